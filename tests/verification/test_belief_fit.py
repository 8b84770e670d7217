"""The detector-model fit (tuning/fit_detector.py) on synthetic views with known rates."""

import numpy as np
import pytest

from openfmnav.tuning.fit_detector import _kind, _sequence_rows, fit
from openfmnav.verification.belief import parse_detector_model

pytest.importorskip("sklearn", reason="the fit needs scikit-learn (the dev extra)")


def synthetic(seed=0):
    """Views of chairs (true), armchairs (a look-alike of chair) and lamps (other) asked as
    "chair": a chair is detected in 80% of views, an armchair (confused, from its first
    detection on) in 50%, a lamp in 5%."""
    rng = np.random.default_rng(seed)
    views, dets = [], []
    rate = {"chair": 0.8, "armchair": 0.5, "lamp": 0.05}
    for inst, cat in enumerate(["chair"] * 30 + ["armchair"] * 30 + ["lamp"] * 30):
        first = 0 if cat == "chair" else int(rng.integers(3))
        for k in range(20):
            hit = bool(rng.random() < rate[cat]) or (cat != "chair" and k == first)
            if cat != "chair" and k < first:
                continue
            alike = bool(rng.random() < (0.6 if cat == "armchair" else 0.1))
            views.append(
                {
                    "key": (1, "chair", inst),
                    "frame": k,
                    "true": cat == "chair",
                    "category": cat,
                    "hit": hit,
                    "alike": alike,
                    "distance_m": float(rng.uniform(0.5, 4.5)),
                    "pixels": int(rng.integers(200, 20000)),
                }
            )
            if hit:
                score = float(rng.normal(0.72 if cat != "lamp" else 0.6, 0.1))
                dets.append(
                    {
                        "label": "chair",
                        "score": score,
                        "distance_m": 2.0,
                        "pixels": 3000,
                        "true": cat == "chair",
                        "category": cat,
                    }
                )
    return views, dets


def test_kind_uses_the_agents_lookalike_table_both_ways():
    table = {"chair": {"armchair"}, "armchair": {"chair"}, "lamp": {"fan"}}
    assert _kind("chair", "chair", table) == "true"
    assert _kind("chair", "armchair", table) == "alike"
    assert _kind("fan", "lamp", table) == "alike"  # listed only under lamp
    assert _kind("chair", "lamp", table) == "other"


def test_false_instances_count_from_their_first_detection_on():
    views, _ = synthetic()
    sets = _sequence_rows(views, {"chair": {"armchair"}})
    assert len(sets["true"]) == 30 * 20
    # The first detection of a false instance makes the candidate: its view is not counted.
    assert all(r["category"] == "armchair" for r in sets["alike"])
    assert len(sets["alike"]) < sum(v["category"] == "armchair" for v in views)


def test_fit_recovers_the_rates_and_writes_a_loadable_model():
    views, dets = synthetic()
    raw = fit(views, dets)
    raw["fitted_on"] = {"house_seeds": "synthetic"}
    m = parse_detector_model(raw)
    row = {"distance_m": 2.5, "pixels": 3000}
    assert m.hit["true"].prob(row) == pytest.approx(0.8, abs=0.06)
    assert m.hit["alike"].prob(row) == pytest.approx(0.5, abs=0.08)
    assert m.hit["other"].prob(row) < 0.12
    arow = {"distance_m": 2.5, "alike_before": 1.0}
    assert m.alike["alike"].prob(arow) > m.alike["true"].prob(arow)
    assert raw["confusions"]["chair"]["armchair"] > raw["confusions"]["chair"]["lamp"]
