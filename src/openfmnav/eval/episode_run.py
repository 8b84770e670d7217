"""One episode in a worker: run it, record it, and the ground truth logged beside it.

Per episode the runner draws a seed from the run seed and the episode id (same seed whatever the
worker or the order), resets the environment with the episode, resets the agent with the
instruction (and the target categories, which only baselines read), and steps until the
environment ends the episode. Ground-truth facts the agent never sees (distance to goal, whether
a target is in view) are logged beside its actions for the failure analysis.
:mod:`openfmnav.eval.worker` (the pool's side) and :mod:`openfmnav.eval.sequence_run` (goal
sequences) both run episodes with :func:`run_episode`.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import math
import time
import zlib
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from openfmnav.eval.failures import categorize
from openfmnav.types import Action

if TYPE_CHECKING:
    from openfmnav.agent import Agent
    from openfmnav.envs.base import NavEnv

log = logging.getLogger(__name__)

# Failure-analysis thresholds: they sort finished episodes into failure categories and never
# change an action, so they are not agent decisions and not in tuning/decisions.yaml.
# Share of the frame the target's pixels must cover to count as "in view". Hand-set with the
# failure categories (70b81e7), not swept: 0.002 is about 600 pixels of a 640x480 frame.
VISIBLE_SHARE = 0.002
# A target in view with a median depth of its pixels within this range (m) was detectable.
# Hand-set with the detection split (9900416), not swept.
DETECTABLE_RANGE_M = 3.0


def episode_seed(run_seed: int, episode_id: str) -> int:
    """Seed of one episode: stable across workers, orders and machines."""
    return zlib.crc32(f"{int(run_seed)}:{episode_id}".encode()) & 0x7FFFFFFF


def episode_hashes(episodes: Sequence[Any]) -> dict[str, str]:
    """SHA-256 of each episode's canonical JSON, by episode id (dataclasses or mappings)."""
    out: dict[str, str] = {}
    for ep in episodes:
        is_record = dataclasses.is_dataclass(ep) and not isinstance(ep, type)
        data = _fields(ep) if is_record else ep
        text = json.dumps(data, sort_keys=True, separators=(",", ":"), default=str)
        out[episode_id(ep)] = hashlib.sha256(text.encode("utf-8")).hexdigest()
    return out


def _fields(record: Any) -> Any:
    """A dataclass instance as a dict for hashing: the same JSON as :func:`dataclasses.asdict`
    (run.json hashes of older runs stay valid) without its recursive deep copy, which was most
    of the time of hashing 100,000 episodes. Fields that hold anything but scalars and flat
    lists, tuples or dicts of scalars go through :func:`dataclasses.asdict` as before."""
    values = {f.name: getattr(record, f.name) for f in dataclasses.fields(record)}
    return values if all(_flat(v) for v in values.values()) else dataclasses.asdict(record)


_SCALARS = frozenset({str, int, float, bool, type(None)})


def _flat(value: Any) -> bool:
    kind = type(value)
    if kind in _SCALARS:
        return True
    if kind is tuple or kind is list:
        return all(type(v) in _SCALARS for v in value)
    if kind is dict:
        return all(type(v) in _SCALARS for v in value.values())
    return False


def episode_id(ep: Any) -> str:
    """Id of a unit of work: an episode's ``episode_id``, a goal sequence's ``sequence_id``."""
    return str(
        getattr(ep, "episode_id", None)
        or getattr(ep, "sequence_id", None)
        or (ep.get("episode_id") if isinstance(ep, dict) else ep)
    )


def episode_meta(ep: Any) -> dict[str, Any]:
    """Instruction, kind and targets of an episode object (H1's ``Episode`` or a look-alike)."""
    get = (
        (lambda k, d=None: ep.get(k, d))
        if isinstance(ep, Mapping)
        else (lambda k, d=None: getattr(ep, k, d))
    )
    category = get("object_category")
    instruction = str(get("instruction") or "").strip() or (f"{category}" if category else "")
    cats = tuple(get("target_categories") or ()) or ((category,) if category else ())
    return {
        "episode_id": episode_id(ep),
        "scene_id": get("scene_id"),
        "instruction": instruction,
        "object_category": category,
        "target_categories": list(cats),
        "targets": [int(t) for t in (get("targets") or ())],
        "kind": str(get("kind") or ("objectnav" if category else "free-form")),
        "geodesic_distance": (get("info") or {}).get("geodesic_distance")
        if isinstance(get("info"), Mapping)
        else None,
    }


def _target_share(obs: Any, targets: set[int]) -> float:
    sem = getattr(obs, "semantic", None)
    if sem is None or not targets:
        return 0.0
    ids = np.asarray(sem.instance_ids)
    if ids.size == 0:
        return 0.0
    return float(np.isin(ids, list(targets)).sum()) / float(ids.size)


def _target_near(obs: Any, targets: set[int], range_m: float = DETECTABLE_RANGE_M) -> bool:
    """Whether a target covers ``VISIBLE_SHARE`` of the frame at a median depth within range."""
    sem = getattr(obs, "semantic", None)
    if sem is None or not targets:
        return False
    ids = np.asarray(sem.instance_ids)
    depth = np.asarray(getattr(obs, "depth_m", np.zeros(0)))
    if ids.size == 0 or depth.shape != ids.shape:
        return False
    for t in targets:
        mask = ids == t
        if mask.sum() < VISIBLE_SHARE * ids.size:
            continue
        d = depth[mask]
        d = d[np.isfinite(d) & (d > 0)]
        if d.size and float(np.median(d)) <= range_m:
            return True
    return False


def _true_pose(env: Any, obs: Any) -> Any:
    """The environment's true pose when it has one (observed poses may drift), else the
    observation's."""
    pose = getattr(env, "pose", None)
    return pose if pose is not None and hasattr(pose, "x_m") else obs.pose


def _reset_agent(agent: Agent, meta: Mapping[str, Any], seed: int) -> None:
    from openfmnav.agent import reset_accepts_seed

    kwargs: dict[str, Any] = {"target_categories": list(meta["target_categories"])}
    if reset_accepts_seed(agent):
        kwargs["seed"] = seed
    agent.reset(meta["instruction"], **kwargs)


StepCallback = Callable[[int, Any, Action, Any, Mapping[str, Any], Any], None]


def run_episode(
    env: NavEnv,
    agent: Agent,
    episode: Any,
    *,
    seed: int = 0,
    on_step: StepCallback | None = None,
    max_steps: int = 100_000,
    reset_options: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """Run one episode and return its record (JSON-able).

    Parameters
    ----------
    env : NavEnv
        Reset with ``options={"episode": episode}``.
    agent : Agent
        Reset with the episode's instruction (and target categories, for baselines).
    episode
        An episode object (``episode_id``, ``instruction``, ``object_category``,
        ``target_categories``, ``targets``).
    seed : int
        Seed for the environment and the agent.
    on_step : callable, optional
        ``on_step(t, observation, action, step_info, env_info, agent)`` after each step, with
        the observation the action was chosen on (videos use it).
    max_steps : int
        Safety bound if the environment never ends the episode.
    reset_options : mapping, optional
        More options for ``env.reset`` (a goal sequence's ``{"continue_sensors": True}``).

    Returns
    -------
    dict
        ``status`` ``"ok"``; ``metrics`` (from the environment's final ``info["metrics"]``),
        ``steps``, ``called_stop``, ``trajectory``, ``collision_steps``, ``actions``,
        ``distance_to_goal_m`` per step, ``target_first_seen_step``,
        ``target_seen_near_step`` (first step a target was in view within
        :data:`DETECTABLE_RANGE_M`), ``final_nearby`` (the environment's final
        ``info["nearby_objects"]``, None if it gives none), ``agent`` (its
        :meth:`episode_record`), ``failure`` and ``wall_s``. Exceptions propagate (the
        parallel runner records them as errors).
    """
    meta = episode_meta(episode)
    t0 = time.perf_counter()
    obs, info = env.reset(seed=seed, options={**(reset_options or {}), "episode": episode})
    _reset_agent(agent, meta, seed)
    targets = set(meta["targets"])
    first_seen: int | None = 0 if _target_share(obs, targets) >= VISIBLE_SHARE else None
    seen_near: int | None = 0 if _target_near(obs, targets) else None
    trajectory: list[list[float]] = []
    actions: list[str] = []
    collisions: list[int] = []
    dtg: list[float | None] = []
    modes: list[dict[str, Any]] = []
    fallbacks = 0
    called_stop = False
    t = 0
    metrics: dict[str, Any] = {}
    while t < max_steps:
        p = _true_pose(env, obs)
        trajectory.append([round(p.x_m, 3), round(p.y_m, 3), round(p.yaw_rad, 3)])
        action, step_info = agent.act(obs)
        action = Action.parse(action)
        mode = getattr(step_info, "mode", "") or ""
        label = getattr(step_info, "goal_label", None)
        if not modes or modes[-1]["mode"] != mode or modes[-1]["goal"] != label:
            modes.append({"mode": mode, "first_step": t, "last_step": t, "goal": label})
        else:
            modes[-1]["last_step"] = t
        fallbacks += len(getattr(step_info, "fallbacks", ()) or ())
        prev_obs = obs
        obs, _reward, terminated, truncated, info = env.step(action)
        actions.append(action.name)
        if info.get("collision"):
            collisions.append(t)
        d = info.get("distance_to_goal_m")
        dtg.append(round(float(d), 3) if d is not None and math.isfinite(float(d)) else None)
        if on_step is not None:
            on_step(t, prev_obs, action, step_info, info, agent)
        if first_seen is None and _target_share(obs, targets) >= VISIBLE_SHARE:
            first_seen = t + 1
        if seen_near is None and first_seen is not None and _target_near(obs, targets):
            seen_near = t + 1
        t += 1
        if action == Action.STOP:
            called_stop = True
        if terminated or truncated:
            metrics = dict(info.get("metrics") or {})
            break
    p = _true_pose(env, obs)
    trajectory.append([round(p.x_m, 3), round(p.y_m, 3), round(p.yaw_rad, 3)])
    rec: dict[str, Any] = {
        **meta,
        "seed": seed,
        "status": "ok",
        "error": None,
        "metrics": metrics,
        "steps": t,
        "max_steps": getattr(getattr(env, "config", None), "max_steps", None),
        "called_stop": called_stop,
        "target_first_seen_step": first_seen,
        "target_seen_near_step": seen_near,
        "final_nearby": info.get("nearby_objects"),
        "trajectory": trajectory,
        "actions": actions,
        "collision_steps": collisions,
        "distance_to_goal_m": dtg,
        "modes": modes,
        "step_fallbacks": fallbacks,
        "agent": agent.episode_record() if hasattr(agent, "episode_record") else {},
    }
    rec["failure"] = categorize(rec)
    rec["wall_s"] = round(time.perf_counter() - t0, 3)
    return rec


def error_record(episode: Any, seed: int, exc: BaseException | str, tb: str = "") -> dict[str, Any]:
    """The record of an episode that raised (or whose worker died)."""
    meta = episode_meta(episode)
    message = exc if isinstance(exc, str) else f"{type(exc).__name__}: {exc}"
    return {
        **meta,
        "seed": seed,
        "status": "error",
        "error": message,
        "traceback": tb,
        "metrics": {},
        "steps": 0,
        "failure": "error",
        "agent": {},
    }


# ----------------------------------------------------------------------------------------------
# Workers (module-level so that spawned processes and Ray can import them)
