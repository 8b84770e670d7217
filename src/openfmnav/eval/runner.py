"""Episode runner: a resumable parallel run (:func:`evaluate`) over the episodes of a
:class:`RunSpec`, in this process, a spawn process pool or Ray tasks.

One episode is :func:`openfmnav.eval.worker.run_episode` (re-exported here with the rest of the
worker's API, for compatibility).
"""

from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import logging
import multiprocessing as mp
import time
import traceback
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from openfmnav.eval.records import RunDir, write_json
from openfmnav.eval.summary import format_table, run_name, summarize
from openfmnav.eval.worker import (
    DEFAULT_BUILDER,
    VISIBLE_SHARE,
    RunSpec,
    episode_hashes,
    episode_id,
    episode_meta,
    episode_seed,
    error_record,
    load_builder,
    run_episode,
    run_one,
    worker_init,
    worker_run,
)

log = logging.getLogger(__name__)

EXECUTORS: tuple[str, ...] = ("process", "ray")

__all__ = [
    "DEFAULT_BUILDER",
    "EXECUTORS",
    "VISIBLE_SHARE",
    "EvalResult",
    "RunSpec",
    "compare_table",
    "episode_hashes",
    "episode_id",
    "episode_meta",
    "episode_seed",
    "error_record",
    "evaluate",
    "load_builder",
    "load_summary",
    "run_episode",
    "run_one",
    "spec_replace",
]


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
    retry_errors: bool = True,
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
        Skip episodes already recorded in ``out_dir`` (refused if it holds another run, or the
        same episode ids with other content).
    retry_errors : bool
        With ``resume``, run errored episodes again (their old records move to
        ``errors.jsonl``); without it an errored episode counts as done.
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
    identity = spec.identity(episodes_source, episode_hashes(episodes))
    done = run_dir.open(identity, resume=resume, retry_errors=retry_errors)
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
            initializer=worker_init,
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
                        fut = pool.submit(worker_run, ep)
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
