"""The FMM planner in closed loop on exact box worlds, plus its distance field."""

import math

import numpy as np
import pytest

from openfmnav.config import PlannerConfig
from openfmnav.envs.boxworld import Box, BoxWorld, BoxWorldEnv
from openfmnav.mapping import VSSM
from openfmnav.planning import ObjectGoal, Planner, PointGoal, geodesic_distance
from openfmnav.types import Action, CameraIntrinsics, Observation, Pose

K = CameraIntrinsics(160, 120, 79.0)


def _drive(world, start, goal_fn, steps=200, tilt=0.0):
    """Run planner + map in closed loop; returns (env, vssm, results, actions)."""
    env = BoxWorldEnv(world, start, K)
    obs, _ = env.reset()
    env.tilt = tilt
    obs = env._obs()
    v = VSSM(center_xy=start.xy)
    planner = Planner()
    results, actions = [], []
    for _ in range(steps):
        v.update(obs)
        goal = goal_fn(v)
        res = planner.act(v, obs, goal)
        results.append(res)
        actions.append(res.action)
        if res.reached or res.unreachable:
            break
        obs, *_ = env.step(res.action)
    return env, v, results, actions


def test_geodesic_distance_known_answers():
    trav = np.ones((41, 41), bool)
    src = np.zeros_like(trav)
    src[20, 20] = True
    d = geodesic_distance(trav, src, 0.1)
    assert d[20, 20] == 0.0
    assert d[20, 40] == pytest.approx(2.0, abs=0.05)
    assert d[40, 40] == pytest.approx(2.0 * math.sqrt(2), abs=0.1)
    trav[10, :35] = False  # a wall with a gap on the right
    d = geodesic_distance(trav, src, 0.1)
    straight = 1.6
    assert d[4, 20] > straight + 1.0
    trav[10, :] = False  # now closed: the far side is unreachable
    d = geodesic_distance(trav, src, 0.1)
    assert np.isinf(d[4, 20]) and np.isfinite(d[30, 20])
    assert np.isinf(geodesic_distance(trav, np.zeros_like(trav), 0.1)).all()


def test_routes_around_a_wall():
    world = BoxWorld(0, 8, 0, 6, boxes=[Box(3.9, 4.1, 0.0, 4.5)])
    env, v, res, acts = _drive(world, Pose(1.0, 1.0, 0.0), lambda v: PointGoal((7.0, 1.0)))
    assert res[-1].reached, res[-1].reason
    assert math.hypot(env.pose.x_m - 7.0, env.pose.y_m - 1.0) <= 0.5
    assert env.collisions <= 1
    assert len(acts) < 120


def test_escapes_a_dead_end():
    # A pocket open to the west; the agent starts inside it facing the goal beyond its back.
    pocket = [
        Box(2.0, 4.2, 2.0, 2.2),  # south side
        Box(2.0, 4.2, 3.8, 4.0),  # north side
        Box(4.0, 4.2, 2.0, 4.0),  # back wall (east)
    ]
    world = BoxWorld(0, 8, 0, 6, boxes=pocket)
    env, v, res, acts = _drive(world, Pose(3.0, 3.0, 0.0), lambda v: PointGoal((6.5, 3.0)), 250)
    assert res[-1].reached, res[-1].reason
    assert env.collisions <= 2


def test_recovers_from_collisions_with_an_obstacle_depth_cannot_see():
    # Too low for the obstacle height band (0.25 m), but the body still hits it.
    curb = Box(2.5, 2.8, 0.0, 3.0, 0.0, 0.2)
    world = BoxWorld(0, 6, 0, 5, boxes=[curb])
    env, v, res, acts = _drive(world, Pose(1.0, 1.5, 0.0), lambda v: PointGoal((4.5, 1.5)), 250)
    assert res[-1].reached, res[-1].reason
    assert v.blocked.any()  # the collision left evidence on the map
    # Each collision reveals about a body width of the 3 m curb.
    assert 1 <= env.collisions <= 10
    assert len(res) < 150
    # After a collision the planner never pushes straight on.
    for i in range(1, len(res)):
        if res[i].collision:
            assert res[i].action is not Action.MOVE_FORWARD


def test_never_commands_a_move_into_a_known_blocked_cell():
    rng = np.random.default_rng(1)
    planner = Planner()
    k = CameraIntrinsics(16, 12, 79.0)
    empty = np.zeros((12, 16), np.float32)
    for trial in range(60):
        v = VSSM(center_xy=(0, 0))
        xs = rng.uniform(-2, 2, 30)
        ys = rng.uniform(-2, 2, 30)
        v.mark_blocked(xs, ys)
        pose = Pose(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-math.pi, math.pi))
        obs = Observation(np.zeros((12, 16, 3), np.uint8), empty, pose, 0.0, k)
        planner.reset()
        goal = PointGoal(
            (pose.x_m + 3 * math.cos(pose.yaw_rad), pose.y_m + 3 * math.sin(pose.yaw_rad))
        )
        for _ in range(3):
            res = planner.act(v, obs, goal)
            if res.action is Action.MOVE_FORWARD:
                dx = pose.x_m + 0.25 * math.cos(pose.yaw_rad)
                dy = pose.y_m + 0.25 * math.sin(pose.yaw_rad)
                rr, cc = np.nonzero(v.blocked)
                bx, by = v.grid.cell_to_world(rr, cc)
                assert np.hypot(bx - dx, by - dy).min() > 0.18, f"trial {trial}"
                break


def test_unreachable_goal_is_reported_not_looped_on():
    world = BoxWorld(
        0,
        8,
        0,
        6,
        boxes=[Box(5, 7, 2, 2.2), Box(5, 7, 3.8, 4), Box(5, 5.2, 2, 4), Box(6.8, 7, 2, 4)],
    )
    env, v, res, acts = _drive(world, Pose(2.0, 3.0, math.pi), lambda v: PointGoal((6.0, 3.0)), 200)
    assert res[-1].unreachable, res[-1].reason
    assert len(res) < 160
    # Known walls all around: reported as soon as the map shows it.
    v2 = VSSM(center_xy=(0, 0))
    ring = np.zeros(v2.grid.shape, bool)
    r, c = v2.grid.point_to_cell(3.0, 0.0)
    ring[r - 10 : r + 11, c - 10 : c + 11] = True
    ring[r - 8 : r + 9, c - 8 : c + 9] = False
    v2.occupied |= ring
    v2.explored[r - 30 : r + 31, c - 90 : c + 31] = True
    v2.refresh()
    obs = Observation(
        np.zeros((12, 16, 3), np.uint8),
        np.zeros((12, 16), np.float32),
        Pose(0, 0, 0),
        0.0,
        CameraIntrinsics(16, 12, 79.0),
    )
    out = Planner().act(v2, obs, PointGoal((3.0, 0.0)))
    assert out.unreachable and out.reason == "no path"


def _drive_to_object(world, start, label, search_xy, config=None, steps=200):
    """Closed loop with a perfect detector for box 0 (``label``): search ``search_xy`` until
    the object is on the map, then go to it. Returns (last result, env, path length m)."""
    from openfmnav.types import Detection

    env = BoxWorldEnv(world, start, K)
    obs, _ = env.reset()
    v = VSSM(center_xy=start.xy)
    planner = Planner(config)
    path = 0.0
    for _ in range(steps):
        ids = obs.semantic.instance_ids
        dets = [Detection(label, 0.9, ids == 0)] if (ids == 0).sum() > 3 else []
        v.update(obs, dets)
        inst = v.instances(label)
        goal = ObjectGoal.from_instance(inst[0]) if inst else PointGoal(search_xy)
        res = planner.act(v, obs, goal)
        if res.action is Action.STOP:
            break
        before = env.pose
        obs, *_ = env.step(res.action)
        path += math.hypot(env.pose.x_m - before.x_m, env.pose.y_m - before.y_m)
    return res, env, path


def test_stops_next_to_an_object_in_sight():
    chair = Box(5.0, 5.5, 3.0, 3.5, 0.0, 0.9, "chair")
    world = BoxWorld(0, 8, 0, 6, boxes=[chair])
    res, env, _ = _drive_to_object(world, Pose(1.0, 1.0, 0.5), "chair", (5.2, 3.2), steps=150)
    stopped = res.action is Action.STOP
    assert stopped
    d = env.distance_to_box(0)
    assert 0.25 <= d <= 0.9  # within Habitat's 1.0 m view-point radius, not touching
    bearing = math.atan2(3.25 - env.pose.y_m, 5.25 - env.pose.x_m) - env.pose.yaw_rad
    bearing = (bearing + math.pi) % (2 * math.pi) - math.pi
    assert abs(bearing) < math.radians(39.5)


def test_tilt_returns_to_level_and_is_not_overused():
    world = BoxWorld(0, 8, 0, 6, boxes=[Box(3.9, 4.1, 0.0, 4.5)])
    env, v, res, acts = _drive(
        world, Pose(1.0, 1.0, 0.0), lambda v: PointGoal((7.0, 1.0)), tilt=-math.radians(30)
    )
    assert acts[0] is Action.LOOK_UP or acts[1] is Action.LOOK_UP
    looks = sum(a in (Action.LOOK_UP, Action.LOOK_DOWN) for a in acts)
    assert looks <= 4
    assert res[-1].reached


def test_no_stop_behind_a_tall_wall_but_over_low_furniture():
    k = CameraIntrinsics(16, 12, 79.0)
    obs = Observation(
        np.zeros((12, 16, 3), np.uint8),
        np.zeros((12, 16), np.float32),
        Pose(1.56, 0.0, 0.0),
        0.0,
        k,
    )
    for tall, expect_stop in ((True, False), (False, True)):
        v = VSSM(center_xy=(0, 0))
        r, c = v.grid.point_to_cell(2.02, 0.02)
        cells = np.array([[r + dr, c] for dr in range(-3, 4)])
        v.occupied[cells[:, 0], cells[:, 1]] = True
        wr, wc = v.grid.point_to_cell(1.72, 0.02)
        v.occupied[wr - 10 : wr + 11, wc : wc + 2] = True  # between the agent and the object
        if tall:
            v.tall[wr - 10 : wr + 11, wc : wc + 2] = True
        v.explored[r - 40 : r + 40, c - 60 : c + 20] = True
        v.refresh()
        res = Planner().act(v, obs, ObjectGoal("tv", cells))
        assert (res.action is Action.STOP) is expect_stop, res.reason


def test_backtracks_along_its_own_trail_when_stuck():
    # Free map, but every forward step past x = 0.75 is blocked by something the map cannot
    # show: after repeated collisions in one spot the planner retraces its successful steps.
    k = CameraIntrinsics(16, 12, 79.0)
    empty = np.zeros((12, 16), np.float32)
    v = VSSM(center_xy=(0, 0))
    planner = Planner()
    goal = PointGoal((5.0, 0.0))
    pose = Pose(0.0, 0.0, 0.0)
    reasons = []
    for _ in range(60):
        obs = Observation(np.zeros((12, 16, 3), np.uint8), empty, pose, 0.0, k)
        res = planner.act(v, obs, goal)
        reasons.append(res.reason)
        if res.action is Action.MOVE_FORWARD:
            nx = pose.x_m + 0.25 * math.cos(pose.yaw_rad)
            ny = pose.y_m + 0.25 * math.sin(pose.yaw_rad)
            if nx <= 0.76 or res.reason == "backtrack":
                pose = Pose(nx, ny, pose.yaw_rad)
        elif res.action is Action.TURN_LEFT:
            pose = Pose(pose.x_m, pose.y_m, pose.yaw_rad + math.radians(30))
        elif res.action is Action.TURN_RIGHT:
            pose = Pose(pose.x_m, pose.y_m, pose.yaw_rad - math.radians(30))
        if "backtrack" in reasons and pose.x_m < 0.3:
            break
    assert planner.n_backtracks >= 1
    assert pose.x_m < 0.3 and abs(pose.y_m) < 1e-6  # went back along the way it came


def _approach_tv_on_stand(config):
    """A TV on a low stand: its 0.5 m stop lies only behind it, in a pocket entered far round."""
    tv = Box(5.0, 5.08, 2.6, 3.4, 0.6, 1.2, "tv")
    stand = Box(4.55, 5.0, 2.3, 3.7, 0.0, 0.55)
    pocket = [Box(5.7, 5.8, 0.9, 6.0), Box(5.0, 5.1, 3.7, 6.0), Box(5.0, 5.1, 0.9, 2.3)]
    world = BoxWorld(0, 8, 0, 6, boxes=[tv, stand, *pocket])
    res, env, path = _drive_to_object(world, Pose(2.5, 3.0, 0.0), "tv", (4.0, 3.0), config)
    return res.action, path, env.pose


def test_a_farther_stop_beats_a_long_way_round_to_the_nearest():
    from openfmnav.config import PlannerConfig

    action, path, pose = _approach_tv_on_stand(PlannerConfig())
    assert action is Action.STOP and pose.x_m < 4.8 and path <= 4.5  # in front of the stand
    # Without the detour check it would walk round into the pocket behind the TV; that pocket
    # is unexplored and on the far side of the TV from where the camera saw it, so it is no
    # goal region any more (field.unseen_far_side) and the agent still stops in front.
    action, path_round, pose = _approach_tv_on_stand(PlannerConfig(detour_check_m=1000.0))
    assert action is Action.STOP and pose.x_m < 4.8 and path_round <= 4.5


def _object_and_tall_wall(x, half_cells, *, wall_x, explored):
    """A map with an object's cells across y = 0 at ``x`` (2 x ``half_cells`` + 1 cells) and a
    tall wall one cell thick at ``wall_x``; ``explored`` (rows each side, columns before and after
    the object) is marked explored. Returns (vssm, object cells)."""
    v = VSSM(center_xy=(0, 0))
    r, c = v.grid.point_to_cell(x, 0.0)
    cells = np.array([[r + dr, c] for dr in range(-half_cells, half_cells + 1)])
    v.occupied[cells[:, 0], cells[:, 1]] = True
    wr, wc = v.grid.point_to_cell(wall_x, 0.0)
    v.occupied[wr - 30 : wr + 31, wc] = True
    v.tall[wr - 30 : wr + 31, wc] = True
    rows, before, after = explored
    v.explored[r - rows : r + rows, c - before : c + after] = True
    v.refresh()
    return v, cells


def test_no_stop_on_the_far_side_of_the_wall_a_painting_hangs_on():
    # The painting's cells lie on the wall's surface; from the other room the line of sight
    # crosses the wall just before reaching them (mapped one cell thick here, as a 10 cm wall
    # often is after projection).
    k = CameraIntrinsics(16, 12, 79.0)
    v, painting = _object_and_tall_wall(2.0, 4, wall_x=2.06, explored=(40, 40, 40))
    goal = ObjectGoal("painting", painting)
    for x, yaw, expect_stop in ((2.45, math.pi, False), (1.6, 0.0, True)):
        obs = Observation(
            np.zeros((12, 16, 3), np.uint8),
            np.zeros((12, 16), np.float32),
            Pose(x, 0.0, yaw),
            0.0,
            k,
        )
        res = Planner().act(v, obs, goal)
        assert (res.action is Action.STOP) is expect_stop, (x, res.reason)


def test_a_tight_passage_is_tried_with_less_clearance_before_giving_up():
    # A 2 m long passage barely wider than the body (0.36 m): the coarse field leads through
    # it at full clearance, but from the start's heading lattice the forward check at full
    # clearance never lets the agent in, and it circles in front of it (sim-val-v2-0080,
    # between a kitchen island and a counter). No progress must relax the clearance before the
    # goal is reported unreachable (but not below the body's radius: squeezed closer, the
    # agent collides and can end up where no plan leads out).
    gap_m, yaw_rad = 0.5, 0.26
    lo, hi = 3.0 - gap_m / 2, 3.0 + gap_m / 2
    world = BoxWorld(0, 8, 0, 6, boxes=[Box(2.5, 4.5, 0.0, lo), Box(2.5, 4.5, hi, 6.0)])
    start = Pose(1.0, 3.1, yaw_rad)
    env, v, res, acts = _drive(world, start, lambda v: PointGoal((6.5, 3.0)), 300)
    assert res[-1].reached, res[-1].reason
    assert any(r.reason == "relax clearance" for r in res)
    assert env.pose.x_m > 4.5  # through the passage
    assert env.collisions <= 2


def _printer_in_a_tall_ring(v):
    """A printer at (2, 0) whose cabinet's tall rim rings it 0.1-0.15 m out: no cell of its
    stop region sees it over the map's tall cells. Returns its goal."""
    r, c = v.grid.point_to_cell(2.0, 0.0)
    cells = np.array([[r + dr, c + dc] for dr in (-1, 0, 1) for dc in (-1, 0, 1)])
    v.occupied[cells[:, 0], cells[:, 1]] = True
    ring = np.zeros((7 + 2, 7 + 2), bool)
    ring[1:-1, 1:-1] = True
    ring[3:-3, 3:-3] = False
    rr, cc = np.nonzero(ring)
    v.tall[rr + r - 4, cc + c - 4] = True
    v.explored[r - 60 : r + 60, c - 60 : c + 60] = True
    v.refresh()
    return ObjectGoal("printer", cells)


def _obs_at(pose):
    k = CameraIntrinsics(16, 12, 79.0)
    return Observation(
        np.zeros((12, 16, 3), np.uint8), np.zeros((12, 16), np.float32), pose, 0.0, k
    )


def test_the_camera_confirms_a_stop_where_no_stop_place_sees_the_object_on_the_map():
    v = VSSM(center_xy=(0, 0))
    goal = _printer_in_a_tall_ring(v)
    obs = _obs_at(Pose(1.4, 0.0, 0.0))  # 0.55 m from its nearest cell, facing it
    v.last_detections = {"printer": goal.cells.copy()}
    planner = Planner()
    planner.act(v, obs, goal)  # the first step computes the field: its region is out of sight
    res = planner.act(v, obs, goal)
    assert res.action is Action.STOP and res.reason == "at object"
    v.last_detections = {}  # the camera does not see it: the map's veto stands
    assert planner.act(v, obs, goal).action is not Action.STOP


def test_no_camera_stop_through_a_doorway_when_the_room_offers_a_stop_in_sight():
    # A basket just inside a room; the agent stands outside, 0.64 m off, seeing it through the
    # doorway past the wall's end (sim-val-v2-0029). Inside the room, cells near the basket
    # see it on the map: the agent must go there, not stop outside the room.
    v = VSSM(center_xy=(0, 0))
    r, c = v.grid.point_to_cell(2.2, 0.0)
    cells = np.array([[r + dr, c + dc] for dr in (-1, 0, 1) for dc in (-1, 0, 1)])
    v.occupied[cells[:, 0], cells[:, 1]] = True
    w0 = v.grid.point_to_cell(2.0, -2.0)
    w1 = v.grid.point_to_cell(2.05, 0.3)
    rs = slice(min(w0[0], w1[0]), max(w0[0], w1[0]) + 1)
    cs = slice(min(w0[1], w1[1]), max(w0[1], w1[1]) + 1)
    v.occupied[rs, cs] = True
    v.tall[rs, cs] = True  # the wall, up to the doorway at y > 0.3
    v.explored[r - 60 : r + 60, c - 60 : c + 60] = True
    v.refresh()
    goal = ObjectGoal("laundry basket", cells)
    obs = _obs_at(Pose(1.75, 0.45, -math.pi / 4))  # facing the basket
    v.last_detections = {"laundry basket": goal.cells.copy()}
    planner = Planner()
    for _ in range(3):
        res = planner.act(v, obs, goal)
        assert res.action is not Action.STOP, res.reason


def test_a_look_the_camera_answered_no_is_not_repeated_for_the_goal():
    # Within the stop distance of the ringed printer, the object out of the picture: the agent
    # turns to look once; facing it, the camera does not see it; from then on, the planner's
    # own way to the goal region must not be undone by a turn back to look (sim-val-v2-0006,
    # -0033, -0039: 200+ steps of look / turn back in place).
    v = VSSM(center_xy=(0, 0))
    goal = _printer_in_a_tall_ring(v)
    planner = Planner()
    pose = Pose(1.52, 0.2, math.pi / 2)
    reasons = []
    for _ in range(40):
        v.last_detections = {}
        res = planner.act(v, _obs_at(pose), goal)
        reasons.append(res.reason)
        turn = {Action.TURN_LEFT: math.radians(30), Action.TURN_RIGHT: -math.radians(30)}
        if res.action in turn:
            pose = Pose(pose.x_m, pose.y_m, pose.yaw_rad + turn[res.action])
        elif res.action is Action.MOVE_FORWARD:
            pose = Pose(
                pose.x_m + 0.25 * math.cos(pose.yaw_rad),
                pose.y_m + 0.25 * math.sin(pose.yaw_rad),
                pose.yaw_rad,
            )
        if res.unreachable:
            break
    looks = [r == "look at object" for r in reasons]
    runs = sum(a and not b for a, b in zip(looks, [False, *looks[:-1]], strict=True))
    assert runs == 1 and sum(looks) <= 4, reasons


def test_a_look_that_never_settles_is_given_up_after_a_full_turn(monkeypatch):
    # The stop rule keeps asking for a look (the object at the edge of the picture, the sight
    # line changing with the heading) while the plan turns the agent back: without a bound this
    # repeated to the end of the episode (dev5-0052: 240 steps in place by a floor lamp).
    from openfmnav.planning import planner as planner_module
    from openfmnav.planning.planner import PlanResult

    def always_look(*_args, **_kwargs):
        return PlanResult(Action.TURN_LEFT, distance_m=0.0, reason="look at object")

    monkeypatch.setattr(planner_module.sight, "stop_action", always_look)
    v = VSSM(center_xy=(0, 0))
    goal = _printer_in_a_tall_ring(v)
    planner = Planner()
    obs = _obs_at(Pose(1.0, 0.0, 0.0))
    reasons = [planner.act(v, obs, goal).reason for _ in range(30)]
    looks = sum(r == "look at object" for r in reasons)
    assert looks == round(360 / planner.config.turn_deg), reasons
    assert all(r != "look at object" for r in reasons[looks:]), reasons
    # A new goal may look again.
    other = ObjectGoal("lamp", goal.cells + 40)
    assert planner.act(v, obs, other).reason == "look at object"


def test_a_retrace_is_dropped_by_the_object_not_resumed_on_leaving():
    # A sink behind a tall wall, 0.6 m from the agent: near enough to skip recovery, but no
    # stop here. A retrace left half done must not resume on the next step away (it led back
    # here, and the agent went to and fro for 200 steps).
    k = CameraIntrinsics(16, 12, 79.0)
    v, sink = _object_and_tall_wall(2.2, 3, wall_x=1.9, explored=(60, 60, 40))
    planner = Planner()
    here = Pose(1.6, 0.0, 0.0)
    planner.recovery.extend_trail(Pose(1.35, 0.0, 0.0))
    planner.recovery.extend_trail(here)
    planner.recovery.remaining = 2  # retracing was under way
    obs = Observation(np.zeros((12, 16, 3), np.uint8), np.zeros((12, 16), np.float32), here, 0.0, k)
    res = planner.act(v, obs, ObjectGoal("sink", sink))
    assert res.action is not Action.STOP and res.reason != "backtrack"
    assert planner.recovery.remaining == 0
    away = Pose(1.35, 0.0, math.pi)  # a step back, out of the object's stop radius
    obs = Observation(np.zeros((12, 16, 3), np.uint8), np.zeros((12, 16), np.float32), away, 0.0, k)
    assert planner.act(v, obs, ObjectGoal("sink", sink)).reason != "backtrack"


def test_a_painting_above_a_bed_is_stopped_at_from_the_closest_reachable_place():
    # The bed keeps the agent just beyond the 0.9 m stop of the painting hung above it: the
    # stop region is less than a step away, but no forward step at any heading lands in it.
    # The agent stops where it is (in sight, within half a step more) rather than go to and
    # fro until the goal is given up as making no progress.
    painting = Box(5.9, 6.0, 2.6, 3.4, 1.1, 1.7, "painting")
    wall = Box(6.0, 6.1, 0.0, 6.0, 0.0, 2.5)
    bed = Box(5.2, 5.9, 2.0, 4.0, 0.0, 0.5)
    world = BoxWorld(0, 8, 0, 6, boxes=[painting, wall, bed])
    res, env, _ = _drive_to_object(world, Pose(2.0, 3.0, 0.0), "painting", (4.5, 3.0), steps=300)
    assert res.action is Action.STOP, res.reason
    assert env.distance_to_box(0) <= 1.0  # within the 1.0 m view-point radius


def _pace(config, poses):
    """Planner results for a goal 5 m away while the agent is at ``poses`` (whatever it chose)."""
    v = VSSM(center_xy=(0, 0))
    r, c = v.grid.point_to_cell(0.0, 0.0)
    v.explored[r - 80 : r + 80, c - 80 : c + 80] = True
    v.refresh()
    planner = Planner(config)
    return [planner.act(v, _obs_at(p), PointGoal((5.0, 0.0))) for p in poses]


def test_pacing_between_two_spots_gives_the_goal_up():
    # A map that changes with the view made the plan lead back and forth over 1 m for 300
    # steps (dev5-0044) while the goal distance jumped so that no-progress never counted up.
    # Here the no-progress count is kept out of the way; the pacing check alone gives up.
    cfg = PlannerConfig(stuck_steps=100000)
    to_and_fro = [Pose(0.0 + 0.25 * (t % 2), 0.0, 0.0) for t in range(60)]
    res = _pace(cfg, to_and_fro)
    first = next(i for i, x in enumerate(res) if x.unreachable)
    assert res[first].reason == "pacing" and first == cfg.pace_steps - 1
    # Walking on is not pacing, and 0 turns the check off.
    walking = [Pose(0.1 * t - 3.0, 0.0, 0.0) for t in range(60)]
    assert not any(x.unreachable for x in _pace(cfg, walking))
    off = PlannerConfig(stuck_steps=100000, pace_steps=0)
    assert not any(x.unreachable for x in _pace(off, to_and_fro))
