import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from toy_world import ToyEpisode, toy_episodes

from openfmnav.eval.records import RunDirError, read_records
from openfmnav.eval.runner import RunSpec, episode_seed, evaluate

TOY = "toy_world:build"


def spec(**kw):
    base = dict(agent="toy", builder=TOY, seed=3, options={"max_steps": 12})
    base.update(kw)
    return RunSpec(**base)


def strip_timing(summary):
    return {k: v for k, v in summary.items() if k != "timing"}


def test_evaluate_toy_gives_known_success_rate_and_records(tmp_path):
    eps = toy_episodes(9)
    res = evaluate(spec(), eps, tmp_path / "run", episodes_source="toy9", progress=False)
    recs = read_records(tmp_path / "run" / "episodes.jsonl")
    assert [r["episode_id"] for r in recs] == [e.episode_id for e in eps]
    # Episodes 0, 3, 6 walk two steps too far (fail); 4 has a wall right after the goal but
    # walks exactly to it (success). So 6 of 9 succeed.
    s = res.summary
    assert s["n"] == 9 and s["n_errors"] == 0
    assert s["metrics"]["success"]["mean"] == pytest.approx(6 / 9, abs=1e-4)
    lo, hi = s["metrics"]["success"]["ci95"]
    assert lo < 6 / 9 < hi
    assert s["failures"]["success"] == 6
    assert s["failures"]["stop_too_far"] == 3  # stopped 0.5 m past the marker
    # Seeds are derived from the run seed and episode id, not the worker or order.
    assert recs[0]["seed"] == episode_seed(3, "toy-000")
    assert recs[0]["agent"]["seed"] == recs[0]["seed"]
    # Usage of the toy agent: ceil(t/5) reason calls vs ceil(t/4) scheduled.
    assert s["models"]["reason_calls_vs_schedule"] < 1.0
    on_disk = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert strip_timing(on_disk) == strip_timing(s)


def test_refuses_non_empty_dir_without_resume_and_other_run_with_resume(tmp_path):
    eps = toy_episodes(3)
    out = tmp_path / "run"
    evaluate(spec(), eps, out, episodes_source="toy3", progress=False)
    with pytest.raises(RunDirError, match="--resume"):
        evaluate(spec(), eps, out, episodes_source="toy3", progress=False)
    with pytest.raises(RunDirError, match="another run .*agent"):
        evaluate(spec(agent="fbe"), eps, out, episodes_source="toy3", progress=False, resume=True)
    with pytest.raises(RunDirError, match="another run .*config"):
        evaluate(
            spec(config={"agent": {"seed": 1}}),
            eps,
            out,
            episodes_source="toy3",
            progress=False,
            resume=True,
        )
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("x")
    with pytest.raises(RunDirError, match="no run.json"):
        evaluate(spec(), eps, other, episodes_source="toy3", progress=False, resume=True)
    # Same run resumed: nothing left to do, same summary.
    res = evaluate(spec(), eps, out, episodes_source="toy3", progress=False, resume=True)
    assert res.ran == 0 and res.skipped == 3


def test_crashing_episode_is_recorded_as_error_and_run_continues(tmp_path):
    eps = toy_episodes(4)
    eps.insert(2, ToyEpisode("toy-crash", "crash", goal_x_m=1.0))
    res = evaluate(spec(), eps, tmp_path / "run", episodes_source="x", progress=False)
    recs = {r["episode_id"]: r for r in read_records(tmp_path / "run" / "episodes.jsonl")}
    assert len(recs) == 5
    assert recs["toy-crash"]["status"] == "error"
    assert "crashed on purpose" in recs["toy-crash"]["error"]
    assert "Traceback" in recs["toy-crash"]["traceback"]
    assert res.summary["n_errors"] == 1 and res.summary["failures"]["error"] == 1
    assert res.summary["n"] == 5


def test_bad_arguments(tmp_path):
    eps = toy_episodes(2)
    with pytest.raises(ValueError, match="unknown executor 'dask'"):
        evaluate(spec(), eps, tmp_path / "a", episodes_source="x", executor="dask")
    with pytest.raises(ValueError, match="duplicate episode ids"):
        evaluate(spec(), eps + eps[:1], tmp_path / "b", episodes_source="x")
    with pytest.raises(ValueError, match="no episodes"):
        evaluate(spec(), [], tmp_path / "c", episodes_source="x")
    with pytest.raises(ValueError, match="module:function"):
        evaluate(spec(builder="nocolon"), eps, tmp_path / "d", episodes_source="x", progress=False)


def test_torn_last_line_is_ignored_and_rewritten_on_resume(tmp_path):
    eps = toy_episodes(4)
    out = tmp_path / "run"
    full = evaluate(spec(), eps, out, episodes_source="toy4", progress=False).summary
    f = out / "episodes.jsonl"
    lines = f.read_text().splitlines(keepends=True)
    # Keep two records and half of the third, as if killed mid-write.
    f.write_text("".join(lines[:2]) + lines[2][: len(lines[2]) // 2])
    assert len(read_records(f)) == 2
    res = evaluate(spec(), eps, out, episodes_source="toy4", progress=False, resume=True)
    assert res.ran == 2 and res.skipped == 2
    assert len(read_records(f)) == 4
    assert strip_timing(res.summary) == strip_timing(full)


def test_corrupt_record_in_the_middle_is_an_error(tmp_path):
    f = tmp_path / "episodes.jsonl"
    f.write_text('{"episode_id": "a"}\nnot json\n{"episode_id": "b"}\n')
    with pytest.raises(RunDirError, match="line 2 is not JSON"):
        read_records(f)


@pytest.mark.slow
@pytest.mark.integration
def test_killed_subprocess_then_resume_gives_the_uninterrupted_summary(tmp_path):
    eps_n = 8
    reference = evaluate(
        spec(options={"max_steps": 12, "step_sleep_s": 0.02}),
        toy_episodes(eps_n),
        tmp_path / "ref",
        episodes_source="toy8",
        progress=False,
    ).summary
    out = tmp_path / "killed"
    code = (
        "from openfmnav.eval.runner import RunSpec, evaluate\n"
        "from toy_world import toy_episodes\n"
        f"s = RunSpec(agent='toy', builder={TOY!r}, seed=3,"
        " options={'max_steps': 12, 'step_sleep_s': 0.02})\n"
        f"evaluate(s, toy_episodes({eps_n}), {str(out)!r}, episodes_source='toy8',"
        " progress=False)\n"
    )
    # The child imports the toy world from the test fixtures folder.
    fixtures = str(Path(__file__).parents[1] / "fixtures")
    path = os.pathsep.join(p for p in (fixtures, os.environ.get("PYTHONPATH", "")) if p)
    env = {**os.environ, "PYTHONPATH": path}
    proc = subprocess.Popen([sys.executable, "-c", code], start_new_session=True, env=env)
    f = out / "episodes.jsonl"
    deadline = time.time() + 60
    while time.time() < deadline:
        if f.exists() and len(f.read_text().splitlines()) >= 3:
            break
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    n_done = len(read_records(f))
    assert 3 <= n_done < eps_n, "the run should have been killed mid-way"
    res = evaluate(
        spec(options={"max_steps": 12, "step_sleep_s": 0.02}),
        toy_episodes(eps_n),
        out,
        episodes_source="toy8",
        progress=False,
        resume=True,
    )
    assert res.skipped == n_done and res.ran == eps_n - n_done
    assert strip_timing(res.summary) == strip_timing(reference)


@pytest.mark.slow
def test_process_pool_survives_a_dying_worker(tmp_path):
    eps = toy_episodes(4)
    eps.insert(1, ToyEpisode("toy-die", "die", goal_x_m=1.0))
    res = evaluate(spec(), eps, tmp_path / "run", episodes_source="x", workers=2, progress=False)
    recs = {r["episode_id"]: r for r in read_records(Path(tmp_path / "run/episodes.jsonl"))}
    assert set(recs) == {e.episode_id for e in eps}
    assert recs["toy-die"]["status"] == "error"
    assert "died" in recs["toy-die"]["error"]
    assert all(recs[e.episode_id]["status"] == "ok" for e in eps if e.episode_id != "toy-die")
    ref = evaluate(
        spec(),
        [e for e in eps if e.episode_id != "toy-die"],
        tmp_path / "ref",
        episodes_source="x",
        progress=False,
    )
    assert res.summary["failures"]["success"] == ref.summary["failures"]["success"]
