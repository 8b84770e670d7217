"""Explored space and frontiers on rendered rooms (embedded simulator) and synthetic depth.

A 360° scan from one end of a long closed room: the far end lies beyond the 5 m depth range,
so there is a genuine frontier there, and the floor 3–5 m away is seen only by sparse rays (at
5 cm cells the sampled rows are several cells apart out there). The explored area must be one
region without holes, and frontier cells must lie in the room's true free space.
"""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest
from scipy import ndimage

from openfmnav.config import SimConfig
from openfmnav.envs.boxworld import BoxWorld
from openfmnav.envs.sim.env import SimEnv
from openfmnav.envs.sim.episodes import Episode
from openfmnav.exploration.frontiers import frontier_mask
from openfmnav.mapping import VSSM
from openfmnav.types import Action, CameraIntrinsics, Observation, Pose
from tests.envs.conftest import box_house, make_object

CFG = SimConfig(width_px=320, height_px=240)


def _episode(x: float, y: float) -> Episode:
    return Episode(
        "t-0", "house-00000", 0, (x, y, 0.0), 0.0, None, "Find the cabinet.", (0,), ("cabinet",),
        "demand",
    )  # fmt: skip


def _scan(house, start):
    env = SimEnv(CFG)
    try:
        obs, _ = env.reset(options={"episode": _episode(*start), "house": house})
        v = VSSM(center_xy=start)
        v.update(obs)
        for _ in range(12):
            obs, *_ = env.step(Action.TURN_LEFT)
            v.update(obs)
    finally:
        env.close()
    return v


def _true_free(v, house, margin_m=0.0):
    """(rows, cols) bool cells whose centre is inside the room and outside every object."""
    g = v.grid
    xs, ys = np.broadcast_arrays(
        *g.cell_to_world(np.arange(g.rows)[:, None], np.arange(g.cols)[None, :])
    )
    free = (xs > 0.05 + margin_m) & (xs < house.width_m - 0.05 - margin_m)
    free &= (ys > 0.05 + margin_m) & (ys < house.depth_m - 0.05 - margin_m)
    for ob in house.objects:
        # The object's width (size_m[0]) runs along x when it faces ±y (yaw ±90°).
        hx, hy = ob.size_m[0] / 2 + margin_m, ob.size_m[1] / 2 + margin_m
        if abs(math.sin(ob.yaw_rad)) < 0.5:
            hx, hy = hy, hx
        free &= ~((np.abs(xs - ob.x_m) < hx) & (np.abs(ys - ob.y_m) < hy))
    return free


@pytest.fixture(scope="module")
def long_room():
    cab = make_object(0, "cabinet", 7.2, 2.0, yaw=0.0, size=(0.5, 0.4, 0.85))  # out of range
    house = box_house(7.5, 4.0, objects=(cab,))
    return house, _scan(house, (1.2, 2.0))


def test_scan_of_a_long_room_explores_one_region_without_holes(long_room) -> None:
    house, v = long_room
    explored = v.explored
    inside = _true_free(v, house)
    # Everything within 4 m of the camera is explored (the floor 3-4 m away too).
    g = v.grid
    xs, ys = g.cell_to_world(np.arange(g.rows)[:, None], np.arange(g.cols)[None, :])
    near = inside & (np.hypot(xs - 1.2, ys - 2.0) < 4.0)
    assert explored[near].mean() > 0.99
    # One connected region, and no hole in it bigger than a few cells (no stripes, no
    # checkerboard of unexplored gaps between sparse far rays).
    _, _, stats, _ = cv2.connectedComponentsWithStats(explored.astype(np.uint8), connectivity=8)
    areas = np.sort(stats[1:, cv2.CC_STAT_AREA])
    assert areas[:-1].sum() <= 3  # at most a stray wall hit apart
    # (The cabinet's inside, never seen, is a hole of the map but not of the free space.)
    holes = ndimage.binary_fill_holes(explored) & ~explored & inside
    nh, lab = cv2.connectedComponents(holes.astype(np.uint8), connectivity=4)
    sizes = np.bincount(lab.ravel())[1:]
    assert sizes.sum() <= 10 and (sizes <= 4).all(), f"holes {sorted(sizes.tolist())}"
    # Nothing outside the walls.
    assert not explored[~_true_free(v, house, margin_m=-0.1)].any()


def test_frontier_cells_lie_in_the_true_free_space(long_room) -> None:
    house, v = long_room
    fm = frontier_mask(v, (0, v.grid.rows, 0, v.grid.cols))
    # The far end (beyond the 5 m range) is a real frontier ...
    rr, cc = np.nonzero(fm)
    x, _ = v.grid.cell_to_world(rr, cc)
    assert fm.sum() > 30 and np.median(x) > 5.5
    # ... and frontier cells outside the true free space are under 2%.
    outside = fm & ~_true_free(v, house)
    assert outside.sum() < 0.02 * fm.sum()


def test_frontiers_behind_furniture_stay_in_the_room() -> None:
    # A wide cabinet in the middle of a room casts a shadow: genuine frontiers along it.
    cab = make_object(0, "cabinet", 3.2, 2.0, yaw=0.0, size=(1.4, 0.5, 0.85))
    house = box_house(5.0, 4.0, objects=(cab,))
    v = _scan(house, (1.2, 2.0))
    fm = frontier_mask(v, (0, v.grid.rows, 0, v.grid.cols))
    rr, cc = np.nonzero(fm)
    x, _ = v.grid.cell_to_world(rr, cc)
    assert fm.sum() > 10 and (x > 2.9).all()  # along the shadow behind the cabinet
    assert (fm & ~_true_free(v, house)).sum() < 0.02 * fm.sum()
    # Frontier clusters are few and long, not a speckle of single cells.
    n, _ = cv2.connectedComponents(fm.astype(np.uint8), connectivity=8)
    assert n - 1 <= 6


K = CameraIntrinsics(640, 480, 79.0)


def test_far_floor_is_carved_without_stripes_on_synthetic_depth() -> None:
    # A 12 m room, camera 1 m from the west wall facing east: the east wall is out of range
    # (depth 0 there, as the simulator reports it), so only floor rays reach 3-5 m.
    world = BoxWorld(-1.0, 11.0, -6.0, 6.0)
    pose = Pose(0.0, 0.0, 0.0)
    depth, _ = world.render(pose, 0.0, K)
    depth = np.where(depth <= 5.0, depth, 0.0).astype(np.float32)
    v = VSSM(center_xy=(0.0, 0.0))
    v.update(Observation(np.zeros((480, 640, 3), np.uint8), depth, pose, 0.0, K))
    g = v.grid
    xs, ys = np.broadcast_arrays(
        *g.cell_to_world(np.arange(g.rows)[:, None], np.arange(g.cols)[None, :])
    )
    bearing = np.abs(np.arctan2(ys, xs))
    r = np.hypot(xs, ys)
    # Inside the view (1 degree in from its edges), from 2 m out to 4.8 m: all explored.
    wedge = (bearing < math.radians(39.5 - 1.0)) & (r > 2.0) & (r < 4.8)
    assert v.explored[wedge].all()
    # Nothing past the farthest floor the camera saw (5 m of depth), nothing behind it.
    assert not v.explored[(xs > 5.1) | (xs < -0.3)].any()
    # No frontier inside the wedge: only at its edges and far end.
    fm = frontier_mask(v, (0, g.rows, 0, g.cols))
    inner = (bearing < math.radians(39.5 - 2.0)) & (r > 1.5) & (r < 4.7)
    assert not (fm & inner).any()


def test_floor_glimpsed_behind_an_obstacle_is_not_explored() -> None:
    # A low wide box 1.5 m ahead; the floor beyond it is seen only by rays over its top,
    # sparse at range: it stays unexplored rather than becoming a checkerboard.
    from openfmnav.envs.boxworld import Box

    world = BoxWorld(-1.0, 11.0, -6.0, 6.0, boxes=[Box(1.5, 1.8, -3.0, 3.0, 0.0, 0.45)])
    pose = Pose(0.0, 0.0, 0.0)
    depth, _ = world.render(pose, 0.0, K)
    depth = np.where(depth <= 5.0, depth, 0.0).astype(np.float32)
    v = VSSM(center_xy=(0.0, 0.0))
    v.update(Observation(np.zeros((480, 640, 3), np.uint8), depth, pose, 0.0, K))
    g = v.grid
    xs, ys = np.broadcast_arrays(
        *g.cell_to_world(np.arange(g.rows)[:, None], np.arange(g.cols)[None, :])
    )
    behind = (xs > 2.2) & (xs < 4.5) & (np.abs(ys) < 1.0)
    assert not v.explored[behind].any()
    front = (xs > 0.5) & (xs < 1.4) & (np.abs(ys) < 0.3)
    assert v.explored[front].all()
