"""Depth → map projection against known geometry (exact ray-cast box rooms)."""

import dataclasses
import math

import numpy as np
import pytest

from openfmnav.config import MapConfig
from openfmnav.envs.boxworld import Box, BoxWorld
from openfmnav.mapping import VSSM, project_depth
from openfmnav.types import CameraIntrinsics, Observation, Pose

K = CameraIntrinsics(640, 480, 79.0)


ORIGIN = Pose(0.0, 0.0, 0.0)


def _obs(depth, pose=ORIGIN, tilt=0.0, k=K):
    return Observation(np.zeros((k.height_px, k.width_px, 3), np.uint8), depth, pose, tilt, k)


def _cells_xy(vssm, mask):
    rr, cc = np.nonzero(mask)
    return vssm.grid.cell_to_world(rr, cc)


def test_wall_at_two_metres_lands_in_the_right_cells():
    world = BoxWorld(-6.0, 2.02, -6.0, 6.0)  # the wall x = 2.02 faces the camera
    depth, _ = world.render(Pose(0, 0, 0), 0.0, K)
    assert depth[240, 320] == pytest.approx(2.02, abs=1e-4)
    v = VSSM(center_xy=(0.0, 0.0))
    v.update(_obs(depth))
    x, y = _cells_xy(v, v.occupied)
    # Every obstacle cell is the 5 cm column [2.0, 2.05) holding the wall ...
    assert x.min() == pytest.approx(2.025) and x.max() == pytest.approx(2.025)
    # ... spanning the horizontal field of view: |y| <= 2 tan(39.5 deg) = 1.65 m.
    half = 2.0 * math.tan(math.radians(79.0 / 2))
    assert y.min() == pytest.approx(-half, abs=0.1) and y.max() == pytest.approx(half, abs=0.1)
    # Free space is carved between the camera and the wall, nothing behind it.
    ex, ey = _cells_xy(v, v.explored)
    assert ex.max() <= 2.05
    r, c = v.grid.point_to_cell(1.0, 0.0)
    assert v.explored[r, c] and not v.occupied[r, c]
    r, c = v.grid.point_to_cell(1.9, 1.0)  # inside the frustum near the wall
    assert v.explored[r, c]
    r, c = v.grid.point_to_cell(1.0, 1.5)  # outside the frustum (39.5 deg half angle)
    assert not v.explored[r, c]


def test_yaw_and_tilt_keep_the_wall_in_place():
    world = BoxWorld(-6.0, 6.0, -6.0, 2.02)  # wall y = 2.02, inside the cell [2.0, 2.05)
    pose = Pose(0.5, 0.0, math.pi / 2)  # facing +y
    for tilt in (0.0, -math.radians(30)):
        depth, _ = world.render(pose, tilt, K)
        v = VSSM(center_xy=(0.0, 0.0))
        v.update(_obs(depth, pose, tilt))
        x, y = _cells_xy(v, v.occupied)
        assert len(y) > 20
        assert np.allclose(y, 2.025), f"tilt {tilt}: obstacle rows {np.unique(y)}"
        # Looking down sees the floor: that is explored, never an obstacle.
        r, c = v.grid.point_to_cell(0.5, 1.2)
        assert v.explored[r, c] and not v.occupied[r, c]


def test_low_box_is_an_obstacle_and_floor_is_not():
    world = BoxWorld(-6.0, 6.0, -6.0, 6.0, boxes=[Box(1.5, 2.0, -0.25, 0.25, 0.0, 0.5)])
    depth, _ = world.render(Pose(0, 0, 0), -math.radians(30), K)
    v = VSSM(center_xy=(0.0, 0.0))
    v.update(_obs(depth, tilt=-math.radians(30)))
    x, y = _cells_xy(v, v.occupied)
    assert len(x) > 5
    assert (x >= 1.5 - 0.05).all() and (x <= 2.05).all() and (np.abs(y) <= 0.3).all()


def test_invalid_depth_marks_nothing_and_beyond_range_carves():
    v = VSSM(center_xy=(0.0, 0.0))
    for bad in (np.zeros((480, 640), np.float32), np.full((480, 640), np.nan, np.float32)):
        v.update(_obs(bad))
        assert not v.occupied.any()
        # Only the agent's own footprint (it stands there) is explored.
        x, y = _cells_xy(v, v.explored)
        assert len(x) > 0 and np.hypot(x, y).max() <= 0.2
    # Too-near readings (below min depth) are no reading either.
    v.update(_obs(np.full((480, 640), 0.2, np.float32)))
    assert not v.occupied.any()
    # Nothing within range (+inf): the obstacle band straight ahead is free out to 5 m.
    v.update(_obs(np.full((480, 640), np.inf, np.float32)))
    assert not v.occupied.any()
    r, c = v.grid.point_to_cell(4.8, 0.0)
    assert v.explored[r, c]
    r, c = v.grid.point_to_cell(5.3, 0.0)
    assert not v.explored[r, c]
    # With carving beyond range disabled nothing but the footprint is explored.
    v2 = VSSM(dataclasses.replace(MapConfig(), carve_beyond_range=False))
    v2.update(_obs(np.full((480, 640), np.inf, np.float32)))
    x, y = _cells_xy(v2, v2.explored)
    assert np.hypot(x, y).max() <= 0.2


def test_noisy_invalid_pixels_give_no_false_obstacles():
    world = BoxWorld(-6.0, 3.0, -6.0, 6.0)
    depth, _ = world.render(Pose(0, 0, 0), 0.0, K)
    rng = np.random.default_rng(0)
    holes = rng.random(depth.shape) < 0.3
    depth = depth.copy()
    depth[holes] = np.where(rng.random(holes.sum()) < 0.5, 0.0, np.nan)
    v = VSSM(center_xy=(0.0, 0.0))
    v.update(_obs(depth))
    x, _ = _cells_xy(v, v.occupied)
    assert len(x) > 0 and np.allclose(x, 3.025)


def test_full_turn_in_a_closed_room_explores_it_and_closes_it():
    world = BoxWorld(0.0, 6.0, 0.0, 5.0)
    v = VSSM(center_xy=(3.0, 2.5))
    for i in range(12):
        pose = Pose(3.0, 2.5, i * math.radians(30))
        depth, _ = world.render(pose, 0.0, K)
        v.update(_obs(depth, pose))
    g = v.grid
    xs, ys = g.cell_to_world(np.arange(g.rows)[:, None], np.arange(g.cols)[None, :])
    interior = (xs > 0.05) & (xs < 5.95) & (ys > 0.05) & (ys < 4.95)
    assert v.explored[interior].mean() > 0.97
    outside = (xs < -0.1) | (xs > 6.1) | (ys < -0.1) | (ys > 5.1)
    assert not v.explored[outside].any()
    # Walls close the room: flood fill from the agent over non-obstacle cells stays inside.
    import cv2

    free = (~v.occupied).astype(np.uint8)
    r, c = g.point_to_cell(3.0, 2.5)
    mask = np.zeros((g.rows + 2, g.cols + 2), np.uint8)
    cv2.floodFill(free, mask, (int(c), int(r)), 2)
    reached = free == 2
    assert not reached[outside].any()
    assert reached[interior].mean() > 0.95


def test_bad_input_errors_name_the_value():
    v = VSSM()
    with pytest.raises(ValueError, match="depth_m must have shape"):
        project_depth(np.zeros((10, 10)), K, Pose(0, 0, 0), 0.0, 0.88)
    bad_pose = Pose(0.0, 0.0, 0.0)
    object.__setattr__(bad_pose, "yaw_rad", float("nan"))
    obs = _obs(np.ones((480, 640), np.float32))
    object.__setattr__(obs, "pose", bad_pose)
    with pytest.raises(ValueError, match="pose.yaw_rad"):
        v.update(obs)
    with pytest.raises(ValueError, match="Pose.x_m"):
        Pose(float("nan"), 0.0, 0.0)
    with pytest.raises(ValueError, match="cell_m"):
        VSSM(dataclasses.replace(MapConfig(), cell_m=-0.05))
    with pytest.raises(ValueError, match="stride"):
        project_depth(np.zeros((480, 640)), K, Pose(0, 0, 0), 0.0, 0.88, stride=0)


def test_walls_are_tall_and_low_furniture_is_not():
    world = BoxWorld(-6.0, 3.02, -6.0, 6.0, boxes=[Box(1.52, 1.9, -0.3, 0.3, 0.0, 0.5)])
    depth, _ = world.render(Pose(0, 0, 0), 0.0, K)
    v = VSSM(center_xy=(0.0, 0.0))
    v.update(_obs(depth))
    x, y = _cells_xy(v, v.tall)
    assert len(x) > 0 and np.allclose(x, 3.025)  # only the wall
    x, _ = _cells_xy(v, v.occupied & ~v.tall)
    assert ((x > 1.5) & (x < 1.95)).any()  # the low box is an obstacle, not tall


def test_low_obstacle_under_the_rays_near_the_camera_is_kept():
    # A 0.5 m box, seen from afar, then right in front of the camera where every ray passes
    # above it (the camera cannot see lower than 31.8 deg): carving must not erase it.
    world = BoxWorld(-6.0, 4.02, -6.0, 6.0, boxes=[Box(0.52, 0.9, -0.3, 0.3, 0.0, 0.5)])
    v = VSSM(center_xy=(0.0, 0.0))
    far = Pose(-1.5, 0.0, 0.0)
    depth, _ = world.render(far, 0.0, K)
    v.update(_obs(depth, far))
    r, c = v.grid.point_to_cell(0.54, 0.0)
    assert v.occupied[r, c]
    near = Pose(0.2, 0.0, 0.0)
    depth, _ = world.render(near, 0.0, K)
    for _ in range(5):
        v.update(_obs(depth, near))
    assert v.occupied[r, c]
