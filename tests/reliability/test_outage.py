"""Fault injection: an LLM server that is down for a while, then recovers; eval then --resume."""

from __future__ import annotations

from pathlib import Path

import pytest
from toy_world import toy_episodes

from openfmnav.eval.records import read_records
from openfmnav.eval.runner import RunSpec, evaluate

pytestmark = pytest.mark.reliability


def no_timing(summary):
    return {k: v for k, v in summary.items() if k != "timing"}


def test_outage_then_resume_equals_a_run_without_the_outage(flaky_server, tmp_path, monkeypatch):
    pytest.importorskip("openai", reason='needs the openai extra: pip install -e ".[openai]"')
    monkeypatch.syspath_prepend(str(Path(__file__).parent))
    spec = RunSpec(
        agent="toy",
        builder="_outage_builder:build",
        seed=1,
        options={"base_url": flaky_server.base_url},
    )
    eps = toy_episodes(6)
    clean = evaluate(spec, eps, tmp_path / "clean", episodes_source="toy6", progress=False)
    assert clean.summary["n_errors"] == 0

    out = tmp_path / "outage"
    # Up for the first 2 episodes, then down for the rest of the run.
    calls = {"n": 0}
    real_reset = None

    import _outage_builder

    real_reset = _outage_builder.ProposingToyAgent.reset

    def reset(self, instruction, **kw):
        calls["n"] += 1
        flaky_server.down = calls["n"] > 2
        return real_reset(self, instruction, **kw)

    monkeypatch.setattr(_outage_builder.ProposingToyAgent, "reset", reset)
    first = evaluate(spec, eps, out, episodes_source="toy6", progress=False)
    assert first.summary["n_errors"] == 4
    errs = [r for r in read_records(out / "episodes.jsonl") if r["status"] != "ok"]
    assert all("HTTP 503" in r["error"] or "503" in r["error"] for r in errs), errs[0]["error"]

    monkeypatch.setattr(_outage_builder.ProposingToyAgent, "reset", real_reset)
    flaky_server.down = False  # the server recovers
    res = evaluate(spec, eps, out, episodes_source="toy6", progress=False, resume=True)
    assert res.ran == 4 and res.skipped == 2
    recs = read_records(out / "episodes.jsonl")
    assert len(recs) == 6 and all(r["status"] == "ok" for r in recs)
    assert all(r["agent"]["proposed"] == ["marker"] for r in recs)
    assert no_timing(res.summary) == no_timing(clean.summary)
