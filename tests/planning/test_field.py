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
