"""openfmnav.planning."""
