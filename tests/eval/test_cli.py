"""Bad input to ``openfmnav eval / run / compare`` gives a clear error, no traceback."""

import json

from toy_world import toy_episodes

from openfmnav.cli import main
from openfmnav.eval.runner import RunSpec, evaluate


def run_cli(argv, capsys):
    code = main(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


def test_unknown_agent_and_ablation(tmp_path, capsys):
    code, _, err = run_cli(["eval", "--agent", "vlfm", "--out", str(tmp_path / "a")], capsys)
    assert code == 2 and "unknown agent 'vlfm'" in err and "openfmnav, fbe, random" in err
    code, _, err = run_cli(
        ["eval", "--agent", "openfmnav", "--ablate", "gpt4", "--out", str(tmp_path / "a")], capsys
    )
    assert code == 2 and "unknown ablation 'gpt4'" in err
    code, _, err = run_cli(["run", "bed", "--agent", "nope"], capsys)
    assert code == 2 and "unknown agent 'nope'" in err


def test_episode_file_that_does_not_parse(tmp_path, capsys):
    bad = tmp_path / "eps.json"
    bad.write_text("{not json")
    code, _, err = run_cli(["eval", "--episodes", str(bad), "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and "eps.json" in err
    wrong = tmp_path / "eps2.json"
    wrong.write_text(json.dumps({"format": "openfmnav-episodes-v1", "episodes": [{"x": 1}]}))
    code, _, err = run_cli(["eval", "--episodes", str(wrong), "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and "error" in err
    code, _, err = run_cli(["eval", "--limit", "0", "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and "--limit" in err
    code, _, err = run_cli(
        ["eval", "--set", "agent.reason_intervall=3", "--out", str(tmp_path / "o")], capsys
    )
    assert code == 2 and "reason_intervall" in err
    assert not (tmp_path / "o").exists()


def test_out_dir_with_another_runs_records_is_refused(tmp_path, capsys):
    out = tmp_path / "run"
    evaluate(
        RunSpec(agent="toy", builder="toy_world:build"),
        toy_episodes(2),
        out,
        episodes_source="sim-val[:2]",
        progress=False,
    )
    before = (out / "episodes.jsonl").read_text()
    code, _, err = run_cli(["eval", "--limit", "2", "--out", str(out)], capsys)
    assert code == 2 and "not empty" in err and "--resume" in err
    code, _, err = run_cli(["eval", "--limit", "2", "--out", str(out), "--resume"], capsys)
    assert code == 2 and "another run" in err
    assert (out / "episodes.jsonl").read_text() == before


def test_compare_prints_one_table_of_several_runs(tmp_path, capsys):
    for name, n in (("a", 3), ("b", 6)):
        evaluate(
            RunSpec(agent="toy", builder="toy_world:build"),
            toy_episodes(n),
            tmp_path / name,
            episodes_source=f"toy{n}",
            progress=False,
        )
    code, out, _ = run_cli(["compare", str(tmp_path / "a"), str(tmp_path / "b")], capsys)
    assert code == 0
    # Two tables (changed on purpose: per-kind and failure columns moved to a second table
    # with readable headers): overall metrics, then per kind and failures.
    lines = out.strip().splitlines()
    assert len(lines) == 10 and "SR % [95% CI]" in lines[0]
    assert lines[2].startswith("toy (a)") and lines[3].startswith("toy (b)")
    # toy6: episodes 0 and 3 fail -> 66.7 %; toy3: episode 0 fails -> 66.7 %
    assert "66.7" in lines[2] and "66.7" in lines[3]
    assert "±" not in out and "stopped too far" in lines[6]
    assert lines[8].startswith("toy (a)") and lines[9].startswith("toy (b)")
    code, _, err = run_cli(["compare", str(tmp_path / "missing")], capsys)
    assert code == 2 and "no such run directory" in err


def test_run_targets_must_be_catalog_categories(tmp_path, capsys):
    code, _, err = run_cli(
        ["run", "I need to lie down", "--targets", "bed,unicorn", "--out", str(tmp_path)], capsys
    )
    assert code == 2 and "unknown category 'unicorn'" in err
    code, _, err = run_cli(["run", "bed", "--size", "huge", "--out", str(tmp_path)], capsys)
    assert code == 2 and "unknown house size 'huge'" in err
    assert not (tmp_path / "episode.json").exists()


def test_run_picks_ground_truth_targets_given_by_the_user():
    from openfmnav.config import SimConfig
    from openfmnav.envs.sim.env import SimEnv
    from openfmnav.envs.sim.instruction_episode import parse_targets, pick_episode

    def no_proposals(instruction):  # --targets must not consult the agent
        raise AssertionError("the agent was asked for targets")

    with SimEnv(SimConfig(width_px=64, height_px=48)) as env:
        ep, how = pick_episode(
            "I'm exhausted, I need to lie down",
            7,
            env,
            no_proposals,
            targets=parse_targets(" Bed, couch ,bed"),
        )
        house = env.house
        want = {o.instance_id for o in house.objects if o.category in ("bed", "couch")}
        assert set(ep.targets) == want and "given with --targets" in how
        assert set(ep.target_categories) <= {"bed", "couch"}
        assert ep.geodesic_distance_m >= 2.0 and env.nav.is_free(*ep.start_xy)
