"""The shipped dev4 episode set: its table validates, its halves are as its README says."""

from collections import Counter
from pathlib import Path

import openfmnav.eval as ev
from openfmnav.envs.sim.episodes import load_episodes
from openfmnav.envs.sim.make_split import VERSIONS, load_phrasings_v3

DEV4 = Path(ev.__file__).parent / "data" / "dev4"


def test_dev4_table_and_halves():
    table = load_phrasings_v3(DEV4 / "phrasings.json")  # raises on an unknown category
    assert len(table["demand"]) == 50 and len(table["where"]) == 18
    used = {s for v in VERSIONS.values() for s in v["seeds"]}
    for name, prefix, seeds in (
        ("dev4_tune.json", "dev4-", range(800, 812)),
        ("dev4_frozen.json", "dev4f-", range(812, 824)),
    ):
        eps = load_episodes(DEV4 / name)
        assert len(eps) == 60 and all(e.episode_id.startswith(prefix) for e in eps)
        assert Counter(e.kind for e in eps) == {
            "objectnav": 24,
            "demand": 18,
            "attribute": 12,
            "where": 6,
        }
        houses = {e.house_seed for e in eps}
        assert houses <= set(seeds) and not houses & used
        phrasings = {p for t in table["demand"] + table["where"] for p in t["phrasings"]}
        assert all(e.instruction in phrasings for e in eps if e.kind in ("demand", "where"))
