"""Statistical checks of the oracle's detector error profiles (docs/perception.md).

Synthetic frames: each instance fills a box with a known depth, so the distance and the mask
size of every instance are known. Rates are measured over many frames with seeded generators;
tolerances are several binomial standard deviations wide.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from openfmnav.config import ConfigError, RoleConfig, config_from_dict, with_overrides
from openfmnav.envs.sim.catalog import CATEGORIES
from openfmnav.foundation.backends.oracle import (
    ATTRIBUTE_MISMATCH_SCORE,
    FALSE_POSITIVE_SCORES,
    MATCH_SCORE,
    OraclePerceiver,
    attributes_match,
    visible_instances,
)
from openfmnav.foundation.profiles import (
    LOOKALIKE_GROUPS,
    PROFILE_TABLE,
    lookalikes,
    resolve_detector,
    resolve_sim,
)
from openfmnav.language.vocabulary import load_vocabulary, parse_label
from openfmnav.types import (
    CameraIntrinsics,
    Detection,
    ObjectLabel,
    Observation,
    Pose,
    SemanticFrame,
)

H, W = 120, 160


def frame(
    boxes: dict[int, tuple[ObjectLabel, tuple[int, int, int, int], float]],
) -> Observation:
    """Instance id -> (label, (r0, c0, r1, c1), depth m); background at 2 m."""
    ids = np.full((H, W), -1, dtype=np.int32)
    depth = np.full((H, W), 2.0, dtype=np.float32)
    for inst, (_lab, (r0, c0, r1, c1), d) in boxes.items():
        ids[r0:r1, c0:c1] = inst
        depth[r0:r1, c0:c1] = d
    sem = SemanticFrame(instance_ids=ids, objects={i: lab for i, (lab, _, _) in boxes.items()})
    return Observation(
        rgb=np.zeros((H, W, 3), np.uint8),
        depth_m=depth,
        pose=Pose(0.0, 0.0, 0.0),
        tilt_rad=0.0,
        intrinsics=CameraIntrinsics(W, H, 79.0),
        semantic=sem,
    )


def perceiver(profile: str = "realistic", seed: int = 0, **kw) -> OraclePerceiver:
    return OraclePerceiver(RoleConfig(backend="oracle", profile=profile, seed=seed, **kw))


def detections_of(dets: list[Detection], obs: Observation, inst: int) -> list[Detection]:
    """Detections whose mask covers instance ``inst`` (bleed may add background pixels)."""
    ids = obs.semantic.instance_ids
    return [d for d in dets if (d.mask & (ids == inst)).sum() == (ids == inst).sum()]


CHAIR = ObjectLabel("chair", {"color": "red"})
BIG = (10, 10, 60, 60)  # 2500 px, above the small-mask size of realistic (1500)


# -- misses ------------------------------------------------------------------------------------


@pytest.mark.parametrize(("distance_m", "expected"), [(1.0, 0.15), (3.0, 0.325), (5.0, 0.5)])
def test_realistic_misses_grow_with_distance(distance_m, expected) -> None:
    obs = frame({1: (CHAIR, BIG, distance_m)})
    p = perceiver(false_positive_rate=0.0)
    n = 3000
    missed = sum(not detections_of(p.detect(obs, ["chair"]), obs, 1) for _ in range(n))
    rate = missed / n
    assert rate == pytest.approx(expected, abs=4 * np.sqrt(expected * (1 - expected) / n))
    if distance_m == 1.0:
        assert rate >= 0.13  # the brief: at least 0.15 at 1 m (within sampling error)
    if distance_m == 5.0:
        assert rate >= 0.47  # at least 0.5 at 5 m


def test_small_masks_are_missed_more_and_out_of_range_counts_as_far() -> None:
    small = frame({1: (CHAIR, (10, 10, 18, 18), 1.0)})  # 64 px at 1 m
    p = perceiver(false_positive_rate=0.0)
    n = 2000
    small_miss = sum(not p.detect(small, ["chair"]) for _ in range(n)) / n
    e = PROFILE_TABLE["realistic"]
    want = e.miss_probability(1.0, 64, 50)
    assert want > 0.15 + 0.3
    assert small_miss == pytest.approx(want, abs=0.05)
    # No valid depth on the mask (beyond the sensor's range) is as far as far_m.
    far = frame({1: (CHAIR, BIG, 0.0)})
    far_miss = sum(not p.detect(far, ["chair"]) for _ in range(n)) / n
    assert far_miss == pytest.approx(e.miss_probability(e.far_m, 2500, 50), abs=0.05)
    assert far_miss > 0.5


def test_hard_is_harsher_on_every_axis() -> None:
    r, h = PROFILE_TABLE["realistic"], PROFILE_TABLE["hard"]
    assert h.miss_at_1m > r.miss_at_1m and h.miss_at_5m > r.miss_at_5m
    assert h.small_mask_px > r.small_mask_px and h.small_mask_miss > r.small_mask_miss
    assert h.lookalike_rate > r.lookalike_rate
    assert h.confusion_frame_rate > r.confusion_frame_rate
    assert h.false_positive_rate > r.false_positive_rate
    assert h.tp_score_mean - h.fp_score_mean < r.tp_score_mean - r.fp_score_mean
    assert h.color_misread_rate > r.color_misread_rate
    assert h.bleed_rate > r.bleed_rate and h.bleed_px > r.bleed_px
    assert h.depth_noise_m > r.depth_noise_m and h.pose_drift_m_per_m > r.pose_drift_m_per_m


# -- persistent look-alike confusions -----------------------------------------------------------


def couch_scene(n: int = 24) -> Observation:
    boxes = {}
    for i in range(n):
        r, c = divmod(i, 6)
        boxes[100 + i] = (
            ObjectLabel("couch", {"color": "gray"}),
            (r * 25, c * 25, r * 25 + 20, c * 25 + 20),
            1.5,
        )
    return frame(boxes)


def test_a_confusing_lookalike_comes_back_in_most_frames_at_true_positive_scores() -> None:
    obs = couch_scene()
    insts = [i for i, _ in visible_instances(obs.semantic, 50)]
    assert "couch" in lookalikes("bed")
    confusing_share = []
    per_instance_rate: dict[tuple[int, int], float] = {}
    scores: list[float] = []
    for seed in range(10):
        p = perceiver(seed=seed, false_positive_rate=0.0)
        conf = {i for i in insts if p.is_confusing(i, "bed")}
        confusing_share.append(len(conf) / len(insts))
        hits = dict.fromkeys(insts, 0)
        frames = 60
        for _ in range(frames):
            for d in p.detect(obs, ["bed"]):
                (inst,) = {int(v) for v in obs.semantic.instance_ids[d.mask] if v >= 0}
                hits[inst] += 1
                scores.append(d.score)
        for i in insts:
            per_instance_rate[(seed, i)] = hits[i] / frames
            if i not in conf:
                assert hits[i] == 0  # only confusing instances come back (no random FPs here)
        # The same instance stays confusing for the episode: reset with the same seed agrees.
        p.reset(seed)
        assert conf == {i for i in insts if p.is_confusing(i, "bed")}
    share = float(np.mean(confusing_share))
    assert share >= 0.3 and share == pytest.approx(0.35, abs=0.08)
    rates = [r for r in per_instance_rate.values() if r > 0]
    assert np.mean(rates) >= 0.5
    assert np.mean(rates) == pytest.approx(0.6, abs=0.05)
    # Scores of confusions are drawn like true positives: mean ~0.72, sd ~0.12.
    assert np.mean(scores) == pytest.approx(0.72, abs=0.02)
    assert np.std(scores) == pytest.approx(0.12, abs=0.02)
    # Other seeds confuse other instances.
    sets = {
        frozenset(i for i in insts if perceiver(seed=s).is_confusing(i, "bed")) for s in range(5)
    }
    assert len(sets) > 1


def test_lookalike_table_covers_the_catalog_and_is_symmetric() -> None:
    vocab = load_vocabulary()
    known = set(CATEGORIES) | {vocab.canonical(c) for c in CATEGORIES} | {"stool", "ottoman"}
    for group in LOOKALIKE_GROUPS:
        for c in group:
            assert c in known, c
            assert vocab.canonical(c) == c
    for c in CATEGORIES:
        for other in lookalikes(c):
            assert c in lookalikes(other)
    assert {"armchair", "bed", "bench"} <= lookalikes("couch")
    assert {"computer", "painting", "mirror"} <= lookalikes("tv")
    assert {"dryer", "dishwasher"} <= lookalikes("washing machine")
    covered = {c for g in LOOKALIKE_GROUPS for c in g}
    assert len(covered & set(CATEGORIES)) >= 45  # most simulator categories have look-alikes


# -- random false positives and score overlap ---------------------------------------------------


def test_random_false_positives_and_overlapping_score_distributions() -> None:
    # toilet has no look-alike: every detection of "toilet" here is a random false positive.
    obs = frame(
        {
            1: (CHAIR, BIG, 1.0),
            2: (ObjectLabel("tv"), (70, 70, 110, 150), 2.0),
        }
    )
    assert not lookalikes("toilet")
    p = perceiver(seed=3)
    n = 6000
    fp_scores: list[float] = []
    tp_scores: list[float] = []
    fp_frames = 0
    for _ in range(n):
        dets = p.detect(obs, ["toilet", "chair"])
        fps = [d for d in dets if d.label == "toilet"]
        fp_frames += bool(fps)
        fp_scores += [d.score for d in fps]
        tp_scores += [d.score for d in detections_of(dets, obs, 1) if d.label == "chair"]
    rate = fp_frames / n
    assert rate >= 0.02 and rate == pytest.approx(0.03, abs=0.01)
    tp_mean, tp_sd = float(np.mean(tp_scores)), float(np.std(tp_scores))
    fp_mean, fp_sd = float(np.mean(fp_scores)), float(np.std(fp_scores))
    assert tp_mean <= 0.75 and tp_sd >= 0.1
    assert fp_mean >= 0.55 and fp_sd >= 0.09  # sd 0.1 before clipping, ~180 samples
    # No threshold separates them: at the agent's 0.55, many FPs pass and some TPs fail.
    assert np.mean(np.array(fp_scores) >= 0.55) > 0.5
    assert np.mean(np.array(tp_scores) < 0.55) > 0.05


def test_false_positive_without_other_objects_is_a_patch_of_wall_or_floor() -> None:
    obs = frame({})
    p = perceiver(seed=1, false_positive_rate=1.0)
    dets = p.detect(obs, ["toilet"])
    assert len(dets) == 1 and dets[0].mask.any()


# -- colour misreads and mask bleed -------------------------------------------------------------


def test_colours_are_misread_about_one_time_in_eight() -> None:
    red = ObjectLabel("chair", {"color": "red"})
    blue = ObjectLabel("chair", {"color": "blue"})
    obs = frame({1: (red, BIG, 1.0), 2: (blue, (10, 80, 60, 130), 1.0)})
    p = perceiver(seed=5, miss_rate=0.0, false_positive_rate=0.0)
    n = 3000
    red_wrong = blue_as_red = 0
    for _ in range(n):
        dets = p.detect(obs, ["red chair"])
        (red_det,) = detections_of(dets, obs, 1)
        (blue_det,) = detections_of(dets, obs, 2)
        red_wrong += red_det.score == ATTRIBUTE_MISMATCH_SCORE
        blue_as_red += blue_det.score != ATTRIBUTE_MISMATCH_SCORE
    assert red_wrong / n >= 0.1 and red_wrong / n == pytest.approx(0.12, abs=0.02)
    # A misread blue chair is read as one of the 11 other colours, red among them.
    assert 0 < blue_as_red / n == pytest.approx(0.12 / 11, abs=0.008)
    # A plain label does not care about colour: no misread can miss the chair.
    assert all(
        d.score != ATTRIBUTE_MISMATCH_SCORE for _ in range(200) for d in p.detect(obs, ["chair"])
    )


def test_masks_bleed_onto_the_background_only() -> None:
    red = ObjectLabel("chair", {"color": "red"})
    other = ObjectLabel("tv")
    # The TV touches the chair on its right: bleed must never cover it.
    obs = frame({1: (red, (30, 30, 70, 70), 1.0), 2: (other, (30, 70, 70, 110), 1.0)})
    ids = obs.semantic.instance_ids
    p = perceiver(seed=2, miss_rate=0.0, false_positive_rate=0.0)
    n = 2000
    bled = 0
    for _ in range(n):
        for d in p.detect(obs, ["chair"]):
            extra = d.mask & (ids != 1)
            assert not (extra & (ids == 2)).any()
            if extra.any():
                bled += 1
                rows = np.flatnonzero(d.mask.any(axis=1))
                assert rows[0] == 30 - 4 and rows[-1] == 69 + 4  # bleed_px = 4
    assert bled / n >= 0.1 and bled / n == pytest.approx(0.15, abs=0.03)


# -- perfect is the legacy oracle, seeds reproduce ----------------------------------------------


def legacy_detect(rng, cfg, vocab, obs, labels):
    """The oracle's detect() as it was before profiles (copied), for the bit-identity check."""
    miss, fpr, noise = cfg["miss_rate"], cfg["false_positive_rate"], cfg["score_noise"]

    def noisy(s):
        if noise > 0:
            s += float(rng.normal(0.0, noise))
        return float(np.clip(s, 0.0, 1.0))

    def box(mask):
        rows = np.flatnonzero(mask.any(axis=1))
        cols = np.flatnonzero(mask.any(axis=0))
        return (float(cols[0]), float(rows[0]), float(cols[-1] + 1), float(rows[-1] + 1))

    frame_ = obs.semantic
    ids = np.asarray(frame_.instance_ids)
    visible = visible_instances(frame_, 50)
    wanted = []
    for label in dict.fromkeys(labels):
        try:
            wanted.append((label, parse_label(label, vocab)))
        except ValueError:
            continue
    out = []
    for text, want in wanted:
        matched = set()
        for inst, _n in visible:
            have = frame_.objects[inst]
            if vocab.canonical(have.category) != want.category:
                continue
            matched.add(inst)
            score = MATCH_SCORE if attributes_match(want, have) else ATTRIBUTE_MISMATCH_SCORE
            if miss > 0 and rng.random() < miss:
                continue
            mask = ids == inst
            out.append(Detection(text, noisy(score), mask, box(mask)))
        if fpr > 0 and rng.random() < fpr:
            others = [i for i, _n in visible if i not in matched]
            if others:
                inst = int(others[int(rng.integers(len(others)))])
                mask = ids == inst
                lo, hi = FALSE_POSITIVE_SCORES
                out.append(Detection(text, noisy(float(rng.uniform(lo, hi))), mask, box(mask)))
    return out


@pytest.mark.parametrize(
    "knobs",
    [
        {"miss_rate": 0.0, "false_positive_rate": 0.0, "score_noise": 0.0},
        {"miss_rate": 0.2, "false_positive_rate": 0.05, "score_noise": 0.1},
    ],
)
def test_perfect_is_the_legacy_oracle_draw_for_draw(knobs) -> None:
    obs = frame(
        {
            1: (CHAIR, BIG, 1.0),
            2: (ObjectLabel("chair", {"color": "blue"}), (10, 80, 60, 130), 4.0),
            3: (ObjectLabel("couch", {"color": "gray"}), (70, 10, 110, 80), 2.0),
            4: (ObjectLabel("tv"), (70, 90, 110, 150), 3.0),
        }
    )
    labels = ["chair", "red chair", "bed", "sofa", "television", "toilet"]
    cfg = RoleConfig(backend="oracle", seed=7, **(knobs if knobs["miss_rate"] else {}))
    p = OraclePerceiver(cfg)
    p.reset(11)
    rng = np.random.default_rng(11)
    vocab = load_vocabulary()
    for _ in range(200):
        got = p.detect(obs, labels)
        want = legacy_detect(rng, knobs, vocab, obs, labels)
        assert [(d.label, d.score, d.box_xyxy) for d in got] == [
            (d.label, d.score, d.box_xyxy) for d in want
        ]
        assert all(np.array_equal(a.mask, b.mask) for a, b in zip(got, want, strict=True))


@pytest.mark.parametrize("profile", ["realistic", "hard"])
def test_seeds_reproduce_and_differ(profile) -> None:
    obs = couch_scene()
    labels = ["bed", "couch", "toilet", "gray couch"]

    def run(seed):
        p = perceiver(profile, seed=0)
        p.reset(seed)
        return [
            [(d.label, round(d.score, 12), int(d.mask.sum())) for d in p.detect(obs, labels)]
            for _ in range(30)
        ]

    assert run(4) == run(4)
    assert run(4) != run(5)


# -- configuration ------------------------------------------------------------------------------


def test_profile_config_validation_and_resolution() -> None:
    with pytest.raises(
        ConfigError, match=r"foundation\.percept\.profile.*'perfect', 'realistic', 'hard'"
    ):
        config_from_dict({"foundation": {"percept": {"profile": "noisy"}}})
    cfg = config_from_dict({})
    assert cfg.foundation.percept.profile == "perfect"
    assert resolve_detector(cfg.foundation.percept) == PROFILE_TABLE["perfect"]
    sim = resolve_sim(cfg)
    assert sim.depth_noise_m == 0.0 and sim.pose_drift_m_per_m == 0.0
    real = with_overrides(cfg, {"foundation.percept.profile": "realistic"})
    sim = resolve_sim(real)
    assert sim.depth_noise_m == PROFILE_TABLE["realistic"].depth_noise_m > 0
    assert sim.pose_drift_m_per_m == PROFILE_TABLE["realistic"].pose_drift_m_per_m > 0
    # An explicit sim value (0 included) wins over the profile; knobs override the detector.
    off = with_overrides(real, {"sim.depth_noise_m": 0.0})
    assert resolve_sim(off).depth_noise_m == 0.0
    knob = with_overrides(real, {"foundation.percept.false_positive_rate": 0.0})
    e = resolve_detector(knob.foundation.percept)
    assert e.false_positive_rate == 0.0 and e.miss_at_5m == PROFILE_TABLE["realistic"].miss_at_5m
    flat = resolve_detector(dataclasses.replace(knob.foundation.percept, miss_rate=0.1))
    assert flat.miss_at_1m == flat.miss_at_5m == 0.1
    # Switching the profile back and forth through the dotted overrides keeps sim values unset.
    back = with_overrides(real, {"foundation.percept.profile": "perfect"})
    assert resolve_sim(back).depth_noise_m == 0.0
