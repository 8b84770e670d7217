import json

import numpy as np
import pytest
from scipy.sparse.csgraph import connected_components

from openfmnav.envs.sim.catalog import CATEGORIES
from openfmnav.envs.sim.house import MAX_SEED, House, generate_house

SEEDS = (0, 1, 7, 42, 123)


def test_same_seed_gives_byte_identical_json() -> None:
    a = generate_house(7).to_json()
    b = generate_house(7).to_json()
    assert a == b
    assert generate_house(8).to_json() != a


def test_json_round_trip() -> None:
    for h in (generate_house(3), generate_house(3, "large")):
        back = House.from_dict(json.loads(h.to_json()))
        assert back.to_json() == h.to_json() and back.size == h.size


def test_large_houses_are_their_own_stream_and_bad_sizes_are_named() -> None:
    std, big = generate_house(7), generate_house(7, "large")
    assert big.to_json() == generate_house(7, "large").to_json()
    assert (std.scene_id, big.scene_id) == ("house-00007", "house-large-00007")
    assert "size" not in std.to_dict() and big.to_dict()["size"] == "large"
    areas = [generate_house(s, "large").width_m * generate_house(s, "large").depth_m for s in SEEDS]
    assert min(areas) > 150.0
    with pytest.raises(ValueError, match="unknown house size 'huge'.*standard, large"):
        generate_house(7, "huge")


@pytest.mark.parametrize("bad", [-1, MAX_SEED + 1, 1.5, "7", None, True])
def test_bad_seed_names_the_value(bad: object) -> None:
    with pytest.raises(ValueError, match="seed"):
        generate_house(bad)  # type: ignore[arg-type]


def test_malformed_house_record() -> None:
    with pytest.raises(ValueError, match="format"):
        House.from_dict({"rooms": []})
    d = generate_house(1).to_dict()
    del d["rooms"][0]["kind"]
    with pytest.raises(ValueError, match="kind"):
        House.from_dict(d)


@pytest.mark.parametrize("size", ["standard", "large"])
@pytest.mark.parametrize("seed", SEEDS)
def test_rooms_doors_connect_everything(seed: int, size: str) -> None:
    h = generate_house(seed, size)
    assert (4 <= len(h.rooms) <= 9) if size == "standard" else (10 <= len(h.rooms) <= 14)
    kinds = [r.kind for r in h.rooms]
    for needed in ("living room", "kitchen", "bathroom", "bedroom"):
        assert needed in kinds
    # Rooms tile the house rectangle.
    assert sum(r.area_m2 for r in h.rooms) == pytest.approx(h.width_m * h.depth_m, rel=1e-6)
    n = len(h.rooms)
    adj = np.zeros((n, n), dtype=int)
    for d in h.doors:
        adj[d.room_a, d.room_b] = adj[d.room_b, d.room_a] = 1
        assert 0.85 <= d.width_m <= 1.05
    ncomp, _ = connected_components(adj, directed=False)
    assert ncomp == 1


@pytest.mark.parametrize("seed", SEEDS)
def test_objects_follow_room_commonsense(seed: int) -> None:
    h = generate_house(seed)
    kind = {r.room_id: r.kind for r in h.rooms}
    allowed = {
        "toilet": {"bathroom"},
        "bathtub": {"bathroom"},
        "shower": {"bathroom"},
        "bed": {"bedroom"},
        "nightstand": {"bedroom"},
        "stove": {"kitchen"},
        "refrigerator": {"kitchen"},
        "washing machine": {"laundry room"},
        "treadmill": {"gym"},
        "couch": {"living room", "office"},
    }
    for o in h.objects:
        assert o.category in CATEGORIES
        assert o.color
        if o.category in allowed:
            assert kind[o.room_id] in allowed[o.category], (o.category, kind[o.room_id])
        room = h.room(o.room_id)
        assert room.contains(o.x_m, o.y_m)
    # Every bathroom has a toilet; every kitchen a refrigerator.
    for r in h.rooms:
        cats = {o.category for o in h.objects if o.room_id == r.room_id}
        if r.kind == "bathroom":
            assert "toilet" in cats
        if r.kind == "kitchen":
            assert "refrigerator" in cats


def test_houses_vary_and_have_colour_distractors() -> None:
    sizes = set()
    distractor_houses = 0
    for seed in range(12):
        h = generate_house(seed)
        sizes.add((len(h.rooms), len(h.objects)))
        by_cat: dict[str, set[str]] = {}
        for o in h.objects:
            by_cat.setdefault(o.category, set()).add(o.color)
        if any(len(c) >= 2 for c in by_cat.values()):
            distractor_houses += 1
    assert len(sizes) >= 6
    assert distractor_houses >= 10
