"""The Ray executor writes the same records as local workers (local Ray, 2 CPUs)."""

import os
from pathlib import Path

import pytest
from toy_world import ToyEpisode, toy_episodes

from openfmnav.eval.records import read_records
from openfmnav.eval.runner import RunSpec, evaluate


@pytest.mark.slow
@pytest.mark.integration
def test_ray_run_matches_the_local_run_and_records_a_crash(tmp_path):
    ray = pytest.importorskip("ray")
    spec = RunSpec(agent="toy", builder="toy_world:build", seed=1)
    eps = toy_episodes(5)
    eps.append(ToyEpisode("toy-crash", "crash", goal_x_m=1.0))
    local = evaluate(spec, eps, tmp_path / "local", episodes_source="t", progress=False)
    # Ray's workers import the builder by name: give them the fixtures folder too.
    fixtures = str(Path(__file__).parents[1] / "fixtures")
    parts = [fixtures, *os.environ.get("PYTHONPATH", "").split(os.pathsep)]
    path = os.pathsep.join(os.path.abspath(p) for p in parts if p)
    ray.init(
        num_cpus=2,
        include_dashboard=False,
        log_to_driver=False,
        runtime_env={"env_vars": {"PYTHONPATH": path}},
    )
    try:
        res = evaluate(
            spec,
            eps,
            tmp_path / "ray",
            episodes_source="t",
            progress=False,
            executor="ray",
            workers=2,
        )
    finally:
        ray.shutdown()
    strip = lambda s: {k: v for k, v in s.items() if k != "timing"}  # noqa: E731
    assert strip(res.summary) == strip(local.summary)
    recs = {r["episode_id"]: r for r in read_records(tmp_path / "ray" / "episodes.jsonl")}
    assert recs["toy-crash"]["status"] == "error"
    assert res.summary["timing"]["executor"] == "ray"


def test_missing_ray_names_the_extra(monkeypatch):
    import builtins

    from openfmnav.eval import ray_executor

    real = builtins.__import__

    def fake(name, *a, **k):
        if name == "ray":
            raise ImportError("no ray")
        return real(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", fake)
    with pytest.raises(ImportError, match=r"openfmnav\[ray\]"):
        ray_executor.import_ray()
