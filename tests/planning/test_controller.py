"""Heading choice, turn hysteresis and camera tilt."""

import math

import numpy as np

from openfmnav.config import PlannerConfig
from openfmnav.mapping import VSSM
from openfmnav.planning.controller import Controller
from openfmnav.types import Action, CameraIntrinsics, Observation, Pose


def _explored_map():
    v = VSSM(center_xy=(0, 0))
    v.explored[:] = True
    return v


def _towards(gx, gy):
    return lambda x, y: np.hypot(x - gx, y - gy)


def _free(yaws, margin_m):
    return np.zeros(len(yaws), bool)


def test_steps_forward_towards_the_goal_and_turns_otherwise():
    ctl = Controller(PlannerConfig())
    v = _explored_map()
    res = ctl.choose_motion(v, Pose(0, 0, 0), _towards(3, 0), _free, 3.0, False, 0)
    assert res.action is Action.MOVE_FORWARD and res.waypoint_xy == (0.25, 0.0)
    res = ctl.choose_motion(v, Pose(0, 0, 0), _towards(0, 3), _free, 3.0, False, 0)
    assert res.action is Action.TURN_LEFT
    res = ctl.choose_motion(v, Pose(0, 0, 0), _towards(0, -3), _free, 3.0, False, 0)
    assert res.action is Action.TURN_RIGHT


def test_never_steps_into_a_blocked_heading_and_reports_boxed_in():
    ctl = Controller(PlannerConfig())
    v = _explored_map()

    def ahead_blocked(yaws, margin_m):
        return np.isclose(np.cos(yaws), 1.0)

    res = ctl.choose_motion(v, Pose(0, 0, 0), _towards(3, 0), ahead_blocked, 3.0, False, 0)
    assert res.action is not Action.MOVE_FORWARD
    margins = []

    def all_blocked(yaws, margin_m):
        margins.append(margin_m)
        return np.ones(len(yaws), bool)

    res = ctl.choose_motion(v, Pose(0, 0, 0), _towards(3, 0), all_blocked, 3.0, False, 3)
    assert res.reason == "boxed in" and res.unreachable
    assert margins == [0.0, -PlannerConfig().squeeze_margin_m]  # tried a tighter squeeze
    res = ctl.choose_motion(v, Pose(0, 0, 0), _towards(3, 0), all_blocked, 3.0, False, 1)
    assert not res.unreachable


def test_turn_hysteresis():
    ctl = Controller(PlannerConfig())
    assert ctl.turn_towards(-0.1) is Action.TURN_RIGHT
    ctl.taken(Action.TURN_LEFT)
    assert ctl.turn_towards(-0.1) is Action.TURN_LEFT  # no flip right after a left turn
    assert ctl.turn_towards(-math.radians(60)) is Action.TURN_RIGHT
    ctl.taken(Action.MOVE_FORWARD)
    assert ctl.turn_towards(-0.1) is Action.TURN_RIGHT


def test_tilt_back_to_level_and_look_down_once_before_unseen_floor():
    ctl = Controller(PlannerConfig())
    k = CameraIntrinsics(16, 12, 79.0)
    img = np.zeros((12, 16, 3), np.uint8)
    depth = np.zeros((12, 16), np.float32)
    for tilt, want in ((0.5, Action.LOOK_DOWN), (-0.5, Action.LOOK_UP), (0.1, None)):
        assert ctl.tilt_action(Observation(img, depth, Pose(0, 0, 0), tilt, k)) is want
    v = VSSM(center_xy=(0, 0))  # nothing explored
    assert ctl.should_look_down(v, Pose(0, 0, 0))
    ctl.taken(Action.LOOK_DOWN)
    assert not ctl.should_look_down(v, Pose(0, 0, 0))  # cooldown
    assert not ctl.should_look_down(_explored_map(), Pose(0, 0, 0))
