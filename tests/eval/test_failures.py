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


MODE_KEYS = ("mode", "first_step", "last_step", "goal")


def _stop_at(nearby, *, modes=(("object", 0, 89, "chair"),), target_categories=("chair",), **kw):
    return _rec(
        steps=90,
        called_stop=True,
        metrics={"distance_to_goal_m": 6.0},
        target_categories=list(target_categories),
        final_nearby=nearby,
        # As the runner writes them: named objects.
        modes=[dict(zip(MODE_KEYS, m, strict=True)) for m in modes],
        **kw,
    )


def test_detection_failures_split_by_what_the_agent_stopped_at():
    from openfmnav.eval.failures import DETECTION_KINDS, detection_kind

    stool = {"instance_id": 4, "category": "armchair", "distance_m": 0.6, "target": False}
    far_stool = {**stool, "distance_m": 1.3}
    lamp = {"instance_id": 5, "category": "lamp", "distance_m": 0.4, "target": False}
    blue_chair = {"instance_id": 6, "category": "chair", "distance_m": 0.7, "target": False}
    assert detection_kind(_stop_at([lamp, stool])) == "lookalike"  # armchair looks like a chair
    assert detection_kind(_stop_at([blue_chair])) == "lookalike"  # right category, wrong colour
    assert detection_kind(_stop_at([lamp, far_stool])) == "false_positive"
    assert detection_kind(_stop_at([])) == "false_positive"
    # A stop that was no object decision (no frontier left) is not a detector error.
    gave_up = _stop_at([lamp], modes=(("frontier", 0, 80, None), ("none", 81, 89, None)))
    assert detection_kind(gave_up) == "other"
    legacy = {**gave_up, "modes": [list(m.values()) for m in gave_up["modes"]]}  # older records
    assert detection_kind(legacy) == "other"
    assert detection_kind({**_stop_at([lamp]), "modes": [["object", 0, 89, "chair"]]}) == (
        "false_positive"
    )
    assert detection_kind(_stop_at(None)) == "other"  # older records: no ground truth
    # Timed out after a target was in view: within 3 m is a miss, only farther is "other".
    assert detection_kind(_rec(target_first_seen_step=50, target_seen_near_step=80)) == (
        "missed_in_view"
    )
    assert detection_kind(_rec(target_first_seen_step=50, target_seen_near_step=None)) == "other"
    # Other categories have no kind.
    assert detection_kind(_rec()) is None
    assert detection_kind(_rec(metrics={"success": 1.0, "distance_to_goal_m": 0.0})) is None
    assert set(DETECTION_KINDS) == {"lookalike", "false_positive", "missed_in_view", "other"}


def test_summary_and_table_carry_the_detection_split():
    from openfmnav.eval.summary import format_table, summarize

    lamp = {"instance_id": 5, "category": "lamp", "distance_m": 0.4, "target": False}
    sofa = {"instance_id": 7, "category": "couch", "distance_m": 0.5, "target": False}
    recs = [
        {**_stop_at([lamp]), "episode_id": "a"},
        {**_stop_at([sofa], target_categories=["bed"]), "episode_id": "b"},
        {**_rec(target_first_seen_step=3, target_seen_near_step=9), "episode_id": "c"},
        {**_rec(), "episode_id": "d"},
    ]
    s = summarize(recs)
    assert s["failures"]["detection"] == 3 and s["failures"]["exploration"] == 1
    assert s["detection_split"] == {
        "lookalike": 1,
        "false_positive": 1,
        "missed_in_view": 1,
        "other": 0,
    }
    table = format_table([("x", s)])
    for name in (
        "stopped at a look-alike",
        "stopped at a random false positive",
        "target missed in view",
    ):
        assert f"detection: {name}" in table
    assert table.splitlines()[-1].split()[-4:] == ["1", "1", "1", "0"]
