"""``openfmnav bench sim [--json]``: render and step rates of the embedded simulator.

On a full generated house (default: the largest house of the ``sim-val-v2`` split), at 640×480 and
320×240, it measures

* ``build_s``: house generation + navigability + MuJoCo compile + GL context;
* ``render_rgbd_ms``: one RGB + depth render (one pass, read together);
* ``render_full_ms``: RGB + depth + instance ids (two passes), what a step renders;
* ``step_ms`` / ``steps_per_s``: ``SimEnv.step`` with a fixed mix of actions (forward, turns,
  looks), everything included (collision check, geodesic lookup, observation).

It is a benchmark, not a test: the numbers depend on the machine and its load.
"""

from __future__ import annotations

import argparse
import math
import platform
import time
from typing import Any

_RESOLUTIONS = ((640, 480), (320, 240))


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--seed",
        type=int,
        default=None,
        help="house seed (default: the house of sim-val-v2 with most objects)",
    )
    parser.add_argument(
        "--size", default=None, help="house size of --seed: standard or large (default large)"
    )
    parser.add_argument("--steps", type=int, default=100, help="steps per resolution")
    parser.add_argument("--renders", type=int, default=30, help="renders per measurement")


def _largest_split_house() -> tuple[int, str]:
    """(seed, size) of the sim-val v2 house with most objects (v2 is pinned so that the numbers
    stay comparable with those measured before v3 existed)."""
    from openfmnav.envs.sim.episodes import load_episodes
    from openfmnav.envs.sim.house import generate_house

    houses = sorted({(e.house_seed, e.house_size) for e in load_episodes("sim-val-v2")})
    return max(houses, key=lambda h: (len(generate_house(*h).objects), -h[0]))


def run(args: argparse.Namespace) -> dict[str, Any]:
    import numpy as np

    from openfmnav.config import SimConfig
    from openfmnav.envs.sim.env import SimEnv
    from openfmnav.envs.sim.episodes import Episode
    from openfmnav.envs.sim.house import check_seed, check_size
    from openfmnav.types import Action

    if args.steps < 1 or args.renders < 1:
        raise ValueError(f"--steps and --renders must be >= 1, got {args.steps}, {args.renders}")
    if args.seed is not None:
        seed, size = check_seed(args.seed), check_size(args.size or "large")
    else:
        seed, size = _largest_split_house()
    result: dict[str, Any] = {
        "house_seed": seed,
        "house_size": size,
        "machine": platform.machine(),
        "python": platform.python_version(),
        "resolutions": {},
    }
    for w, h in _RESOLUTIONS:
        t0 = time.perf_counter()
        env = SimEnv(SimConfig(width_px=w, height_px=h))
        house = env.load_house(seed, size)
        build_s = time.perf_counter() - t0
        assert env.nav is not None and env._built is not None
        pts = env.nav.reachable_points()
        rng = np.random.default_rng(0)
        poses = [
            (float(p[0]), float(p[1]), float(rng.uniform(-math.pi, math.pi)))
            for p in pts[rng.choice(len(pts), size=args.renders)]
        ]
        env.render_view(*poses[0])  # warm up
        t = time.perf_counter()
        for x, y, yaw in poses:
            env.render_view(x, y, yaw, instances=False)
        rgbd_ms = (time.perf_counter() - t) / len(poses) * 1000
        t = time.perf_counter()
        for x, y, yaw in poses:
            env.render_view(x, y, yaw, instances=True)
        full_ms = (time.perf_counter() - t) / len(poses) * 1000
        # Steps: an episode whose target is the first object with view points.
        target = next(
            o.instance_id for o in house.objects if env.nav.has_view_points(o.instance_id)
        )
        start = pts[len(pts) // 2]
        ep = Episode(
            "bench",
            house.scene_id,
            seed,
            (float(start[0]), float(start[1]), 0.0),
            0.0,
            None,
            "bench",
            (target,),
            (house.object(target).category,),
            "demand",
            house_size=size,
        )
        env.reset(options={"episode": ep})
        cycle = [Action.MOVE_FORWARD] * 4 + [
            Action.TURN_LEFT,
            Action.MOVE_FORWARD,
            Action.TURN_RIGHT,
            Action.LOOK_DOWN,
            Action.LOOK_UP,
            Action.TURN_LEFT,
        ]
        done = 0
        collisions = 0
        t = time.perf_counter()
        while done < args.steps:
            _, _, term, trunc, info = env.step(cycle[done % len(cycle)])
            collisions += int(info["collision"])
            done += 1
            if term or trunc:
                env.reset(options={"episode": ep})
        step_s = (time.perf_counter() - t) / done
        env.close()
        result["resolutions"][f"{w}x{h}"] = {
            "build_s": round(build_s, 3),
            "geoms": int(env._built.model.ngeom),
            "objects": len(house.objects),
            "rooms": len(house.rooms),
            "render_rgbd_ms": round(rgbd_ms, 2),
            "render_full_ms": round(full_ms, 2),
            "step_ms": round(step_s * 1000, 2),
            "steps_per_s": round(1.0 / step_s, 1),
            "steps": done,
            "collisions": collisions,
        }
    result["targets"] = {"640x480": 10.0, "320x240": 30.0}
    result["meets_targets"] = all(
        result["resolutions"][k]["steps_per_s"] >= v for k, v in result["targets"].items()
    )
    return result


def format(result: dict[str, Any]) -> str:  # noqa: A001 - the bench protocol's name
    lines = [
        f"simulator benchmark, house seed {result['house_seed']} "
        f"({result.get('house_size', 'standard')})",
        f"{'resolution':>10} {'build s':>8} {'geoms':>6} {'RGB-D ms':>9} {'+inst ms':>9} "
        f"{'step ms':>8} {'steps/s':>8} {'target':>7}",
    ]
    for key, r in result["resolutions"].items():
        target = result["targets"].get(key, float("nan"))
        lines.append(
            f"{key:>10} {r['build_s']:>8.2f} {r['geoms']:>6d} {r['render_rgbd_ms']:>9.1f} "
            f"{r['render_full_ms']:>9.1f} {r['step_ms']:>8.1f} {r['steps_per_s']:>8.1f} "
            f"{target:>7.0f}"
        )
    lines.append("meets targets: " + ("yes" if result["meets_targets"] else "NO"))
    return "\n".join(lines)
