"""``openfmnav bench episode``: a full 500-step OpenFMNav episode, simulator included.

Runs the offline defaults (embedding Propose/Reason, oracle Percept/Discover) in the house and
from the start of one ``sim-val`` episode at 640×480 and at 320×240. By default the agent is
asked for an object the house does not have (``--instruction episode`` keeps the episode's
own), so it explores for all 500 steps, with frontiers and Reasoner calls, as in the worst case
of a real search. A STOP from the agent is still replaced by TURN_LEFT (counted as
``stops_overridden``); everything else is the real loop. Times: ``setup_s`` (house generation,
MuJoCo model, renderer, first reset), ``models_s`` (loading the offline text model, once per
process), ``loop_s`` (the 500 steps: agent and simulator), ``episode_s = setup_s + loop_s``
(the target: ≤ 60 s at 640×480, ≤ 30 s at 320×240 on the 2-core reference machine), and the
per-step median / p90 of the agent and the simulator.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import numpy as np

RESOLUTIONS: tuple[tuple[int, int], ...] = ((640, 480), (320, 240))
TARGETS_S: dict[str, float] = {"640x480": 60.0, "320x240": 30.0}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--episode", default="sim-val-v2-0003", help="sim-val episode id")
    parser.add_argument("--steps", type=int, default=500, help="steps per episode (500)")
    parser.add_argument(
        "--instruction",
        default="absent",
        help="'absent' (default: an object the house lacks), 'episode', or any text",
    )
    parser.add_argument(
        "--resolution", action="append", metavar="WxH", help="only these (default both)"
    )


def _absent_instruction(episode: Any) -> str:
    """'Find the X.' for the first catalog category that the episode's house does not have."""
    from openfmnav.envs.sim.catalog import CATEGORIES
    from openfmnav.envs.sim.house import generate_house

    present = {o.category for o in generate_house(episode.house_seed, episode.house_size).objects}
    for category in CATEGORIES:
        if category not in present and category != "stairs":
            return f"Find the {category}."
    raise ValueError(f"house {episode.house_seed} has every catalog category")


def _one(episode: Any, instruction: str, width: int, height: int, steps: int) -> dict[str, Any]:
    from openfmnav.agent import OpenFMNavAgent
    from openfmnav.config import Config, with_overrides
    from openfmnav.factory import make_env, make_nav_parts, make_roles
    from openfmnav.types import Action

    cfg = with_overrides(
        Config(), {"sim.width_px": width, "sim.height_px": height, "sim.max_steps": steps}
    )
    t0 = time.perf_counter()
    agent = OpenFMNavAgent(
        make_roles(cfg), cfg.agent, nav=make_nav_parts(cfg), step_budget=cfg.sim.max_steps
    )
    # Load the offline text model now so it is timed apart (once per process in an eval).
    agent.roles.proposer.propose(instruction)
    models_s = time.perf_counter() - t0
    t1 = time.perf_counter()
    env = make_env(cfg)
    obs, _ = env.reset(seed=0, options={"episode": episode})
    agent.reset(instruction, seed=0)
    setup_s = time.perf_counter() - t1
    agent_ms: list[float] = []
    sim_ms: list[float] = []
    overridden = 0
    t2 = time.perf_counter()
    for _ in range(steps):
        a0 = time.perf_counter()
        action, _info = agent.act(obs)
        a1 = time.perf_counter()
        if action == Action.STOP:
            action = Action.TURN_LEFT
            overridden += 1
        obs, _r, term, trunc, _i = env.step(action)
        a2 = time.perf_counter()
        agent_ms.append(1000 * (a1 - a0))
        sim_ms.append(1000 * (a2 - a1))
        if term or trunc:
            break
    loop_s = time.perf_counter() - t2
    env.close()
    rec = agent.episode_record()
    key = f"{width}x{height}"
    return {
        "resolution": key,
        "steps": len(agent_ms),
        "models_s": round(models_s, 2),
        "setup_s": round(setup_s, 2),
        "loop_s": round(loop_s, 2),
        "episode_s": round(setup_s + loop_s, 2),
        "target_s": TARGETS_S.get(key),
        "agent_ms_median": round(float(np.median(agent_ms)), 2),
        "agent_ms_p90": round(float(np.percentile(agent_ms, 90)), 2),
        "sim_ms_median": round(float(np.median(sim_ms)), 2),
        "sim_ms_p90": round(float(np.percentile(sim_ms, 90)), 2),
        "stops_overridden": overridden,
        "reason_calls": rec["calls"]["reason"],
        "reason_skipped": rec["calls"]["reason_skipped"],
    }


def run(args: argparse.Namespace) -> dict[str, Any]:
    from openfmnav.envs.sim.episodes import load_episodes

    # Any shipped version (the default episode is v2's, so numbers stay comparable).
    eps = [
        e
        for split in ("sim-val-v1", "sim-val-v2", "sim-val-v3")
        for e in load_episodes(split)
        if e.episode_id == args.episode
    ]
    if not eps:
        raise ValueError(f"no sim-val episode {args.episode!r}")
    if args.steps < 1:
        raise ValueError(f"--steps must be at least 1, got {args.steps}")
    sizes = []
    for text in args.resolution or [f"{w}x{h}" for w, h in RESOLUTIONS]:
        w, sep, h = text.lower().partition("x")
        if not sep or not w.isdigit() or not h.isdigit():
            raise ValueError(f"--resolution expects WxH, got {text!r}")
        sizes.append((int(w), int(h)))
    import os

    if args.instruction == "absent":
        instruction = _absent_instruction(eps[0])
    elif args.instruction == "episode":
        instruction = eps[0].instruction
    else:
        instruction = args.instruction
    return {
        "episode": args.episode,
        "instruction": instruction,
        "cpus": os.cpu_count(),
        "runs": [_one(eps[0], instruction, w, h, args.steps) for w, h in sizes],
    }


def format(result: dict[str, Any]) -> str:  # noqa: A001 - the bench module contract
    lines = [
        f"episode {result['episode']} ({result['instruction']!r}), offline defaults, "
        f"{result['cpus']} CPUs",
        f"{'resolution':>10} {'steps':>5} {'episode s':>9} {'target s':>8} {'setup s':>7} "
        f"{'loop s':>7} {'agent ms med/p90':>16} {'sim ms med/p90':>15} {'models s':>8} "
        f"{'reason calls':>12}",
    ]
    for r in result["runs"]:
        lines.append(
            f"{r['resolution']:>10} {r['steps']:>5} {r['episode_s']:>9.1f} "
            f"{(r['target_s'] or 0):>8.0f} {r['setup_s']:>7.1f} {r['loop_s']:>7.1f} "
            f"{r['agent_ms_median']:>7.1f}/{r['agent_ms_p90']:<8.1f} "
            f"{r['sim_ms_median']:>6.1f}/{r['sim_ms_p90']:<8.1f} {r['models_s']:>8.1f} "
            f"{r['reason_calls']:>12}"
        )
    return "\n".join(lines)
