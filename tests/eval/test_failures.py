"""Failure categories assigned from episode records (the paper's failure analysis)."""

from openfmnav.eval.failures import CATEGORIES, categorize


def _rec(**kw):
    rec = {
        "status": "ok",
        "metrics": {"success": 0.0, "distance_to_goal_m": 5.0},
        "steps": 500,
        "max_steps": 500,
        "called_stop": False,
        "target_first_seen_step": None,
        "trajectory": [[float(i) * 0.1, 0.0, 0.0] for i in range(501)],
        "collision_steps": [],
    }
    metrics = kw.pop("metrics", {})
    rec.update(kw)
    rec["metrics"] = {**rec["metrics"], **metrics}
    return rec


def test_each_category_from_its_evidence():
    assert categorize(_rec(status="error")) == "error"
    assert categorize(_rec(metrics={"success": 1.0, "distance_to_goal_m": 0.0})) == "success"
    stuck = _rec(trajectory=[[1.0, 1.0, 0.0]] * 501, collision_steps=list(range(450, 500)))
    assert categorize(stuck) == "collision"
    assert categorize(_rec()) == "exploration"  # timed out, target never in view
    seen = _rec(target_first_seen_step=120)
    assert categorize(seen) == "detection"  # in view, never went to it
    assert categorize(_rec(target_first_seen_step=120, metrics={"distance_to_goal_m": 0.4})) == (
        "stop_too_far"
    )
    wrong = _rec(steps=90, called_stop=True, metrics={"distance_to_goal_m": 6.0})
    assert categorize(wrong) == "detection"  # stopped at something else
    near = _rec(steps=90, called_stop=True, metrics={"distance_to_goal_m": 0.5})
    assert categorize(near) == "stop_too_far"
    assert set(CATEGORIES) >= {"success", "collision", "exploration", "detection", "stop_too_far"}


def test_a_stop_on_the_last_allowed_step_is_a_timeout():
    # The random baseline stops at its last step: that is running out of time, not a wrong
    # object; without max_steps in the record (older records) the STOP counts as decided.
    assert categorize(_rec(called_stop=True)) == "exploration"
    assert categorize(_rec(called_stop=True, max_steps=None)) == "detection"
    assert categorize(_rec(called_stop=True, steps=499)) == "detection"
