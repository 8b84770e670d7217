"""The fitted detector model (verification/belief.py) and the belief test that uses it."""

import json
import math

import numpy as np
import pytest

from openfmnav.config import AgentConfig, ConfigError, load_config
from openfmnav.foundation.lookalikes import lookalikes
from openfmnav.types import CameraIntrinsics, Detection, Observation, Pose
from openfmnav.verification.belief import (
    MODEL_FILE,
    belief,
    load_detector_model,
    logit,
    parse_detector_model,
)
from openfmnav.verification.geometry import world_to_pixel
from openfmnav.verification.verifier import TargetVerifier

K = CameraIntrinsics(160, 120, 79.0)
OBJ = (2.0, 0.0, 0.5)  # a chair-sized object 2 m in front of the camera at the origin


def frame(yaw=0.0):
    """An observation facing ``yaw`` and the object's mask (its pixels read its depth)."""
    depth = np.full((K.height_px, K.width_px), 4.5, np.float32)
    o = Observation(np.zeros((120, 160, 3), np.uint8), depth, Pose(0.0, 0.0, yaw), 0.0, K)
    mask = np.zeros(depth.shape, bool)
    pix = world_to_pixel(*OBJ, o)
    if pix is not None and 0 <= pix[0] < K.width_px and 0 <= pix[1] < K.height_px:
        r, c = int(pix[1]), int(pix[0])
        mask[max(0, r - 10) : r + 10, max(0, c - 10) : c + 10] = True
        depth[mask] = pix[2]
    return o, mask


def logistic(features, coef, intercept):
    return {"features": list(features), "coef": list(coef), "intercept": intercept}


def hand_model(**over):
    """A model with round numbers: a true object is detected in 80% of views, a look-alike
    taken for it in 50%, a random false positive in 5%; a look-alike label shows on a true one
    10% of the time, on a look-alike 60%, on another object 10%; a first detection is true with
    probability 0.5, a false one a look-alike with 0.5 (the features' coefficients are 0)."""
    hit, alike = ("distance_m", "log_pixels"), ("distance_m", "alike_before")
    data = {
        "hit_true": logistic(hit, (0.0, 0.0), logit(0.8)),
        "hit_alike": logistic(hit, (0.0, 0.0), logit(0.5)),
        "hit_other": logistic(hit, (0.0, 0.0), logit(0.05)),
        "alike_true": logistic(alike, (0.0, 0.0), logit(0.1)),
        "alike_alike": logistic(alike, (0.0, 0.0), logit(0.6)),
        "alike_other": logistic(alike, (0.0, 0.0), logit(0.1)),
        "first": logistic(("score", "distance_m", "log_pixels"), (0.0, 0.0, 0.0), 0.0),
        "first_alike": logistic(("score", "distance_m", "log_pixels"), (0.0, 0.0, 0.0), 0.0),
        "fitted_on": {"house_seeds": "test"},
    }
    data.update(over)
    return parse_detector_model(data)


def posterior(views, model=None):
    """Belief after a first detection and ``views`` of (hit, alike) at 2 m, 2000 px."""
    m = model or hand_model()
    llr, split = m.prior(0.7, 2.0, 2000.0)
    before = False
    for k, (hit, alike) in enumerate(views):
        llr, split = m.update(llr, split, None if k == 0 else hit, alike, 2.0, 2000.0, before)
        before = before or alike
    return belief(llr)


def fitted(model=None, **kw):
    cfg = AgentConfig(verify_model="fitted", **kw)
    return TargetVerifier(cfg, lookalikes, model or hand_model())


def test_packaged_model_loads_with_probabilities_in_range_and_monotone():
    m = load_detector_model()
    assert m.fitted_on["house_seeds"] == "1100-1119" and m.fitted_on["profile"] == "realistic"
    for d in (0.5, 1.0, 2.0, 3.0, 5.0):
        for px in (100.0, 2000.0, 20000.0):
            for part in m.hit.values():
                assert 0.0 < part.prob({"distance_m": d, "pixels": px}) < 1.0
        for part in m.alike.values():
            assert 0.0 < part.prob({"distance_m": d, "alike_before": 1.0}) < 1.0
        # A true object is detected more often than a random false positive.
        row = {"distance_m": d, "pixels": 2000.0}
        assert m.hit["true"].prob(row) > m.hit["other"].prob(row)
        # A look-alike label at its place is likelier on a look-alike than on the real thing.
        arow = {"distance_m": d, "alike_before": 0.0}
        assert m.alike["alike"].prob(arow) > m.alike["true"].prob(arow)
    # Score: a confident first detection is likelier true than a weak one.
    assert m.prior(0.9, 2.0, 2000.0)[0] > m.prior(0.6, 2.0, 2000.0)[0]
    # More hits -> higher posterior; look-alike views instead -> lower.
    hits = [posterior([(True, False)] * n, m) for n in range(1, 6)]
    assert all(b > a for a, b in zip(hits, hits[1:], strict=False))
    assert 0.0 < hits[0] < hits[-1] < 1.0
    assert posterior([(True, False)] + [(False, True)] * 4, m) < hits[0]


def test_three_hypotheses_tell_a_lookalike_from_a_random_false_positive():
    # The false mass shifts with the evidence: a miss towards "a random false positive" (it
    # seldom comes back), a repeat towards "a look-alike" (confusions come in runs).
    m = hand_model()
    assert posterior([(True, False), (True, False), (True, False)]) > 0.5
    # Detected as the label in every view, but a look-alike label there every time: no.
    assert posterior([(True, True)] * 6) < 0.2
    # Seen only as the label, never as a look-alike: yes.
    assert posterior([(True, False)] * 6) > 0.9
    llr, split = m.prior(0.7, 2.0, 2000.0)
    after_miss = m.update(llr, split, False, False, 2.0, 2000.0, False)
    after_hit = m.update(llr, split, True, False, 2.0, 2000.0, False)
    assert after_miss[1] < split < after_hit[1]
    assert after_miss[0] < llr < after_hit[0]


def test_bad_model_file_is_refused_naming_it(tmp_path):
    bad = tmp_path / MODEL_FILE
    bad.write_text("{not json", encoding="utf-8")
    with pytest.raises(ValueError, match=rf"detector model .*{MODEL_FILE}: not JSON"):
        load_detector_model(bad)
    data = {"hit_true": logistic(("distance_m",), (1.0,), 0.0)}
    bad.write_text(json.dumps(data), encoding="utf-8")
    with pytest.raises(ValueError, match="lacks hit_alike, hit_other"):
        load_detector_model(bad)
    with pytest.raises(ValueError, match="hit_true needs features"):
        hand_model(hit_true=logistic(("distance_m",), (1.0,), 0.0))
    with pytest.raises(ValueError, match="cannot read"):
        load_detector_model(tmp_path / "missing.json")


def test_repeated_detections_confirm_and_the_record_carries_the_belief():
    v = fitted()
    v.reset(["chair"])
    o, m = frame()
    beliefs = []
    for t in range(5):
        v.update(o, [Detection("chair", 0.8, m)], t)
        beliefs.append(belief(v.candidates[0].llr))
    assert beliefs[0] == pytest.approx(posterior([(True, False)]))
    assert all(b > a for a, b in zip(beliefs, beliefs[1:], strict=False))
    assert beliefs[-1] == pytest.approx(posterior([(True, False)] * 5))
    assert v.candidates[0].status == "confirmed"
    rec = v.record()
    assert rec["candidates"][0]["p_label"] == pytest.approx(beliefs[-1], abs=1e-3)
    confirm = [e for e in rec["events"] if e["to"] == "confirmed"]
    tau = v.config.verify_accept_p
    first = next(k for k, b in enumerate(beliefs) if b >= tau)
    assert confirm and confirm[0]["p_label"] >= tau and confirm[0]["step"] == first
    verdict = v.check_stop("chair", OBJ[:2], 4)
    assert verdict.kind == "stop" and verdict.record()["p_label"] >= tau


def test_misses_and_lookalikes_reject_at_the_reject_threshold():
    v = fitted()
    v.reset(["couch"])
    o, m = frame()
    v.update(o, [Detection("couch", 0.8, m)], 0)
    # Seen as an armchair (a look-alike) and not as a couch, view after view.
    for t in range(1, 6):
        v.update(o, [Detection("armchair", 0.8, m)], t)
    c = v.candidates[0]
    assert c.lookalike_only == 5 and c.status == "rejected"
    assert belief(c.llr) <= 0.1
    assert v.is_rejected("couch", OBJ[:2])
    assert v.check_stop("couch", OBJ[:2], 6).kind == "reject"
    # Looking away: no evidence.
    away, _ = frame(yaw=math.pi)
    llr = c.llr
    v.update(away, [], 7)
    assert c.llr == llr


def test_thresholds_follow_the_config():
    loose = fitted(verify_accept_p=0.7)
    strict = fitted(verify_accept_p=0.99)
    o, m = frame()
    for v in (loose, strict):
        v.reset(["chair"])
        for t in range(2):
            v.update(o, [Detection("chair", 0.8, m)], t)
    p = posterior([(True, False)] * 2)
    assert 0.7 <= p < 0.99
    assert loose.candidates[0].status == "confirmed"
    assert strict.candidates[0].status == "candidate"
    with pytest.raises(ValueError, match="verify_reject_p"):
        fitted(verify_accept_p=0.6, verify_reject_p=0.6)


def test_config_keys_of_the_belief_test():
    cfg = load_config({"agent": {"verify_model": "fitted", "verify_accept_p": 0.95}})
    assert cfg.agent.verify_model == "fitted" and cfg.agent.verify_accept_p == 0.95
    with pytest.raises(ConfigError, match="agent.verify_model"):
        load_config({"agent": {"verify_model": "learned"}})
    with pytest.raises(ConfigError, match="agent.verify_accept_p"):
        load_config({"agent": {"verify_accept_p": 1.5}})
