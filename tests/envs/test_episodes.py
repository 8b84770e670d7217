import json
import math
import re
from collections import Counter
from pathlib import Path

import pytest

from openfmnav.envs.sim.catalog import HM3D_CATEGORIES, SPECS
from openfmnav.envs.sim.episodes import (
    Episode,
    episodes_json,
    load_episodes,
    save_episodes,
    split_path,
)
from openfmnav.envs.sim.house import generate_house
from openfmnav.envs.sim.make_split import house_episodes, load_phrasings_v3, split_version
from openfmnav.envs.sim.navigation import build_nav_grid

#: Minimum episodes per kind in each shipped split (v3 trades ObjectNav for user phrasings).
MIN_KINDS = {
    "sim-val-v1": {"objectnav": 50, "demand": 15, "attribute": 15},
    "sim-val-v2": {"objectnav": 50, "demand": 15, "attribute": 15},
    "sim-val-v3": {"objectnav": 40, "demand": 30, "attribute": 20, "where": 10},
}


@pytest.mark.parametrize("split", sorted(MIN_KINDS))
def test_sim_val_split_shape(split: str) -> None:
    eps = load_episodes(split)
    assert len(eps) >= 100
    assert len({e.house_seed for e in eps}) >= 20
    kinds = Counter(e.kind for e in eps)
    for kind, n in MIN_KINDS[split].items():
        assert kinds[kind] >= n, kind
    cats = {e.object_category for e in eps if e.kind == "objectnav"}
    assert cats == set(HM3D_CATEGORIES)
    assert len({e.episode_id for e in eps}) == len(eps)
    for e in eps:
        if e.kind == "objectnav":
            assert e.instruction == f"Find a {e.object_category}."
            assert e.target_categories == (e.object_category,)
        else:
            assert e.object_category is None and e.target_categories


#: Every colour a category may take (paintings and mirrors have gold frames).
ALL_COLORS = {c for spec in SPECS.values() for c in spec.colors}


def _color_word(instruction: str) -> str:
    (color,) = [w for w in re.findall(r"[a-z]+", instruction.lower()) if w in ALL_COLORS]
    return color


@pytest.mark.parametrize("split", sorted(MIN_KINDS))
def test_every_sim_val_episode_is_reachable_and_consistent(split: str) -> None:
    eps = load_episodes(split)
    by_seed: dict[int, list[Episode]] = {}
    for e in eps:
        by_seed.setdefault(e.house_seed, []).append(e)
    for seed, group in by_seed.items():
        house = generate_house(seed, group[0].house_size)
        nav = build_nav_grid(house)
        for e in group:
            assert e.scene_id == house.scene_id
            objs = [house.object(t) for t in e.targets]
            assert {o.category for o in objs} <= set(e.target_categories)
            if e.kind == "objectnav":
                # Targets are all reachable instances of the category.
                want = {
                    o.instance_id
                    for o in house.objects
                    if o.category == e.object_category and nav.has_view_points(o.instance_id)
                }
                assert set(e.targets) == want
            if e.kind == "attribute":
                color = _color_word(e.instruction)
                (cat,) = e.target_categories
                assert all(o.color == color for o in objs)
                others = [o for o in house.objects if o.category == cat and o.color != color]
                assert others, "attribute episodes need distractors"
            assert nav.is_free(*e.start_xy)
            geo = nav.lookup(nav.target_field(e.targets), *e.start_xy)
            assert math.isfinite(geo) and geo >= 1.0
            assert geo == pytest.approx(e.info["geodesic_distance"], abs=0.01)
            assert e.info["euclidean_distance"] <= geo + 0.06


def test_episodes_are_deterministic(tmp_path: Path) -> None:
    a = house_episodes(105, 5, __import__("numpy").random.default_rng(3), "x", 0)
    b = house_episodes(105, 5, __import__("numpy").random.default_rng(3), "x", 0)
    assert episodes_json(a) == episodes_json(b)
    p1 = save_episodes(a, tmp_path / "a.json")
    p2 = save_episodes(load_episodes(p1), tmp_path / "b.json")
    assert p1.read_bytes() == p2.read_bytes()


@pytest.mark.slow
@pytest.mark.parametrize("version", [1, 2, 3])
def test_shipped_split_regenerates_byte_identical(version: int) -> None:
    text = episodes_json(split_version(version), name="sim-val", version=version)
    assert text == split_path(f"sim-val-v{version}").read_text(encoding="utf-8")


def test_sim_val_names_the_newest_version_and_v2_v3_houses_are_large() -> None:
    assert split_path("sim-val") == split_path("sim-val-v3")
    v1, v2, v3 = (load_episodes(f"sim-val-v{v}") for v in (1, 2, 3))
    assert {e.house_size for e in v1} == {"standard"}
    assert {e.house_size for e in v2} == {e.house_size for e in v3} == {"large"}
    assert all(e.scene_id.startswith("house-large-") for e in v2 + v3)
    ids = [{e.episode_id for e in v} for v in (v1, v2, v3)]
    assert not (ids[0] & ids[1] or ids[0] & ids[2] or ids[1] & ids[2])
    # v3 houses are new: not v1's, v2's, nor the seeds 300-309 other benches use.
    seeds3 = {e.house_seed for e in v3}
    assert len(seeds3) == 24
    assert not seeds3 & ({e.house_seed for e in v1 + v2} | set(range(300, 310)))
    # v2 houses have 10-14 rooms and more floor than any v1 house on average.
    rooms1 = [len(generate_house(s).rooms) for s in sorted({e.house_seed for e in v1})[:4]]
    rooms2 = [len(generate_house(s, "large").rooms) for s in sorted({e.house_seed for e in v2})[:4]]
    assert max(rooms1) <= 9 and min(rooms2) >= 10


def test_v3_instructions_come_from_the_v3_tables() -> None:
    table = load_phrasings_v3()
    v3 = load_episodes("sim-val-v3")
    demand = {p: set(e["targets"]) for e in table["demand"] for p in e["phrasings"]}
    where = {p: set(e["kept_in"]) for e in table["where"] for p in e["phrasings"]}
    forms = Counter()
    for e in v3:
        if e.kind == "demand":
            assert set(e.target_categories) <= demand[e.instruction], e.episode_id
        elif e.kind == "where":
            assert set(e.target_categories) <= where[e.instruction], e.episode_id
        elif e.kind == "attribute":
            color = _color_word(e.instruction)
            (cat,) = e.target_categories
            matches = [
                form
                for form, templates in table["attribute"].items()
                for t in templates
                for name in table["names"][cat]
                if t.format(color=color, name=name) == e.instruction
            ]
            assert matches, e.instruction
            forms[matches[0]] += 1
    assert forms["prenominal"] >= 8 and forms["postnominal"] >= 8
    # No v1/v2 phrasing reappears, and demand phrasings rarely repeat.
    old = {e.instruction for v in (1, 2) for e in load_episodes(f"sim-val-v{v}")}
    free = [e.instruction for e in v3 if e.kind != "objectnav"]
    assert not set(free) & old
    assert len(set(free)) >= 0.9 * len(free)


def test_v3_where_targets_are_in_the_rooms_the_table_names() -> None:
    table = load_phrasings_v3()
    rooms_of = {p: e.get("rooms") for e in table["where"] for p in e["phrasings"]}
    for e in load_episodes("sim-val-v3"):
        if e.kind == "where" and rooms_of[e.instruction]:
            house = generate_house(e.house_seed, "large")
            kinds = {r.room_id: r.kind for r in house.rooms}
            for t in e.targets:
                assert kinds[house.object(t).room_id] in rooms_of[e.instruction]


def test_v3_tables_are_checked_against_the_catalog(tmp_path: Path) -> None:
    table = load_phrasings_v3()
    table["where"][0]["kept_in"] = ["cupboardd"]
    p = tmp_path / "t.json"
    p.write_text(json.dumps(table), encoding="utf-8")
    with pytest.raises(ValueError, match="cupboardd"):
        load_phrasings_v3(p)


def _write(tmp_path: Path, doc: object) -> Path:
    p = tmp_path / "eps.json"
    p.write_text(json.dumps(doc), encoding="utf-8")
    return p


def test_malformed_episode_files(tmp_path: Path) -> None:
    good = load_episodes("sim-val")[0].to_dict()
    p = tmp_path / "broken.json"
    p.write_text("{not json", encoding="utf-8")
    with pytest.raises(ValueError, match="not valid JSON"):
        load_episodes(p)
    with pytest.raises(ValueError, match="expected a list"):
        load_episodes(_write(tmp_path, {"episodes": 3}))
    bad = dict(good)
    del bad["targets"]
    with pytest.raises(ValueError, match="missing field 'targets'"):
        load_episodes(_write(tmp_path, {"episodes": [bad]}))
    bad = dict(good, object_category="unicorn")
    with pytest.raises(ValueError, match="unknown category 'unicorn'"):
        load_episodes(_write(tmp_path, {"episodes": [bad]}))
    bad = dict(good, house_seed=-4)
    with pytest.raises(ValueError, match="-4"):
        load_episodes(_write(tmp_path, {"episodes": [bad]}))
    with pytest.raises(ValueError, match="duplicate"):
        load_episodes(_write(tmp_path, {"episodes": [good, good]}))
    with pytest.raises(ValueError, match="unknown episode split 'sim-test'"):
        load_episodes("sim-test")
    with pytest.raises(FileNotFoundError):
        load_episodes(tmp_path / "missing.json")


def test_habitat_fields_round_trip() -> None:
    e = load_episodes("sim-val")[0]
    d = e.to_dict()
    for key in (
        "episode_id",
        "scene_id",
        "start_position",
        "start_rotation",
        "object_category",
        "info",
        "instruction",
        "targets",
    ):
        assert key in d
    assert len(d["start_position"]) == 3 and len(d["start_rotation"]) == 4
    # The quaternion alone gives back the yaw.
    d2 = dict(d)
    del d2["start_yaw_rad"]
    assert Episode.from_dict(d2).start_yaw_rad == pytest.approx(e.start_yaw_rad, abs=1e-5)
    assert Episode.from_dict(d) == e
    assert len({e, Episode.from_dict(d)}) == 1  # hashable despite the info dict


def test_v3_phrasings_are_not_dev_set_instructions() -> None:
    # The dev set's tune half may be tuned on; v3's tables must not share its sentences.
    from openfmnav.eval.devset import load_dev_set

    def norm(text: str) -> str:
        return " ".join(re.findall(r"[a-z']+", text.lower()))

    dev = {norm(it.instruction) for it in load_dev_set()}
    table = load_phrasings_v3()
    phrasings = [p for sec in ("demand", "where") for e in table[sec] for p in e["phrasings"]]
    assert not {norm(p) for p in phrasings} & dev
