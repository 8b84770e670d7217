"""CLI commands, one module each (see :mod:`openfmnav.cli`)."""
