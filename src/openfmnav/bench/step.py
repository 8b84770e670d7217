"""``openfmnav bench step``: per-step time of mapping, frontiers and planning.

The observation stream is generated, not recorded: an exact ray-cast box house
(:mod:`openfmnav.envs.boxworld`, 14 × 12 m, six rooms, furniture) at the requested image size,
explored in closed loop by nearest-frontier navigation with this package's own VSSM, frontier
search and planner; so the bench needs no simulator. Detections come from the world's instance
ids (untimed, as a model's time is not the navigation core's). Each step times

* ``mapping``: ``VSSM.update`` (depth projection, carving, score fusion),
* ``frontiers``: ``find_frontiers`` (every step, the worst case; agents call it less often),
* ``verification``: ``TargetVerifier.update`` with every label a goal (the worst case; only
  with ``agent.verification`` on, as for the openfmnav agent by default),
* ``planning``: ``Planner.act`` (collision check, reused or recomputed FMM field, action),
* ``naive_planning``: what the public OpenFMNav code does instead of ``planning``: inflate the
  480 × 480 local window around the agent and run fast marching over all of it at 5 cm, every
  step (timed on the same map, result unused),

and reports median and p90 of each and of the whole step, plus the ratios naive / ours.
OpenCV is limited to one thread so the numbers are one-core numbers.

``--whole-house`` first explores the house untimed, in the same closed loop, until no frontier
is left (or ``--warmup-steps``), and times the next ``--steps`` on the map of the whole house
with every object on it: what a step costs to a robot that remembers the house across goals
(``agent.new_task``), where the map and the verification candidates only grow.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import cv2
import numpy as np

from openfmnav.config import Config
from openfmnav.envs.boxworld import Box, BoxWorld, BoxWorldEnv
from openfmnav.exploration import find_frontiers
from openfmnav.mapping import VSSM
from openfmnav.mapping.relocalize import ScanMatcher
from openfmnav.planning import PointGoal
from openfmnav.planning.fmm import geodesic_distance, inflate
from openfmnav.planning.planner import Planner
from openfmnav.types import Action, CameraIntrinsics, Detection, Observation, Pose
from openfmnav.verification.verifier import make_verifier, verification_enabled


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--steps", type=int, default=200, help="steps to run (default 200)")
    parser.add_argument("--width", type=int, default=640, help="depth width in px (640)")
    parser.add_argument("--height", type=int, default=480, help="depth height in px (480)")
    parser.add_argument(
        "--no-naive", action="store_true", help="skip the naive full-window FMM comparison"
    )
    parser.add_argument(
        "--goal-interval",
        type=int,
        default=20,
        help="steps between frontier goal updates, as the agent's reason interval (20)",
    )
    parser.add_argument(
        "--whole-house",
        action="store_true",
        help="explore the whole house untimed first, then time --steps on its full map",
    )
    parser.add_argument(
        "--warmup-steps",
        type=int,
        default=1500,
        help="most untimed steps of --whole-house exploration (1500)",
    )


def house() -> BoxWorld:
    """A 14 × 12 m six-room box house with doors and labelled furniture."""
    t = 0.1
    walls = [
        # x = 5 wall, doors at y 2-3 and 8-9
        Box(5 - t, 5 + t, 0, 2),
        Box(5 - t, 5 + t, 3, 8),
        Box(5 - t, 5 + t, 9, 12),
        # x = 10 wall, door at y 5-6
        Box(10 - t, 10 + t, 0, 5),
        Box(10 - t, 10 + t, 6, 12),
        # y = 6 walls, doors at x 2-3 and 11.5-12.5
        Box(0, 2, 6 - t, 6 + t),
        Box(3, 5, 6 - t, 6 + t),
        Box(10, 11.5, 6 - t, 6 + t),
        Box(12.5, 14, 6 - t, 6 + t),
    ]
    furniture = [
        Box(0.3, 2.3, 0.3, 1.2, 0, 0.8, "couch"),
        Box(3.5, 4.5, 4.5, 5.5, 0, 0.5, "table"),
        Box(0.5, 2.5, 9.5, 11.5, 0, 0.6, "bed"),
        Box(7.0, 7.5, 1.0, 1.5, 0, 0.9, "chair"),
        Box(8.5, 9.5, 10.8, 11.8, 0.6, 1.3, "tv"),
        Box(12.8, 13.5, 1.0, 1.6, 0, 0.8, "toilet"),
        Box(11.0, 12.0, 9.0, 9.6, 0, 0.9, "sink"),
        Box(6.0, 6.6, 7.0, 7.6, 0, 1.1, "plant"),
    ]
    return BoxWorld(0.0, 14.0, 0.0, 12.0, 2.6, walls + furniture)


def _detections(obs: Observation) -> list[Detection]:
    sem = obs.semantic
    if sem is None:
        return []
    out = []
    for i, lab in sem.objects.items():
        m = sem.instance_ids == i
        if int(m.sum()) >= 20:
            out.append(Detection(lab.category, 0.8, m))
    return out


def _naive_plan(vssm: VSSM, pose: Pose, goal_xy: tuple[float, float], radius_m: float) -> float:
    """The public code's way: inflate the 480x480 local window and FMM all of it at 5 cm."""
    rs, cs = vssm.local_window(pose.xy)
    obs = vssm.obstacles_in((rs.start, rs.stop, cs.start, cs.stop))
    trav = ~inflate(obs, radius_m, vssm.grid.cell_m)
    gr, gc = vssm.grid.point_to_cell(*goal_xy)
    src = np.zeros_like(trav)
    r, c = gr - rs.start, gc - cs.start
    r = min(max(r, 0), src.shape[0] - 1)
    c = min(max(c, 0), src.shape[1] - 1)
    src[r, c] = True
    d = geodesic_distance(trav, src, vssm.grid.cell_m)
    return float(d[src.shape[0] // 2, src.shape[1] // 2])


def _nearest(frontiers: list[Any], skip: list[tuple[float, float]]) -> PointGoal | None:
    for f in frontiers:
        far = f.distance_m > 0.5
        fresh = all(np.hypot(f.goal_xy[0] - x, f.goal_xy[1] - y) > 0.75 for x, y in skip)
        if f.reachable and far and fresh:
            return PointGoal(f.goal_xy)
    return None


def _stats(values: list[float]) -> dict[str, float]:
    a = np.asarray(values, dtype=np.float64)
    return {
        "median_ms": float(np.median(a)),
        "p90_ms": float(np.percentile(a, 90)),
        "mean_ms": float(a.mean()),
    }


def _explore_untimed(
    env: BoxWorldEnv,
    vssm: VSSM,
    planner: Planner,
    verifier: Any,
    labels: list[str],
    cfg: Config,
    obs: Observation,
    args: argparse.Namespace,
) -> tuple[int, Observation]:
    """Explore the house in the bench's loop, untimed, until no frontier is left.

    Returns the number of steps taken (at most ``--warmup-steps``) and the last observation;
    the map, the verifier and the environment are left where the exploration ended.
    """
    limit = int(args.warmup_steps)
    if limit < 1:
        raise ValueError(f"--warmup-steps must be >= 1, got {limit}")
    goal: PointGoal | None = None
    skip: list[tuple[float, float]] = []
    goal_t = -(10**9)
    idle = 0
    t = 0
    while t < limit:
        dets = _detections(obs)
        vssm.update(obs, dets, labels=labels)
        if verifier is not None:
            verifier.update(obs, dets, t)
        frontiers = find_frontiers(vssm, obs.pose, cfg.exploration)
        if goal is None or t - goal_t >= args.goal_interval:
            goal = _nearest(frontiers, skip)
            goal_t = t
        res = planner.act(vssm, obs, goal)
        if (res.reached or res.unreachable) and goal is not None:
            skip.append(goal.xy)
            goal = _nearest(frontiers, skip)
            goal_t = t
            res = planner.act(vssm, obs, goal)
        # Done when no frontier is worth going to for a full turn's worth of steps.
        idle = idle + 1 if goal is None and t >= 12 else 0
        t += 1
        if idle >= 12:
            break
        action = Action.TURN_LEFT if t <= 12 or goal is None else res.action
        if action is Action.STOP:
            action = Action.TURN_LEFT
        obs, _, _, _, _ = env.step(action)
    return t, obs


def run(args: argparse.Namespace) -> dict[str, Any]:
    steps = int(args.steps)
    if steps < 1:
        raise ValueError(f"--steps must be >= 1, got {steps}")
    cv2.setNumThreads(1)
    cfg = Config()
    k = CameraIntrinsics(int(args.width), int(args.height), cfg.sim.hfov_deg)
    world = house()
    env = BoxWorldEnv(
        world,
        Pose(2.5, 3.5, 0.3),
        k,
        camera_height_m=cfg.sim.camera_height_m,
        max_depth_m=cfg.map.max_depth_m,
    )
    obs, _ = env.reset()
    vssm = VSSM(cfg.map, center_xy=obs.pose.xy)
    planner = Planner(cfg.planner, hfov_deg=cfg.sim.hfov_deg)
    # Ask for what an agent's prompt holds: the paper's prior objects plus the world's labels.
    labels = sorted(set(cfg.agent.prior_objects) | {b.label for b in world.boxes if b.label})
    verifier = make_verifier(cfg.agent) if verification_enabled(cfg.agent, "openfmnav") else None
    if verifier is not None:
        verifier.reset(labels)
    times: dict[str, list[float]] = {
        "mapping": [],
        "verification": [],
        "frontiers": [],
        "planning": [],
        "step": [],
        "relocalization": [],
        "step_relocalized": [],
        "naive_planning": [],
    }
    goal: PointGoal | None = None
    skip: list[tuple[float, float]] = []
    goal_t = -(10**9)
    replans = 0
    scan = 12
    warmup = 0
    if getattr(args, "whole_house", False):
        warmup, obs = _explore_untimed(env, vssm, planner, verifier, labels, cfg, obs, args)
    # With the house explored there is no frontier left: drive from object to object, as a
    # session of goals in a remembered house does.
    # The scan matcher (map.relocalize, off by default) is timed beside the step, not in it; it
    # starts from the map's obstacles as after a load.
    matcher = ScanMatcher.for_map(vssm)
    objects = [
        PointGoal((float(inst.center_xy[0]), float(inst.center_xy[1])))
        for lb in labels
        for inst in vssm.instances(lb)
    ]

    def next_object(current: PointGoal | None) -> PointGoal | None:
        if not warmup or not objects:
            return None
        i = objects.index(current) + 1 if current in objects else 0
        return objects[i % len(objects)]

    for t in range(warmup, warmup + steps):
        dets = _detections(obs)
        t0 = time.perf_counter()
        vssm.update(obs, dets, labels=labels)
        tv = time.perf_counter()
        if verifier is not None:
            verifier.update(obs, dets, t)
            times["verification"].append((time.perf_counter() - tv) * 1e3)
        t1 = time.perf_counter()
        frontiers = find_frontiers(vssm, obs.pose, cfg.exploration)
        t2 = time.perf_counter()
        if goal is None or t - goal_t >= args.goal_interval:
            goal = _nearest(frontiers, skip) or next_object(goal)
            goal_t = t
        res = planner.act(vssm, obs, goal)
        if (res.reached or res.unreachable) and goal is not None:
            skip.append(goal.xy)  # as an agent does: never the same spent goal again
            goal = _nearest(frontiers, skip) or next_object(goal)
            goal_t = t
            res = planner.act(vssm, obs, goal)
        t3 = time.perf_counter()
        replans += int(res.replanned)
        times["mapping"].append((tv - t0) * 1e3)
        times["frontiers"].append((t2 - t1) * 1e3)
        times["planning"].append((t3 - t2) * 1e3)
        times["step"].append((t3 - t0) * 1e3)
        t5 = time.perf_counter()
        matcher.observe(vssm.last_frame)
        times["relocalization"].append((time.perf_counter() - t5) * 1e3)
        times["step_relocalized"].append(times["step"][-1] + times["relocalization"][-1])
        if not args.no_naive:
            gxy = goal.xy if goal is not None else obs.pose.xy
            t4 = time.perf_counter()
            _naive_plan(vssm, obs.pose, gxy, cfg.planner.agent_radius_m)
            times["naive_planning"].append((time.perf_counter() - t4) * 1e3)
        action = Action.TURN_LEFT if t < scan or (warmup and t - warmup < scan) else res.action
        if action is Action.STOP:
            action = Action.TURN_LEFT
        obs, _, _, _, _ = env.step(action)
    explored_m2 = float(vssm.explored.sum()) * vssm.grid.cell_m**2
    result: dict[str, Any] = {
        "steps": steps,
        "warmup_steps": warmup,
        "image": f"{k.width_px}x{k.height_px}",
        "cell_m": cfg.map.cell_m,
        "map_cells": list(vssm.grid.shape),
        "local_window_cells": [
            int(round(cfg.map.local_size_m / cfg.map.cell_m)),
            int(round(cfg.map.local_size_m / cfg.map.cell_m)),
        ],
        "plan_downsample": cfg.planner.plan_downsample,
        "field_recomputes": replans,
        "collisions": env.collisions,
        "explored_m2": round(explored_m2, 2),
        "labels_on_map": [lb for lb in labels if vssm.instances(lb)],
        "parts": {name: _stats(v) for name, v in times.items() if v},
    }
    if times["naive_planning"]:
        p = result["parts"]
        ver = times["verification"] or [0.0] * len(times["mapping"])
        naive_step = [
            m + v + f + n
            for m, v, f, n in zip(
                times["mapping"], ver, times["frontiers"], times["naive_planning"], strict=True
            )
        ]
        p["naive_step"] = _stats(naive_step)
        result["speedup_planning_median"] = p["naive_planning"]["median_ms"] / max(
            1e-9, p["planning"]["median_ms"]
        )
        result["speedup_step_median"] = p["naive_step"]["median_ms"] / max(
            1e-9, p["step"]["median_ms"]
        )
        result["speedup_planning_mean"] = p["naive_planning"]["mean_ms"] / max(
            1e-9, p["planning"]["mean_ms"]
        )
    return result


def format(result: dict[str, Any]) -> str:  # noqa: A001 - the bench module contract
    warm = result.get("warmup_steps") or 0
    lines = [
        (f"whole house explored first ({warm} untimed steps); " if warm else "")
        + f"bench step: {result['steps']} steps, depth {result['image']}, "
        f"{result['cell_m'] * 100:.0f} cm cells, map {result['map_cells'][0]}x"
        f"{result['map_cells'][1]}, local window {result['local_window_cells'][0]}x"
        f"{result['local_window_cells'][1]}, one thread",
        f"{'part':<16}{'median ms':>12}{'p90 ms':>10}{'mean ms':>10}",
    ]
    for name, s in result["parts"].items():
        lines.append(f"{name:<16}{s['median_ms']:>12.2f}{s['p90_ms']:>10.2f}{s['mean_ms']:>10.2f}")
    if "speedup_step_median" in result:
        lines.append(
            f"naive/ours: planning {result['speedup_planning_median']:.1f}x (median), "
            f"{result['speedup_planning_mean']:.1f}x (mean); whole step "
            f"{result['speedup_step_median']:.1f}x (median)"
        )
    lines.append(
        f"field recomputed {result['field_recomputes']} of {result['steps']} steps; "
        f"collisions {result['collisions']}; explored {result['explored_m2']} m2; "
        f"labels on map: {', '.join(result['labels_on_map']) or 'none'}"
    )
    return "\n".join(lines)
