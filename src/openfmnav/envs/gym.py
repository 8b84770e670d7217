"""The embedded simulator as a registered Gymnasium environment.

``import openfmnav.envs`` registers ``"openfmnav/ObjectNav-v0"`` (entry point
:class:`ObjectNavEnv`; MuJoCo is imported only when the environment is made) and the goal
sequence form ``"openfmnav/ObjectNavSequence-v0"`` (:mod:`openfmnav.envs.gym_sequence`)::

    import gymnasium
    import openfmnav.envs  # noqa: F401  (registers the id)

    env = gymnasium.make("openfmnav/ObjectNav-v0", episodes="sim-val")
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

Observations are plain arrays in a ``Dict`` space (what Gymnasium tooling expects) rather than
the typed :class:`~openfmnav.types.Observation` that :class:`~openfmnav.envs.sim.env.SimEnv`
returns; that object is ``env.unwrapped.observation`` for the library's agents (not in
``info``, which Gymnasium's checker compares by value).
"""

from __future__ import annotations

import math
import string
from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from openfmnav.types import Action

ENV_ID = "openfmnav/ObjectNav-v0"

#: Characters an instruction may hold (printable ASCII and typographic quotes).
INSTRUCTION_CHARSET = string.printable + "’‘“”"
INSTRUCTION_MAX_CHARS = 512
#: Bound of every pose component in the observation space (metres, radians): finite, as
#: Gymnasium recommends, and far beyond any house.
POSE_LIMIT = 1000.0


class ObjectNavEnv(gymnasium.Env):
    """Gymnasium face of :class:`~openfmnav.envs.sim.env.SimEnv`.

    Parameters
    ----------
    config : SimConfig, mapping or None
        Simulator settings (a mapping is read as the ``sim`` section of a config, validated).
    episodes : str or sequence of Episode
        Split name, episode file or list that ``reset`` draws from (``options`` as in
        :meth:`SimEnv.reset <openfmnav.envs.sim.env.SimEnv.reset>` choose one).
    render_mode : None
        No render modes; the RGB view is in the observation.

    Observation space (``Dict``)
    ----------------------------
    rgb : (H, W, 3) uint8
    depth : (H, W, 1) float32, metres along the optical axis in [0, max_depth_m]; 0 is "no
        reading"
    pose : (3,) float32, (x_m, y_m, yaw_rad) in the world frame
    tilt : (1,) float32, camera pitch in radians (positive up)
    instruction : Text, the episode's instruction

    Action space: ``Discrete(6)``, the values of :class:`~openfmnav.types.Action` (0 STOP,
    1 MOVE_FORWARD, 2 TURN_LEFT, 3 TURN_RIGHT, 4 LOOK_UP, 5 LOOK_DOWN). Reward is
    :class:`SimEnv`'s (0 until the end, success at the end).
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        config: Any = None,
        episodes: str | Sequence[Any] = "sim-val",
        render_mode: str | None = None,
    ) -> None:
        from openfmnav.config import Config, SimConfig, config_from_dict

        if render_mode is not None:
            raise ValueError(f"render_mode must be None (no render modes), got {render_mode!r}")
        if config is None:
            sim = SimConfig()
        elif isinstance(config, SimConfig):
            sim = config
        elif isinstance(config, Config):
            sim = config.sim
        elif isinstance(config, Mapping):
            sim = config_from_dict({"sim": dict(config)}).sim
        else:
            raise ValueError(f"config must be a SimConfig or a mapping, got {type(config)}")
        self.config = sim
        self.render_mode = render_mode
        self._episodes = episodes
        self._sim: Any = None  # built on first reset: no MuJoCo before it is needed
        #: The last typed observation (what the library's agents take).
        self.observation: Any = None
        h, w = sim.height_px, sim.width_px
        self.observation_space = spaces.Dict(
            {
                "rgb": spaces.Box(0, 255, (h, w, 3), np.uint8),
                "depth": spaces.Box(0.0, float(sim.max_depth_m), (h, w, 1), np.float32),
                "pose": spaces.Box(-POSE_LIMIT, POSE_LIMIT, (3,), np.float32),
                "tilt": spaces.Box(-math.pi / 2, math.pi / 2, (1,), np.float32),
                "instruction": spaces.Text(
                    INSTRUCTION_MAX_CHARS, min_length=0, charset=INSTRUCTION_CHARSET
                ),
            }
        )
        self.action_space = spaces.Discrete(len(Action))

    @property
    def sim(self) -> Any:
        """The wrapped :class:`SimEnv` (made on first use)."""
        if self._sim is None:
            from openfmnav.envs.sim.env import SimEnv

            self._sim = SimEnv(self.config, self._episodes)
        return self._sim

    def _obs(self, obs: Any) -> dict[str, Any]:
        sim = self.sim
        instruction = sim.episode.instruction if sim.episode is not None else ""
        depth = np.nan_to_num(np.asarray(obs.depth_m, np.float32), nan=0.0)
        depth = np.clip(depth, 0.0, float(self.config.max_depth_m))
        return {
            "rgb": np.asarray(obs.rgb, np.uint8),
            "depth": depth[..., None],
            "pose": np.array([obs.pose.x_m, obs.pose.y_m, obs.pose.yaw_rad], np.float32),
            "tilt": np.array([obs.tilt_rad], np.float32),
            "instruction": instruction[:INSTRUCTION_MAX_CHARS],
        }

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        super().reset(seed=seed)
        # SimEnv draws its episode from its own generator, seeded here the same way.
        obs, info = self.sim.reset(seed=seed, options=options)
        self.observation = obs
        return self._obs(obs), {k: v for k, v in info.items() if k != "observation"}

    def step(self, action: Any) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.sim.step(Action(int(action)))
        self.observation = obs
        info = {k: v for k, v in info.items() if k != "observation"}  # it is self.observation
        return self._obs(obs), float(reward), bool(terminated), bool(truncated), info

    def close(self) -> None:
        if self._sim is not None:
            self._sim.close()
        super().close()


#: The goal-sequence form (:class:`openfmnav.envs.gym_sequence.SequenceNavEnv`).
SEQUENCE_ENV_ID = "openfmnav/ObjectNavSequence-v0"


def register() -> None:
    """Register :data:`ENV_ID` and :data:`SEQUENCE_ENV_ID` with Gymnasium (once; no simulator
    import)."""
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point="openfmnav.envs.gym:ObjectNavEnv")
    if SEQUENCE_ENV_ID not in gymnasium.registry:
        gymnasium.register(
            id=SEQUENCE_ENV_ID, entry_point="openfmnav.envs.gym_sequence:SequenceNavEnv"
        )
