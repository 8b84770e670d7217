"""VSSM score channels: projection of detections, growth, fusion both ways, queries."""

import math

import numpy as np
import pytest

from openfmnav.envs.boxworld import Box, BoxWorld, BoxWorldEnv
from openfmnav.mapping import VSSM
from openfmnav.types import Action, CameraIntrinsics, Detection, Observation, Pose

K = CameraIntrinsics(160, 120, 79.0)
CHAIR = Box(2.0, 2.5, -0.25, 0.25, 0.0, 0.9, "chair")


def _room(*boxes):
    return BoxWorld(-1.0, 5.0, -3.0, 3.0, boxes=list(boxes))


def _obs(world, pose, tilt=0.0):
    depth, ids = world.render(pose, tilt, K)
    return Observation(np.zeros((120, 160, 3), np.uint8), depth, pose, tilt, K), ids


def test_detection_lands_on_the_object_cells():
    world = _room(CHAIR)
    obs, ids = _obs(world, Pose(0, 0, 0))
    v = VSSM(center_xy=(0, 0))
    v.update(obs, [Detection("chair", 0.8, ids == 0)])
    cells = v.cells_above("chair", 0.55)
    assert len(cells) > 3
    x, y = v.grid.cell_to_world(cells[:, 0], cells[:, 1])
    assert (x >= 1.95).all() and (x <= 2.55).all() and (np.abs(y) <= 0.3).all()
    inst = v.instances("chair")
    assert len(inst) == 1 and inst[0].score == pytest.approx(0.8)
    cx, cy = inst[0].center_xy
    assert 1.95 <= cx <= 2.55 and abs(cy) < 0.3
    assert v.labels_near((1.5, 0.0), 1.0) == ["chair"]
    assert v.labels_near((-0.5, 2.0), 1.0) == []


def test_repeated_detection_reinforces_and_missing_one_fades():
    world = _room(CHAIR)
    obs, ids = _obs(world, Pose(0, 0, 0))
    v = VSSM(center_xy=(0, 0))
    v.update(obs, [Detection("chair", 0.6, ids == 0)])
    s1 = v.channel("chair").max()
    v.update(obs, [Detection("chair", 0.6, ids == 0)])
    s2 = v.channel("chair").max()
    assert s1 == pytest.approx(0.6) and 0.6 < s2 <= 1.0

    # A wrong detection on the empty floor/wall area to the left, not repeated.
    w = _room()
    obs2, _ = _obs(w, Pose(0, 0, math.radians(90)))
    fake = np.zeros((120, 160), bool)
    fake[30:90, 60:100] = True
    v2 = VSSM(center_xy=(0, 0))
    v2.update(obs2, [Detection("bed", 0.9, fake)])
    assert v2.instances("bed") and v2.instances("bed")[0].score == pytest.approx(0.9)
    v2.update(obs2, [])  # seen again, nothing there
    v2.update(obs2, [])
    assert v2.channel("bed").max() < 0.55
    assert v2.instances("bed") == []


def test_labels_not_asked_for_do_not_fade():
    world = _room(CHAIR)
    obs, ids = _obs(world, Pose(0, 0, 0))
    v = VSSM(center_xy=(0, 0))
    v.update(obs, [Detection("chair", 0.8, ids == 0)], labels=["chair"])
    v.update(obs, [], labels=["tv"])  # the detector was not asked about chairs
    assert v.channel("chair").max() == pytest.approx(0.8)
    assert v.labels == ["chair", "tv"]
    v.update(obs, [], labels=["chair"])
    assert v.channel("chair").max() < 0.55


def test_channel_added_at_step_50_works_like_one_from_step_0():
    world = BoxWorld(-1.0, 6.0, -3.0, 3.0, boxes=[Box(3.0, 3.5, 1.0, 1.5, 0, 0.9, "chair")])
    env = BoxWorldEnv(world, Pose(0.0, 0.0, 0.0), K)
    obs, _ = env.reset()
    a = VSSM(center_xy=(0, 0))
    b = VSSM(center_xy=(0, 0))
    a.add_channel("chair")  # present from step 0
    rng = np.random.default_rng(0)
    for t in range(60):
        sem = obs.semantic
        dets = []
        if t >= 50:
            dets = [Detection("chair", 0.9, sem.instance_ids == 0)]
        a.update(obs, dets, labels=["chair"])
        b.update(obs, dets, labels=["chair"] if t >= 50 else [])
        if t == 49:
            assert "chair" not in b.labels
        act = [Action.TURN_LEFT, Action.MOVE_FORWARD][int(rng.integers(2))]
        obs, *_ = env.step(act if t < 50 else Action.TURN_LEFT)
    assert np.array_equal(a.channel("chair"), b.channel("chair"))
    assert np.array_equal(a.occupied, b.occupied) and np.array_equal(a.explored, b.explored)
    ia, ib = a.instances("chair"), b.instances("chair")
    assert len(ia) == len(ib) >= 1
    assert ia[0].center_xy == ib[0].center_xy


def test_label_text_is_the_key_and_bad_masks_are_rejected():
    world = _room(CHAIR)
    obs, ids = _obs(world, Pose(0, 0, 0))
    v = VSSM()
    v.update(obs, [Detection("Red  Chair", 0.7, ids == 0)])
    assert v.labels == ["red chair"] and v.has_channel("red chair")
    assert v.channel("red chair").dtype == np.float32
    assert v.instances("chair") == []
    with pytest.raises(KeyError, match="no channel 'sofa'"):
        v.channel("sofa")
    with pytest.raises(ValueError, match="mask for 'chair' has shape"):
        v.update(obs, [Detection("chair", 0.7, np.ones((10, 10), bool))])
    with pytest.raises(ValueError, match="label must not be empty"):
        v.add_channel("  ")


def test_collision_blocked_cells_and_local_window():
    v = VSSM(center_xy=(0, 0))
    n = v.mark_blocked(np.array([1.02, 1.03]), np.array([0.02, 0.02]))
    assert n == 1 and v.obstacles[v.grid.point_to_cell(1.02, 0.02)]
    rs, cs = v.local_window((0.0, 0.0))
    assert (rs.stop - rs.start, cs.stop - cs.start) == (480, 480)
    rs, cs = v.local_window((23.0, 23.0))  # near the corner: clipped, still 480 cells
    assert rs.stop == v.grid.rows and rs.stop - rs.start == 480


def test_object_out_of_the_vertical_view_does_not_fade():
    clock = Box(4.9, 5.0, -0.2, 0.2, 1.7, 2.1, "clock")  # high on the wall x = 5
    world = _room(clock)
    v = VSSM(center_xy=(0, 0))
    far, ids = _obs(world, Pose(1.5, 0.0, 0.0))
    assert (ids == 0).sum() > 3
    v.update(far, [Detection("clock", 0.9, ids == 0)])
    assert v.instances("clock")
    near, ids = _obs(world, Pose(4.3, 0.0, 0.0))  # 0.6 m from the wall: clock above the view
    assert (ids == 0).sum() == 0
    for _ in range(3):
        v.update(near, [], labels=["clock"])
    assert v.instances("clock") and v.instances("clock")[0].score == pytest.approx(0.9)
    for _ in range(2):  # back where it was visible, and nothing detected: it fades
        v.update(far, [], labels=["clock"])
    assert v.instances("clock") == []


def test_last_frame_detections_and_the_side_an_object_was_seen_from():
    world = _room(CHAIR)
    v = VSSM(center_xy=(0, 0))
    obs, ids = _obs(world, Pose(0, 0, 0))
    v.update(obs, [Detection("chair", 0.8, ids == 0)])
    cells = v.cells_above("chair", 0.55)
    assert v.seen_in_last_frame("Chair", cells)
    r, c = v.grid.point_to_cell(0.0, 2.0)
    assert not v.seen_in_last_frame("chair", np.array([[r, c]]))  # not where it landed
    assert not v.seen_in_last_frame("table", cells)
    u = v.view_direction("chair", (2.25, 0.0), 1.0)
    assert u is not None and u[0] == pytest.approx(-1.0, abs=0.05)  # seen from -x
    assert v.view_direction("chair", (-0.5, 2.5), 0.5) is None  # no view of anything there
    obs, _ = _obs(world, Pose(0, 0, math.pi))  # looking away: nothing detected
    v.update(obs, [])
    assert not v.seen_in_last_frame("chair", cells)
    assert v.view_direction("chair", (2.25, 0.0), 1.0) is not None  # remembered


def test_labels_in_sight_stop_at_a_tall_wall():
    v = VSSM(center_xy=(0, 0))
    g = v.grid

    def paint(label, x0, x1, y0, y1):
        ch = v.add_channel(label)
        r0, c0 = g.point_to_cell(x0, y0)
        r1, c1 = g.point_to_cell(x1, y1)
        ch[r0 : r1 + 1, c0 : c1 + 1] = 0.9

    paint("sink", 0.0, 0.4, 0.0, 0.4)
    paint("toilet", 1.2, 1.6, 0.0, 0.4)  # same room
    paint("refrigerator", -1.6, -1.2, 0.0, 0.4)  # behind the wall at x = -0.6
    paint("stove", 4.0, 4.4, 0.0, 0.4)  # too far
    rw, cw = g.point_to_cell(-0.6, -2.0)
    rw2, _ = g.point_to_cell(-0.6, 2.0)
    v.tall[rw : rw2 + 1, cw] = True
    v.refresh()
    sink = v.instances("sink")[0]
    got = v.labels_in_sight(sink.cells, 2.5)
    assert set(got) == {"sink", "toilet"}
    v.tall[:] = False
    assert set(v.labels_in_sight(sink.cells, 2.5)) == {"sink", "toilet", "refrigerator"}
    with pytest.raises(ValueError, match="radius_m"):
        v.labels_in_sight(sink.cells, float("nan"))
