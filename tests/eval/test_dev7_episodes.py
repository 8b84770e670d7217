"""The dev7 episode files: regenerate from the code, targets honour the writers' constraints."""

from __future__ import annotations

import json
import math
from functools import cache
from pathlib import Path

import pytest

from openfmnav.envs.sim.episodes import Episode, load_episodes
from openfmnav.envs.sim.house import House, SceneObject, generate_house
from openfmnav.envs.sim.make_dev_episodes import (
    DEV7_DIR,
    HOUSE_SIZE,
    NEAR_M,
    SEEDS,
    Dev7Item,
    Houses,
    footprint_distance,
    item_episode,
    load_items,
    related,
    resolve_goal,
)
from openfmnav.envs.sim.navigation import build_nav_grid

HALVES = ("tune", "frozen")


@cache
def _episodes(half: str) -> tuple[Episode, ...]:
    return tuple(load_episodes(DEV7_DIR / f"episodes_{half}.json"))


@cache
def _items() -> dict[str, Dev7Item]:
    return {it.id: it for it in load_items()}


@cache
def _house(seed: int) -> House:
    return generate_house(seed, HOUSE_SIZE)


def _item(ep: Episode) -> Dev7Item:
    return _items()["dev7" + ep.episode_id.split("-", 2)[2]]


def _all() -> list[Episode]:
    return [e for h in HALVES for e in _episodes(h)]


def test_halves_kinds_and_houses_match_the_instructions() -> None:
    ids = [e.episode_id for e in _all()]
    assert len(ids) == len(set(ids))
    assert len(ids) >= 200  # one per kept instruction; the generator prints the skips
    for half in HALVES:
        for ep in _episodes(half):
            item = _item(ep)
            assert ep.episode_id.startswith(f"dev7-{half}-")
            assert item.half == half, ep.episode_id
            assert ep.kind == item.kind
            assert ep.instruction == item.instruction
            assert ep.house_seed in SEEDS and ep.house_size == HOUSE_SIZE
    kinds = {e.kind for e in _all()}
    assert kinds == {"objectnav", "demand", "where", "attribute", "relation", "multi"}


def test_a_subset_regenerates_byte_identically() -> None:
    houses = Houses()
    shipped = {e.episode_id: e for e in _all()}
    firsts: dict[str, Episode] = {}
    for ep in _all():
        firsts.setdefault(ep.kind, ep)
    for ep in firsts.values():
        again = item_episode(_item(ep), houses)
        assert isinstance(again, Episode), again
        want = json.dumps(shipped[ep.episode_id].to_dict(), sort_keys=True)
        assert json.dumps(again.to_dict(), sort_keys=True) == want


def test_every_target_satisfies_its_constraints_and_every_constraint_has_a_distractor() -> None:
    for ep in _all():
        item = _item(ep)
        house = _house(ep.house_seed)
        goal = resolve_goal(item)
        assert not isinstance(goal, str)
        targets = [house.object(t) for t in ep.targets]
        same = [o for o in house.objects if o.category in goal.categories]
        assert {o.category for o in targets} <= set(goal.categories), ep.episode_id
        if goal.anchor is not None:
            assert goal.anchor not in ep.target_categories, ep.episode_id
        if item.color:
            assert all(o.color == item.color for o in targets), ep.episode_id
            assert any(o.color != item.color for o in same), ep.episode_id
        if item.not_colors:
            assert not any(o.color in item.not_colors for o in targets), ep.episode_id
            assert any(o.color in item.not_colors for o in same), ep.episode_id
        if goal.anchor is not None:
            anchors = house.objects_of(goal.anchor)
            assert all(any(related(o, a, item.relation) for a in anchors) for o in targets)
            unrelated = [o for o in same if not any(related(o, a, item.relation) for a in anchors)]
            assert unrelated, f"{ep.episode_id}: no distractor away from the {goal.anchor}"
            if item.relation not in ("across from", "opposite", "facing"):
                assert all(
                    min(footprint_distance(o, a) for a in anchors) <= NEAR_M for o in targets
                )


def test_targets_are_every_reachable_instance_that_fits() -> None:
    # One episode per kind: the targets are not a subset picked by chance.
    firsts: dict[str, Episode] = {}
    for ep in _all():
        firsts.setdefault(ep.kind, ep)
    for ep in firsts.values():
        item, house = _item(ep), _house(ep.house_seed)
        nav = build_nav_grid(house)
        goal = resolve_goal(item)
        assert not isinstance(goal, str)
        fits = {
            o.instance_id
            for o in house.objects
            if o.category in goal.categories
            and nav.has_view_points(o.instance_id)
            and (item.color is None or o.color == item.color)
            and o.color not in item.not_colors
            and (
                goal.anchor is None
                or any(related(o, a, item.relation) for a in house.objects_of(goal.anchor))
            )
        }
        assert set(ep.targets) == fits, ep.episode_id


def _box(iid: int, x: float, y: float, w: float, d: float, yaw_deg: float = 90.0) -> SceneObject:
    return SceneObject(
        instance_id=iid,
        category="chair",
        attributes={"color": "red"},
        room_id=0,
        x_m=x,
        y_m=y,
        yaw_rad=math.radians(yaw_deg),
        size_m=(w, d, 1.0),
    )


def test_footprint_distance_against_known_answers() -> None:
    a = _box(0, 0.0, 0.0, 1.0, 1.0)
    assert footprint_distance(a, _box(1, 3.0, 0.0, 1.0, 1.0)) == pytest.approx(2.0)
    # Corner to corner along the diagonal: sqrt(2) * (2 - 1).
    assert footprint_distance(a, _box(1, 2.0, 2.0, 1.0, 1.0)) == pytest.approx(math.sqrt(2))
    # A square turned 45 degrees points a corner at the other: 3 - 0.5 - sqrt(0.5).
    turned = _box(1, 3.0, 0.0, 1.0, 1.0, yaw_deg=45.0)
    assert footprint_distance(a, turned) == pytest.approx(2.5 - math.sqrt(0.5))
    # Two long thin boxes crossing like a plus sign: no corner inside the other, still 0.
    assert footprint_distance(_box(0, 0, 0, 4.0, 0.2), _box(1, 0, 0, 0.2, 4.0)) == 0.0


def test_facing_needs_the_anchor_ahead_in_the_same_room() -> None:
    chair = _box(0, 0.0, 0.0, 0.8, 0.8, yaw_deg=0.0)  # front towards +x
    assert related(chair, _box(1, 4.0, 0.5, 1.0, 0.3), "across from")
    assert not related(chair, _box(1, -4.0, 0.0, 1.0, 0.3), "across from")  # behind it
    assert not related(chair, _box(1, 4.0, 0.5, 1.0, 0.3), "next to")  # 3 m away


def test_goals_come_from_the_writers_names() -> None:
    items = _items()
    # Only small things a house cannot hold: skipped, with the reason.
    assert resolve_goal(items["dev7a003"]) == "no acceptable name is a house category"
    # Furniture the writer named, the small thing itself not.
    goal = resolve_goal(items["dev7a042"])
    assert not isinstance(goal, str) and goal.categories == ("coffee table", "nightstand")
    # Only container places named: the furniture that holds them.
    goal = resolve_goal(items["dev7a041"])
    assert not isinstance(goal, str) and {"counter", "cabinet"} <= set(goal.categories)
    # An anchor's category never becomes a target.
    goal = resolve_goal(items["dev7a101"])
    assert not isinstance(goal, str)
    assert goal.categories == ("lamp",) and goal.anchor == "nightstand"


def test_the_readme_documents_the_files() -> None:
    text = (DEV7_DIR / "README.md").read_text(encoding="utf-8")
    for name in ("episodes_tune.json", "episodes_frozen.json", "make_dev_episodes"):
        assert name in text
    assert Path(DEV7_DIR / "episodes_tune.json").exists()
