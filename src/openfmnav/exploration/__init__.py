"""openfmnav.exploration."""
