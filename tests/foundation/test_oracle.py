from __future__ import annotations

import numpy as np
import pytest

from openfmnav.config import RoleConfig
from openfmnav.foundation.backends.oracle import OraclePerceiver, OracleSeer
from openfmnav.types import ObjectLabel


def scene(make_observation):
    return make_observation(
        {
            1: (ObjectLabel("chair", {"color": "red"}), (0, 0, 10, 10)),
            2: (ObjectLabel("chair", {"color": "blue"}), (0, 20, 10, 30)),
            3: (ObjectLabel("couch", {"color": "gray"}), (20, 0, 40, 30)),
            4: (ObjectLabel("tv"), (20, 40, 30, 60)),
            5: (ObjectLabel("plant"), (40, 50, 41, 51)),  # one pixel: too small to see
        }
    )


def cfg(**kw):
    return RoleConfig(backend="oracle", min_pixels=20, **kw)


def test_plain_labels_and_synonyms_find_all_instances_with_exact_masks(make_obs):
    obs = scene(make_obs)
    dets = OraclePerceiver(cfg()).detect(obs, ["chair", "sofa", "television", "potted plant"])
    by = {}
    for d in dets:
        by.setdefault(d.label, []).append(d)
    assert sorted(by) == ["chair", "sofa", "television"]  # the 1-pixel plant is not seen
    assert len(by["chair"]) == 2 and all(d.score == pytest.approx(0.9) for d in by["chair"])
    ids = obs.semantic.instance_ids
    assert np.array_equal(by["sofa"][0].mask, ids == 3)
    assert by["television"][0].box_xyxy == (40.0, 20.0, 60.0, 30.0)


def test_attribute_phrase_scores_only_the_matching_instance_high(make_obs):
    obs = scene(make_obs)
    dets = OraclePerceiver(cfg()).detect(obs, ["red chair", "grey sofa"])
    chairs = sorted((d for d in dets if d.label == "red chair"), key=lambda d: -d.score)
    assert len(chairs) == 2
    assert np.array_equal(chairs[0].mask, obs.semantic.instance_ids == 1)
    assert chairs[0].score >= 0.55 > chairs[1].score
    (sofa,) = [d for d in dets if d.label == "grey sofa"]
    assert sofa.score >= 0.55  # grey == gray


def test_unknown_label_finds_nothing_and_missing_semantic_is_an_error(make_obs):
    obs = scene(make_obs)
    assert OraclePerceiver(cfg()).detect(obs, ["marble statue"]) == []
    bare = make_obs({})
    object.__setattr__(bare, "semantic", None)
    with pytest.raises(ValueError, match="observation.semantic"):
        OraclePerceiver(cfg()).detect(bare, ["chair"])


def test_miss_rate_false_positives_and_noise_are_seeded(make_obs):
    obs = scene(make_obs)
    p = OraclePerceiver(cfg(miss_rate=0.5, false_positive_rate=0.5, score_noise=0.05, seed=3))
    runs = []
    for _ in range(2):
        p.reset()
        runs.append(
            [
                [(d.label, round(d.score, 6)) for d in p.detect(obs, ["chair", "tv"])]
                for _ in range(50)
            ]
        )
    assert runs[0] == runs[1]  # same seed, same errors
    flat = [x for frame in runs[0] for x in frame]
    n_tv = sum(1 for lab, _ in flat if lab == "tv")
    # 50 frames: the true tv survives about half the time, false "tv" detections add ~25.
    assert 30 < n_tv < 70
    assert all(0.0 <= s <= 1.0 for _, s in flat)
    assert len({s for _, s in flat}) > 10  # noise varies scores

    none = OraclePerceiver(cfg(miss_rate=1.0)).detect(obs, ["chair", "tv"])
    assert none == []


def test_false_positive_uses_another_visible_object_mask(make_obs):
    obs = scene(make_obs)
    dets = OraclePerceiver(cfg(false_positive_rate=1.0)).detect(obs, ["tv"])
    assert len(dets) == 2
    fp = [d for d in dets if not np.array_equal(d.mask, obs.semantic.instance_ids == 4)]
    assert len(fp) == 1 and 0.55 <= fp[0].score <= 0.8
    assert fp[0].mask.sum() >= 20


def test_seer_lists_visible_categories_largest_first(make_obs):
    assert OracleSeer(cfg()).see(scene(make_obs)) == ["couch", "tv", "chair"]
