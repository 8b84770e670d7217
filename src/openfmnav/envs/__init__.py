"""openfmnav.envs: environments. Importing it registers ``"openfmnav/ObjectNav-v0"`` with
Gymnasium (:mod:`openfmnav.envs.gym`; the simulator itself is imported when the environment is
made)."""

from openfmnav.envs.gym import ENV_ID, register

register()

__all__ = ["ENV_ID", "register"]
