"""openfmnav.envs."""
