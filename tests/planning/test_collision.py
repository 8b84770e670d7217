"""The body check for a forward step and the collision marks."""

import math

import numpy as np

from openfmnav.mapping import VSSM
from openfmnav.planning.collision import collided, mark_collision, moves_blocked
from openfmnav.types import Action, Pose


def _map_with_obstacle(x, y):
    v = VSSM(center_xy=(0, 0))
    r, c = v.grid.point_to_cell(x, y)
    v.occupied[r, c] = True
    return v


def test_obstacle_ahead_blocks_only_headings_towards_it():
    v = _map_with_obstacle(0.4, 0.0)
    pose = Pose(0.0, 0.0, 0.0)
    yaws = np.array([0.0, math.pi / 2, math.pi])
    out = moves_blocked(v, pose, yaws, reach_m=0.25, clearance_m=0.2)
    assert out.tolist() == [True, False, False]
    # Beyond reach + clearance it does not block.
    assert not moves_blocked(v, pose, yaws[:1], reach_m=0.1, clearance_m=0.2)[0]
    # A margin widens the required clearance; a negative one narrows it.
    assert moves_blocked(v, pose, yaws[:1], reach_m=0.1, clearance_m=0.2, margin_m=0.1)[0]
    assert not moves_blocked(v, pose, yaws[:1], reach_m=0.25, clearance_m=0.2, margin_m=-0.08)[0]


def test_obstacle_behind_the_body_never_freezes_it():
    v = _map_with_obstacle(-0.1, 0.0)  # touching the body from behind
    out = moves_blocked(v, Pose(0.0, 0.0, 0.0), np.array([0.0]), reach_m=0.25, clearance_m=0.2)
    assert not out[0]


def test_collided_needs_a_forward_step_that_did_not_move():
    a, b = Pose(0.0, 0.0, 0.0), Pose(0.01, 0.0, 0.0)
    assert collided(b, a, Action.MOVE_FORWARD, 0.05)
    assert not collided(Pose(0.25, 0.0, 0.0), a, Action.MOVE_FORWARD, 0.05)
    assert not collided(b, a, Action.TURN_LEFT, 0.05)
    assert not collided(b, None, Action.MOVE_FORWARD, 0.05)


def test_collision_marks_a_wider_strip_for_an_unseen_obstacle():
    widths = {}
    for known in (True, False):
        v = VSSM(center_xy=(0, 0))
        mark_collision(v, Pose(0.0, 0.0, math.pi / 2), 0.18, known)
        rr, cc = np.nonzero(v.blocked)
        xs, ys = v.grid.cell_to_world(rr, cc)
        assert ys.min() > 0.15 and (ys - 0.18).max() < 0.2  # just ahead (+y), not behind
        widths[known] = xs.max() - xs.min()
    assert widths[False] > widths[True] + 0.1
