"""``openfmnav session --seed 7 "find a bed" "I'm thirsty" ... [--out DIR]``: goals in a row.

One agent, one house: the first goal begins with :meth:`reset` (or, with ``--map FILE`` that
exists, with the map of FILE), every later one with :meth:`new_task`, so the map is kept, and
each goal starts where the agent stopped for the one before (``--ablate memory``: every goal
begins with :meth:`reset`, an empty map, as ``eval`` does). ``--sequence sim-seq:N`` runs
sequence N (0-based) of a sequence split instead of free instructions.

Writes ``DIR/goal_NN/episode.json`` (the ``run`` record of goal NN, from 01) and
``DIR/goal_NN/map.png`` per goal, ``DIR/session.mp4`` (all goals; ``.gif`` without ffmpeg) and
``DIR/session.json`` (the sequence, and per goal success, SPL, steps and start pose).

Targets of free instructions, as for ``run`` without ``--targets``: the objects of house
``--seed`` that match what the proposer proposes for each instruction (so the metrics say
whether the agent reached what *it* judged to satisfy it). The first start is a navigable point
at least 2 m from the first goal's targets, drawn with the seed.
"""

from __future__ import annotations

import argparse
import logging
import math
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from openfmnav.commands.common import add_agent_arguments, load_cli_config
from openfmnav.redact import terminal_safe

log = logging.getLogger(__name__)

SESSION_FILE = "session.json"
SESSION_FORMAT = "openfmnav.session/1"
VIDEO_FILE = "session.mp4"


def register(sub: Any) -> None:
    p = sub.add_parser(
        "session",
        help="run several goals in a row in one house, keeping the map (records, maps, video)",
        description=__doc__.split("\n\n")[0] if __doc__ else None,
    )
    p.add_argument("instructions", nargs="*", help='goals in order, e.g. "find a bed"')
    p.add_argument(
        "--seed",
        type=int,
        default=7,
        help="house and start of free instructions; goal i's agent seed is SEED + i (default 7)",
    )
    p.add_argument("--size", default="standard", help="house size: standard, large")
    p.add_argument(
        "--sequence", metavar="SPLIT:N", help="run sequence N (0-based) of a sequence split"
    )
    p.add_argument("--out", default="runs/session", help="output directory")
    add_agent_arguments(p)
    p.add_argument("--no-video", action="store_true", help="skip the video")
    p.add_argument("--no-progress", action="store_true", help="no progress bar or lines")
    p.add_argument(
        "--map",
        metavar="FILE",
        help="the house's map file: loaded before the first goal if it exists, written after "
        "the last",
    )
    p.set_defaults(func=main)


def parse_sequence_arg(text: str) -> tuple[str, int]:
    """``"sim-seq:3"`` → ``("sim-seq", 3)``.

    Raises
    ------
    ValueError
        Naming ``text`` when it is not ``SPLIT:N`` with N a non-negative integer.
    """
    name, sep, index = text.rpartition(":")
    if not sep or not name or not index.isdigit():
        raise ValueError(f"--sequence expects SPLIT:N (e.g. sim-seq:0), got {text!r}")
    return name, int(index)


def pick_sequence(text: str) -> Any:
    """The sequence ``--sequence SPLIT:N`` names (a shipped split name or a file path)."""
    from openfmnav.envs.sim.sequences import load_sequences

    name, index = parse_sequence_arg(text)
    seqs = load_sequences(name)
    if index >= len(seqs):
        raise ValueError(f"--sequence {text!r}: {name} has sequences 0-{len(seqs) - 1}")
    return seqs[index]


def free_sequence(instructions: Sequence[str], seed: int, size: str, env: Any, agent: Any) -> Any:
    """A :class:`SequenceEpisode` for free instructions in house ``seed`` (module docstring).

    Raises
    ------
    ValueError
        An empty instruction, one the simulator can never satisfy, one whose proposals match
        no object of the house, or no start 2 m from the first goal's targets.
    """
    import numpy as np

    from openfmnav.envs.sim.instruction_episode import check_simulable, target_matches
    from openfmnav.envs.sim.sequences import SequenceEpisode, SequenceGoal, annotate_goals

    house = env.load_house(seed, size)
    goals = []
    for i, text in enumerate(instructions):
        if not text.strip():
            raise ValueError(f"instruction {i + 1} is empty")
        proposals = list(agent.roles.proposer.propose(text.strip()).objects)
        check_simulable(text, proposals)
        objs = [o for o in house.objects if any(target_matches(o, p) for p in proposals)]
        if not objs:
            wanted = ", ".join(sorted({p.category for p in proposals})) or "none"
            raise ValueError(
                f"{house.scene_id} has no object of the categories proposed for {text!r} "
                f"({wanted}); try another --seed"
            )
        cats = tuple(sorted({o.category for o in objs}))
        targets = tuple(sorted(o.instance_id for o in objs))
        goals.append(SequenceGoal(text.strip(), "demand", None, targets, cats))
    goals = annotate_goals(house, goals)
    rng = np.random.default_rng(seed)
    points = np.asarray(env.nav.reachable_points())
    field = env.nav.target_field(goals[0].targets)
    for i in rng.permutation(len(points))[:2000]:
        x, y = (float(v) for v in points[i][:2])
        d = env.nav.lookup(field, x, y)
        if math.isfinite(d) and d >= 2.0:
            break
    else:
        raise ValueError(f"no start at least 2 m from a target in {house.scene_id}")
    return SequenceEpisode(
        sequence_id=f"session-{seed}",
        scene_id=house.scene_id,
        house_seed=house.seed,
        house_size=house.size,
        start_position=(x, y, 0.0),
        start_yaw_rad=float(rng.uniform(-math.pi, math.pi)),
        goals=tuple(goals),
        info={"geodesic_distance": round(float(d), 3)},
    )


def prepare_session_dir(out: Path) -> Path:
    """Create ``out``; a non-empty one is reused only when its ``session.json`` is an earlier
    openfmnav session's (its ``format`` marker), never on the file name alone.

    Raises
    ------
    FileExistsError
        ``out`` is a file, or a non-empty directory that holds no openfmnav session.
    PermissionError
        ``out`` cannot be written.
    """
    from openfmnav.commands.run_cli import prepare_out_dir

    def is_session(doc: Any) -> bool:
        return isinstance(doc, dict) and doc.get("format") == SESSION_FORMAT

    return prepare_out_dir(out, SESSION_FILE, is_session, "session")


class _GoalVideo:
    """The session video seen through one goal: its first text line names the goal."""

    def __init__(self, video: Any, label: str) -> None:
        self.video, self.label = video, label

    def add(self, rgb: Any, map_img: Any, lines: Sequence[str] = ()) -> None:
        lines = list(lines)
        head = f"{self.label} | {lines[0]}" if lines else self.label
        self.video.add(rgb, map_img, [head, *lines[1:]])

    @property
    def n_frames(self) -> int:
        return int(self.video.n_frames)


def main(args: argparse.Namespace) -> int:
    import sys

    from openfmnav.agent.memory import ContinuingAgent
    from openfmnav.commands.run_cli import _Progress, _Recorder, final_map
    from openfmnav.config import config_to_dict
    from openfmnav.envs.sim.house import check_size
    from openfmnav.eval.records import EPISODE_FORMAT, EPISODE_FORMAT_KEY, write_json, writing
    from openfmnav.eval.runner import run_episode
    from openfmnav.factory import check_agent, make_agent, make_env
    from openfmnav.redact import watch_config
    from openfmnav.viz.video import EpisodeVideo

    if bool(args.sequence) == bool(args.instructions):
        raise ValueError("give either instructions or --sequence SPLIT:N (one of them)")
    check_agent(args.agent, args.ablate, sequences=True)
    memory = "memory" not in args.ablate  # --ablate memory: an empty map at every goal
    if args.agent != "openfmnav":
        raise ValueError(f"session needs the openfmnav agent (it keeps a map), not {args.agent!r}")
    size = check_size(args.size)
    seq = pick_sequence(args.sequence) if args.sequence else None
    cfg = load_cli_config(args.config, args.set)
    watch_config(config_to_dict(cfg))
    map_file = Path(args.map) if args.map else None
    out = prepare_session_dir(Path(args.out))
    quiet = bool(args.no_progress)
    if not quiet:
        print("loading the simulator and the models ...", file=sys.stderr, flush=True)
    env: Any = make_env(cfg)  # the simulator: load_house, nav, pose
    agent: Any = make_agent(args.agent, cfg, ablations=args.ablate)
    if seq is None:
        seq = free_sequence(args.instructions, args.seed, size, env, agent)
        how = f"{seq.scene_id}, targets from the proposals"
    else:
        how = f"{args.sequence} ({seq.sequence_id}, {seq.scene_id})"
    loaded = map_file is not None and map_file.exists()
    if loaded:
        assert map_file is not None
        agent.load_map(map_file, house_id=seq.scene_id)  # one line and no change if refused
    video = None if args.no_video else EpisodeVideo(out / VIDEO_FILE, fps=8)
    start = (seq.start_position[0], seq.start_position[1], seq.start_yaw_rad)
    goals: list[dict[str, Any]] = []
    t0 = time.perf_counter()
    for i, goal in enumerate(seq.goals):
        episode = seq.goal_episode(i, start)
        label = f"goal {i + 1}/{len(seq.goals)}: {goal.instruction}"
        if not quiet:
            print(label, file=sys.stderr, flush=True)
        progress = _Progress(getattr(cfg.sim, "max_steps", None), enabled=not quiet)
        rec_cb = _Recorder(
            None if video is None else _GoalVideo(video, label), agent, env, progress
        )
        # The first goal of a fresh session is an episode; every other one the session's next.
        fresh = (i == 0 and not loaded) or not memory
        run_agent = agent if fresh else ContinuingAgent(agent)
        try:
            record = run_episode(
                env,
                run_agent,
                episode,
                seed=args.seed + i,
                on_step=rec_cb,
                # The robot's odometry goes on from goal to goal (drift is not reset).
                reset_options={"continue_sensors": True} if i > 0 else None,
            )
        finally:
            progress.close()
        pose = env.pose  # the true pose: the next goal starts exactly here
        start = (pose.x_m, pose.y_m, pose.yaw_rad)
        record[EPISODE_FORMAT_KEY] = EPISODE_FORMAT
        record["episode"] = episode.to_dict()
        record["episode_choice"] = f"{how}, goal {i + 1}"
        record["config"] = config_to_dict(cfg)
        gdir = out / f"goal_{i + 1:02d}"
        gdir.mkdir(exist_ok=True)
        write_json(gdir / "episode.json", record)
        m = record["metrics"]
        ok = "SUCCESS" if m.get("success") else "failure"
        title = (
            f'goal {i + 1} "{goal.instruction}": {ok} ({record["failure"]}), '
            f"{record['steps']} steps"
        )
        if getattr(agent, "vssm", None) is not None:
            import imageio.v2 as imageio

            with writing(gdir / "map.png", f"the record {gdir / 'episode.json'} is written"):
                imageio.imwrite(gdir / "map.png", final_map(agent, env, record, title))
        goals.append(
            {
                "index": i + 1,
                "instruction": goal.instruction,
                "kind": goal.kind,
                "target_categories": list(goal.target_categories),
                "repeat_of": goal.repeat_of,
                "seen_before_likely": goal.seen_before_likely,
                "start_position": episode.to_dict()["start_position"],
                "start_yaw_rad": episode.to_dict()["start_yaw_rad"],
                "success": bool(m.get("success")),
                "spl": float(m.get("spl", 0.0)),
                "steps": int(record["steps"]),
                "distance_to_goal_m": m.get("distance_to_goal_m"),
                "failure": record["failure"],
                "dir": gdir.name,
            }
        )
        print(
            f"goal {i + 1:2d}: {ok:7s} SPL {goals[-1]['spl']:.3f} {record['steps']:4d} steps  "
            f"{terminal_safe(goal.instruction)}"
        )
    written = [out / SESSION_FILE]
    if map_file is not None:
        map_file.parent.mkdir(parents=True, exist_ok=True)
        written.append(agent.save_map(map_file, house_id=seq.scene_id))
    if video is not None and video.n_frames:
        with writing(video.path, "the goal records are written"):
            written.append(video.close())
    n = len(goals)
    doc = {
        "format": SESSION_FORMAT,
        "source": how,
        "seed": args.seed,
        "map_loaded": str(map_file) if loaded else None,
        "sequence": seq.to_dict(),
        "goals": goals,
        "summary": {
            "goals": n,
            "success": sum(g["success"] for g in goals) / n,
            "spl": sum(g["spl"] for g in goals) / n,
            "steps": sum(g["steps"] for g in goals),
            "wall_s": round(time.perf_counter() - t0, 1),
        },
        "config": config_to_dict(cfg),
    }
    write_json(out / SESSION_FILE, doc)
    env.close()
    s = doc["summary"]
    print(
        f"session    : {n} goals in {seq.scene_id}; success {s['success']:.2f}, "
        f"SPL {s['spl']:.3f}, {s['steps']} steps"
    )
    print(f"wrote      : {', '.join(str(p) for p in written)} and {n} goal_NN directories")
    return 0
