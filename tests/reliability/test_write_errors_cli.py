"""Every OSError while writing is one line naming the path, exit 1, with the records already
written intact; every unreadable JSON input names its file."""

from __future__ import annotations

import errno
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from toy_world import toy_episodes

from openfmnav.cli import main
from openfmnav.eval import records
from openfmnav.eval.runner import RunSpec, evaluate

pytestmark = pytest.mark.reliability


@pytest.fixture
def toy_eval(monkeypatch):
    """``openfmnav eval`` on four toy episodes (the CLI path, the toy world's agent and env)."""
    import openfmnav.commands.eval_cli as eval_cli
    import openfmnav.eval.runner as runner

    real = runner.RunSpec
    monkeypatch.setattr(eval_cli, "load_episode_list", lambda source, limit: toy_episodes(4))
    monkeypatch.setattr(
        runner, "RunSpec", lambda **kw: real(**{**kw, "agent": "toy", "builder": "toy_world:build"})
    )


def failing_write_after(n_ok: int, err: int, monkeypatch) -> None:
    """The records file takes ``n_ok`` records, then half of the next, then fails with ``err``."""
    real = records._write_all
    calls = {"n": 0}

    def write_all(fd: int, data: bytes) -> None:
        calls["n"] += 1
        if calls["n"] <= n_ok:
            return real(fd, data)
        real(fd, data[: len(data) // 2])  # a partial line reaches the disk
        raise OSError(err, os.strerror(err))

    monkeypatch.setattr(records, "_write_all", write_all)


@pytest.mark.parametrize("err", [errno.ENOSPC, errno.EFBIG, errno.EACCES])
def test_eval_append_that_fails_is_one_line_and_keeps_the_records(
    toy_eval, tmp_path, capsys, monkeypatch, err
):
    out = tmp_path / "run"
    failing_write_after(2, err, monkeypatch)
    assert main(["eval", "--out", str(out), "--no-progress"]) == 1
    lines = capsys.readouterr().err.strip().splitlines()
    assert "Traceback" not in "\n".join(lines)
    last = lines[-1]
    assert last.startswith("openfmnav eval: error: cannot write ")
    assert str(out / "episodes.jsonl") in last and errno.errorcode[err] in last
    assert "--resume" in last
    text = (out / "episodes.jsonl").read_text()
    assert text.endswith("\n")  # the partial line was cut off again
    assert [json.loads(line)["episode_id"] for line in text.splitlines()] == [
        "toy-000",
        "toy-001",
    ]


def test_eval_write_error_then_resume_completes(toy_eval, tmp_path, capsys, monkeypatch):
    out = tmp_path / "run"
    real = records._write_all
    state = {"n": 0, "fail": True}

    def write_all(fd: int, data: bytes) -> None:
        state["n"] += 1
        if state["fail"] and state["n"] == 2:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        real(fd, data)

    monkeypatch.setattr(records, "_write_all", write_all)
    assert main(["eval", "--out", str(out), "--no-progress"]) == 1
    assert len((out / "episodes.jsonl").read_text().splitlines()) == 1
    state["fail"] = False  # space freed
    assert main(["eval", "--out", str(out), "--no-progress", "--resume"]) == 0
    ids = [json.loads(x)["episode_id"] for x in (out / "episodes.jsonl").read_text().splitlines()]
    assert sorted(ids) == ["toy-000", "toy-001", "toy-002", "toy-003"]
    capsys.readouterr()


def test_eval_under_a_real_file_size_limit(tmp_path):
    """RLIMIT_FSIZE in a child process: the kernel answers EFBIG to the append that passes it."""
    script = textwrap.dedent(
        """
        import resource, signal, sys
        from toy_world import toy_episodes
        import openfmnav.commands.eval_cli as eval_cli
        import openfmnav.eval.runner as runner
        real = runner.RunSpec
        eval_cli.load_episode_list = lambda source, limit: toy_episodes(12)
        runner.RunSpec = lambda **kw: real(**{**kw, "agent": "toy", "builder": "toy_world:build"})
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # EFBIG instead of being killed
        limit = int(sys.argv[2])
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
        from openfmnav.cli import main
        sys.exit(main(["eval", "--out", sys.argv[1], "--no-progress"]))
        """
    )
    fixtures = str(Path(__file__).parents[1] / "fixtures")
    env = {**os.environ, "PYTHONPATH": fixtures + os.pathsep + os.environ.get("PYTHONPATH", "")}

    def child(out: Path, limit: int) -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            [sys.executable, "-c", script, str(out), str(limit)],
            capture_output=True,
            text=True,
            env=env,
            timeout=300,
        )

    free = child(tmp_path / "free", 2**40)
    assert free.returncode == 0, free.stderr
    run_size = (tmp_path / "free" / "run.json").stat().st_size
    lines = (tmp_path / "free" / "episodes.jsonl").read_text().splitlines(keepends=True)
    limit = max(run_size, (tmp_path / "free" / "summary.json").stat().st_size // 4) + 1
    fits = 0
    while fits < len(lines) and sum(len(x) for x in lines[: fits + 1]) <= limit:
        fits += 1
    if fits == len(lines):
        pytest.skip("the records are too small to pass the limit")
    proc = child(tmp_path / "capped", limit)
    assert proc.returncode == 1, proc.stderr
    err = proc.stderr.strip()
    assert "Traceback" not in err
    assert "episodes.jsonl: File too large (EFBIG)" in err.splitlines()[-1]
    kept = (tmp_path / "capped" / "episodes.jsonl").read_text()
    assert kept.endswith("\n")  # every record before the limit, whole; none cut
    ids = [json.loads(x)["episode_id"] for x in kept.splitlines()]
    assert ids == [json.loads(x)["episode_id"] for x in lines[:fits]]


def test_summary_write_that_fails_leaves_no_temp_file(tmp_path, monkeypatch):
    target = tmp_path / "summary.json"
    records.write_json(target, {"n": 1})
    real_fsync = os.fsync

    def full(fd: int) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(records.os, "fsync", full)
    with pytest.raises(records.OutputWriteError, match=r"summary.json: No space left on device"):
        records.write_json(target, {"n": 2})
    monkeypatch.setattr(records.os, "fsync", real_fsync)
    assert json.loads(target.read_text()) == {"n": 1}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["summary.json"]


@pytest.fixture
def run_dir(tmp_path: Path) -> Path:
    out = tmp_path / "run"
    evaluate(
        RunSpec(agent="toy", builder="toy_world:build"),
        toy_episodes(2),
        out,
        episodes_source="toy2",
        progress=False,
    )
    return out


def test_report_onto_a_full_device_is_one_line(run_dir, tmp_path, capsys, monkeypatch):
    out = tmp_path / "report.html"
    assert main(["report", str(run_dir), "--out", str(out)]) == 0
    before = out.read_text()
    real = Path.write_text

    def full(self: Path, *a, **k):
        if self.name.endswith(".tmp"):
            real(self, "<!DOCTYPE html>partial", encoding="utf-8")
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(self))
        return real(self, *a, **k)

    monkeypatch.setattr(Path, "write_text", full)
    capsys.readouterr()
    assert main(["report", str(run_dir), "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert f"cannot write {out}: No space left on device (ENOSPC)" in err
    assert out.read_text() == before  # the earlier report is intact
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.html", "run"]


def test_report_onto_an_existing_directory_is_one_line(run_dir, tmp_path, capsys):
    target = tmp_path / "somewhere"
    target.mkdir()
    assert main(["report", str(run_dir), "--out", str(target)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"cannot write {target}: Is a directory (EISDIR)" in err
    assert list(target.iterdir()) == []


def test_compare_json_into_a_full_device_is_one_line(run_dir):
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    with open("/dev/full", "w") as full:
        proc = subprocess.run(
            [sys.executable, "-m", "openfmnav.cli", "compare", str(run_dir), "--json"],
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            timeout=120,
        )
    assert proc.returncode == 1
    err = proc.stderr.strip()
    assert err.count("\n") == 0, err
    assert "cannot write standard output (/dev/full): No space left on device (ENOSPC)" in err


@pytest.mark.parametrize("name", ["summary.json", "run.json"])
@pytest.mark.parametrize("command", ["compare", "report"])
def test_a_json_input_that_does_not_parse_is_named(run_dir, capsys, name, command):
    (run_dir / name).write_text("")
    assert main([command, str(run_dir)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{run_dir / name}: empty" in err
    (run_dir / name).write_text("{oops")
    assert main([command, str(run_dir)]) == 2
    err = capsys.readouterr().err
    assert f"{run_dir / name}: not JSON (" in err and "line 1 column 2" in err


def test_resume_with_a_run_json_that_does_not_parse_is_named(run_dir):
    (run_dir / "run.json").write_bytes(b"\xff\xfe not text")
    with pytest.raises(records.RunDirError, match=r"run.json: not JSON \(not UTF-8"):
        records.RunDir(run_dir).open({}, resume=True)
