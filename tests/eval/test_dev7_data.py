"""The shipped dev7 set: three blind writers' items, converted for ``bench propose``, halves by
the id rule, every name a vocabulary or house object, anchors never targets."""

import json
from collections import Counter
from pathlib import Path

import openfmnav.eval as ev
from openfmnav.eval.devset import assign_halves, load_dev_set
from openfmnav.language.vocabulary import load_vocabulary

DEV7 = Path(ev.__file__).parent / "data" / "dev7"
KIND = {"demand": "demand", "where": "where", "objectnav": "objectnav", "color": "attribute"}
KIND |= {"relation": "relation", "mixed": "multi"}


def _raw() -> list[dict]:
    out = []
    for w in "abc":
        lines = (DEV7 / f"writer_{w}.jsonl").read_text(encoding="utf-8").splitlines()
        out += [json.loads(line) for line in lines if line.strip()]
    return out


def test_each_writer_wrote_120_items_in_the_briefs_mix():
    raw = _raw()
    for w in "abc":
        mine = [r for r in raw if r["id"].startswith(w)]
        assert Counter(r["kind"] for r in mine) == {
            "demand": 40,
            "where": 25,
            "objectnav": 20,
            "color": 15,
            "relation": 15,
            "mixed": 5,
        }
        assert sum(1 for r in mine if r["kind"] == "color" and r.get("not_colors")) >= 8


def test_names_are_known_and_anchors_are_never_targets():
    names = {e.name for e in load_vocabulary().entries}
    for r in _raw():
        assert set(r["acceptable"]) <= names, r["id"]
        for key in ("category", "anchor"):
            assert r.get(key) in (None, *names), (r["id"], key)
        if r.get("anchor"):
            assert r["anchor"] not in r["acceptable"], r["id"]


def test_the_converted_set_follows_the_raw_items_and_the_halves_rule():
    items = load_dev_set(DEV7 / "instructions.jsonl")
    raw = {f"dev7{r['id']}": r for r in _raw()}
    assert [i.id for i in items] == list(raw)
    for i in items:
        r = raw[i.id]
        assert (i.kind, i.instruction, list(i.acceptable)) == (
            KIND[r["kind"]],
            r["instruction"],
            r["acceptable"],
        )
        if r.get("not_colors"):
            assert i.attributes["not_color"] == r["not_colors"][0]
    halves = assign_halves({k: [i.id for i in items if i.kind == k] for k in set(KIND.values())})
    assert all(halves[i.id] == i.half for i in items)
