"""``openfmnav run "INSTRUCTION" [--seed 7] [--out DIR]``: one episode on the embedded simulator.

Writes ``DIR/episode.json`` (the record: instruction, proposals, every decision with the
frontier descriptions and scores, actions, metrics, model usage), ``DIR/map.png`` (the final
VSSM with trajectory, frontiers, goal and, for reference, the true targets) and
``DIR/episode.mp4`` (RGB beside the growing map, the current goal and reasoning written below;
``.gif`` if ffmpeg is missing). Prints a short summary.

Which house, start and targets: see :mod:`openfmnav.envs.sim.instruction_episode`.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from openfmnav.commands.common import add_agent_arguments, load_cli_config
from openfmnav.envs.sim.instruction_episode import parse_targets, pick_episode, with_instruction
from openfmnav.redact import terminal_safe

log = logging.getLogger(__name__)


def register(sub: Any) -> None:
    p = sub.add_parser(
        "run",
        help="run one episode on the embedded simulator (record, map picture, video)",
        description=__doc__.split("\n\n")[0] if __doc__ else None,
    )
    p.add_argument(
        "instruction",
        nargs="?",
        default="",
        help='what to find, e.g. "I\'m exhausted, I need to lie down" (optional with --episode)',
    )
    p.add_argument("--seed", type=int, default=7, help="picks the house/episode (default 7)")
    p.add_argument("--out", default="runs/run", help="output directory (default runs/run)")
    add_agent_arguments(p)
    p.add_argument(
        "--targets",
        help="ground-truth target categories for an instruction not in the split, comma "
        "separated (e.g. bed,couch); default: the categories the agent proposes",
    )
    p.add_argument(
        "--size", default="standard", help="house size for a generated house: standard, large"
    )
    p.add_argument("--episode", help="run this episode id of --episodes instead")
    p.add_argument("--episodes", default="sim-val", help="episode split or file to match")
    p.add_argument("--no-video", action="store_true", help="skip the video")
    p.add_argument("--video", default="episode.mp4", help="video file name (.mp4 or .gif)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar or lines")
    p.add_argument(
        "--map",
        metavar="FILE",
        help="the house's map file: loaded before the episode if it exists (the episode is "
        "then the next goal of that session), written back after it",
    )
    p.set_defaults(func=main)


class _Recorder:
    """``on_step`` callback: one video frame per step, and progress (bar or plain lines)."""

    def __init__(self, video: Any, agent: Any, env: Any, progress: Any = None) -> None:
        self.video = video
        self.agent = agent
        self.env = env
        self.progress = progress
        self.extent: Any = None
        self.trajectory: list[tuple[float, float, float]] = []
        self.last_reasoning = ""

    def __call__(self, t: int, obs: Any, action: Any, info: Any, env_info: Any, agent: Any) -> None:
        from openfmnav.viz.map import render_map, view_box
        from openfmnav.viz.video import EpisodeVideo, VideoExtent, area_phrase, goal_phrase

        if self.progress is not None:
            self.progress.step(t + 1)
        p = obs.pose
        self.trajectory.append((p.x_m, p.y_m, p.yaw_rad))
        vssm = getattr(agent, "vssm", None)
        if vssm is None or self.video is None:
            return
        dec = info.extra.decision
        if dec:
            fr = dec["frontiers"]
            how = {"reasoner": "Reasoner scores", "reused": "scores reused, areas unchanged"}.get(
                dec["how"], dec["how"]
            )
            order = [dec["chosen"]] + [i for i in range(len(fr)) if i != dec["chosen"]]
            parts = [f"{area_phrase(fr[i])} {fr[i]['score']:.2f}" for i in order]
            self.last_reasoning = (
                f"step {dec['step']} ({dec['reason'].replace('_', ' ')}; {how}): "
                + (f"chose {parts[0]}" if parts else "no frontier")
                + (f"; others: {'; '.join(parts[1:5])}" if len(parts) > 1 else "")
            )
        if self.extent is None:
            house = getattr(self.env, "house", None)
            bounds = (0.0, 0.0, house.width_m, house.depth_m) if house is not None else None
            self.extent = VideoExtent(vssm.grid, bounds)
        pts = [(q[0], q[1]) for q in self.trajectory]
        box = self.extent.update(view_box(vssm, pts, min_size_m=8.0))
        looking = agent.proposal_labels() if hasattr(agent, "proposal_labels") else []
        img = render_map(
            vssm,
            trajectory=self.trajectory,
            frontiers=getattr(agent, "frontiers", []),
            goal_xy=info.goal_xy,
            goal_text=info.goal_label if info.mode == "object" else None,
            looking_for=looking,
            box=box,
            max_px=EpisodeVideo.HEIGHT_PX,
            legend=True,
            legend_fixed_height=True,
        )
        d = env_info.get("distance_to_goal_m")
        doing = goal_phrase(info.mode, getattr(info, "goal_area", None) or info.goal_label)
        lines = [
            f"step {t}  action {action.name}  {doing}"
            + (
                f"  (true distance to target {d:.1f} m, not known to the agent)"
                if d is not None and math.isfinite(d)
                else ""
            ),
            f"looking for: {', '.join(looking[:6])}"
            + (
                f"  | endgame since step {endgame}: any of them will do"
                if (endgame := getattr(agent, "endgame_step", None)) is not None
                else ""
            )
            + (f"  | fallbacks: {', '.join(info.fallbacks)}" if info.fallbacks else ""),
            f"last frontier choice: {self.last_reasoning}"
            if self.last_reasoning
            else "last frontier choice: (none yet)",
        ]
        self.video.add(obs.rgb, img, lines)


class _Progress:
    """Steps of the episode: a tqdm bar on a terminal, a plain line every 50 steps otherwise."""

    def __init__(self, total: int | None, *, enabled: bool = True) -> None:
        import sys

        self.total = total
        self.enabled = enabled
        self.tty = sys.stderr.isatty()
        self.bar: Any = None
        self.t0 = time.perf_counter()
        if enabled and self.tty:
            from tqdm import tqdm

            self.bar = tqdm(total=total, unit="step", desc="episode", leave=False)

    def step(self, n: int) -> None:
        if not self.enabled:
            return
        if self.bar is not None:
            self.bar.update(n - self.bar.n)
        elif n % 50 == 0:
            import sys

            of = f"/{self.total}" if self.total else ""
            print(
                f"step {n}{of} ({time.perf_counter() - self.t0:.0f} s elapsed)",
                file=sys.stderr,
                flush=True,
            )

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def final_map(agent: Any, env: Any, record: dict[str, Any], title: str) -> Any:
    """The final VSSM picture with the true targets marked (reference only)."""
    from openfmnav.viz.map import render_map

    vssm = agent.vssm
    traj = record["trajectory"]
    house = getattr(env, "house", None)
    markers = []
    if house is not None:
        for tid in record.get("targets", []):
            o = house.object(tid)
            markers.append((o.x_m, o.y_m, "target"))
    goal = agent.goal.xy if getattr(agent, "goal", None) is not None else None
    img = render_map(
        vssm,
        trajectory=traj,
        frontiers=getattr(agent, "frontiers", []),
        goal_xy=goal,
        goal_text=None,
        looking_for=agent.proposal_labels() if hasattr(agent, "proposal_labels") else [],
        max_px=800,
        title=title,
        markers=markers,
    )
    return img


def output_files(out: Path, video: str | None) -> list[Path]:
    """The files ``run`` writes in ``out``: the record, the map picture and the video (and the
    ``.gif`` it falls back to without ffmpeg).

    Raises
    ------
    ValueError
        ``video`` is not a plain ``.mp4`` or ``.gif`` file name, or is the name of another
        output.
    """
    from openfmnav.eval.records import EPISODE_FILE

    files = [out / EPISODE_FILE, out / "map.png"]
    if video is not None:
        v = Path(video)
        if v.name != video or v.suffix.lower() not in (".mp4", ".gif"):
            raise ValueError(f"--video must be a file name ending in .mp4 or .gif, got {video!r}")
        if video in (EPISODE_FILE, "map.png"):
            raise ValueError(f"--video {video!r} is the name of another output of run")
        files += [out / video, out / v.with_suffix(".gif").name]
    return files


def check_inputs_not_overwritten(outputs: list[Path], reads: list[Path]) -> None:
    """Refuse when a file ``run`` would write is one it reads (``--config``, ``--episodes``).

    Raises
    ------
    RunDirError
        Naming both.
    """
    from openfmnav.eval.records import check_output_path

    for f in outputs:
        check_output_path(f, reads=reads, guard_parent=False)


def prepare_out_dir(
    out: Path,
    marker: str | None = None,
    is_ours: Callable[[Any], bool] | None = None,
    what: str = "run",
) -> Path:
    """Create ``out`` (or reuse an earlier run's directory) and check that it is writable.

    A non-empty directory is reused only when its ``marker`` file (default ``episode.json``) is
    one of openfmnav's (``is_ours`` on its JSON, default
    :func:`openfmnav.eval.records.is_episode_record`): a Habitat episode file of that name is
    not overwritten. ``what`` names the output in messages ("run", "session").

    Raises
    ------
    FileExistsError
        ``out`` is a file, or a non-empty directory that is not an earlier run's output.
    PermissionError
        ``out`` cannot be created or written to (read-only, a file in its path, ...).
    """
    from openfmnav.eval.records import EPISODE_FILE, RunDirError, is_episode_record, read_json

    marker = marker or EPISODE_FILE
    is_ours = is_ours or is_episode_record
    if out.exists() and not out.is_dir():
        raise FileExistsError(f"--out {str(out)!r} exists and is not a directory")
    if out.is_dir():
        entries = sorted(p.name for p in out.iterdir())
        if entries and marker not in entries:
            shown = ", ".join(entries[:3]) + (", ..." if len(entries) > 3 else "")
            raise FileExistsError(
                f"--out {str(out)!r} is not empty and holds no earlier {what} ({shown}); "
                "choose another directory"
            )
        if entries:
            record = out / marker
            try:
                ours = is_ours(read_json(record))
            except RunDirError:  # not JSON, not readable, a directory: not ours either
                ours = False
            if not ours:
                raise FileExistsError(
                    f"--out {str(out)!r} holds {marker}, which is not an openfmnav {what} "
                    f"record ({record}); choose another directory"
                )
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".openfmnav-write-test"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise PermissionError(
            f"--out {str(out)!r} cannot be written ({exc.strerror or type(exc).__name__})"
        ) from exc
    return out


def model_calls_line(calls: dict[str, Any], interval: int | None = None) -> str:
    """The ``model calls`` summary line, in words that add up (see ``docs/episode.md``).

    ``{"reason": 20, "reason_skipped": 31, "reason_schedule": 25, ...}`` reads "Reasoner 20
    calls for 51 frontier choices (31 reused the last scores: areas unchanged; the paper's
    schedule, one call per 20 steps, would make 25)".
    """
    r, skipped = int(calls.get("reason", 0)), int(calls.get("reason_skipped", 0))
    sched = int(calls.get("reason_schedule", 0))
    delta = f"{interval}" if interval else "δ"
    return (
        f"Reasoner {r} calls for {r + skipped} frontier choices ({skipped} reused the last "
        f"scores: areas unchanged; the paper's schedule, one call per {delta} steps, would "
        f"make {sched}); "
        f"DiscoverVLM {calls.get('discover', 0)}, PerceptVLM {calls.get('perceive', 0)} "
        "(one per step)"
    )


def main(args: argparse.Namespace) -> int:
    import sys

    from openfmnav.eval.records import write_json
    from openfmnav.eval.runner import run_episode
    from openfmnav.factory import check_agent, make_agent, make_env
    from openfmnav.viz.video import EpisodeVideo

    if not args.instruction.strip() and not args.episode:
        raise ValueError("the instruction is empty (give one, or --episode ID)")
    check_agent(args.agent, args.ablate)
    map_file = Path(args.map) if getattr(args, "map", None) else None
    if map_file is not None and args.agent != "openfmnav":
        raise ValueError(f"--map needs the openfmnav agent, not {args.agent!r}")
    from openfmnav.envs.sim.house import check_size

    targets, size = parse_targets(args.targets), check_size(args.size)  # fail before loading
    cfg = load_cli_config(args.config, args.set)
    from openfmnav.config import config_to_dict
    from openfmnav.eval.records import EPISODE_FORMAT, EPISODE_FORMAT_KEY, writing
    from openfmnav.redact import watch_config

    watch_config(config_to_dict(cfg))  # the key variables it names are masked in the record
    # Before any work, nothing simulated is lost: the outputs are not inputs, and --out is ours.
    reads = [Path(p) for p in (args.config, args.episodes, args.map) if p and Path(p).is_file()]
    outputs = output_files(Path(args.out), None if args.no_video else args.video)
    check_inputs_not_overwritten(outputs, reads)
    if map_file is not None and map_file.resolve() in {o.resolve() for o in outputs}:
        raise ValueError(f"--map {str(map_file)!r} is a file run writes in --out")
    out = prepare_out_dir(Path(args.out))
    quiet = bool(getattr(args, "no_progress", False))
    if not quiet:
        print("loading the simulator and the models ...", file=sys.stderr, flush=True)
    t0 = time.perf_counter()
    env = make_env(cfg)
    agent = make_agent(args.agent, cfg, ablations=args.ablate)
    if args.episode:
        from openfmnav.envs.sim.episodes import load_episodes

        eps = [e for e in load_episodes(args.episodes) if e.episode_id == args.episode]
        if not eps:
            raise ValueError(f"no episode {args.episode!r} in {args.episodes!r}")
        episode, how = eps[0], f"{args.episodes} episode {args.episode}"
    else:

        def propose(instruction: str) -> list[Any]:
            agent.reset(instruction)
            return list(getattr(agent, "proposals", []))

        episode, how = pick_episode(
            args.instruction, args.seed, env, propose, args.episodes, targets=targets, size=size
        )
    if args.episode:
        episode = with_instruction(episode, args.instruction)
    args.instruction = episode.instruction
    run_agent: Any = agent
    if map_file is not None and map_file.exists():
        from openfmnav.agent.memory import ContinuingAgent

        # Refused (one line, the file untouched) for another house, version or grid.
        run_agent.load_map(map_file, house_id=episode.scene_id)
        run_agent = ContinuingAgent(agent)  # the episode is the session's next goal
    t_load = time.perf_counter() - t0
    video = None if args.no_video else EpisodeVideo(out / args.video, fps=8)
    progress = _Progress(getattr(cfg.sim, "max_steps", None), enabled=not quiet)
    rec_cb = _Recorder(video, agent, env, progress)
    t1 = time.perf_counter()
    try:
        record = run_episode(env, run_agent, episode, seed=args.seed, on_step=rec_cb)
    finally:
        progress.close()
    t_episode = time.perf_counter() - t1
    record[EPISODE_FORMAT_KEY] = EPISODE_FORMAT
    record["episode"] = episode.to_dict()
    record["episode_choice"] = how
    record["config"] = config_to_dict(cfg)
    write_json(out / "episode.json", record)
    m = record["metrics"]
    ok = "SUCCESS" if m.get("success") else "failure"
    dist = m.get("distance_to_goal_m", float("nan"))
    title = (
        f'"{args.instruction}": {ok} ({record["failure"]}), {record["steps"]} steps, '
        f"final distance to target {dist:.2f} m"
    )
    written = [out / "episode.json"]
    if map_file is not None:
        map_file.parent.mkdir(parents=True, exist_ok=True)
        written.append(run_agent.save_map(map_file, house_id=episode.scene_id))
    t2 = time.perf_counter()
    if getattr(agent, "vssm", None) is not None:
        import imageio.v2 as imageio

        with writing(out / "map.png", f"the record {out / 'episode.json'} is written"):
            imageio.imwrite(out / "map.png", final_map(agent, env, record, title))
        written.append(out / "map.png")
    if video is not None and video.n_frames:
        with writing(video.path, f"the record {out / 'episode.json'} is written"):
            written.append(video.close())
    t_write = time.perf_counter() - t2
    env.close()
    a = record["agent"]
    props = ", ".join(p["text"] for p in a.get("proposals", [])) or "-"
    calls = a.get("calls", {})
    interval = getattr(getattr(cfg, "agent", None), "reason_interval", None)
    print(f"instruction : {terminal_safe(args.instruction)}")
    print(f"episode     : {how}; targets {', '.join(episode.target_categories)}")
    print(f"proposals   : {props}")
    print(
        f"result      : {ok} ({record['failure']}) after {record['steps']} steps; "
        f"distance to target {dist:.2f} m, "
        f"SPL {m.get('spl', 0):.3f}, success within 1 m {bool(m.get('success_1m'))}"
    )
    if calls:
        print(f"model calls : {model_calls_line(calls, interval)}")
    print(f"wrote       : {', '.join(str(p) for p in written)}")
    print(
        f"time        : {t_load:.1f} s loading, {t_episode:.1f} s episode, "
        f"{t_write:.1f} s writing pictures"
    )
    log.info("episode record: %s", json.dumps(record["metrics"]))
    return 0
