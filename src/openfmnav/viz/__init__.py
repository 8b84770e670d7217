"""openfmnav.viz."""
