"""Frontiers of hand-made maps are where a person would put them."""

import dataclasses
import math

import numpy as np
import pytest

from openfmnav.config import ExplorationConfig, MapConfig
from openfmnav.exploration import describe, find_frontiers, frontier_is_open
from openfmnav.mapping import VSSM
from openfmnav.types import AreaDescription, AreaObject, Pose

CFG = dataclasses.replace(MapConfig(), map_size_m=12.0, local_size_m=12.0)


def _rect(v, x0, x1, y0, y1):
    """Bool mask of the cells whose centres lie in [x0, x1] x [y0, y1]."""
    g = v.grid
    xs, ys = g.cell_to_world(np.arange(g.rows)[:, None], np.arange(g.cols)[None, :])
    return (xs >= x0) & (xs <= x1) & (ys >= y0) & (ys <= y1)


def _room(inner_wall=False):
    """Explored room [0, 4] x [0, 3]: walls left, bottom and top (door x 1.0-1.8), open right."""
    v = VSSM(CFG, center_xy=(2.0, 1.5))
    v.explored[_rect(v, 0.0, 4.0, 0.0, 3.0)] = True
    wall = (
        _rect(v, 0.0, 0.1, 0.0, 3.0)
        | _rect(v, 0.0, 4.0, 0.0, 0.1)
        | (_rect(v, 0.0, 4.0, 2.9, 3.0) & ~_rect(v, 1.0, 1.8, 2.8, 3.1))
    )
    if inner_wall:
        wall |= _rect(v, 0.3, 2.5, 2.0, 2.1)
    v.occupied[wall] = True
    v.refresh()
    return v


def test_two_openings_give_two_frontiers_nearest_first():
    v = _room()
    fr = find_frontiers(v, Pose(1.0, 1.5, 0.0))
    assert len(fr) == 2
    door, side = fr
    # The door in the top wall: cells at y ~ 3, x within the opening.
    x, y = v.grid.cell_to_world(door.cells[:, 0], door.cells[:, 1])
    assert np.all(np.abs(y - 2.975) < 0.08) and x.min() >= 1.0 and x.max() <= 1.8
    assert door.goal_xy[0] == pytest.approx(1.4, abs=0.2)
    assert door.goal_xy[1] == pytest.approx(3.0, abs=0.1)
    assert door.distance_m == pytest.approx(math.hypot(0.4, 1.5), abs=0.35)
    # The open right side: a vertical line at x ~ 4 along most of the room.
    x, y = v.grid.cell_to_world(side.cells[:, 0], side.cells[:, 1])
    assert np.all(np.abs(x - 3.975) < 0.08) and y.max() - y.min() > 2.3
    assert side.goal_xy[0] == pytest.approx(4.0, abs=0.1)
    assert side.goal_xy[1] == pytest.approx(1.5, abs=0.3)
    assert side.distance_m == pytest.approx(3.0, abs=0.35)
    assert [f.id for f in fr] == [0, 1]
    assert door.size_cells == len(door.cells)


def test_distance_is_geodesic_around_a_wall():
    v = _room(inner_wall=True)
    fr = find_frontiers(v, Pose(1.0, 1.5, 0.0))
    door = min(fr, key=lambda f: abs(f.goal_xy[1] - 3.0))
    # Around the inner wall's open end at x = 2.5: much longer than the straight 1.55 m.
    assert door.distance_m > 2.8


def test_small_openings_are_dropped_and_long_ones_split():
    v = _room()
    small = dataclasses.replace(ExplorationConfig(), min_frontier_cells=20)
    fr = find_frontiers(v, Pose(1.0, 1.5, 0.0), small)
    assert len(fr) == 1 and fr[0].goal_xy[0] == pytest.approx(4.0, abs=0.1)
    split = dataclasses.replace(ExplorationConfig(), max_frontier_m=1.0)
    fr = find_frontiers(v, Pose(1.0, 1.5, 0.0), split)
    assert len(fr) == 4  # the door (0.8 m) plus three pieces of the 2.8 m side


def test_descriptions_list_labels_within_a_metre():
    v = _room()
    v.add_channel("bed")[_rect(v, 3.4, 3.6, 1.4, 1.6)] = 0.9
    v.add_channel("tv")[_rect(v, 3.4, 3.6, 0.4, 0.6)] = 0.3  # below threshold
    v.add_channel("chair")[_rect(v, 3.2, 3.3, 2.5, 2.6)] = 0.8
    v.refresh()
    door, side = find_frontiers(v, Pose(1.0, 1.5, 0.0))
    assert side.labels == ("bed", "chair")
    assert side.area == AreaDescription((AreaObject("bed"), AreaObject("chair")))
    assert side.description == "This area contains bed and chair."
    assert door.area == AreaDescription() and door.description == "This area contains nothing."


def test_area_description_is_a_hashable_record_rendered_as_text_and_phrase():
    area = AreaDescription.of(["  sofa ", "sofa", "", AreaObject("toilet", ("beige", "white"))])
    assert area.names == ("sofa", "toilet that is not beige or white")
    assert str(area) == area.text
    assert area.text == "This area contains sofa and toilet that is not beige or white."
    assert area.phrase() == "area with sofa and toilet that is not beige or white"
    # Equal records hash alike (the agent keys reused scores by them); the marking counts.
    same = AreaDescription((AreaObject("sofa"), AreaObject("toilet", ("beige", "white"))))
    assert same == area and len({area, same, AreaDescription.of(["sofa", "toilet"])}) == 2
    assert AreaDescription.of(["mop and bucket"]).objects == (AreaObject("mop and bucket"),)


def test_describe_and_open_check():
    assert describe(["a", "b", "c"]) == "This area contains a, b and c."
    assert describe(["sofa", "sofa"]) == "This area contains sofa."
    assert describe([]) == "This area contains nothing."
    v = _room()
    door, side = find_frontiers(v, Pose(1.0, 1.5, 0.0))
    assert frontier_is_open(v, door)
    v.explored[_rect(v, 0.5, 2.5, 2.5, 4.5)] = True  # explore beyond the door
    v.refresh()
    assert not frontier_is_open(v, door) and frontier_is_open(v, side)


def test_empty_map_has_no_frontiers():
    assert find_frontiers(VSSM(CFG), Pose(0.0, 0.0, 0.0)) == []


def _room_with_bed_shadow():
    """The room of ``_room``; a bed at x 2.0-3.0, y 0.6-1.4 hides the floor behind it (x > 3)."""
    v = _room()
    v.occupied[_rect(v, 2.0, 3.0, 0.6, 1.4)] = True
    # Unseen behind the bed: x 3.0-3.6 between y 0.7 and 1.3 (0.36 m², enclosed by seen floor).
    v.explored[_rect(v, 3.0, 3.6, 0.7, 1.3)] = False
    v.refresh()
    return v


def test_an_enclosed_pocket_behind_furniture_makes_no_frontier():
    v = _room_with_bed_shadow()
    pose = Pose(1.0, 1.5, 0.0)
    kept = find_frontiers(v, pose, dataclasses.replace(ExplorationConfig(), max_pocket_m2=0.0))
    fr = find_frontiers(v, pose)
    # With pockets kept, the shadow is one more frontier (described next to the bed area).
    assert len(kept) == 3 and len(fr) == 2
    for f in fr:  # the door and the open side remain
        x, y = v.grid.cell_to_world(f.cells[:, 0], f.cells[:, 1])
        assert (y > 2.9).all() or (x > 3.9).all()


def test_a_larger_unseen_area_is_still_a_frontier():
    v = _room_with_bed_shadow()
    # 0.6 x 2.0 m unseen behind the bed: larger than max_pocket_m2 (1 m²).
    v.explored[_rect(v, 3.0, 3.6, 0.2, 2.2)] = False
    v.refresh()
    assert len(find_frontiers(v, Pose(1.0, 1.5, 0.0))) == 3
