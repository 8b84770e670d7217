"""The trail and backtracking, without a map."""

import math

from openfmnav.config import PlannerConfig
from openfmnav.planning.recovery import Recovery
from openfmnav.types import Action, Pose


def test_trail_erases_loops_and_keeps_the_newest():
    rec = Recovery(PlannerConfig(trail_length=3))
    for x in (0.0, 0.25, 0.5):
        rec.extend_trail(Pose(x, 0.0, 0.0))
    rec.extend_trail(Pose(0.26, 0.0, 0.0))  # back near the second crumb: the loop is cut
    assert [p.x_m for p in rec.trail] == [0.0, 0.26]
    for x in (1.0, 2.0, 3.0):
        rec.extend_trail(Pose(x, 0.0, 0.0))
    assert [p.x_m for p in rec.trail] == [1.0, 2.0, 3.0]


def test_stuck_needs_collisions_in_one_spot():
    cfg = PlannerConfig()
    rec = Recovery(cfg)
    rec.extend_trail(Pose(0.0, 0.0, 0.0))
    here = Pose(0.5, 0.0, 0.0)
    for i in range(cfg.stuck_min_steps):
        rec.record(here, i < 1, here, Action.TURN_LEFT)
    assert not rec.stuck()  # one collision only
    rec.record(here, True, here, Action.MOVE_FORWARD)
    assert rec.stuck() and rec.collisions == 2 and rec.consecutive_collisions == 2
    moving = Recovery(cfg)
    moving.extend_trail(Pose(0.0, 0.0, 0.0))
    for i in range(cfg.stuck_min_steps):
        moving.record(Pose(0.25 * i, 0.0, 0.0), True, None, Action.MOVE_FORWARD)
    assert not moving.stuck()  # collisions, but the agent got around


def test_backtrack_retraces_the_trail_and_avoids_the_spot():
    cfg = PlannerConfig()
    rec = Recovery(cfg)
    for x in (0.0, 0.25, 0.5):
        rec.extend_trail(Pose(x, 0.0, 0.0))
    pose = Pose(0.75, 0.0, 0.0)
    for i in range(cfg.stuck_min_steps):
        rec.record(pose, i % 2 == 0, pose, Action.MOVE_FORWARD)
    res, started = rec.maybe_backtrack(pose)
    assert started and rec.n_backtracks == 1 and rec.avoid == [(0.75, 0.0, cfg.avoid_radius_m)]
    assert res is not None and res.reason == "backtrack"
    assert res.action in (Action.TURN_LEFT, Action.TURN_RIGHT)  # the crumb is behind
    back = Pose(0.75, 0.0, math.pi)  # turned round
    res, started = rec.maybe_backtrack(back)
    assert not started and res is not None and res.action is Action.MOVE_FORWARD
    assert res.waypoint_xy == (0.5, 0.0)
    res, _ = rec.maybe_backtrack(Pose(0.5, 0.0, math.pi))  # at the crumb: on to the next
    assert res is not None and res.waypoint_xy == (0.25, 0.0) and rec.remaining == 2
    rec.record(back, True, back, Action.MOVE_FORWARD)  # a collision stops retracing
    assert rec.remaining == 0
    rec.new_goal()
    assert rec.avoid == []
