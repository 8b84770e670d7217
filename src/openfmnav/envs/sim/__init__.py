"""openfmnav.envs.sim."""
