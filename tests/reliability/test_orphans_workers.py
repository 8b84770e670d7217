"""Workers end with the eval that started them (issue: orphans after SIGKILL or SIGTERM).

Each test runs ``evaluate`` with two spawn workers in a subprocess on toy episodes: two quick
ones, then slow ones (about 10 s each), so when the parent is signalled its workers are in the
middle of an episode. The parent's descendants (workers and multiprocessing's resource tracker)
are read from ``/proc`` before the signal; after it none may be left.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from openfmnav.eval.lock import RunLock
from openfmnav.eval.records import read_records

pytestmark = [
    pytest.mark.reliability,
    pytest.mark.slow,
    pytest.mark.integration,
    pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc (Linux)"),
]

FIXTURES = str(Path(__file__).parents[1] / "fixtures")

SCRIPT = """
import sys
from toy_world import ToyEpisode
from openfmnav.eval.runner import EvalInterrupted, RunSpec, evaluate

spec = RunSpec(agent="toy", builder="toy_world:build", seed=1,
               options={"max_steps": 200, "step_sleep_s": 0.05})
quick = [ToyEpisode(f"quick-{i}", "walk 2", goal_x_m=0.5) for i in range(2)]
slow = [ToyEpisode(f"slow-{i}", "walk 200", goal_x_m=0.5) for i in range(4)]
try:
    evaluate(spec, quick + slow, sys.argv[1], episodes_source="toy", workers=2, progress=False)
except EvalInterrupted as exc:  # as the eval CLI does
    print(exc, file=sys.stderr)
    sys.exit(exc.exit_status)
"""


def _state(pid: int) -> str | None:
    """The process state letter of ``pid`` (``"Z"`` zombie), None if there is no such process."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except (FileNotFoundError, ProcessLookupError):
        return None
    return stat.rsplit(")", 1)[1].split()[0]


def _alive(pid: int) -> bool:
    return _state(pid) not in (None, "Z")  # a zombie has ended (nobody reaped it yet)


def _descendants(root: int) -> set[int]:
    children: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue
        children.setdefault(ppid, []).append(int(entry.name))
    out: set[int] = set()
    todo = [root]
    while todo:
        for child in children.get(todo.pop(), []):
            if child not in out:
                out.add(child)
                todo.append(child)
    return out


def _start(out: Path) -> subprocess.Popen[str]:
    path = os.pathsep.join(p for p in (FIXTURES, os.environ.get("PYTHONPATH", "")) if p)
    return subprocess.Popen(
        [sys.executable, "-c", SCRIPT, str(out)],
        env={**os.environ, "PYTHONPATH": path},
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # a signal to the test's process group never reaches it
    )


def _workers_mid_episode(proc: subprocess.Popen[str], out: Path) -> set[int]:
    """Wait for the two quick records (the workers then run slow episodes); the descendants."""
    records = out / "episodes.jsonl"
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline:
        if records.exists() and len(read_records(records)) >= 2:
            break
        if proc.poll() is not None:
            pytest.fail(f"the run ended early: {proc.stderr.read() if proc.stderr else ''}")
        time.sleep(0.05)
    else:
        pytest.fail("the quick episodes were not recorded within 90 s")
    time.sleep(0.3)  # the slow episodes are submitted right after
    kids = _descendants(proc.pid)
    assert len(kids) >= 2, f"expected two workers, found {sorted(kids)}"
    return kids


def _left_alive(pids: set[int], within_s: float) -> set[int]:
    deadline = time.monotonic() + within_s
    while time.monotonic() < deadline:
        alive = {p for p in pids if _alive(p)}
        if not alive:
            return set()
        time.sleep(0.05)
    return {p for p in pids if _alive(p)}


def _cleanup(pids: set[int]) -> None:
    for p in pids:  # only processes this test started (its subprocess's descendants)
        if _alive(p):
            os.kill(p, signal.SIGKILL)


def test_sigkill_of_the_parent_ends_its_workers(tmp_path):
    out = tmp_path / "run"
    proc = _start(out)
    kids: set[int] = set()
    try:
        kids = _workers_mid_episode(proc, out)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
        left = _left_alive(kids, within_s=5.0)
        assert not left, f"workers outlived their killed parent: {sorted(left)}"
        # The records that were finished are intact, and the OS dropped the run's lock.
        recs = read_records(out / "episodes.jsonl")
        assert sorted(r["episode_id"] for r in recs) == ["quick-0", "quick-1"]
        assert RunLock(out).acquire()
    finally:
        if proc.poll() is None:
            proc.kill()
        _cleanup(kids)


@pytest.mark.parametrize(
    ("sig", "status"), [(signal.SIGTERM, 143), (signal.SIGINT, 130), (signal.SIGHUP, 129)]
)
def test_a_stop_signal_stops_the_pool_keeps_records_and_exits_128_plus_signal(
    tmp_path, sig, status
):
    out = tmp_path / "run"
    proc = _start(out)
    kids: set[int] = set()
    try:
        kids = _workers_mid_episode(proc, out)
        t0 = time.monotonic()
        os.kill(proc.pid, sig)
        _, err = proc.communicate(timeout=20)
        stopped_s = time.monotonic() - t0
        assert proc.returncode == status, err
        # It said so, in one line, without waiting for the 10 s episodes in flight.
        name = signal.Signals(sig).name
        lines = [ln for ln in err.splitlines() if "interrupted" in ln]
        assert lines == [
            f"interrupted by {name}: stopped the workers; 2 of 6 episodes have a record in "
            f"{out / 'episodes.jsonl'} (--resume continues)"
        ], err
        assert "Traceback" not in err, err
        assert stopped_s < 8.0
        assert not _left_alive(kids, within_s=3.0)
        recs = read_records(out / "episodes.jsonl")
        assert sorted(r["episode_id"] for r in recs) == ["quick-0", "quick-1"]
        assert RunLock(out).acquire()  # released: a --resume may continue at once
    finally:
        if proc.poll() is None:
            proc.kill()
        _cleanup(kids)


def test_eval_cli_reports_a_stop_signal_in_one_line_with_128_plus_signum(
    tmp_path, capsys, monkeypatch
):
    import openfmnav.eval.runner as runner
    from openfmnav.cli import main

    def interrupted(*_a, **_k):
        exc = runner.EvalInterrupted(signal.SIGTERM)
        exc.out_dir, exc.recorded, exc.total = tmp_path, 0, 1
        raise exc

    monkeypatch.setattr(runner, "evaluate", interrupted)
    argv = ["eval", "--episodes", "sim-val-v1", "--limit", "1", "--agent", "random"]
    assert main([*argv, "--out", str(tmp_path), "--no-progress"]) == 143
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [
        "openfmnav eval: interrupted by SIGTERM: stopped the workers; 0 of 1 episodes have a "
        f"record in {tmp_path / 'episodes.jsonl'} (--resume continues)"
    ]


def test_signal_handlers_are_restored_after_a_run(tmp_path):
    from toy_world import toy_episodes

    from openfmnav.eval.runner import RunSpec, evaluate

    before = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)}
    spec = RunSpec(agent="toy", builder="toy_world:build", seed=1)
    evaluate(spec, toy_episodes(1), tmp_path / "run", episodes_source="t", progress=False)
    assert {s: signal.getsignal(s) for s in before} == before
