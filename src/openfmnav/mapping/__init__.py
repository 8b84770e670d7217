"""openfmnav.mapping."""
