"""Target verification: evidence fusion over views, negative evidence, rejection, re-check."""

import dataclasses
import math

import numpy as np
import pytest

from openfmnav.config import AgentConfig, ConfigError, load_config
from openfmnav.foundation.lookalikes import LOOKALIKE_GROUPS, lookalikes
from openfmnav.language.vocabulary import load_vocabulary
from openfmnav.mapping.projection import pixels_to_world
from openfmnav.types import CameraIntrinsics, Detection, Observation, Pose
from openfmnav.verification.verifier import (
    TargetVerifier,
    make_verifier,
    place_detection,
    verification_enabled,
    world_to_pixel,
)

K = CameraIntrinsics(160, 120, 79.0)
OBJ = (2.0, 0.0, 0.5)  # a chair-sized object 2 m in front of the camera at the origin


def frame(yaw=0.0, x=0.0, y=0.0, occluder_m=None):
    """An observation facing ``yaw``; the object's pixels read its depth, the rest 4.5 m (or
    ``occluder_m`` everywhere: a surface in front of the object)."""
    depth = np.full((K.height_px, K.width_px), 4.5, np.float32)
    pose = Pose(x, y, yaw)
    o = Observation(np.zeros((120, 160, 3), np.uint8), depth, pose, 0.0, K)
    mask = np.zeros(depth.shape, bool)
    pix = world_to_pixel(*OBJ, o)
    if pix is not None:
        u, v, zc = pix
        if 0 <= u < K.width_px and 0 <= v < K.height_px:
            r, c = int(v), int(u)
            mask[max(0, r - 10) : r + 10, max(0, c - 10) : c + 10] = True
            depth[mask] = zc
    if occluder_m is not None:
        depth[:] = occluder_m
    return o, mask


def det(mask, label="chair", score=0.9):
    return Detection(label, score, mask)


def verifier(**kw):
    return TargetVerifier(AgentConfig(**kw), lookalikes)


def test_world_to_pixel_inverts_pixels_to_world():
    o, _ = frame(yaw=0.4, x=0.3, y=-0.2)
    o = dataclasses.replace(o, tilt_rad=-0.3)
    x, y, z = pixels_to_world(
        np.array([70.0]), np.array([30.0]), np.array([2.5]), K, o.pose, o.tilt_rad, 0.88
    )
    u, v, zc = world_to_pixel(float(x[0]), float(y[0]), float(z[0]), o)
    assert u == pytest.approx(30.0) and v == pytest.approx(70.0) and zc == pytest.approx(2.5)


def test_confirmations_raise_the_evidence_until_confirmed():
    v = verifier()
    v.reset(["chair"])
    llrs = []
    for t in range(5):
        o, m = frame()
        v.update(o, [det(m)], t)
        llrs.append(v.candidates[0].llr)
    assert len(v.candidates) == 1
    assert all(b > a for a, b in zip(llrs, llrs[1:], strict=False) if a < 2.2)
    assert v.candidates[0].status == "confirmed" and v.candidates[0].hits == 5
    cx, cy = v.candidates[0].xy
    assert math.hypot(cx - OBJ[0], cy - OBJ[1]) < 0.2
    assert v.events and v.events[-1]["to"] == "confirmed"


def test_negative_evidence_lowers_and_rejection_is_remembered():
    v = verifier()
    v.reset(["chair"])
    o, m = frame()
    v.update(o, [det(m)], 0)
    first = v.candidates[0].llr
    v.update(o, [], 1)  # in view, in range, not hidden, not detected
    assert v.candidates[0].llr < first and v.candidates[0].misses == 1
    for t in range(2, 6):
        v.update(o, [], t)
    assert v.candidates[0].status == "rejected"
    assert v.is_rejected("chair", OBJ[:2])
    assert not v.is_rejected("chair", (OBJ[0], OBJ[1] + 3.0))
    assert v.record()["events"][-1]["why"] == "not_detected_in_view"
    # One more detection does not bring it back (remembered, not retried every step).
    v.update(o, [det(m)], 6)
    assert v.is_rejected("chair", OBJ[:2])
    verdict = v.check_stop("chair", OBJ[:2], 6)
    assert verdict.kind == "reject"


def test_no_negative_evidence_out_of_view_or_behind_something():
    v = verifier()
    v.reset(["chair"])
    o, m = frame()
    v.update(o, [det(m)], 0)
    llr = v.candidates[0].llr
    turned, _ = frame(yaw=math.pi)  # facing away
    v.update(turned, [], 1)
    hidden, _ = frame(occluder_m=1.0)  # a wall 1 m in front
    v.update(hidden, [], 2)
    far, _ = frame(x=-3.0)  # 5 m away: beyond verify_view_m
    v.update(far, [], 3)
    assert v.candidates[0].llr == llr and v.candidates[0].misses == 0


def test_a_lookalike_at_the_same_place_demands_more_evidence():
    o, m = frame()
    plain, alike, mostly = verifier(), verifier(), verifier()
    for v in (plain, alike, mostly):
        v.reset(["couch"])
    assert "armchair" in alike.extra_labels() and "couch" not in alike.extra_labels()
    for t in range(6):
        plain.update(o, [det(m, "couch")], t)
        # A true couch taken for an armchair now and then: mostly seen as a couch.
        alike.update(o, [det(m, "couch")] + ([det(m, "armchair")] if t < 2 else []), t)
        mostly.update(o, [det(m, "couch"), det(m, "armchair")], t)
    # A view with both labels at one place is no evidence either way.
    assert alike.candidates[0].llr == pytest.approx(plain.candidates[0].llr - 2 * alike.hit_llr)
    assert mostly.candidates[0].llr == pytest.approx(0.0)
    assert plain.candidates[0].status == "confirmed"
    assert alike.candidates[0].status == "confirmed"
    assert alike.candidates[0].lookalikes_seen == {"armchair"}
    assert mostly.candidates[0].status == "candidate"
    # Seen as an armchair in more views than as a couch: needs verify_lookalike_weight more.
    mostly.update(o, [det(m, "armchair")], 6)
    c = mostly.candidates[0]
    assert c.lookalike_only == 1 and c.lookalike_views > c.hits
    cfg = mostly.config
    assert mostly.accept_llr(c) == cfg.verify_accept_llr + cfg.verify_lookalike_weight
    assert alike.accept_llr(alike.candidates[0]) == cfg.verify_accept_llr
    # An armchair seen as "couch" in half of the views and as "armchair" in all: rejected.
    w = verifier()
    w.reset(["couch"])
    for t in range(12):
        w.update(o, [det(m, "couch"), det(m, "armchair")] if t % 2 else [det(m, "armchair")], t)
    assert w.candidates[0].status == "rejected"


def test_a_lookalike_beside_the_candidate_is_not_at_its_place():
    o, m = frame()
    v = verifier()
    v.reset(["couch"])
    v.update(o, [det(m, "couch")], 0)
    # The same mask moved 0.8 m sideways in the picture: a neighbouring armchair.
    side, _ = frame()
    shifted = np.roll(m, 32, axis=1)
    side.depth_m[shifted] = side.depth_m[m].max()
    v.update(side, [det(m, "couch"), det(shifted, "armchair")], 1)
    assert v.candidates[0].lookalike_views == 0


def test_many_detections_and_few_misses_confirm_whatever_the_lookalikes():
    o, m = frame()
    v = verifier()
    v.reset(["couch"])
    views = [[det(m, "couch")]] + [[det(m, "armchair")]] * 2 + [[]] + [[det(m, "couch")]] * 7
    for t, d in enumerate(views):
        v.update(o, d, t)
    c = v.candidates[0]
    assert (c.hits, c.misses, c.lookalike_only) == (8, 3, 2)
    assert c.status == "confirmed" and not v.is_rejected("couch", OBJ[:2])
    # The same views without the dominance rule: rejected early, not revived.
    strict = verifier(verify_confirm_hits=1000)
    strict.reset(["couch"])
    for t, d in enumerate(views):
        strict.update(o, d, t)
    assert strict.candidates[0].status == "rejected"


def test_another_goal_label_at_the_same_place_is_lookalike_evidence():
    # Both proposed: a couch detected as "couch" in every view, as "bed" in three.
    o, m = frame()
    v = verifier()
    v.reset(["couch", "bed"])
    assert "couch" not in v.extra_labels()  # asked for as a goal, not as a look-alike
    for t in range(8):
        v.update(o, [det(m, "couch")] + ([det(m, "bed")] if t in (0, 2, 4) else []), t)
    couch = v.candidate_at("couch", OBJ[:2])
    bed = v.candidate_at("bed", OBJ[:2])
    assert couch is not None and bed is not None
    assert couch.status == "confirmed" and couch.goal_only == 7
    assert bed.status == "rejected" and bed.lookalike_only == 5


def test_an_object_seen_once_is_weak():
    o, m = frame()
    v = verifier()
    v.reset(["chair"])
    v.update(o, [det(m)], 0)
    assert v.weak("chair", OBJ[:2])
    v.update(o, [det(m)], 1)
    assert not v.weak("chair", OBJ[:2])
    # A map object 1 m from the candidate (centred on its cells): the candidate speaks for it.
    assert not v.weak("chair", (OBJ[0] + 1.0, OBJ[1]))
    # No candidate anywhere near: no evidence, so weak (not driven to while frontiers remain),
    # and a STOP there is rejected at once and remembered, not looked at forever.
    far = (OBJ[0] + 3.0, OBJ[1])
    assert v.weak("chair", far)
    verdict = v.check_stop("chair", far, 2)
    assert verdict.kind == "reject" and verdict.reason == "no_candidate"
    assert v.is_rejected("chair", far) and not v.is_rejected("chair", OBJ[:2])


def test_a_detection_overlapping_two_candidates_is_no_miss_for_either():
    v = verifier()
    v.reset(["couch"])
    o, m = frame()
    v.update(o, [det(m, "couch")], 0)
    v.candidates.append(dataclasses.replace(v.candidates[0], id=1, xy=(2.3, 0.1)))
    v.update(o, [det(m, "couch")], 1)
    assert [c.misses for c in v.candidates] == [0, 0]


def test_close_range_recheck_before_stop():
    v = verifier(verify_max_rechecks=2)
    v.reset(["chair"])
    o, m = frame(x=1.0)  # 1 m away: close views count 1.5 times
    v.update(o, [det(m)], 0)
    assert v.check_stop("chair", OBJ[:2], 0).kind == "look"  # seen once: not confirmed yet
    v.update(o, [det(m)], 1)
    v.update(o, [det(m)], 2)  # three close views: 3 x 1.5 x log(0.7 / 0.35) > 2.2
    assert v.candidates[0].status == "confirmed"
    assert v.check_stop("chair", OBJ[:2], 2).kind == "stop"
    # Detected one view ago (the close-range detector misses now and then): still a stop.
    v.update(o, [], 3)
    assert v.check_stop("chair", OBJ[:2], 3).kind == "stop"
    # Confirmed but not detected in the last two views: look again rather than stop.
    v.update(o, [], 4)
    assert v.check_stop("chair", OBJ[:2], 4).kind == "look"


def test_undecided_after_the_rechecks_is_rejected():
    v = verifier(verify_max_rechecks=1)
    v.reset(["chair"])
    o, m = frame()
    v.update(o, [det(m)], 0)
    v.update(o, [], 1)  # llr now negative, not yet at the reject bound
    assert v.candidates[0].status == "candidate"
    assert v.check_stop("chair", OBJ[:2], 1).kind == "look"
    verdict = v.check_stop("chair", OBJ[:2], 2)
    assert verdict.kind == "reject" and verdict.reason == "rechecks_done_undecided"
    assert v.is_rejected("chair", OBJ[:2])


def test_after_the_rechecks_weak_positive_evidence_is_not_enough():
    v = verifier(verify_max_rechecks=1)
    v.reset(["chair"])
    o, m = frame()
    v.update(o, [det(m)], 0)  # one hit at 2 m: +0.69, below half the accept bound (1.1)
    assert 0.0 < v.candidates[0].llr < 0.5 * v.config.verify_accept_llr
    assert v.check_stop("chair", OBJ[:2], 5).kind == "look"
    assert v.check_stop("chair", OBJ[:2], 6).kind == "reject"
    w = verifier(verify_max_rechecks=1)
    w.reset(["chair"])
    w.update(o, [det(m)], 0)
    w.update(o, [det(m)], 1)  # +1.39: halfway there
    assert w.check_stop("chair", OBJ[:2], 5).kind == "look"
    assert w.check_stop("chair", OBJ[:2], 6).kind == "stop"


def test_lookalikes_come_from_the_vocabulary_table():
    names = set(load_vocabulary().names)
    assert all(n in names for g in LOOKALIKE_GROUPS for n in g)
    assert lookalikes("sofa")[:1] == ["armchair"]  # synonyms are made canonical
    assert "couch" not in lookalikes("couch")
    assert lookalikes("unicorn") == [] and lookalikes("globe", limit=0) == []
    assert len(lookalikes("chair", limit=2)) == 2


def test_config_keys_are_validated():
    cfg = load_config({"agent": {"verification": True, "verify_accept_llr": 3.0}})
    assert cfg.agent.verification is True and cfg.agent.verify_accept_llr == 3.0
    with pytest.raises(ConfigError, match="agent.verification"):
        load_config({"agent": {"verification": "yes"}})
    with pytest.raises(ConfigError, match="agent.verify_target_rate"):
        load_config({"agent": {"verify_target_rate": 1.5}})
    with pytest.raises(ConfigError, match="verify_reject_llr"):
        load_config({"agent": {"verify_reject_llr": 1.0}})
    with pytest.raises(ValueError, match="verify_target_rate"):
        make_verifier(AgentConfig(verify_target_rate=0.4, verify_lookalike_rate=0.5))


def test_verification_default_per_agent_and_ablation():
    cfg = AgentConfig()
    assert verification_enabled(cfg, "openfmnav")
    assert not verification_enabled(cfg, "fbe")
    assert not verification_enabled(cfg, "openfmnav", ("verification",))
    on = AgentConfig(verification=True)
    assert verification_enabled(on, "fbe")
    assert not verification_enabled(AgentConfig(verification=False), "openfmnav")


# ------------------------------------------------------------------ agent level (closed loop)


class Confuser:
    """Detector that sees ``stool`` as ``chair`` in every other frame at a true-positive score
    (a persistent look-alike confusion), and the real chair as ``chair``."""

    def __init__(self):
        self.frames = 0

    def detect(self, observation, labels):
        self.frames += 1
        sem = observation.semantic
        out = []
        for i, lab in sem.objects.items():
            m = sem.instance_ids == i
            if m.sum() < 4:
                continue
            if lab.category in labels:
                out.append(Detection(lab.category, 0.9, m))
            if lab.category == "stool" and "chair" in labels and self.frames % 2 == 0:
                out.append(Detection("chair", 0.9, m))
        return out


def _world():
    from openfmnav.envs.boxworld import Box, BoxWorld

    boxes = [
        Box(3.9, 4.1, 0.0, 2.5),  # wall x = 4 with a door at y 2.5-3.5
        Box(3.9, 4.1, 3.5, 6.0),
        Box(6.5, 7.0, 4.5, 5.0, 0.0, 0.8, "chair"),
        Box(2.5, 2.9, 1.0, 1.4, 0.0, 0.6, "stool"),  # the look-alike, near the start
    ]
    return BoxWorld(0.0, 8.0, 0.0, 6.0, boxes=boxes)


@pytest.mark.parametrize("verify", [False, True])
def test_fbe_with_verification_rejects_a_persistent_false_positive(verify):
    from openfmnav.agent.baselines import FBEAgent
    from openfmnav.config import Config
    from openfmnav.envs.boxworld import BoxWorldEnv
    from openfmnav.types import Action

    cfg = Config(agent=AgentConfig(verification=verify))
    env = BoxWorldEnv(_world(), Pose(1.0, 1.0, 0.0))
    agent = FBEAgent(Confuser(), cfg)
    obs, _ = env.reset()
    agent.reset("find a chair", target_categories=["chair"])
    last = None
    for _ in range(400):
        action, last = agent.act(obs)
        obs, _, term, trunc, _ = env.step(action)
        if term or trunc or action is Action.STOP:
            break
    assert last is not None and last.action is Action.STOP
    if not verify:
        # Without verification it stops at the stool (the look-alike seen as a chair).
        assert env.distance_to_box(3) < 1.0 and env.distance_to_box(2) > 2.0
        assert agent.episode_record()["verification"] is None
        return
    assert env.distance_to_box(2) < 1.0  # at the real chair
    rec = agent.episode_record()["verification"]
    rejected = [c for c in rec["candidates"] if c["status"] == "rejected"]
    assert rejected and math.hypot(rejected[0]["xy"][0] - 2.7, rejected[0]["xy"][1] - 1.2) < 0.6
    assert any(e["to"] == "rejected" for e in rec["events"])
    assert any(c["status"] == "confirmed" for c in rec["candidates"])


def test_openfmnav_agent_rejects_the_lookalike_and_stops_at_the_chair():
    from types import SimpleNamespace

    from openfmnav.agent import OpenFMNavAgent
    from openfmnav.config import Config
    from openfmnav.envs.boxworld import BoxWorldEnv
    from openfmnav.factory import make_nav_parts
    from openfmnav.foundation.build import Roles
    from openfmnav.foundation.roles import Discovery, Proposal, Scores
    from openfmnav.types import Action, TargetObject

    roles = Roles(
        proposer=SimpleNamespace(propose=lambda text: Proposal((TargetObject("chair"),))),
        discoverer=SimpleNamespace(discover=lambda *a: Discovery()),
        perceiver=Confuser(),
        reasoner=SimpleNamespace(score=lambda g, t, d: Scores(tuple(0.5 for _ in d))),
    )

    def run(verification):
        cfg = Config(
            agent=AgentConfig(
                discover_frequency=0.0, prior_objects=("chair",), verification=verification
            )
        )
        agent = OpenFMNavAgent(roles, cfg.agent, nav=make_nav_parts(cfg))
        env = BoxWorldEnv(_world(), Pose(1.0, 1.0, 0.0))
        obs, _ = env.reset()
        agent.reset("find a chair")
        action = None
        for _ in range(400):
            action, _info = agent.act(obs)
            obs, _, term, trunc, _ = env.step(action)
            if term or trunc or action is Action.STOP:
                break
        return agent, env, action

    agent, env, action = run(False)  # Algorithm 1: stops at the stool seen as a chair
    assert action is Action.STOP and env.distance_to_box(3) < 1.0
    agent, env, action = run(None)  # default: verification on
    assert action is Action.STOP and env.distance_to_box(2) < 1.0
    rec = agent.episode_record()
    assert rec["verification"]["rejected"] >= 1
    assert any(g["reason"] == "object_rejected" for g in rec["goal_changes"])
    assert "stool" in agent.verifier.extra_labels()


def test_several_lookalikes_each_seen_now_and_then_do_not_outvote_the_goal():
    # A true bed seen as "bed" in every view and, in turn, as a couch, a bench or a crib (each
    # in a third of the views): look-alike views pooled outnumber nothing per label.
    o, m = frame()
    v = verifier()
    v.reset(["bed"])
    rivals = ["couch", "bench", "crib"]
    for t in range(9):
        v.update(o, [det(m, "bed"), det(m, rivals[t % 3])], t)
    c = v.candidates[0]
    assert c.lookalike_views == 9 and v.top_alike(c) == 3
    assert c.status == "confirmed"
    # One look-alike label in every view as well: a doubtful object, not confirmed.
    w = verifier()
    w.reset(["bed"])
    for t in range(9):
        w.update(o, [det(m, "bed"), det(m, "couch")], t)
    assert w.candidates[0].status != "confirmed"


def test_a_rejected_fragment_does_not_hide_a_confirmed_candidate_at_the_same_object():
    o, m = frame()
    v = verifier()
    v.reset(["couch"])
    for t in range(6):
        v.update(o, [det(m, "couch")], t)
    good = v.candidates[0]
    assert good.status == "confirmed"
    # A second candidate of the same label 0.3 m away (another side of one large couch),
    # rejected; asked about a point nearer the rejected one, the confirmed one answers.
    bad = dataclasses.replace(good, id=1, xy=(good.xy[0], good.xy[1] + 0.3), status="rejected")
    v.candidates.append(bad)
    near_bad = (good.xy[0], good.xy[1] + 0.25)
    assert v.candidate_at("couch", near_bad) is good
    assert not v.is_rejected("couch", near_bad)
    good.status = "rejected"
    assert v.is_rejected("couch", near_bad)


def test_a_lookalike_seen_almost_as_often_as_the_goal_is_a_rival():
    # A bed taken for a couch: "couch" in every view, "bed" in 8 of 10 (a look-alike is seen
    # under its own label about as often as under the goal's).
    o, m = frame()
    views = [[det(m, "couch")] + ([det(m, "bed")] if t % 5 else []) for t in range(10)]
    v = verifier()
    v.reset(["couch"])
    lax = verifier(verify_rival_ratio=1.0)
    lax.reset(["couch"])
    for t, d in enumerate(views):
        v.update(o, d, t)
        lax.update(o, d, t)
    assert v.rivalled(v.candidates[0]) and v.candidates[0].status != "confirmed"
    assert not lax.rivalled(lax.candidates[0]) and lax.candidates[0].status == "confirmed"


def test_a_lookalike_on_another_box_beside_a_goal_detection_is_no_confusion():
    # A dryer beside the washing machine: near enough to share the place, but its own box.
    o, m = frame()
    shifted = np.roll(m, 21, axis=1)
    o.depth_m[shifted] = o.depth_m[m].max()
    v = verifier()
    v.reset(["couch"])
    v.update(o, [det(m, "couch")], 0)
    p = place_detection(det(shifted, "armchair"), o)
    assert p is not None and v._same_place(v.candidates[0], p)
    for t in range(1, 4):
        v.update(o, [det(m, "couch"), det(shifted, "armchair")], t)
    assert v.candidates[0].lookalike_views == 0
    # The same look-alike on the goal's own box is counted.
    v.update(o, [det(m, "couch"), det(m, "armchair")], 4)
    assert v.candidates[0].lookalike_views == 1


def test_a_map_instance_off_its_rejected_candidate_is_rejected_too():
    # A large rejected object: the map's instance is centred 0.9 m from the candidate (beyond
    # the covering radius, within the reach of goal_candidate, which the STOP re-check asks).
    o, m = frame()
    v = verifier()
    v.reset(["tv"])
    v.update(o, [det(m, "tv")], 0)
    c = v.candidates[0]
    c.status = "rejected"
    off = (c.xy[0], c.xy[1] + 0.9)
    assert v.candidate_at("tv", off) is None and v.goal_candidate("tv", off) is c
    assert v.is_rejected("tv", off)
    assert not v.is_confirmed("tv", off)
    far = (c.xy[0], c.xy[1] + 3.0)
    assert not v.is_rejected("tv", far)


def test_after_the_rechecks_a_rival_outnumbered_by_the_goal_label_allows_the_stop():
    # A true chair that the detector also takes for an armchair in most views (sim-val-v2-0020
    # at realistic: "chair" in 54 views, "armchair" in 44 at its place, rejected): the chair
    # alone in 4 views, both labels in 12, the armchair alone in one, the chair alone in
    # ``last`` more. The armchair is a rival (13 >= 0.75 x 17), the shared credit is taken back,
    # but the chair label explains ``last + 3`` views more than the armchair does.
    o, m = frame()

    def run(last):
        v = verifier(verify_max_rechecks=0)
        v.reset(["chair"])
        views = (
            [[det(m, "chair")]] * 4
            + [[det(m, "chair"), det(m, "armchair")]] * 12
            + [[det(m, "armchair")]]
            + [[det(m, "chair")]] * last
        )
        for t, d in enumerate(views):
            v.update(o, d, t)
        return v, v.check_stop("chair", OBJ[:2], len(views))

    v, verdict = run(1)
    c = v.candidates[0]
    assert v.rivalled(c) and c.status == "candidate"
    assert v.rival_margin(c) == 17 - 13 == v.config.verify_rival_margin
    assert verdict.kind == "stop" and verdict.reason == "rechecks_done_margin"
    # One view fewer of the chair alone: the margin is short, the candidate is rejected.
    v, verdict = run(0)
    assert v.rival_margin(v.candidates[0]) == 3 and verdict.kind == "reject"
