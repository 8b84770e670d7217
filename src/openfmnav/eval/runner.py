"""Episode runner: one episode (:func:`run_episode`), a resumable parallel run (:func:`evaluate`).

The runner knows no simulator and no agent: a :class:`RunSpec` names a *builder*
(``"module:function"``, default :func:`openfmnav.factory.build_env_and_agent`) that every worker
calls once to make its environment and agent, so workers can be processes (multiprocessing
``spawn``), Ray tasks or the calling process, and tests can run the same code on a toy world.

Per episode the runner draws a seed from the run seed and the episode id (same seed whatever the
worker or the order), resets the environment with the episode, resets the agent with the
instruction (and the target categories, which only baselines read), and steps until the
environment ends the episode. Ground-truth facts the agent never sees (distance to goal, whether
a target is in view) are logged beside its actions for the failure analysis.
"""

from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import importlib
import logging
import math
import multiprocessing as mp
import time
import traceback
import zlib
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from openfmnav.eval.failures import categorize
from openfmnav.eval.records import RunDir, write_json
from openfmnav.eval.summary import format_table, run_name, summarize
from openfmnav.types import Action

log = logging.getLogger(__name__)

DEFAULT_BUILDER = "openfmnav.factory:build_env_and_agent"
EXECUTORS: tuple[str, ...] = ("process", "ray")
# Share of the frame the target's pixels must cover to count as "in view" (failure analysis).
VISIBLE_SHARE = 0.002
# A target in view with a median depth of its pixels within this range (m) was detectable.
DETECTABLE_RANGE_M = 3.0


@dataclass(frozen=True)
class RunSpec:
    """What a worker needs to build its environment and agent (picklable, JSON-able).

    Attributes
    ----------
    agent : str
        Agent name (``openfmnav``, ``fbe``, ``random``).
    ablations : tuple of str
        Ablations of the OpenFMNav agent.
    config : dict
        The full config as a plain dict (:func:`openfmnav.config.config_to_dict`).
    builder : str
        ``"module:function"``; ``function(spec) -> (env, agent)``.
    seed : int
        Run seed; each episode's seed derives from it and the episode id.
    options : dict
        Extra builder options (JSON-able).
    """

    agent: str
    ablations: tuple[str, ...] = ()
    config: Mapping[str, Any] = field(default_factory=dict)
    builder: str = DEFAULT_BUILDER
    seed: int = 0
    options: Mapping[str, Any] = field(default_factory=dict)

    def identity(self, episodes: str) -> dict[str, Any]:
        """The ``run.json`` identity checked by ``--resume``."""
        return {
            "agent": self.agent,
            "ablations": sorted(self.ablations),
            "config": dict(self.config),
            "episodes": episodes,
            "seed": self.seed,
            "builder": self.builder,
            "options": dict(self.options),
        }


def load_builder(path: str) -> Callable[[RunSpec], tuple[Any, Any]]:
    """Import ``"module:function"``.

    Raises
    ------
    ValueError
        If ``path`` is not of that form or does not name a callable.
    """
    mod_name, sep, fn_name = path.partition(":")
    if not sep or not mod_name or not fn_name:
        raise ValueError(f"builder must be 'module:function', got {path!r}")
    module = importlib.import_module(mod_name)
    fn = getattr(module, fn_name, None)
    if not callable(fn):
        raise ValueError(f"builder {path!r} names no function")
    return fn


def episode_seed(run_seed: int, episode_id: str) -> int:
    """Seed of one episode: stable across workers, orders and machines."""
    return zlib.crc32(f"{int(run_seed)}:{episode_id}".encode()) & 0x7FFFFFFF


def episode_id(ep: Any) -> str:
    return str(
        getattr(ep, "episode_id", None) or (ep.get("episode_id") if isinstance(ep, dict) else ep)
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


def _reset_agent(agent: Any, meta: Mapping[str, Any], seed: int) -> None:
    from openfmnav.agent import reset_accepts_seed

    kwargs: dict[str, Any] = {"target_categories": list(meta["target_categories"])}
    if reset_accepts_seed(agent):
        kwargs["seed"] = seed
    agent.reset(meta["instruction"], **kwargs)


StepCallback = Callable[[int, Any, Action, Any, Mapping[str, Any], Any], None]


def run_episode(
    env: Any,
    agent: Any,
    episode: Any,
    *,
    seed: int = 0,
    on_step: StepCallback | None = None,
    max_steps: int = 100_000,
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
    obs, info = env.reset(seed=seed, options={"episode": episode})
    _reset_agent(agent, meta, seed)
    targets = set(meta["targets"])
    first_seen: int | None = 0 if _target_share(obs, targets) >= VISIBLE_SHARE else None
    seen_near: int | None = 0 if _target_near(obs, targets) else None
    trajectory: list[list[float]] = []
    actions: list[str] = []
    collisions: list[int] = []
    dtg: list[float | None] = []
    modes: list[list[Any]] = []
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
        if not modes or modes[-1][0] != mode or modes[-1][3] != label:
            modes.append([mode, t, t, label])
        else:
            modes[-1][2] = t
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

_WORKER: dict[str, Any] = {}


def _worker_init(spec: RunSpec) -> None:
    _WORKER.clear()
    _WORKER["spec"] = spec
    env, agent = load_builder(spec.builder)(spec)
    _WORKER["env"] = env
    _WORKER["agent"] = agent


def _worker_run(episode: Any) -> dict[str, Any]:
    spec: RunSpec = _WORKER["spec"]
    seed = episode_seed(spec.seed, episode_id(episode))
    try:
        return run_episode(_WORKER["env"], _WORKER["agent"], episode, seed=seed)
    except Exception as exc:  # noqa: BLE001 - recorded as the episode's error, run continues
        log.warning("episode %s failed: %s", episode_id(episode), exc)
        return error_record(episode, seed, exc, traceback.format_exc())


def run_one(spec: RunSpec, episode: Any) -> dict[str, Any]:
    """Run one episode in this process, building (and caching) the env and agent for ``spec``."""
    if _WORKER.get("spec") != spec:
        _worker_init(spec)
    return _worker_run(episode)


# ----------------------------------------------------------------------------------------------
# The run


@dataclass
class EvalResult:
    summary: dict[str, Any]
    out_dir: Path
    ran: int
    skipped: int


def _progress(total: int, initial: int, enabled: bool) -> Any:
    if not enabled:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, initial=initial, unit="ep", dynamic_ncols=True)


def evaluate(
    spec: RunSpec,
    episodes: Sequence[Any],
    out_dir: str | Path,
    *,
    episodes_source: str,
    workers: int = 1,
    resume: bool = False,
    executor: str = "process",
    address: str | None = None,
    progress: bool = True,
) -> EvalResult:
    """Run ``episodes`` with ``spec``, writing records to ``out_dir`` (see :mod:`.records`).

    Parameters
    ----------
    spec : RunSpec
    episodes : sequence
        Episode objects (picklable).
    out_dir : path
        Output directory; must be empty or absent unless ``resume``.
    episodes_source : str
        Name or path the episodes came from (part of the run's identity).
    workers : int
        Parallel workers. With the ``process`` executor and ``workers == 1`` the episodes run in
        this process (same code, no spawn); more use a ``spawn`` process pool.
    resume : bool
        Skip episodes already recorded in ``out_dir`` (refused if it holds another run).
    executor : {"process", "ray"}
    address : str, optional
        Ray cluster address (``ray`` executor only); default starts or joins a local one.
    progress : bool
        Show a tqdm progress bar.

    Returns
    -------
    EvalResult
        The summary (also written to ``summary.json``), the output dir and counts.

    Raises
    ------
    ValueError
        Unknown executor, ``workers < 1``, an empty episode list or duplicate episode ids.
    RunDirError
        A non-empty ``out_dir`` without ``resume``, or another run's records with it.
    """
    if executor not in EXECUTORS:
        raise ValueError(f"unknown executor {executor!r} (allowed: {', '.join(EXECUTORS)})")
    if int(workers) < 1:
        raise ValueError(f"workers must be at least 1, got {workers!r}")
    if not episodes:
        raise ValueError("no episodes to run")
    ids = [episode_id(e) for e in episodes]
    dup = {i for i in ids if ids.count(i) > 1}
    if dup:
        raise ValueError(f"duplicate episode ids: {sorted(dup)[:5]}")
    run_dir = RunDir(out_dir)
    done = run_dir.open(spec.identity(episodes_source), resume=resume)
    done_ids = {str(r["episode_id"]) for r in done}
    todo = [e for e in episodes if episode_id(e) not in done_ids]
    skipped = len(episodes) - len(todo)
    if skipped:
        log.info("resuming: %d of %d episodes already done", skipped, len(episodes))
    bar = _progress(len(episodes), skipped, progress)
    t0 = time.perf_counter()
    ran = 0
    successes = sum(
        1
        for r in done
        if r.get("episode_id") in set(ids) and (r.get("metrics") or {}).get("success")
    )

    def finish(rec: dict[str, Any]) -> None:
        nonlocal ran, successes
        run_dir.append(rec)
        ran += 1
        successes += bool((rec.get("metrics") or {}).get("success"))
        if bar is not None:
            bar.update(1)
            bar.set_postfix(SR=f"{successes / (skipped + ran):.2f}", last=rec.get("failure"))

    try:
        if executor == "ray":
            from openfmnav.eval.ray_executor import run_ray

            run_ray(spec, todo, finish, workers=workers, address=address)
        elif workers == 1:
            for ep in todo:
                finish(run_one(spec, ep))
        else:
            _run_pool(spec, todo, finish, workers)
    finally:
        run_dir.close()
        if bar is not None:
            bar.close()
    run_info = {
        "agent": spec.agent,
        "ablations": sorted(spec.ablations),
        "episodes": episodes_source,
        "seed": spec.seed,
    }
    records = run_dir.records()
    summary = summarize(records, episode_ids=ids, run=run_info)
    wall = [float(r.get("wall_s", 0.0)) for r in records if r.get("status") == "ok"]
    summary["timing"] = {
        "this_run_wall_s": round(time.perf_counter() - t0, 2),
        "episode_wall_s_mean": round(sum(wall) / len(wall), 3) if wall else None,
        "workers": workers,
        "executor": executor,
    }
    write_json(run_dir.summary_file, summary)
    return EvalResult(summary=summary, out_dir=run_dir.path, ran=ran, skipped=skipped)


def _run_pool(
    spec: RunSpec, todo: Sequence[Any], finish: Callable[[dict[str, Any]], None], workers: int
) -> None:
    """Spawn-process pool with at most ``workers`` episodes in flight.

    An exception inside an episode comes back as that episode's error record (the worker
    catches it). A worker that dies outright (segfault, killed) breaks the pool: the episodes
    that were in flight are rerun one at a time in a fresh pool, so the one that kills its
    worker alone is recorded as an error ("worker process died") and the run goes on.
    """
    ctx = mp.get_context("spawn")
    queue = list(todo)
    solo: set[str] = set()  # suspects of a worker death, run alone
    while queue:
        pool = cf.ProcessPoolExecutor(
            max_workers=min(workers, len(queue)),
            mp_context=ctx,
            initializer=_worker_init,
            initargs=(spec,),
        )
        broken = False
        in_flight: dict[cf.Future[dict[str, Any]], Any] = {}
        try:
            while (queue or in_flight) and not broken:
                while queue and len(in_flight) < workers:
                    alone = episode_id(queue[0]) in solo
                    if in_flight and (
                        alone or any(episode_id(e) in solo for e in in_flight.values())
                    ):
                        break
                    ep = queue.pop(0)
                    try:
                        fut = pool.submit(_worker_run, ep)
                    except cf.process.BrokenProcessPool:
                        # A worker died while we were submitting: this one never started.
                        queue.insert(0, ep)
                        broken = True
                        break
                    in_flight[fut] = ep
                if broken:
                    break
                done, _ = cf.wait(in_flight, return_when=cf.FIRST_COMPLETED)
                for fut in done:
                    ep = in_flight.pop(fut)
                    seed = episode_seed(spec.seed, episode_id(ep))
                    try:
                        finish(fut.result())
                    except cf.process.BrokenProcessPool:
                        broken = True
                        in_flight[fut] = ep  # handled below with the others in flight
                    except Exception as exc:  # noqa: BLE001 - e.g. the builder raised
                        finish(error_record(ep, seed, exc, traceback.format_exc()))
            if broken:
                # Episodes that finished before the pool broke keep their results.
                for fut in list(in_flight):
                    if fut.done() and not fut.cancelled() and fut.exception() is None:
                        finish(fut.result())
                        del in_flight[fut]
                suspects = list(in_flight.values())
                if len(suspects) == 1:
                    ep = suspects[0]
                    seed = episode_seed(spec.seed, episode_id(ep))
                    finish(error_record(ep, seed, "worker process died during the episode"))
                else:
                    solo.update(episode_id(e) for e in suspects)
                    queue[:0] = suspects
                log.warning("a worker process died; restarting the pool")
        finally:
            pool.shutdown(wait=not broken, cancel_futures=True)


def load_summary(path: str | Path) -> dict[str, Any]:
    """The summary of a run directory, computed from its records (so that summaries written
    by older versions show every column), else read from its ``summary.json``.

    Raises
    ------
    FileNotFoundError
        If the directory holds neither.
    """
    import json

    rd = RunDir(path)
    if rd.records_file.exists():
        run = json.loads(rd.run_file.read_text(encoding="utf-8")) if rd.run_file.exists() else {}
        info = {k: run.get(k) for k in ("agent", "ablations", "episodes", "seed")}
        if rd.summary_file.exists():
            old = json.loads(rd.summary_file.read_text(encoding="utf-8"))
            info = old.get("run") or info
        return summarize(rd.records(), run=info)
    if rd.summary_file.exists():
        return dict(json.loads(rd.summary_file.read_text(encoding="utf-8")))
    raise FileNotFoundError(f"{str(path)!r} holds no summary.json or episodes.jsonl")


def compare_table(dirs: Iterable[str | Path]) -> str:
    """One table of several run directories (see :func:`load_summary`)."""
    rows = []
    for d in dirs:
        s = load_summary(d)
        rows.append((f"{run_name(s)} ({Path(d).name})", s))
    return format_table(rows)


def spec_replace(spec: RunSpec, **changes: Any) -> RunSpec:
    return dataclasses.replace(spec, **changes)
