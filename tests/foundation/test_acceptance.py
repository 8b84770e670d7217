"""The acceptance model (foundation/acceptance.py, tuning/acceptance.json) and the OpenAI
reply's probabilities (parsing.parse_proposal_probabilities)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from openfmnav.foundation.acceptance import (
    ACCEPTANCE_PATH,
    FEATURES,
    AcceptanceModelError,
    candidate_features,
    load_model,
    model_from_dict,
)
from openfmnav.foundation.parsing import ReplyError, parse_proposal_probabilities
from openfmnav.language.instruction import parse_instruction
from openfmnav.language.vocabulary import load_vocabulary
from openfmnav.types import NAMED_REASON, TargetObject


def test_packaged_model_reproduces_the_fit_scripts_probabilities() -> None:
    data = json.loads(ACCEPTANCE_PATH.read_text(encoding="utf-8"))
    model = load_model()
    assert data["fitted_on"]["half"] == "tune"
    checks = data["checks"]
    assert len(checks) >= 10
    x = np.asarray([c["x"] for c in checks])
    want = np.asarray([c["p"] for c in checks])
    # scikit-learn's probabilities (standardised regression + Platt) against the numpy formula
    # on raw features with coefficients rounded to 6 decimals.
    np.testing.assert_allclose(model.probabilities(x), want, atol=2e-4)
    assert want.min() < 0.2 and want.max() > 0.5  # the rows span the range, not one value


def test_probabilities_in_unit_interval_and_monotone_in_similarity() -> None:
    model = load_model()
    rng = np.random.default_rng(0)
    x = rng.uniform(0, 1, size=(200, len(FEATURES)))
    p = model.probabilities(x)
    assert np.all((p >= 0) & (p <= 1))
    sim = FEATURES.index("sim")
    grid = np.repeat(x[:1], 21, axis=0)
    grid[:, sim] = np.linspace(-0.2, 1.2, 21)
    ps = model.probabilities(grid)
    assert np.all(np.diff(ps) > 0)
    # Extreme inputs stay finite and inside [0, 1].
    assert np.all(np.isfinite(model.probabilities(np.full((1, len(FEATURES)), 1e6))))


def test_missing_or_bad_model_file_gives_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(AcceptanceModelError, match="not found.*fit_acceptance"):
        load_model(tmp_path / "none.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json", encoding="utf-8")
    with pytest.raises(AcceptanceModelError, match="bad.json: not JSON"):
        load_model(bad)
    good = json.loads(ACCEPTANCE_PATH.read_text(encoding="utf-8"))
    with pytest.raises(AcceptanceModelError, match="missing key 'coef'"):
        model_from_dict({k: v for k, v in good.items() if k != "coef"})
    with pytest.raises(AcceptanceModelError, match="differ from the code's"):
        model_from_dict({**good, "features": [*good["features"][:-1], "other"]})
    with pytest.raises(AcceptanceModelError, match="not finite"):
        model_from_dict({**good, "intercept": float("nan")})
    with pytest.raises(AcceptanceModelError, match="must be > 0"):
        model_from_dict({**good, "calibration": {"a": -1.0, "b": 0.0}})


def test_features_read_the_roles_of_the_parser() -> None:
    vocab = load_vocabulary()
    parsed = parse_instruction("find the lamp next to the couch", vocab)
    pool = [
        TargetObject("lamp", {}, NAMED_REASON, 1.0),
        TargetObject("couch", {}, "", 0.4),
        TargetObject("nightstand", {}, "where lamp is kept", 0.7),
    ]
    x = candidate_features(pool, parsed, vocab, [0.6, 0.5, 0.3], [0.0, 0.2, 0.0])
    f = {name: x[:, i] for i, name in enumerate(FEATURES)}
    assert f["named"].tolist() == [1, 0, 0]
    assert f["anchor"].tolist() == [0, 1, 0]
    assert f["place"].tolist() == [0, 0, 1]
    assert f["first"].tolist() == [1, 0, 0]
    np.testing.assert_allclose(f["sim_gap"], [0.0, 0.1, 0.3])
    assert f["house"][1] == 1  # a couch is a simulator category


def test_reply_probabilities_become_scores() -> None:
    objs, _t, missing = parse_proposal_probabilities(
        '{"objects": [{"category": "knife", "probability": 0.9},'
        ' {"category": "drawer", "probability": "40%"}]}'
    )
    assert [(o.category, o.score) for o in objs] == [("knife", 0.9), ("drawer", 0.4)]
    assert missing == ()


def test_missing_or_invalid_probability_falls_back_and_is_named() -> None:
    objs, _t, missing = parse_proposal_probabilities(
        '{"objects": [{"category": "bed", "probability": 0.8},'
        ' {"category": "couch", "probability": 1.7},'
        ' {"category": "pillow", "probability": "high"},'
        ' {"category": "blanket", "score": 0.3}]}'
    )
    # Invalid ones take the lowest valid probability; one with an old "score" keeps it.
    assert [(o.category, o.score) for o in objs] == [
        ("bed", 0.8),
        ("couch", 0.8),
        ("pillow", 0.8),
        ("blanket", 0.3),
    ]
    assert missing == ("couch", "pillow", "blanket")
    old, _t, missing = parse_proposal_probabilities('{"objects": ["bed", {"category": "sofa"}]}')
    # The format without probabilities is read as before, not counted as missing ones.
    assert [(o.category, o.score) for o in old] == [("bed", 1.0), ("couch", 1.0)]
    assert missing == ()
    with pytest.raises(ReplyError):
        parse_proposal_probabilities('{"objects": []}')


def test_openai_proposer_ranks_by_probability_and_counts_missing_ones(fake_server: Any) -> None:
    pytest.importorskip("openai")
    from openfmnav.config import OpenAIProposeConfig
    from openfmnav.foundation.backends.openai_backend import OpenAIProposer

    fake_server.script = [
        (
            "reply",
            '{"objects": [{"category": "couch", "probability": 0.55},'
            ' {"category": "bed", "probability": 0.92}, {"category": "pillow"}]}',
        )
    ]
    cfg = OpenAIProposeConfig(
        backend="openai",
        model="test-model",
        base_url=fake_server.base_url,
        api_key_env="OPENFMNAV_TEST_KEY",
        timeout_s=2.0,
        max_retries=0,
    )
    p = OpenAIProposer(cfg)
    out = p.propose("I'm exhausted, I need to lie down")
    assert [(o.category, o.score) for o in out.objects] == [
        ("bed", 0.92),
        ("couch", 0.55),
        ("pillow", 0.55),
    ]
    assert out.fallback is None  # the reply was usable
    assert p.usage.errors == {"probability": 1}


def test_proposer_with_the_model_carries_its_probabilities(encoder: Any) -> None:
    from openfmnav.foundation.backends.embedding_proposer import EmbeddingProposer

    text = "I fancy a bowl of cereal before work"  # written for this test
    with_model = EmbeddingProposer(encoder=encoder, acceptance="packaged")
    out = with_model.propose(text)
    scores = [o.score for o in out.objects]
    assert scores and all(0.0 <= s <= 1.0 for s in scores)
    assert scores == sorted(scores, reverse=True)
    # The scores are the model's probabilities of the internal candidates' features.
    parsed, pool, patients = with_model.candidates(text)
    p = load_model().probabilities(with_model.candidate_features(text, parsed, pool, patients))
    by_name = {o.text: round(float(q), 3) for o, q in zip(pool, p, strict=True)}
    assert [by_name[o.text] for o in out.objects] == scores
    assert len(set(scores)) > 1  # not the flat 1.0s of the internal scores
