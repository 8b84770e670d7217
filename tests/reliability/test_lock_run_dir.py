"""One writer per run directory (issue: two ``eval --resume`` on one directory both appended).

A holder process takes the directory's lock (``eval.lock``, an ``fcntl.flock``); while it lives,
a second writer, fresh or ``--resume``, is refused naming its PID and writes nothing. When the
holder is killed (SIGKILL: no cleanup runs) the OS drops the lock and a resume goes on.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from toy_world import ToyEpisode, toy_episodes

from openfmnav.cli import main
from openfmnav.eval.lock import LOCK_FILE, RunLock, RunLockedError
from openfmnav.eval.records import RunDirError, read_records
from openfmnav.eval.runner import RunSpec, evaluate

pytestmark = pytest.mark.reliability

FIXTURES = str(Path(__file__).parents[1] / "fixtures")

# A real first writer: a slow eval (about 10 s an episode) in a subprocess.
SLOW_RUN = """
import sys
from toy_world import ToyEpisode
from openfmnav.eval.runner import RunSpec, evaluate

spec = RunSpec(agent="toy", builder="toy_world:build", seed=1,
               options={"max_steps": 200, "step_sleep_s": 0.05})
eps = [ToyEpisode("quick-0", "walk 2", goal_x_m=0.5)]
eps += [ToyEpisode(f"slow-{i}", "walk 200", goal_x_m=0.5) for i in range(3)]
evaluate(spec, eps, sys.argv[1], episodes_source="toy", progress=False, resume=True)
"""


def slow_spec() -> RunSpec:
    return RunSpec(
        agent="toy",
        builder="toy_world:build",
        seed=1,
        options={"max_steps": 200, "step_sleep_s": 0.05},
    )


def slow_episodes() -> list[ToyEpisode]:
    eps = [ToyEpisode("quick-0", "walk 2", goal_x_m=0.5)]
    return eps + [ToyEpisode(f"slow-{i}", "walk 200", goal_x_m=0.5) for i in range(3)]


def _child_env() -> dict[str, str]:
    path = os.pathsep.join(p for p in (FIXTURES, os.environ.get("PYTHONPATH", "")) if p)
    return {**os.environ, "PYTHONPATH": path}


def _wait_for(cond, what: str, proc: subprocess.Popen, timeout_s: float = 60.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if cond():
            return
        if proc.poll() is not None:
            pytest.fail(f"the first writer ended before {what}")
        time.sleep(0.05)
    pytest.fail(f"timed out waiting for {what}")


@pytest.mark.slow
@pytest.mark.integration
def test_a_second_writer_is_refused_with_the_holders_pid_until_it_dies(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.Popen(
        [sys.executable, "-c", SLOW_RUN, str(out)], env=_child_env(), start_new_session=True
    )
    try:
        records = out / "episodes.jsonl"
        _wait_for(lambda: records.exists() and len(read_records(records)) == 1, "a record", proc)
        before = records.read_bytes()
        for resume in (True, False):
            with pytest.raises(RunLockedError, match=rf"in use by another eval \(pid {proc.pid}\)"):
                evaluate(
                    slow_spec(),
                    slow_episodes(),
                    out,
                    episodes_source="toy",
                    progress=False,
                    resume=resume,
                )
        assert records.read_bytes() == before  # the refused writers wrote nothing
        assert not (out / "errors.jsonl").exists()
        assert issubclass(RunLockedError, RunDirError)  # exit status 2 like other refusals
    finally:
        os.kill(proc.pid, signal.SIGKILL)  # no cleanup runs: only the OS can drop the lock
        proc.wait()
    # The holder is gone: its lock file is still there, its lock is not. A resume goes on
    # (episode pacing is not part of a run's identity: the slow episodes now run at once).
    assert (out / LOCK_FILE).exists()
    fast = RunSpec(agent="toy", builder="toy_world:build", seed=1, options={"max_steps": 200})
    res = evaluate(fast, slow_episodes(), out, episodes_source="toy", progress=False, resume=True)
    assert (res.skipped, res.ran) == (1, 3)
    ids = [r["episode_id"] for r in read_records(out / "episodes.jsonl")]
    assert sorted(ids) == sorted(e.episode_id for e in slow_episodes())  # each once


def _hold(directory: Path) -> subprocess.Popen:
    """A process that holds the lock of ``directory`` until its stdin closes."""
    code = (
        "import sys\n"
        "from openfmnav.eval.lock import RunLock\n"
        f"lock = RunLock({str(directory)!r}); lock.acquire()\n"
        "print('held', flush=True)\n"
        "sys.stdin.read()\n"
    )
    proc = subprocess.Popen(
        [sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
    )
    assert proc.stdout is not None and proc.stdout.readline().strip() == "held"
    return proc


def _release(proc: subprocess.Popen) -> None:
    assert proc.stdin is not None
    proc.stdin.close()
    proc.wait(timeout=10)


def test_a_fresh_run_into_a_locked_empty_directory_is_refused_then_runs(tmp_path):
    out = tmp_path / "run"
    holder = _hold(out)
    try:
        with pytest.raises(RunLockedError, match=rf"pid {holder.pid}"):
            evaluate(slow_spec(), toy_episodes(2), out, episodes_source="t", progress=False)
        assert sorted(p.name for p in out.iterdir()) == [LOCK_FILE]  # nothing else written
    finally:
        _release(holder)


def test_a_finished_run_leaves_its_lock_free_and_resume_works(tmp_path):
    out = tmp_path / "run"
    spec = RunSpec(agent="toy", builder="toy_world:build", seed=1)
    evaluate(spec, toy_episodes(2), out, episodes_source="t", progress=False)
    assert (out / LOCK_FILE).read_text().strip() == str(os.getpid())  # the last holder
    res = evaluate(spec, toy_episodes(2), out, episodes_source="t", progress=False, resume=True)
    assert res.ran == 0 and res.skipped == 2
    # A refused run (another run's config) releases the lock too.
    with pytest.raises(RunDirError, match="another run"):
        evaluate(
            RunSpec(agent="fbe", builder="toy_world:build", seed=1),
            toy_episodes(2),
            out,
            episodes_source="t",
            progress=False,
            resume=True,
        )
    lock = RunLock(out)
    assert lock.acquire()
    lock.release()


def test_two_locks_of_one_directory_in_one_process_conflict(tmp_path):
    first, second = RunLock(tmp_path), RunLock(tmp_path)
    assert first.acquire()
    with pytest.raises(RunLockedError, match=rf"pid {os.getpid()}"):
        second.acquire()
    first.release()
    assert second.acquire()
    second.release()


def test_an_absent_lock_file_is_not_created_by_a_probe(tmp_path):
    assert RunLock(tmp_path / "none").acquire(create=False) is False
    assert not (tmp_path / "none").exists()


def test_eval_cli_refuses_a_locked_directory_in_one_line_with_status_2(tmp_path, capsys):
    out = tmp_path / "run"
    holder = _hold(out)
    try:
        argv = ["eval", "--episodes", "sim-val-v1", "--limit", "1", "--agent", "random"]
        code = main([*argv, "--out", str(out), "--resume", "--no-progress"])
    finally:
        _release(holder)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert err == [
        f"openfmnav eval: error: output directory {str(out)!r} is in use by another eval "
        f"(pid {holder.pid}); wait for it to finish or stop it, or choose another directory"
    ]
