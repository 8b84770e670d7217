"""openfmnav.envs: environments. Importing it registers ``"openfmnav/ObjectNav-v0"`` and the goal
sequence form ``"openfmnav/ObjectNavSequence-v0"`` with Gymnasium (:mod:`openfmnav.envs.gym`,
:mod:`openfmnav.envs.gym_sequence`; the simulator itself is imported when an environment is
made)."""

from openfmnav.envs.gym import ENV_ID, SEQUENCE_ENV_ID, register

register()

__all__ = ["ENV_ID", "SEQUENCE_ENV_ID", "register"]
