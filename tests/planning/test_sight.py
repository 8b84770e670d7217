"""Line of sight over the map's tall cells, stop levels and the stop rule."""

import math

import numpy as np
import pytest

from openfmnav.config import PlannerConfig
from openfmnav.mapping import VSSM
from openfmnav.planning.goals import ObjectGoal
from openfmnav.planning.sight import (
    camera_declined,
    line_of_sight,
    sight_blocked,
    stop_action,
    stop_levels,
)
from openfmnav.types import Action, CameraIntrinsics, Observation, Pose


def test_sight_blocked_by_tall_cells_between_but_not_by_own_or_last_cell():
    tall = np.zeros((20, 20), bool)
    own = np.zeros_like(tall)
    tall[10, 5:15] = True  # a wall across row 10
    f = (np.array([2]), np.array([10]))
    assert sight_blocked(tall, own, *f, np.array([18]), np.array([10]))[0]
    assert not sight_blocked(tall, own, *f, np.array([8]), np.array([10]))[0]  # before it
    # A wall right before the target blocks (a painting seen from the far side of its wall)...
    assert sight_blocked(tall, own, *f, np.array([11]), np.array([10]))[0]
    # ...but a tall cell at the target's own end (projection noise) does not, unless asked.
    noisy = np.zeros_like(tall)
    noisy[11, 10] = True
    assert not sight_blocked(noisy, own, *f, np.array([11]), np.array([10]))[0]
    assert sight_blocked(noisy, own, *f, np.array([11]), np.array([10]), skip_end_cells=0.0)[0]
    own[10, 10] = True  # the object's own cell never blocks
    assert not sight_blocked(tall, own, *f, np.array([18]), np.array([10]))[0]


def test_line_of_sight_distance_to_nearest_cell():
    v = VSSM(center_xy=(0, 0))
    r, c = v.grid.point_to_cell(1.0, 0.0)
    goal = ObjectGoal("tv", np.array([[r, c], [r, c + 10]]))
    clear, dist, j = line_of_sight(v, Pose(0.0, 0.0, 0.0), goal)
    x, y = v.grid.cell_to_world(r, c)
    assert clear and j == 0 and dist == pytest.approx(math.hypot(float(x), float(y)))
    v.tall[r, c - 10 : c - 5] = True  # a wall between
    assert not line_of_sight(v, Pose(0.0, 0.0, 0.0), goal)[0]


def test_stop_levels():
    cfg = PlannerConfig(stop_distance_m=0.5, max_stop_distance_m=0.9)
    cells = np.array([[0, 0]])
    assert stop_levels(ObjectGoal("a", cells), cfg) == [0.5, 0.7, 0.9]
    assert stop_levels(ObjectGoal("a", cells, stop_distance_m=0.3), cfg) == [0.3]
    same = PlannerConfig(stop_distance_m=0.5, max_stop_distance_m=0.5)
    assert stop_levels(ObjectGoal("a", cells), same) == [0.5]


def test_stop_rule_faces_then_levels_then_stops():
    cfg = PlannerConfig()
    v = VSSM(center_xy=(0, 0))
    r, c = v.grid.point_to_cell(0.0, 0.4)  # 0.4 m to the left (+y)
    goal = ObjectGoal("chair", np.array([[r, c]]))
    k = CameraIntrinsics(16, 12, 79.0)

    def obs(yaw, tilt=0.0):
        img = np.zeros((12, 16, 3), np.uint8)
        return Observation(img, np.zeros((12, 16), np.float32), Pose(0, 0, yaw), tilt, k)

    def left(_):
        return Action.TURN_LEFT

    res = stop_action(v, obs(0.0), goal, 0.5, 79.0, cfg, left)
    assert res is not None and res.action is Action.TURN_LEFT and res.reason == "face object"
    res = stop_action(v, obs(math.pi / 2, math.radians(30)), goal, 0.5, 79.0, cfg, left)
    assert res is not None and res.action is Action.LOOK_DOWN
    res = stop_action(v, obs(math.pi / 2), goal, 0.5, 79.0, cfg, left)
    assert res is not None and res.action is Action.STOP and res.reached
    assert stop_action(v, obs(math.pi / 2), goal, 0.3, 79.0, cfg, left) is None  # too far


def _printer_on_a_tall_cabinet():
    """A printer 0.65 m ahead (+x) whose map sight line crosses tall cabinet cells."""
    v = VSSM(center_xy=(0, 0))
    r, c = v.grid.point_to_cell(0.65, 0.0)
    goal = ObjectGoal("printer", np.array([[r, c]]))
    v.tall[r, c - 6 : c - 2] = True  # the cabinet's rim around the printer
    k = CameraIntrinsics(16, 12, 79.0)
    img = np.zeros((12, 16, 3), np.uint8)

    def obs(yaw):
        return Observation(img, np.zeros((12, 16), np.float32), Pose(0, 0, yaw), 0.0, k)

    return v, goal, obs


def test_blocked_map_sight_gives_way_to_a_detection_in_this_frame():
    cfg = PlannerConfig(stop_distance_m=0.5, max_stop_distance_m=0.9)
    v, goal, obs = _printer_on_a_tall_cabinet()
    assert not line_of_sight(v, Pose(0.0, 0.0, 0.0), goal)[0]

    def left(_):
        return Action.TURN_LEFT

    trust = {"trust_camera": True}
    assert stop_action(v, obs(0.0), goal, 0.5, 79.0, cfg, left, **trust) is None  # not seen now
    v.last_detections = {"printer": goal.cells.copy()}
    res = stop_action(v, obs(0.0), goal, 0.5, 79.0, cfg, left, **trust)
    assert res is not None and res.action is Action.STOP  # 0.65 m: within the middle stop
    # Only when asked to: the planner trusts the camera where no stop place sees the object.
    assert stop_action(v, obs(0.0), goal, 0.5, 79.0, cfg, left) is None
    cfg_near = PlannerConfig(stop_distance_m=0.5, max_stop_distance_m=0.7)  # middle 0.6 m
    assert stop_action(v, obs(0.0), goal, 0.5, 79.0, cfg_near, left, **trust) is None  # too far


def test_within_the_stop_distance_out_of_sight_and_picture_turns_to_look():
    cfg = PlannerConfig(stop_distance_m=0.9, max_stop_distance_m=0.9)
    v, goal, obs = _printer_on_a_tall_cabinet()

    def left(_):
        return Action.TURN_LEFT

    trust = {"trust_camera": True}
    res = stop_action(v, obs(math.pi / 2), goal, 0.9, 79.0, cfg, left, **trust)
    assert res is not None and res.action is Action.TURN_LEFT and res.reason == "look at object"
    assert stop_action(v, obs(0.0), goal, 0.9, 79.0, cfg, left, **trust) is None  # faces it, unseen
    assert camera_declined(v, obs(0.0), goal, 0.9, 79.0, cfg)  # ...and the camera said no
    assert not camera_declined(v, obs(math.pi / 2), goal, 0.9, 79.0, cfg)  # not asked yet
    # No second look once the camera has said no, nor any without trust in the camera.
    assert (
        stop_action(v, obs(math.pi / 2), goal, 0.9, 79.0, cfg, left, **trust, may_look=False)
        is None
    )
    assert stop_action(v, obs(math.pi / 2), goal, 0.9, 79.0, cfg, left) is None
