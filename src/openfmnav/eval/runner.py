"""Episode runner: a resumable parallel run (:func:`evaluate`) over the episodes of a
:class:`RunSpec`, in this process, a spawn process pool or Ray tasks.

One episode is :func:`openfmnav.eval.worker.run_episode` (re-exported here with the rest of the
worker's API, for compatibility). A unit of work may also be a goal sequence, which writes one
record per goal and is resumed whole (:mod:`openfmnav.eval.sequence_run`).
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import dataclasses
import json
import logging
import multiprocessing as mp
import os
import signal
import threading
import time
import traceback
from collections import Counter
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from openfmnav.eval.lock import RunLock, RunLockedError
from openfmnav.eval.records import RECORDS_FILE, RunDir, dumps, write_json
from openfmnav.eval.sequence_run import (
    as_records,
    check_units,
    take_out_partial,
    unit_error,
    unit_ids,
)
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
    "EvalInterrupted",
    "EvalResult",
    "RunLockedError",
    "RunSpec",
    "compare_table",
    "check_unique_ids",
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
    "stop_on_signals",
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
        Episode objects (picklable), or goal sequences (each one unit of work, one record per
        goal: :mod:`openfmnav.eval.sequence_run`).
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
        Unknown executor, ``workers < 1``, an empty episode list, duplicate episode ids,
        sequences mixed with episodes, or the ``memory`` ablation in a run of episodes.
    RunDirError
        A non-empty ``out_dir`` without ``resume``, or another run's records with it.
    RunLockedError
        Another live process is writing ``out_dir`` (a :class:`RunDirError` naming its PID).
    EvalInterrupted
        SIGINT, SIGTERM or SIGHUP arrived: the workers were stopped, finished records kept.
    """
    if executor not in EXECUTORS:
        raise ValueError(f"unknown executor {executor!r} (allowed: {', '.join(EXECUTORS)})")
    if int(workers) < 1:
        raise ValueError(f"workers must be at least 1, got {workers!r}")
    if not episodes:
        raise ValueError("no episodes to run")
    t_prep = time.perf_counter()
    check_units(episodes, spec.ablations)
    ids = [episode_id(e) for e in episodes]
    check_unique_ids(ids)
    run_dir = RunDir(out_dir)
    identity = spec.identity(episodes_source, episode_hashes(episodes))
    lock = RunLock(run_dir.path)
    try:
        return _run_locked(
            spec,
            episodes,
            ids,
            run_dir,
            lock,
            identity,
            episodes_source=episodes_source,
            t_prep=t_prep,
            workers=workers,
            resume=resume,
            retry_errors=retry_errors,
            executor=executor,
            address=address,
            progress=progress,
        )
    finally:
        lock.release()


def _run_locked(
    spec: RunSpec,
    episodes: Sequence[Any],
    ids: list[str],
    run_dir: RunDir,
    lock: RunLock,
    identity: dict[str, Any],
    *,
    episodes_source: str,
    t_prep: float,
    workers: int,
    resume: bool,
    retry_errors: bool,
    executor: str,
    address: str | None,
    progress: bool,
) -> EvalResult:
    """The body of :func:`evaluate` once its arguments are checked (the caller drops ``lock``)."""
    done = _open_locked(run_dir, lock, identity, resume=resume, retry_errors=retry_errors)
    done = take_out_partial(run_dir, done, episodes)  # a sequence is rerun whole or not at all
    # Records are per episode, or per goal of a sequence (one unit of work writes them all).
    record_ids = [i for e in episodes for i in unit_ids(e)]
    id_set = set(record_ids)
    done_ids = {str(r["episode_id"]) for r in done}
    todo = [e for e in episodes if not all(i in done_ids for i in unit_ids(e))]
    skipped = len(episodes) - len(todo)
    if skipped:
        log.info("resuming: %d of %d episodes already done", skipped, len(episodes))
    prep_s = time.perf_counter() - t_prep
    if prep_s > 1.0:
        log.info("%d episodes checked and hashed in %.1f s", len(episodes), prep_s)
    bar = _progress(len(episodes), skipped, progress)
    t0 = time.perf_counter()
    ran = 0
    counted = [r for r in done if r.get("episode_id") in id_set]
    successes = sum(1 for r in counted if (r.get("metrics") or {}).get("success"))
    n_recorded = len(counted)

    def finish(result: dict[str, Any] | list[dict[str, Any]]) -> None:
        nonlocal ran, successes, n_recorded
        recs = as_records(result)
        if isinstance(result, dict):
            run_dir.append(result)
        else:  # a sequence's goals, in one durable write
            run_dir.append_many(recs)
        ran += 1
        successes += sum(bool((r.get("metrics") or {}).get("success")) for r in recs)
        n_recorded += len(recs)
        if bar is not None:
            bar.update(1)
            sr = successes / max(1, n_recorded)
            bar.set_postfix(SR=f"{sr:.2f}", last=recs[-1].get("failure"))

    try:
        with stop_on_signals():
            if executor == "ray":
                from openfmnav.eval.ray_executor import run_ray

                run_ray(spec, todo, finish, workers=workers, address=address)
            elif workers == 1:
                for ep in todo:
                    finish(run_one(spec, ep))
            else:
                _run_pool(spec, todo, finish, workers)
    except EvalInterrupted as exc:
        exc.out_dir = run_dir.path
        exc.recorded = skipped + ran
        exc.total = len(episodes)
        log.info("%s", exc)
        raise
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
    summary = summarize(records, episode_ids=record_ids, run=run_info)
    wall = [float(r.get("wall_s", 0.0)) for r in records if r.get("status") == "ok"]
    summary["timing"] = {
        "this_run_wall_s": round(time.perf_counter() - t0, 2),
        "episode_wall_s_mean": round(sum(wall) / len(wall), 3) if wall else None,
        "workers": workers,
        "executor": executor,
    }
    write_json(run_dir.summary_file, summary)
    return EvalResult(summary=summary, out_dir=run_dir.path, ran=ran, skipped=skipped)


def check_unique_ids(ids: Sequence[str]) -> None:
    """Refuse repeated episode ids, in time linear in ``len(ids)``.

    Raises
    ------
    ValueError
        Naming up to five repeated ids (sorted).
    """
    if len(set(ids)) == len(ids):
        return
    counts = Counter(ids)
    dup = sorted(i for i, n in counts.items() if n > 1)
    raise ValueError(f"duplicate episode ids: {dup[:5]}")


def _open_locked(
    run_dir: RunDir,
    lock: RunLock,
    identity: dict[str, Any],
    *,
    resume: bool,
    retry_errors: bool,
) -> list[dict[str, Any]]:
    """:meth:`RunDir.open` under the directory's lock (:mod:`.lock`); return the done records.

    The lock is taken before the directory is read when it already holds a run (``run.json``),
    so two resumes never both rewrite ``episodes.jsonl``. An absent, empty or unrelated
    directory gets no lock file before :meth:`RunDir.open` has checked it (a lock file would make
    an empty directory non-empty, and would litter an unrelated one); an existing lock file there
    is still honoured. The lock is then taken right after ``run.json`` is written; should two
    fresh runs have started in the same instant, the one that locks a ``run.json`` that is not
    its own is refused too.

    Raises
    ------
    RunLockedError
        Another live process holds the directory (the message names its PID).
    RunDirError
        As :meth:`RunDir.open`.
    """
    lock.acquire(create=run_dir.run_file.exists())
    done = run_dir.open(identity, resume=resume, retry_errors=retry_errors)
    if not lock.held and lock.acquire(create=True):
        written = json.loads(run_dir.run_file.read_text(encoding="utf-8"))
        # As RunDir.open wrote it: through dumps, then write_json (both redact).
        mine = json.loads(dumps(json.loads(dumps(dict(identity)))))
        if written != mine:
            raise RunLockedError(run_dir.path, None)
    return done


# ----------------------------------------------------------------------------------------------
# Signals: the run stops its workers and keeps its records


class EvalInterrupted(KeyboardInterrupt):
    """The run was stopped by a signal (SIGINT, SIGTERM or SIGHUP); its workers are stopped.

    A :class:`KeyboardInterrupt`, so code that handles Ctrl-C handles it too.

    Attributes
    ----------
    signum : int
    exit_status : int
        ``128 + signum`` (130 SIGINT, 143 SIGTERM, 129 SIGHUP), the shell's convention.
    out_dir, recorded, total
        Set by :func:`evaluate`: the run directory, the episodes that have a record, of how many.
    """

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = int(signum)
        self.exit_status = 128 + self.signum
        self.out_dir: Path | None = None
        self.recorded: int | None = None
        self.total: int | None = None

    def __str__(self) -> str:
        text = f"interrupted by {signal.Signals(self.signum).name}: stopped the workers"
        if self.out_dir is not None:
            text += (
                f"; {self.recorded} of {self.total} episodes have a record in "
                f"{self.out_dir / RECORDS_FILE} (--resume continues)"
            )
        return text


STOP_SIGNALS: tuple[str, ...] = ("SIGINT", "SIGTERM", "SIGHUP")


@contextlib.contextmanager
def stop_on_signals() -> Iterator[None]:
    """While inside, SIGINT, SIGTERM and SIGHUP raise :class:`EvalInterrupted` in the main thread.

    Without this a SIGTERM (``timeout``, a cluster scheduler) ends the runner's process at once:
    no ``finally`` runs and the pool's workers live on. Raising instead unwinds through the
    executors, which stop their workers. Only signals left at their default handling are taken
    (a handler the caller installed is kept), only in the main thread (Python delivers signals
    there), and the old handlers come back on exit. A second signal while stopping is ignored:
    the stop is bounded (see :func:`_stop_pool`).
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    stopping = False

    def handler(signum: int, _frame: Any) -> None:
        nonlocal stopping
        if stopping:
            return
        stopping = True
        raise EvalInterrupted(signum)

    saved: dict[int, Any] = {}
    for name in STOP_SIGNALS:
        sig = getattr(signal, name, None)
        if sig is None:  # SIGHUP on Windows
            continue
        current = signal.getsignal(sig)
        if current in (signal.SIG_DFL, signal.default_int_handler):
            saved[sig] = signal.signal(sig, handler)
    try:
        yield
    finally:
        for sig, old in saved.items():
            signal.signal(sig, old)


def _run_pool(
    spec: RunSpec, todo: Sequence[Any], finish: Callable[[Any], None], workers: int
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
            initargs=(spec, os.getpid()),  # workers end when this process ends
        )
        broken = False
        in_flight: dict[cf.Future[Any], Any] = {}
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
                    try:
                        finish(fut.result())
                    except cf.process.BrokenProcessPool:
                        broken = True
                        in_flight[fut] = ep  # handled below with the others in flight
                    except Exception as exc:  # noqa: BLE001 - e.g. the builder raised
                        finish(unit_error(spec.seed, ep, exc, traceback.format_exc()))
            if broken:
                # Episodes that finished before the pool broke keep their results.
                for fut in list(in_flight):
                    if fut.done() and not fut.cancelled() and fut.exception() is None:
                        finish(fut.result())
                        del in_flight[fut]
                suspects = list(in_flight.values())
                if len(suspects) == 1:
                    died = "worker process died during the episode"
                    finish(unit_error(spec.seed, suspects[0], died))
                else:
                    solo.update(episode_id(e) for e in suspects)
                    queue[:0] = suspects
                log.warning("a worker process died; restarting the pool")
        except BaseException:
            # Interrupted (a signal, Ctrl-C) or the driver failed: the episodes in flight have
            # no one to write their records, so the workers stop now rather than finish them.
            _stop_pool(pool)
            broken = True  # nothing left to wait for below
            raise
        finally:
            pool.shutdown(wait=not broken, cancel_futures=True)


def _stop_pool(pool: cf.ProcessPoolExecutor, timeout_s: float = 5.0) -> int:
    """Terminate the pool's worker processes (SIGTERM, then SIGKILL after ``timeout_s``).

    Returns the number of workers stopped. ``ProcessPoolExecutor`` has no public way to stop
    running work before Python 3.14 (``terminate_workers``), hence its ``_processes``.
    """
    procs = list((getattr(pool, "_processes", None) or {}).values())
    for p in procs:
        if p.is_alive():
            p.terminate()
    deadline = time.monotonic() + timeout_s
    for p in procs:
        p.join(max(0.0, deadline - time.monotonic()))
        if p.is_alive():
            p.kill()
            p.join(1.0)
    pool.shutdown(wait=False, cancel_futures=True)
    return len(procs)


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
