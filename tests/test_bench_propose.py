"""``openfmnav bench propose`` on a tiny dev file with a fake proposer (no model)."""

import json

import pytest

from openfmnav.bench import propose as bench_propose
from openfmnav.cli import main
from openfmnav.eval.devset import load_dev_set
from openfmnav.foundation.roles import Proposal
from openfmnav.types import TargetObject

ITEMS = [
    {
        "id": "t-1",
        "half": "tune",
        "kind": "demand",
        "instruction": "I need to cut bread",
        "acceptable": ["knife", "cutting board"],
    },
    {
        "id": "t-2",
        "half": "tune",
        "kind": "attribute",
        "instruction": "the chair that is red",
        "acceptable": ["chair"],
        "attributes": {"color": "red"},
    },
    {
        "id": "t-3",
        "half": "frozen",
        "kind": "attribute",
        "instruction": "a chair in blue",
        "acceptable": ["chair"],
        "attributes": {"color": "blue"},
    },
    {
        "id": "t-4",
        "half": "frozen",
        "kind": "attribute",
        "instruction": "the sofa, not the red one",
        "acceptable": ["couch"],
        "attributes": {"not_color": "red"},
    },
    {"id": "t-5", "half": "frozen", "kind": "unreadable", "instruction": "qwxz", "acceptable": []},
    {"id": "t-6", "half": "tune", "kind": "unreadable", "instruction": "zzzq", "acceptable": []},
    {
        "id": "t-7",
        "half": "frozen",
        "kind": "objectnav",
        "instruction": "find the sofas",
        "acceptable": ["sofa"],
    },
]


def fake_propose(text: str) -> Proposal:
    answers = {
        # knife second: a hit, but not top-1
        "I need to cut bread": Proposal((TargetObject("plate"), TargetObject("knife"))),
        "the chair that is red": Proposal((TargetObject("chair", {"color": "red"}),)),
        # the colour is wrong: a miss although the category is right
        "a chair in blue": Proposal((TargetObject("chair", {"color": "green"}),)),
        # negation: the red couch does not count, the plain one does
        "the sofa, not the red one": Proposal(
            (TargetObject("red couch"), TargetObject("couch", {"color": "gray"}))
        ),
        "find the sofas": Proposal((TargetObject("sofa"),)),
        "zzzq": Proposal((TargetObject("chair"),)),  # no confidence field: confident, a miss
    }
    if text == "qwxz":
        p = Proposal(())
        object.__setattr__(p, "confidence", 0.2)  # the field the proposer will gain
        return p
    return answers[text]


@pytest.fixture
def dev_file(tmp_path):
    f = tmp_path / "tiny.jsonl"
    f.write_text("\n".join(json.dumps(i) for i in ITEMS) + "\n", encoding="utf-8")
    return f


def test_hits_attributes_negation_and_confidence(dev_file):
    r = bench_propose.evaluate(load_dev_set(dev_file), fake_propose, top_k=5)
    by_id = {row["id"]: row for row in r["items"]}
    assert by_id["t-1"]["hit"] and not by_id["t-1"]["top1"]
    assert by_id["t-2"]["hit"] and by_id["t-2"]["top1"]
    assert not by_id["t-3"]["hit"]
    assert by_id["t-4"]["hit"] and not by_id["t-4"]["top1"]
    assert by_id["t-5"]["hit"] and not by_id["t-6"]["hit"]
    assert by_id["t-7"]["hit"]  # "sofa" and "sofas" both canonicalise to couch
    assert r["overall"]["hit"]["k"] == 5 and r["overall"]["hit"]["n"] == 7
    assert r["by_half"]["frozen"]["hit"]["k"] == 3
    assert r["by_kind"]["attribute"]["all"]["hit"]["k"] == 2
    lo, hi = r["by_kind"]["unreadable"]["all"]["hit"]["ci95"]
    assert 0.0 < lo < 0.5 < hi < 1.0


def test_top_k_limits_what_is_compared(dev_file):
    r = bench_propose.evaluate(load_dev_set(dev_file), fake_propose, top_k=1)
    by_id = {row["id"]: row for row in r["items"]}
    assert not by_id["t-1"]["hit"] and not by_id["t-4"]["hit"]
    with pytest.raises(ValueError, match="top_k"):
        bench_propose.evaluate(load_dev_set(dev_file), fake_propose, top_k=0)


def test_cli_prints_json_and_the_table(dev_file, capsys, monkeypatch):
    calls = []

    def counting(text):
        calls.append(text)
        return Proposal(()) if text == "warm up" else fake_propose(text)

    monkeypatch.setattr(bench_propose, "_build_proposer", lambda args: (counting, lambda: None))
    assert main(["bench", "propose", "--file", str(dev_file), "--half", "frozen", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["n"] == 4 and list(r["by_half"]) == ["frozen"]
    assert calls[0] == "warm up" and len(calls) == 5
    assert main(["bench", "propose", "--file", str(dev_file), "--show-misses"]) == 0
    out = capsys.readouterr().out
    assert "frozen" in out and "t-3" in out and "95% Wilson" in out
