"""The embedded simulator as a Gymnasium-style environment (see :mod:`openfmnav.envs.base`).

``SimEnv.reset(*, seed=None, options={"episode": Episode})`` loads the episode's house
(generated from its seed, compiled into MuJoCo, cached while the house stays the same), puts the
agent at the start pose and returns the first :class:`~openfmnav.types.Observation`.
``SimEnv.step(action)`` applies one Habitat ObjectNav action:

* ``MOVE_FORWARD``: 0.25 m along the heading, unless the agent disc (radius 0.18 m) would touch
  an obstacle on the way; then it stays where it is (no sliding) and ``info["collision"]`` is
  True;
* ``TURN_LEFT`` / ``TURN_RIGHT``: ±30° of yaw;
* ``LOOK_UP`` / ``LOOK_DOWN``: ±30° of camera tilt, limited to ±60°;
* ``STOP``: ends the episode (``terminated``); after 500 steps it is cut (``truncated``).

Every observation has RGB, depth in metres (0 outside ``[min_depth_m, max_depth_m]``), the pose
and tilt (odometry), and the ground-truth instance segmentation. The final ``info`` carries
``"metrics"`` (Habitat Success / SPL / SoftSPL / DistanceToGoal and ``success_1m``, see
:mod:`openfmnav.nav_metrics`) and ``"nearby_objects"`` (ground truth for the failure analysis:
the objects whose footprint is within :data:`NEARBY_M` of the agent at the end).

Sensor errors (``sim.depth_noise_m``, ``sim.pose_drift_m_per_m``; ``None`` or 0 is off): the
observed depth gets Gaussian noise of sd ``depth_noise_m * (depth / 1 m)**2`` (structured-light
and stereo depth error grows with the square of the range) before the range cut; the observed
position drifts: each forward move of length ``L`` adds ``L * (b + e)`` to an offset, with ``b``
a per-episode bias of norm ``pose_drift_m_per_m`` in a random direction and ``e`` per-move
noise of sd ``pose_drift_m_per_m / 2`` per axis (dead reckoning that is wrong by about that much
per metre). Both come from a generator seeded at ``reset(seed=...)``; the true pose (metrics,
collisions, :attr:`SimEnv.pose`) never drifts.
"""

from __future__ import annotations

import dataclasses
import logging
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from openfmnav import nav_metrics as M
from openfmnav.config import SimConfig
from openfmnav.envs.sim.builder import BuiltHouse, build_model
from openfmnav.envs.sim.episodes import Episode, load_episodes
from openfmnav.envs.sim.house import House, generate_house
from openfmnav.envs.sim.navigation import NavGrid, build_nav_grid
from openfmnav.envs.sim.render import HouseRenderer
from openfmnav.types import Action, CameraIntrinsics, ObjectLabel, Observation, Pose, SemanticFrame

log = logging.getLogger(__name__)

#: Objects within this distance (m, agent centre to footprint) are listed in the final info.
NEARBY_M = 1.5

#: Reward terms (Habitat's ObjectNav reward: distance reduction, slack, success bonus).
SLACK_REWARD = -0.01
SUCCESS_REWARD = 2.5


def _wrap(a: float) -> float:
    """Angle wrapped to (-pi, pi]."""
    w = math.atan2(math.sin(a), math.cos(a))
    return math.pi if w == -math.pi else w


class SimEnv:
    """The embedded MuJoCo household simulator (Gymnasium-style).

    Parameters
    ----------
    config : SimConfig or None
        Sensor and motion settings; defaults are Habitat ObjectNav's.
    episodes : str, sequence of Episode, or None
        Where ``reset`` draws an episode from when ``options`` names none: a split name or
        episode file (default ``"sim-val"``), or a list. Loaded on first use.

    Attributes
    ----------
    house : House or None
        The current house (after ``reset``).
    episode : Episode or None
        The current episode.
    nav : NavGrid or None
        Navigability of the current house.
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(
        self, config: SimConfig | None = None, episodes: str | Sequence[Episode] | None = None
    ) -> None:
        self.config = config if config is not None else SimConfig()
        if not isinstance(self.config, SimConfig):
            raise ValueError(f"config must be a SimConfig, got {type(self.config).__name__}")
        self._episode_source = episodes if episodes is not None else "sim-val"
        self._episode_list: list[Episode] | None = None
        self.house: House | None = None
        self.episode: Episode | None = None
        self.nav: NavGrid | None = None
        self._built: BuiltHouse | None = None
        self._renderer: HouseRenderer | None = None
        self._labels: dict[int, ObjectLabel] = {}
        self._generated_seed: tuple[int, str] | None = None
        self.np_random = np.random.default_rng()
        self.intrinsics = CameraIntrinsics(
            self.config.width_px, self.config.height_px, self.config.hfov_deg
        )
        self._x = self._y = self._yaw = self._tilt = 0.0
        self._steps = 0
        self._path_m = 0.0
        self._collisions = 0
        self._done = True
        self._field: np.ndarray | None = None
        self._d0 = math.nan
        self._dist = math.nan
        self._depth_noise_m = float(self.config.depth_noise_m or 0.0)
        self._drift_m_per_m = float(self.config.pose_drift_m_per_m or 0.0)
        self._noise_rng = np.random.default_rng(0)
        self._drift_xy = np.zeros(2)
        self._drift_bias = np.zeros(2)
        self._sensors_started = False  # continue_sensors needs an episode before it

    # -- state -----------------------------------------------------------------------------

    @property
    def pose(self) -> Pose:
        """Agent pose (world frame)."""
        return Pose(self._x, self._y, self._yaw)

    @property
    def tilt_rad(self) -> float:
        return self._tilt

    @property
    def steps(self) -> int:
        return self._steps

    # -- loading ---------------------------------------------------------------------------

    def _episodes(self) -> list[Episode]:
        if self._episode_list is None:
            src = self._episode_source
            self._episode_list = load_episodes(src) if isinstance(src, str) else list(src)
            if not self._episode_list:
                raise ValueError("no episodes to draw from")
        return self._episode_list

    def load_house(self, seed_or_house: int | House, size: str = "standard") -> House:
        """Make current the house of a seed (generated, of ``size``) or a given :class:`House`.

        The compiled model is kept while the house stays the same.
        """
        if isinstance(seed_or_house, House):
            house = seed_or_house
            if house is self.house and self._renderer is not None:
                return house
        else:
            seed = seed_or_house
            if self._renderer is not None and self._generated_seed == (seed, size):
                assert self.house is not None
                return self.house
            house = generate_house(seed, size)
        nav = build_nav_grid(
            house,
            agent_radius_m=self.config.agent_radius_m,
            view_point_radius_m=self.config.view_point_radius_m,
        )
        built = build_model(
            house,
            offscreen_wh=(self.config.width_px, self.config.height_px),
            fovy_deg=self.intrinsics.vfov_deg,
        )
        if self._renderer is not None:
            self._renderer.close()
        self._renderer = HouseRenderer(built, self.config.width_px, self.config.height_px)
        self.house, self.nav, self._built = house, nav, built
        self._generated_seed = (
            None if isinstance(seed_or_house, House) else (house.seed, house.size)
        )
        self._labels = house.labels
        log.debug(
            "loaded %s: %d rooms, %d objects, %d geoms",
            house.scene_id,
            len(house.rooms),
            len(house.objects),
            built.model.ngeom,
        )
        return house

    # -- Gymnasium API ---------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: Mapping[str, Any] | None = None
    ) -> tuple[Observation, dict[str, Any]]:
        """Start an episode.

        Parameters
        ----------
        seed : int or None
            Seeds ``self.np_random`` (used to draw an episode when ``options`` names none).
        options : mapping or None
            ``{"episode": Episode or its dict}`` or ``{"episode_id": str}`` (from the episode
            source); neither draws one at random. ``{"house": House}`` runs the episode in that
            house instead of the one generated from its ``house_seed`` (hand-made test worlds).
            ``{"continue_sensors": True}``: the next goal of a session in the same house, from
            where the last one ended: the odometry drift and the sensor noise go on from where
            they were (a robot's dead reckoning does not restart between requests), instead of
            starting afresh.

        Returns
        -------
        (Observation, dict)
            The first observation and ``info`` (``"episode"``, ``"distance_to_goal_m"``,
            ``"collision"`` False, ``"step"`` 0).

        Raises
        ------
        ValueError
            For an unknown option, an episode whose targets are not in its house, or a start
            that is not free.
        """
        if seed is not None:
            self.np_random = np.random.default_rng(seed)
        options = dict(options or {})
        unknown = set(options) - {"episode", "episode_id", "house", "continue_sensors"}
        if unknown:
            raise ValueError(
                f"unknown reset option(s) {sorted(unknown)} "
                "(allowed: 'episode', 'episode_id', 'house', 'continue_sensors')"
            )
        ep = options.get("episode")
        if ep is None and "episode_id" in options:
            wanted = str(options["episode_id"])
            found = [e for e in self._episodes() if e.episode_id == wanted]
            if not found:
                raise ValueError(f"no episode with id {wanted!r}")
            ep = found[0]
        if ep is None:
            eps = self._episodes()
            ep = eps[int(self.np_random.integers(len(eps)))]
        if isinstance(ep, Mapping):
            ep = Episode.from_dict(ep)
        if not isinstance(ep, Episode):
            raise ValueError(f"options['episode'] must be an Episode, got {type(ep).__name__}")
        given = options.get("house")
        if given is not None and not isinstance(given, House):
            raise ValueError(f"options['house'] must be a House, got {type(given).__name__}")
        house = (
            self.load_house(given)
            if given is not None
            else self.load_house(ep.house_seed, ep.house_size)
        )
        assert self.nav is not None
        ids = {o.instance_id for o in house.objects}
        missing = [t for t in ep.targets if t not in ids]
        if missing:
            raise ValueError(
                f"episode {ep.episode_id!r}: targets {missing} are not objects of {house.scene_id}"
            )
        x, y = ep.start_xy
        if not self.nav.is_free(x, y):
            raise ValueError(
                f"episode {ep.episode_id!r}: start ({x:.2f}, {y:.2f}) is not free "
                f"in {house.scene_id}"
            )
        self.episode = ep
        self._x, self._y, self._yaw, self._tilt = float(x), float(y), _wrap(ep.start_yaw_rad), 0.0
        self._steps = 0
        self._path_m = 0.0
        self._collisions = 0
        self._done = False
        self._field = self.nav.target_field(ep.targets)
        self._d0 = self._distance()
        self._dist = self._d0
        if not (options.get("continue_sensors") and self._sensors_started):
            self._reset_sensor_errors(seed)
        self._sensors_started = True
        if not math.isfinite(self._d0):
            raise ValueError(f"episode {ep.episode_id!r}: no target is reachable from the start")
        obs = self._observe()
        info = {
            "episode": ep.to_dict(),
            "distance_to_goal_m": self._dist,
            "collision": False,
            "step": 0,
        }
        return obs, info

    def step(
        self, action: Action | int | str
    ) -> tuple[Observation, float, bool, bool, dict[str, Any]]:
        """Apply one action; see the module docstring.

        Raises
        ------
        ValueError
            If ``action`` is not an :class:`~openfmnav.types.Action` (or its int or name).
        RuntimeError
            If called before ``reset`` or after the episode ended.
        """
        a = Action.parse(action)
        if self._done or self.episode is None:
            raise RuntimeError("episode is over (or not started): call reset() first")
        assert self.nav is not None
        cfg = self.config
        collision = False
        if a == Action.MOVE_FORWARD:
            nx = self._x + cfg.forward_step_m * math.cos(self._yaw)
            ny = self._y + cfg.forward_step_m * math.sin(self._yaw)
            if self.nav.move_allowed((self._x, self._y), (nx, ny)):
                self._x, self._y = nx, ny
                self._path_m += cfg.forward_step_m
                self._drift(cfg.forward_step_m)
            else:
                collision = True
                self._collisions += 1
        elif a == Action.TURN_LEFT:
            self._yaw = _wrap(self._yaw + math.radians(cfg.turn_deg))
        elif a == Action.TURN_RIGHT:
            self._yaw = _wrap(self._yaw - math.radians(cfg.turn_deg))
        elif a in (Action.LOOK_UP, Action.LOOK_DOWN):
            sign = 1.0 if a == Action.LOOK_UP else -1.0
            lim = math.radians(cfg.max_tilt_deg)
            self._tilt = float(np.clip(self._tilt + sign * math.radians(cfg.tilt_deg), -lim, lim))
            # Snap to the tilt grid so repeated looks return exactly to level.
            self._tilt = round(self._tilt, 12)
        self._steps += 1
        prev = self._dist
        self._dist = self._distance()
        terminated = a == Action.STOP
        truncated = (not terminated) and self._steps >= cfg.max_steps
        reward = (prev - self._dist if math.isfinite(prev - self._dist) else 0.0) + SLACK_REWARD
        info: dict[str, Any] = {
            "collision": collision,
            "distance_to_goal_m": self._dist,
            "step": self._steps,
            "episode": self.episode.to_dict(),
        }
        if terminated or truncated:
            self._done = True
            m = M.episode_metrics(
                called_stop=terminated,
                final_distance_m=self._dist,
                shortest_m=self._d0,
                path_m=self._path_m,
                steps=self._steps,
                collisions=self._collisions,
                threshold_m=cfg.success_distance_m,
            )
            if m["success"]:
                reward += SUCCESS_REWARD
            info["metrics"] = m
            info["nearby_objects"] = self.nearby_objects()
        return self._observe(), float(reward), terminated, truncated, info

    def close(self) -> None:
        """Free the renderer (idempotent)."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __enter__(self) -> SimEnv:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    # -- observations ----------------------------------------------------------------------

    def _distance(self) -> float:
        assert self.nav is not None and self._field is not None
        assert self.episode is not None
        return self.nav.agent_distance(self._field, self._x, self._y, self.episode.targets)

    def distance_to_goal(self) -> float:
        """Geodesic distance (metres) from the agent to the nearest view point of any target."""
        return self._dist

    def render_view(
        self,
        x_m: float,
        y_m: float,
        yaw_rad: float,
        tilt_rad: float = 0.0,
        *,
        instances: bool = True,
    ) -> Observation:
        """Observation from an arbitrary pose in the current house (does not move the agent)."""
        if self._renderer is None:
            raise RuntimeError("no house loaded: call reset() or load_house() first")
        fr = self._renderer.render(
            x_m, y_m, self.config.camera_height_m, yaw_rad, tilt_rad, instances=instances
        )
        depth = fr.depth_m
        bad = (depth < self.config.min_depth_m) | (depth > self.config.max_depth_m)
        depth = np.where(bad, np.float32(0.0), depth).astype(np.float32)
        sem = None
        if fr.instance_ids is not None:
            sem = SemanticFrame(instance_ids=fr.instance_ids, objects=self._labels)
        return Observation(
            rgb=fr.rgb,
            depth_m=depth,
            pose=Pose(x_m, y_m, yaw_rad),
            tilt_rad=tilt_rad,
            intrinsics=self.intrinsics,
            camera_height_m=self.config.camera_height_m,
            semantic=sem,
        )

    def nearby_objects(self, radius_m: float = NEARBY_M) -> list[dict[str, Any]]:
        """Objects whose footprint is within ``radius_m`` of the agent's true position.

        Returns
        -------
        list of dict
            ``instance_id``, ``category``, ``distance_m`` (agent centre to the footprint
            rectangle, 0 inside it) and ``target`` (an instance of the episode's goal),
            nearest first.
        """
        if self.house is None:
            return []
        targets = set(self.episode.targets) if self.episode is not None else set()
        out = []
        for o in self.house.objects:
            hx, hy = o.half_extents_xy
            a = o.yaw_rad - math.pi / 2
            dx, dy = self._x - o.x_m, self._y - o.y_m
            # Into the object's frame (width along u, depth along v), as footprint_corners.
            u = math.cos(a) * dx + math.sin(a) * dy
            v = -math.sin(a) * dx + math.cos(a) * dy
            d = math.hypot(max(abs(u) - hx, 0.0), max(abs(v) - hy, 0.0))
            if d <= radius_m:
                out.append(
                    {
                        "instance_id": o.instance_id,
                        "category": o.category,
                        "distance_m": round(d, 3),
                        "target": o.instance_id in targets,
                    }
                )
        out.sort(key=lambda r: (r["distance_m"], r["instance_id"]))
        return out

    # -- sensor errors ---------------------------------------------------------------------

    def _reset_sensor_errors(self, seed: int | None) -> None:
        self._drift_xy = np.zeros(2)
        self._drift_bias = np.zeros(2)
        if self._depth_noise_m <= 0 and self._drift_m_per_m <= 0:
            return  # perfect sensors draw nothing (np_random's stream stays as it was)
        base = int(seed) if seed is not None else int(self.np_random.integers(2**31))
        self._noise_rng = np.random.default_rng([base, 0x5E7507])
        if self._drift_m_per_m > 0:
            angle = float(self._noise_rng.uniform(0.0, 2.0 * math.pi))
            self._drift_bias = self._drift_m_per_m * np.array([math.cos(angle), math.sin(angle)])

    def _drift(self, moved_m: float) -> None:
        if self._drift_m_per_m <= 0:
            return
        e = self._noise_rng.normal(0.0, self._drift_m_per_m / 2.0, size=2)
        self._drift_xy = self._drift_xy + moved_m * (self._drift_bias + e)

    def _observe(self) -> Observation:
        obs = self.render_view(self._x, self._y, self._yaw, self._tilt)
        if self._depth_noise_m <= 0 and self._drift_m_per_m <= 0:
            return obs
        depth = obs.depth_m
        if self._depth_noise_m > 0:
            # Noise on the true depth, then the sensor's range cut (readings pushed out of
            # range are lost, as on a real sensor).
            fr_depth = depth
            valid = fr_depth > 0
            sd = self._depth_noise_m * np.square(fr_depth, dtype=np.float32)
            noisy = fr_depth + sd * self._noise_rng.standard_normal(
                fr_depth.shape, dtype=np.float32
            )
            bad = (noisy < self.config.min_depth_m) | (noisy > self.config.max_depth_m) | ~valid
            depth = np.where(bad, np.float32(0.0), noisy).astype(np.float32)
        pose = Pose(
            self._x + float(self._drift_xy[0]), self._y + float(self._drift_xy[1]), self._yaw
        )
        return dataclasses.replace(obs, depth_m=depth, pose=pose)
