import math

import numpy as np
import pytest

from openfmnav.envs.sim.house import generate_house
from openfmnav.envs.sim.navigation import build_nav_grid, rect_distance
from tests.envs.conftest import box_house, make_object


def test_rect_distance_known_values() -> None:
    rects = np.array([[0.0, 0.0, 1.0, 0.5, 0.0], [0.0, 0.0, 1.0, 0.5, math.pi / 2]])
    d = rect_distance(np.array([3.0, 0.0, 0.5]), np.array([0.0, 2.0, 0.2]), rects)
    assert d[0, 0] == pytest.approx(2.0)  # 3 - 1 along x
    assert d[1, 0] == pytest.approx(1.5)  # 2 - 0.5 along y
    assert d[2, 0] == 0.0  # inside
    assert d[0, 1] == pytest.approx(2.5)  # rotated: half-size 0.5 along x
    assert d[1, 1] == pytest.approx(1.0)


def test_free_space_respects_agent_radius() -> None:
    nav = build_nav_grid(box_house(), agent_radius_m=0.18)
    # Inner wall faces at 0.05 m; the disc needs 0.18 m of clearance.
    assert nav.is_free(2.0, 2.0)
    assert nav.is_free(0.24, 2.0)
    assert not nav.is_free(0.22, 2.0)
    assert not nav.is_free(-1.0, 2.0)
    assert nav.clearance(1.0, 2.0) == pytest.approx(0.95)


def test_collision_when_walking_into_a_wall() -> None:
    nav = build_nav_grid(box_house())
    assert nav.move_allowed((2.0, 2.0), (2.25, 2.0))
    # From x = 3.5 a 0.25 m step puts the disc edge at 3.93 + ... = inside the wall margin.
    assert not nav.move_allowed((3.6, 2.0), (3.85, 2.0))
    # Furniture blocks too.
    couch = make_object(0, "couch", 2.0, 3.0, size=(2.0, 0.9, 0.85))
    nav2 = build_nav_grid(box_house(objects=(couch,)))
    assert not nav2.move_allowed((2.0, 2.2), (2.0, 2.45))
    assert nav2.move_allowed((2.0, 1.5), (2.0, 1.75))


def test_geodesic_around_a_wall_is_longer_than_straight_line() -> None:
    # Partition at x = 2 from y = 0 to y = 3: the way round goes through the gap at y > 3.
    house = box_house(partition=(2.0, 0.0, 3.0))
    nav = build_nav_grid(house)
    a, b = (1.0, 1.0), (3.0, 1.0)
    straight = math.dist(a, b)
    geo = nav.geodesic_distance(a, b)
    # Shortest way: a tangent from a to the circle of radius r = 0.25 (agent radius + margin)
    # round the wall's end corner (1.95, 3), the arc over it, 0.1 m across the wall top, and the
    # mirror image down to b.
    r = 0.18 + 0.07
    c = (1.95, 3.0)
    dist_c = math.dist(a, c)
    tangent = math.sqrt(dist_c**2 - r**2)
    heading = math.atan2(c[1] - a[1], c[0] - a[0]) + math.asin(r / dist_c)
    expected = 2 * (tangent + r * heading) + 0.1
    assert geo > straight + 2.0
    assert geo == pytest.approx(expected, rel=0.04)
    # Open room: geodesic equals the straight line (within grid error).
    open_nav = build_nav_grid(box_house())
    assert open_nav.geodesic_distance(a, b) == pytest.approx(straight, abs=0.08)


def test_view_points_are_reachable_and_within_one_metre() -> None:
    bed = make_object(0, "bed", 2.0, 1.1, size=(1.6, 2.0, 1.0))
    house = box_house(objects=(bed,))
    nav = build_nav_grid(house)
    vp = nav.view_points(0)
    assert len(vp) > 0
    xs, ys = nav.grid.cell_to_world(vp[:, 0], vp[:, 1])
    d = rect_distance(xs, ys, np.array([[2.0, 1.1, 0.8, 1.0, 0.0]]))[:, 0]
    assert d.max() <= 1.0 + 1e-9
    assert d.min() >= 0.18
    assert nav.reachable[vp[:, 0], vp[:, 1]].all()
    field = nav.target_field([0])
    assert field[vp[:, 0], vp[:, 1]].max() == 0.0
    # Far corner is further than 1 m from the bed and has a positive, finite distance.
    far = nav.lookup(field, 3.7, 3.7)
    assert 0.5 < far < 5.0


@pytest.mark.parametrize("seed", [0, 4, 7])
def test_generated_houses_are_navigable_everywhere(seed: int) -> None:
    house = generate_house(seed)
    nav = build_nav_grid(house)
    # Every room has reachable floor, and the reachable area is one piece covering most free
    # space.
    for r in house.rooms:
        x0, y0, x1, y1 = r.interior()
        r0, c0 = nav.grid.point_to_cell(x0, y0)
        r1, c1 = nav.grid.point_to_cell(x1, y1)
        assert nav.reachable[r0:r1, c0:c1].sum() > 100, r.name
    assert not (nav.reachable & ~nav.free).any()
    assert nav.reachable.sum() >= 0.8 * nav.free.sum()
    # Most objects can be reached (have view points).
    ok = sum(nav.has_view_points(o.instance_id) for o in house.objects)
    assert ok >= 0.85 * len(house.objects)


def test_agent_distance_counts_free_points_outside_the_reachable_margin() -> None:
    # The agent may stand where the reachable area (radius + margin) does not reach, e.g.
    # squeezed past a couch: near a target that is a view point (Habitat: navigable within
    # 1 m), elsewhere it is the nearest reachable cell plus the step to it, never inf.
    house = generate_house(211, "large")
    nav = build_nav_grid(house)
    (couch,) = [o for o in house.objects if o.category == "couch"]
    field = nav.target_field([couch.instance_id])
    x, y = 7.831, 9.678  # where an agent stopped beside this couch in sim-val-v2-0056
    assert nav.is_free(x, y) and not nav.reachable[nav.cell_of(x, y)]
    assert math.isinf(nav.lookup(field, x, y))
    assert nav.agent_distance(field, x, y, [couch.instance_id]) == 0.0
    # Away from any target: free, not reachable, finite and no less than the reachable value.
    from scipy import ndimage

    near_reach = ndimage.binary_dilation(nav.reachable, iterations=4)
    free_only = nav.free & ~nav.reachable & near_reach
    rr, cc = np.nonzero(free_only)
    xs, ys = nav.grid.cell_to_world(rr, cc)
    d = rect_distance(xs, ys, np.array([[couch.x_m, couch.y_m, 0.01, 0.01, 0.0]]))[..., 0]
    i = int(np.argmax(d))
    v = nav.agent_distance(field, float(xs[i]), float(ys[i]), [couch.instance_id])
    assert 0.0 < v < math.inf
    # On reachable cells it is the plain lookup.
    r, c = np.argwhere(nav.reachable)[0]
    px, py = nav.grid.cell_to_world(r, c)
    assert nav.agent_distance(field, px, py, [couch.instance_id]) == nav.lookup(field, px, py)
