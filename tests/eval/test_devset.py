"""The packaged dev set: its schema, its counts per kind and its halves rule."""

import json
from collections import Counter

import pytest

from openfmnav.eval.devset import assign_halves, load_dev_set


def test_packaged_dev_set_has_the_promised_kinds_and_counts():
    items = load_dev_set()
    assert len(items) >= 240
    counts = Counter(it.kind for it in items)
    minimum = {
        "demand": 120,
        "where": 20,
        "attribute": 30,
        "objectnav": 20,
        "relation": 15,
        "multi": 10,
        "unreadable": 10,
    }
    for kind, n in minimum.items():
        assert counts[kind] >= n, kind
    assert len({it.id for it in items}) == len(items)
    assert len({it.instruction.lower() for it in items}) == len(items)
    for it in items:
        assert (it.kind == "unreadable") == (not it.acceptable), it.id


def test_halves_follow_the_stratified_sha1_rule():
    items = load_dev_set()
    by_kind: dict[str, list[str]] = {}
    for it in items:
        by_kind.setdefault(it.kind, []).append(it.id)
    rule = assign_halves(by_kind)
    assert {it.id: it.half for it in items} == rule
    for kind, ids in by_kind.items():
        tune = sum(rule[i] == "tune" for i in ids)
        assert abs(2 * tune - len(ids)) <= 1, kind
    assert {it.id for it in load_dev_set(half="frozen")} == {
        i for i, h in rule.items() if h == "frozen"
    }


def test_bad_lines_are_refused_with_the_line(tmp_path):
    f = tmp_path / "d.jsonl"
    f.write_text(json.dumps({"id": "x", "kind": "wish", "instruction": "hi", "acceptable": ["a"]}))
    with pytest.raises(ValueError, match="d.jsonl:1: kind 'wish'"):
        load_dev_set(f)
    with pytest.raises(ValueError, match="half"):
        load_dev_set(f, half="middle")
