"""Shared check of a dev episode set split by need (dev5, dev6): each half regenerates byte for
byte from the phrasing table and split.json, with the v3 mix of kinds, in houses no sim-val
version uses."""

import json
from collections import Counter
from pathlib import Path

from openfmnav.envs.sim.episodes import episodes_json, load_episodes
from openfmnav.envs.sim.make_split import VERSIONS, load_phrasings_v3, make_split_v3


def assert_halves_regenerate(folder: Path, halves) -> None:
    """``halves``: (half, file name, split name, id prefix, house seeds) per half."""
    table = load_phrasings_v3(folder / "phrasings.json")
    split = json.loads((folder / "split.json").read_text(encoding="utf-8"))
    used = {s for v in VERSIONS.values() for s in v["seeds"]}
    for half, name, title, prefix, seeds in halves:
        t = dict(table)
        t["demand"] = [e for e in table["demand"] if e["need"] in set(split[half]["demand"])]
        t["where"] = [e for e in table["where"] if e["thing"] in set(split[half]["where"])]
        eps = make_split_v3(list(seeds), prefix=prefix, phrasings=t)
        assert episodes_json(eps, name=title, version=3) == (folder / name).read_text("utf-8")
        loaded = load_episodes(folder / name)
        assert Counter(e.kind for e in loaded) == {
            "objectnav": 24,
            "demand": 18,
            "attribute": 12,
            "where": 6,
        }
        assert not {e.house_seed for e in loaded} & used
