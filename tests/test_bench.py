"""The benchmarks run end to end and report what they measured (short runs; no timing asserted)."""

import json

from openfmnav.cli import main


def _bench(capsys, *argv):
    assert main(["bench", *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_bench_episode_explores_for_an_absent_object(capsys):
    r = _bench(capsys, "episode", "--steps", "30", "--resolution", "160x120")
    (run,) = r["runs"]
    assert r["instruction"].startswith("Find the ")
    assert run["steps"] == 30 and run["resolution"] == "160x120"
    assert run["stops_overridden"] == 0  # nothing to find, so the agent never stops
    assert run["agent_ms_median"] > 0 and run["sim_ms_median"] > 0


def test_bench_step_reports_parts_and_the_naive_ratio(capsys):
    r = _bench(capsys, "step", "--steps", "25", "--width", "160", "--height", "120")
    for part in ("mapping", "frontiers", "planning", "step", "naive_step"):
        assert r["parts"][part]["median_ms"] > 0
    assert r["speedup_step_median"] > 0


def test_bench_sim_runs_in_the_largest_split_house(capsys):
    r = _bench(capsys, "sim", "--steps", "3", "--renders", "2")
    assert r["house_size"] == "large"
    for res in r["resolutions"].values():
        assert res["steps_per_s"] > 0 and res["geoms"] > 0


def test_bench_step_whole_house_times_steps_on_the_explored_house(capsys):
    small = ("--steps", "5", "--width", "160", "--height", "120", "--no-naive")
    plain = _bench(capsys, "step", *small)
    r = _bench(capsys, "step", *small, "--whole-house")
    assert plain["warmup_steps"] == 0
    assert 12 < r["warmup_steps"] <= 1500
    # The timed steps start on the map of the explored house, with its objects on it.
    assert r["explored_m2"] > 3 * plain["explored_m2"]
    assert len(r["labels_on_map"]) >= 5
    assert r["parts"]["step"]["median_ms"] > 0
