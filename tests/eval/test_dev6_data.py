"""The shipped dev6 sets: the tables validate, the halves are as the README says."""

import json
from collections import Counter
from pathlib import Path

import openfmnav.eval as ev
from openfmnav.envs.sim.make_split import load_phrasings_v3
from openfmnav.eval.devset import assign_halves, load_dev_set
from tests.eval._need_split import assert_halves_regenerate

DEV6 = Path(ev.__file__).parent / "data" / "dev6"


def test_dev6_object_instructions_halves_follow_the_id_rule():
    items = load_dev_set(DEV6 / "instructions.jsonl")
    assert Counter((i.kind, i.half) for i in items) == {
        ("demand", "tune"): 120,
        ("demand", "frozen"): 120,
        ("where", "tune"): 30,
        ("where", "frozen"): 30,
    }
    halves = assign_halves({k: [i.id for i in items if i.kind == k] for k in ("demand", "where")})
    assert all(halves[i.id] == i.half for i in items)
    assert all(i.acceptable for i in items)


def test_dev6_phrasings_split_by_need_and_listed_in_table_order():
    table = load_phrasings_v3(DEV6 / "phrasings.json")  # raises on an unknown category
    split = json.loads((DEV6 / "split.json").read_text(encoding="utf-8"))
    assert len(table["demand"]) == 70 and len(table["where"]) == 16
    expected = []
    for kind, key, places in (("demand", "need", "targets"), ("where", "thing", "kept_in")):
        tune, frozen = set(split["tune"][kind]), set(split["frozen"][kind])
        assert not tune & frozen
        assert tune | frozen == {e[key] for e in table[kind]}
        for e in table[kind]:
            half = "tune" if e[key] in tune else "frozen"
            expected += [(kind, half, p, tuple(e[places])) for p in e["phrasings"]]
    items = load_dev_set(DEV6 / "phrasings.jsonl")
    assert [(i.kind, i.half, i.instruction, i.acceptable) for i in items] == expected
    assert [i.id for i in items] == [f"dev6p-{n:03d}" for n in range(1, len(expected) + 1)]


def test_dev6_episode_files_regenerate_byte_for_byte():
    assert_halves_regenerate(
        DEV6,
        (
            ("tune", "dev6_tune.json", "dev6-tune", "dev6", range(900, 912)),
            ("frozen", "dev6_frozen.json", "dev6-frozen", "dev6f", range(912, 924)),
        ),
    )
