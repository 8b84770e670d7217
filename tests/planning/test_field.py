"""The distance field: values, reuse rule, stop relaxing, descent path."""

import math

import numpy as np
import pytest

from openfmnav.config import PlannerConfig
from openfmnav.mapping import VSSM
from openfmnav.planning.field import (
    agent_distance,
    compute_field,
    crop_box,
    descent_path,
    field_at,
    needs_replan,
    traversible,
)
from openfmnav.planning.goals import ObjectGoal, PointGoal, field_key, goal_cells
from openfmnav.types import Pose

CFG = PlannerConfig()


def _field(v, pose, goal, levels=(0.0,), start=0, avoid=()):
    box = crop_box(v, pose, goal_cells(v.grid, goal), CFG.crop_margin_m, CFG.plan_downsample)
    return compute_field(v, pose, goal, field_key(goal), box, CFG, list(levels), start, avoid)


def test_open_floor_distance_is_euclidean_minus_the_region():
    v = VSSM(center_xy=(0, 0))
    pose, goal = Pose(0.0, 0.0, 0.0), PointGoal((3.0, 0.0))
    f, level, runs = _field(v, pose, goal)
    assert runs == 1 and level == 0 and f.inflation_m == pytest.approx(0.2)
    d, _, _ = agent_distance(f, v.grid, pose)
    region = 0.8 * CFG.point_reach_m
    assert d == pytest.approx(3.0 - region, abs=0.15)
    vals = field_at(f, v.grid, np.array([1.0, 2.0]), np.array([0.0, 0.0]))
    assert vals[0] > vals[1]
    path = descent_path(f, v.grid, pose)
    ds = [f.dist[r, c] for r, c in path]
    assert ds[-1] == 0.0 and all(a > b for a, b in zip(ds, ds[1:], strict=False))


def test_reused_unless_a_new_obstacle_touches_the_path():
    v = VSSM(center_xy=(0, 0))
    pose, goal = Pose(0.0, 0.0, 0.0), PointGoal((3.0, 0.0))
    f, _, _ = _field(v, pose, goal)
    key = field_key(goal)
    assert not needs_replan(f, v, pose, key, CFG)
    assert needs_replan(f, v, pose, field_key(PointGoal((3.0, 1.0))), CFG)
    v.mark_blocked(np.array([0.5]), np.array([-1.5]))  # off the path: still exact
    assert not needs_replan(f, v, pose, key, CFG)
    v.mark_blocked(np.array([1.5]), np.array([0.0]))  # on the path
    assert needs_replan(f, v, pose, key, CFG)


def test_avoid_disc_is_not_traversible():
    v = VSSM(center_xy=(0, 0))
    box = (400, 560, 400, 560)
    free = traversible(v, box, 0.2)
    avoided = traversible(v, box, 0.2, [(0.0, 0.0, 0.3)])
    assert free.all() and 0 < (~avoided).sum() < free.size
    r, c = v.grid.point_to_cell(0.0, 0.0)
    assert not avoided[r - 400, c - 400]


def test_stop_is_relaxed_when_the_nearest_is_unreachable():
    # An object inside a closed low box: no traversible cell within 0.4 m, some within 0.8 m.
    v = VSSM(center_xy=(0, 0))
    r, c = v.grid.point_to_cell(2.0, 0.0)
    v.occupied[r - 8 : r + 9, c - 8 : c + 9] = True
    goal = ObjectGoal("box", np.array([[r, c]]))
    pose = Pose(0.0, 0.0, 0.0)
    f, level, runs = _field(v, pose, goal, levels=[0.4, 0.65, 0.9])
    assert level >= 1 and runs >= 2
    assert math.isfinite(agent_distance(f, v.grid, pose)[0])


def test_a_relaxed_start_clearance_is_kept_away_from_the_tight_spot():
    v = VSSM(center_xy=(0, 0))
    pose, goal = Pose(0.0, 0.0, 0.0), PointGoal((3.0, 0.0))
    box = crop_box(v, pose, goal_cells(v.grid, goal), CFG.crop_margin_m, CFG.plan_downsample)
    key = field_key(goal)
    f, _, _ = compute_field(v, pose, goal, key, box, CFG, [0.0], 0, start_clearance=1)
    assert f.inflation_m == pytest.approx(CFG.agent_radius_m)
    away = Pose(1.0, 0.0, 0.0)  # farther than CLEARANCE_RESTORE_M from where it was computed
    # Relaxed because nothing was reachable: full clearance is restored out of the spot ...
    assert needs_replan(f, v, away, key, CFG)
    # ... but not when the planner itself starts from the relaxed clearance.
    assert not needs_replan(f, v, away, key, CFG, start_inflation_m=CFG.agent_radius_m)


def test_no_goal_region_behind_the_wall_a_painting_hangs_on():
    from openfmnav.envs.boxworld import Box, BoxWorld
    from openfmnav.planning.field import goal_region
    from openfmnav.types import CameraIntrinsics, Detection, Observation

    k = CameraIntrinsics(160, 120, 79.0)
    # The room ends at x = 3; the painting hangs on that wall, seen from inside.
    world = BoxWorld(-1.0, 3.0, -3.0, 3.0, boxes=[Box(2.97, 3.0, -0.4, 0.4, 1.0, 1.5, "p")])
    v = VSSM(center_xy=(0, 0))
    pose = Pose(1.0, 0.0, 0.0)
    depth, ids = world.render(pose, 0.0, k)
    obs = Observation(np.zeros((120, 160, 3), np.uint8), depth, pose, 0.0, k)
    v.update(obs, [Detection("painting", 0.9, ids == 0)])
    goal = ObjectGoal("painting", v.cells_above("painting", 0.55))
    box = crop_box(v, pose, goal.cells, CFG.crop_margin_m, CFG.plan_downsample)
    trav = traversible(v, box, CFG.agent_radius_m)
    src, forced, _ = goal_region(v, goal, box, trav, 0.9, CFG.point_reach_m)
    rr, cc = np.nonzero(src)
    x, _ = v.grid.cell_to_world(rr + box[0], cc + box[2])
    assert not forced and len(x) > 0
    assert (x < 3.0).all()  # only in the room, none outside the house behind the wall


def test_the_field_says_whether_its_region_sees_the_object():
    v = VSSM(center_xy=(0, 0))
    r, c = v.grid.point_to_cell(2.0, 0.0)
    cells = np.array([[r, c]])
    v.occupied[r, c] = True
    v.explored[r - 60 : r + 60, c - 60 : c + 60] = True
    v.refresh()
    pose = Pose(0.5, 0.0, 0.0)
    goal = ObjectGoal("printer", cells)
    f, _, _ = _field(v, pose, goal, levels=[0.5])
    assert f.sighted
    v.tall[r - 3 : r + 4, c - 3 : c + 4] = True  # a tall rim all round, 0.1-0.15 m out
    v.tall[r - 1 : r + 2, c - 1 : c + 2] = False
    f, _, _ = _field(v, pose, goal, levels=[0.5])
    assert not f.sighted and f.sources.any()  # the whole region, none of it in sight


def test_a_nearer_stop_out_of_sight_loses_to_a_farther_one_in_sight():
    # A tall wall just west of the object and a low cabinet just east of it: the only 0.5 m
    # stops lie behind the wall (none sees the object), the 0.7 m ones beyond the cabinet see
    # it over the cabinet. Both are about as far for an agent coming from the north.
    v = VSSM(center_xy=(0, 0))

    def fill(x0, x1, y0, y1, tall):
        a, b = v.grid.point_to_cell(x0, y0)
        c, d = v.grid.point_to_cell(x1, y1)
        rs = slice(min(a, c), max(a, c) + 1)
        cs = slice(min(b, d), max(b, d) + 1)
        v.occupied[rs, cs] = True
        v.tall[rs, cs] = tall

    r, c = v.grid.point_to_cell(2.0, 0.0)
    fill(2.0, 2.0, 0.0, 0.0, False)  # the object
    fill(1.9, 1.9, -0.6, 0.6, True)  # the wall
    fill(2.05, 2.3, -0.6, 0.6, False)  # the cabinet
    v.explored[r - 60 : r + 60, c - 60 : c + 60] = True
    v.refresh()
    goal = ObjectGoal("printer", np.array([[r, c]]))
    pose = Pose(2.0, 1.5, -math.pi / 2)
    f, level, _ = _field(v, pose, goal, levels=[0.5, 0.7, 0.9])
    rr, cc = np.nonzero(f.sources)
    x, _ = v.grid.cell_to_world(rr + f.box[0], cc + f.box[2])
    assert level == 1 and f.sighted and (x > 2.3).all()
    assert math.isfinite(agent_distance(f, v.grid, pose)[0])
