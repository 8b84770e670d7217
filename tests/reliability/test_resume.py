"""Errored episodes are retried on resume; resume checks the episodes' content, not the path."""

from __future__ import annotations

import json

import pytest
from toy_world import ToyEpisode, toy_episodes

from openfmnav.cli import main
from openfmnav.eval.records import RunDirError, read_records
from openfmnav.eval.runner import RunSpec, evaluate

pytestmark = pytest.mark.reliability

TOY = "toy_world:build"


def spec(**kw):
    return RunSpec(**{"agent": "toy", "builder": TOY, "seed": 3, **kw})


def no_timing(summary):
    return {k: v for k, v in summary.items() if k != "timing"}


def test_resume_runs_errored_episodes_again_and_keeps_their_old_records(tmp_path):
    out = tmp_path / "run"
    eps = toy_episodes(4)
    broken = [*eps[:2], ToyEpisode("toy-002", "crash", goal_x_m=1.0), *eps[3:]]
    first = evaluate(spec(), broken, out, episodes_source="toy", progress=False)
    assert first.summary["n_errors"] == 1
    # The crash is in the agent and repeats, but the resume runs the errored episode again.
    res = evaluate(spec(), broken, out, episodes_source="toy", progress=False, resume=True)
    assert res.ran == 1 and res.skipped == 3  # the errored one ran again
    errors = read_records(out / "errors.jsonl")
    assert [r["episode_id"] for r in errors] == ["toy-002"]  # history kept
    recs = read_records(out / "episodes.jsonl")
    assert sorted(r["episode_id"] for r in recs) == [e.episode_id for e in eps]
    assert len(recs) == 4  # one record per episode, never two
    assert res.summary["n"] == 4 and res.summary["n_errors"] == 1  # it crashed again

    # Without retry an errored episode counts as done.
    again = evaluate(
        spec(), broken, out, episodes_source="toy", progress=False, resume=True, retry_errors=False
    )
    assert again.ran == 0


def test_resume_refuses_an_episode_file_edited_under_the_same_path(tmp_path):
    out = tmp_path / "run"
    eps = toy_episodes(3)
    evaluate(spec(), eps[:2], out, episodes_source="eps.json", progress=False)
    edited = [eps[0], ToyEpisode("toy-001", "walk 9", goal_x_m=2.0), eps[2]]
    with pytest.raises(RunDirError, match=r"content changed \(edited: toy-001; added: toy-002\)"):
        evaluate(spec(), edited, out, episodes_source="eps.json", progress=False, resume=True)


def test_resume_with_another_config_names_the_key(tmp_path):
    out = tmp_path / "run"
    eps = toy_episodes(2)
    cfg = {"robot": {"turn_deg": 30.0}, "sim": {"width_px": 640}}
    evaluate(spec(config=cfg), eps, out, episodes_source="x", progress=False)
    other = {"robot": {"turn_deg": 45.0}, "sim": {"width_px": 640}}
    with pytest.raises(
        RunDirError, match=r"config differs at robot\.turn_deg was 30\.0, now 45\.0"
    ):
        evaluate(spec(config=other), eps, out, episodes_source="x", progress=False, resume=True)


def test_records_are_standard_json(tmp_path):
    out = tmp_path / "run"
    evaluate(spec(), toy_episodes(2), out, episodes_source="x", progress=False)
    text = (out / "episodes.jsonl").read_text()

    def refuse(name):
        raise AssertionError(f"non-standard JSON constant {name}")

    for line in text.splitlines():
        json.loads(line, parse_constant=refuse)


def test_records_never_hold_nan_or_inf(tmp_path):
    from openfmnav.eval.records import RunDir

    rd = RunDir(tmp_path / "r")
    rd.open({"agent": "a"}, resume=False)
    rd.append(
        {"episode_id": "e", "metrics": {"distance_to_goal_m": float("inf"), "x": float("nan")}}
    )
    rd.close()
    line = (tmp_path / "r" / "episodes.jsonl").read_text()
    assert "NaN" not in line and "Infinity" not in line
    assert json.loads(line)["metrics"] == {"distance_to_goal_m": None, "x": None}


def test_eval_exit_status_says_when_episodes_errored(tmp_path, capsys, monkeypatch):
    import toy_world as toy

    import openfmnav.commands.eval_cli as eval_cmd
    import openfmnav.factory as factory

    eps = [*toy_episodes(2), ToyEpisode("toy-crash", "crash", goal_x_m=1.0)]
    monkeypatch.setattr(eval_cmd, "load_episode_list", lambda source, limit: eps)
    monkeypatch.setattr(factory, "build_env_and_agent", toy.build)
    args = ["eval", "--episodes", "x", "--agent", "openfmnav", "--workers", "1", "--no-progress"]
    assert main([*args, "--out", str(tmp_path / "run")]) == eval_cmd.EXIT_EPISODE_ERRORS == 4
    last = capsys.readouterr().out.strip().splitlines()[-1]
    assert last.startswith("1 of 3 episodes errored")
    monkeypatch.setattr(eval_cmd, "load_episode_list", lambda source, limit: eps[:2])
    assert main([*args, "--out", str(tmp_path / "clean")]) == 0
    assert capsys.readouterr().out.strip().splitlines()[-1] == "all 2 episodes have a result"
