"""``openfmnav eval``: run an agent on an episode set, resumable, in parallel; print a table.

The sim-val table (Table 1/2 shape) comes from::

    openfmnav eval --episodes sim-val --limit 50 --agent openfmnav --workers 2 --out runs/openfmnav
    openfmnav eval --episodes sim-val --limit 50 --agent fbe --workers 2 --out runs/fbe
    openfmnav eval --episodes sim-val --limit 50 --agent random --workers 2 --out runs/random
    openfmnav eval --episodes sim-val --limit 50 --agent openfmnav --ablate discovery \
        --workers 2 --out runs/wo_discovery          # likewise --ablate scoring, --ablate cot
    openfmnav compare runs/openfmnav runs/fbe runs/random runs/wo_discovery ...

FBE is given the episodes' target categories; OpenFMNav only the instruction.

Goal sequences (issue #28; ``--episodes sim-seq`` or a sequence file, ``--limit`` counts
sequences): each sequence is one unit of work, its goals run in order in one house, each from
where the goal before stopped, the agent keeping its map (``--ablate memory``: reset at every
goal). One record per goal; ``summary.json`` adds ``sequence.goals.success``,
``sequence.goals.spl``, ``sequence.later_goals.spl``, ``sequence.seen_before.path_ratio``, ...
(:mod:`openfmnav.eval.sequence_summary`)::

    openfmnav eval --episodes sim-seq --limit 10 --workers 2 --out runs/seq
    openfmnav eval --episodes sim-seq --limit 10 --workers 2 --ablate memory --out runs/seq_nomem
    openfmnav compare runs/seq runs/seq_nomem

Writes ``OUT/run.json`` (what was run), ``OUT/episodes.jsonl`` (one record per finished
episode, appended durably; a killed run loses only the episodes in flight) and
``OUT/summary.json``. ``--resume`` continues a killed run and runs errored episodes again (refused
if ``OUT`` holds another agent's, config's or episode file's records); without it a non-empty
``OUT`` is refused.

Exit status: 0 every episode has a result; 2 bad input (config, episode file, output directory);
3 a missing extra or system library; 4 one or more episodes errored (their records say why;
``--resume`` runs them again); 130, 143, 129 stopped by SIGINT (Ctrl-C), SIGTERM or SIGHUP: the
workers are stopped with it and finished episodes are kept. A second ``eval`` on a directory
that a live ``eval`` is writing (``OUT/eval.lock``), fresh or ``--resume``, is refused (2),
naming the writer's PID.
"""

from __future__ import annotations

import argparse
import sys
import threading
import time
from typing import Any

from openfmnav.commands.common import add_agent_arguments, load_cli_config


def register(sub: Any) -> None:
    p = sub.add_parser(
        "eval",
        help="evaluate an agent on many episodes (parallel, resumable) and print a table",
        description=__doc__.split("\n\n")[0] if __doc__ else None,
    )
    p.add_argument(
        "--episodes",
        default="sim-val",
        help="split name or episode JSON file; or a sequence split (sim-seq) or file",
    )
    p.add_argument("--limit", type=int, help="only the first N episodes (or sequences)")
    add_agent_arguments(p)
    p.add_argument("--workers", type=int, help="parallel workers (default eval.workers)")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--resume", action="store_true", help="continue the run in OUT")
    p.add_argument(
        "--retry-errors",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="with --resume, run errored episodes again (default: yes)",
    )
    p.add_argument("--executor", choices=("process", "ray"), help="default eval.executor")
    p.add_argument("--address", help="Ray cluster address (with --executor ray)")
    p.add_argument("--seed", type=int, default=0, help="run seed (episode seeds derive from it)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--report", action="store_true", help="also write OUT/report.html (see openfmnav report)"
    )
    p.set_defaults(func=main)


def _file_format(source: str) -> Any:
    """The ``format`` of a JSON file (None if it is not a JSON object or cannot be read)."""
    import json
    from pathlib import Path

    try:
        data = json.loads(Path(source).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data.get("format") if isinstance(data, dict) else None


def load_sequence_list(source: str, limit: int | None) -> list[Any]:
    """Goal sequences of a sequence split or file, the first ``limit`` of them, each goal
    checked against its house (from the sequence's start).

    Raises
    ------
    ValueError
        If the file does not parse, holds no sequence, or a goal contradicts its house.
    """
    from openfmnav.envs.sim.episodes import check_against_houses
    from openfmnav.envs.sim.sequences import load_sequences

    try:
        seqs = load_sequences(source)
    except ValueError as exc:
        raise ValueError(f"cannot load sequences from {source!r}: {exc}") from exc
    if not seqs:
        raise ValueError(f"no sequences in {source!r}")
    seqs = seqs[:limit] if limit else seqs
    goals = [
        s.goal_episode(i, (s.start_position[0], s.start_position[1], s.start_yaw_rad))
        for s in seqs
        for i in range(len(s.goals))
    ]
    try:
        check_against_houses(goals)
    except ValueError as exc:
        raise ValueError(f"{source}: {exc}") from None
    return seqs


def load_episode_list(source: str, limit: int | None) -> list[Any]:
    """Episodes of a split or file, the first ``limit`` of them; or the goal sequences of a
    sequence split (``sim-seq``) or file (:func:`load_sequence_list`).

    Raises
    ------
    ValueError
        If the file does not parse, holds no episode, or ``limit`` is below 1.
    """
    from openfmnav.envs.sim.episodes import check_against_houses, load_episodes
    from openfmnav.envs.sim.sequences import SEQUENCE_SPLITS, SEQUENCES_FORMAT

    if limit is not None and limit < 1:
        raise ValueError(f"--limit must be at least 1, got {limit}")
    if source in SEQUENCE_SPLITS:
        return load_sequence_list(source, limit)
    t0 = time.perf_counter()
    # A large file takes seconds to check: say so after one, so a silent wait is never long.
    notice = threading.Timer(
        SLOW_LOAD_S,
        lambda: print(
            f"openfmnav eval: loading and checking episodes from {source} ...",
            file=sys.stderr,
            flush=True,
        ),
    )
    notice.daemon = True
    notice.start()
    try:
        try:
            episodes = load_episodes(source)
        except FileNotFoundError:
            raise
        except ValueError as exc:
            if _file_format(source) == SEQUENCES_FORMAT:  # parsed again only on this path
                return load_sequence_list(source, limit)
            raise ValueError(f"cannot load episodes from {source!r}: {exc}") from exc
        if not episodes:
            raise ValueError(f"no episodes in {source!r}")
        episodes = episodes[:limit] if limit else episodes
        try:  # before any episode runs: a contradiction is refused, not recorded as an error
            check_against_houses(episodes)
        except ValueError as exc:
            raise ValueError(f"{source}: {exc}") from None
    finally:
        notice.cancel()
    elapsed_s = time.perf_counter() - t0
    if elapsed_s > SLOW_LOAD_S:
        print(
            f"openfmnav eval: {len(episodes)} episodes loaded and checked in {elapsed_s:.1f} s",
            file=sys.stderr,
            flush=True,
        )
    return episodes


def main(args: argparse.Namespace) -> int:
    from openfmnav.config import config_to_dict
    from openfmnav.eval.runner import EvalInterrupted, RunSpec, evaluate
    from openfmnav.eval.summary import format_table, run_name
    from openfmnav.factory import check_agent

    check_agent(args.agent, args.ablate, sequences=None)  # memory: checked once loaded
    cfg = load_cli_config(args.config, args.set)
    workers = args.workers if args.workers is not None else cfg.eval.workers
    if workers < 1:
        raise ValueError(f"--workers must be at least 1, got {workers}")
    executor = args.executor or cfg.eval.executor
    episodes = load_episode_list(args.episodes, args.limit)
    spec = RunSpec(
        agent=args.agent,
        ablations=tuple(sorted(set(args.ablate))),
        config=config_to_dict(cfg),
        seed=args.seed,
    )
    source = args.episodes + (f"[:{args.limit}]" if args.limit else "")
    try:
        res = evaluate(
            spec,
            episodes,
            args.out,
            episodes_source=source,
            workers=workers,
            resume=args.resume,
            retry_errors=args.retry_errors,
            executor=executor,
            address=args.address,
            progress=not args.no_progress,
        )
    except EvalInterrupted as exc:
        # The workers are stopped and the finished records are on disk: one line, and the
        # shell's status for the signal (130 SIGINT, 143 SIGTERM, 129 SIGHUP).
        print(f"openfmnav eval: {exc}", file=sys.stderr, flush=True)
        return exc.exit_status
    s = res.summary
    print(format_table([(run_name(s), s)]))
    t = s.get("timing", {})
    unit = "sequences" if "sequence" in s else "episodes"
    print(
        f"{res.ran} {unit} run, {res.skipped} already done; "
        f"wall time {t.get('this_run_wall_s', 0):.0f} s with {workers} worker(s). "
        f"Records: {res.out_dir}/episodes.jsonl, summary: {res.out_dir}/summary.json"
    )
    if args.report:
        from openfmnav.viz.report import write_report

        print(f"Report: {write_report([res.out_dir])}")
    n_errors = int(s.get("n_errors") or 0)
    n_records = int(s.get("n") or 0) + int(s.get("n_missing") or 0)
    what = "goals" if "sequence" in s else "episodes"
    if n_errors:
        print(
            f"{n_errors} of {n_records} {what} errored (see 'error' in their records); "
            f"'openfmnav eval ... --out {res.out_dir} --resume' runs them again"
        )
        return EXIT_EPISODE_ERRORS
    print(f"all {n_records} {what} have a result")
    return 0


# Exit status when the run finished but some episodes errored (see the module docstring).
EXIT_EPISODE_ERRORS = 4
# Loading longer than this (s) prints a line on stderr; 100,000 episodes take about 2-3 s.
SLOW_LOAD_S = 1.0
