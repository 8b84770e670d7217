"""openfmnav.eval."""
