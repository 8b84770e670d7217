"""The shipped dev5 set: its table validates, its halves split by need, as its README says."""

import json
from collections import Counter
from pathlib import Path

import openfmnav.eval as ev
from openfmnav.envs.sim.make_split import load_phrasings_v3
from openfmnav.eval.devset import load_dev_set
from tests.eval._need_split import assert_halves_regenerate

DEV5 = Path(ev.__file__).parent / "data" / "dev5"


def test_dev5_halves_split_by_need():
    table = load_phrasings_v3(DEV5 / "phrasings.json")  # raises on an unknown category
    split = json.loads((DEV5 / "split.json").read_text(encoding="utf-8"))
    assert len(table["demand"]) == 78 and len(table["where"]) == 20
    for kind, key in (("demand", "need"), ("where", "thing")):
        tune, frozen = set(split["tune"][kind]), set(split["frozen"][kind])
        assert not tune & frozen
        assert tune | frozen == {e[key] for e in table[kind]}
    items = load_dev_set(DEV5 / "instructions.jsonl")
    assert Counter(i.half for i in items) == {"tune": 245, "frozen": 245}
    by_half = {
        h: {p for e in table["demand"] if e["need"] in split[h]["demand"] for p in e["phrasings"]}
        for h in ("tune", "frozen")
    }
    for i in items:
        if i.kind == "demand":
            assert i.instruction in by_half[i.half]


def test_dev5_episode_files_regenerate_byte_for_byte():
    assert_halves_regenerate(
        DEV5,
        (
            ("tune", "dev5_tune.json", "dev5-tune", "dev5", range(830, 842)),
            ("frozen", "dev5_frozen.json", "dev5-frozen", "dev5f", range(842, 854)),
        ),
    )
