"""The acceptance model: P(a person accepts object o for instruction i), applied with numpy.

The offline proposer (:class:`~openfmnav.foundation.backends.embedding_proposer.EmbeddingProposer`)
builds a list of candidate objects with its own internal scores (named things at 1, a need's
ranking relative to its best, places and patients at fractions). Those scores are orderings set
by hand, not probabilities: several candidates often share 1.0. This module turns each candidate
into a few features (:data:`FEATURES`, :func:`candidate_features`) and maps them through a
logistic regression with a Platt calibration step, fitted by
``python -m openfmnav.tuning.fit_acceptance`` on the tune halves of the labelled dev sets and
stored in ``tuning/acceptance.json``. Fitting needs scikit-learn; applying the model here needs
numpy only.
"""

from __future__ import annotations

import functools
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from openfmnav.language.parsed import ParsedInstruction
from openfmnav.language.vocabulary import HANDLED_KINDS, Vocabulary
from openfmnav.types import NAMED_REASON, TargetObject

#: The packaged fitted model (written by ``python -m openfmnav.tuning.fit_acceptance``).
ACCEPTANCE_PATH: Path = Path(__file__).resolve().parent.parent / "tuning" / "acceptance.json"

#: Feature names, in the order of :func:`candidate_features`'s columns. Each is in [0, 1]
#: except ``sim`` and ``sim_gap`` (cosine-based need scores, about -0.2 to 1.2).
FEATURES: tuple[str, ...] = (
    "score",  # the proposer's internal (hand-set) score of the candidate
    "first",  # 1 for the candidate the internal order puts first
    "rank_recip",  # 1 / (1 + its rank in the internal order)
    "sim",  # need similarity of the candidate (NeedRanker score for the need or the text)
    "sim_gap",  # the best candidate's sim minus this one's
    "lexical",  # share of the instruction's content words its phrases contain (LexicalIndex)
    "named",  # the instruction names it (a target of the parser)
    "acted_on",  # a named thing read as what is acted on (a patient)
    "place",  # a place something is kept or washed in (added by proposal_places)
    "where_place",  # a place, and the instruction asks where something is kept
    "anchor",  # the anchor of a relation of the instruction ("next to the couch")
    "house",  # a category the simulator's houses contain (envs.sim.catalog.CATEGORIES)
    "handled",  # a thing handled, not seen by itself (VocabEntry kind small, textile, device)
    "names_any",  # the instruction names some object (instance-level context)
)


class AcceptanceModelError(ValueError):
    """The acceptance model file is missing or malformed."""


@dataclass(frozen=True)
class AcceptanceModel:
    """A fitted logistic regression over :data:`FEATURES` with a Platt calibration step.

    ``p = sigmoid(platt_a * (coef @ x + intercept) + platt_b)``; with ``platt_a > 0`` the
    probability rises with every feature whose coefficient is positive.

    Attributes
    ----------
    features : tuple of str
        Column names, equal to :data:`FEATURES` (checked at load).
    coef : np.ndarray
        (len(features),) float coefficients on the raw feature values.
    intercept : float
    platt_a, platt_b : float
        The calibration map on the regression's logit.
    """

    features: tuple[str, ...]
    coef: np.ndarray
    intercept: float
    platt_a: float = 1.0
    platt_b: float = 0.0

    def logits(self, x: np.ndarray) -> np.ndarray:
        """(n,) float calibrated logits of an (n, len(features)) feature matrix."""
        x = np.asarray(x, dtype=np.float64)
        if x.ndim != 2 or x.shape[1] != len(self.features):
            raise ValueError(f"features: shape {x.shape}, expected (n, {len(self.features)})")
        return self.platt_a * (x @ self.coef + self.intercept) + self.platt_b

    def probabilities(self, x: np.ndarray) -> np.ndarray:
        """(n,) float P(accept) in [0, 1] of an (n, len(features)) feature matrix."""
        z = np.clip(self.logits(x), -50.0, 50.0)
        return 1.0 / (1.0 + np.exp(-z))


def model_from_dict(data: Mapping[str, Any], where: str = "acceptance model") -> AcceptanceModel:
    """An :class:`AcceptanceModel` from the JSON object the fit script writes.

    Raises
    ------
    AcceptanceModelError
        A key is missing, the features differ from :data:`FEATURES`, or a number is not finite.
    """
    try:
        features = tuple(str(f) for f in data["features"])
        coef = np.asarray([float(c) for c in data["coef"]], dtype=np.float64)
        intercept = float(data["intercept"])
        platt = data.get("calibration", {}) or {}
        a, b = float(platt.get("a", 1.0)), float(platt.get("b", 0.0))
    except KeyError as exc:
        raise AcceptanceModelError(f"{where}: missing key {exc.args[0]!r}") from None
    except (TypeError, ValueError) as exc:
        raise AcceptanceModelError(f"{where}: not a number ({exc})") from None
    if features != FEATURES:
        raise AcceptanceModelError(
            f"{where}: features {list(features)} differ from the code's {list(FEATURES)}; "
            "refit with python -m openfmnav.tuning.fit_acceptance"
        )
    if len(coef) != len(features):
        raise AcceptanceModelError(f"{where}: {len(coef)} coefficients for {len(features)}")
    if not (np.all(np.isfinite(coef)) and math.isfinite(intercept) and math.isfinite(a + b)):
        raise AcceptanceModelError(f"{where}: a coefficient is not finite")
    if a <= 0:
        raise AcceptanceModelError(f"{where}: calibration slope a = {a} must be > 0")
    return AcceptanceModel(features, coef, intercept, a, b)


def load_model(path: str | Path | None = None) -> AcceptanceModel:
    """Read a fitted model file (the packaged ``tuning/acceptance.json`` by default).

    Raises
    ------
    AcceptanceModelError
        The file is missing, not JSON, or malformed (the message names the file).
    """
    if path is None:
        return _packaged()
    return _read(Path(path))


@functools.lru_cache(maxsize=1)
def _packaged() -> AcceptanceModel:
    return _read(ACCEPTANCE_PATH)


def _read(p: Path) -> AcceptanceModel:
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise AcceptanceModelError(
            f"{p}: acceptance model file not found; write it with "
            "python -m openfmnav.tuning.fit_acceptance"
        ) from None
    except json.JSONDecodeError as exc:
        raise AcceptanceModelError(f"{p}: not JSON ({exc.msg}, line {exc.lineno})") from None
    if not isinstance(data, Mapping):
        raise AcceptanceModelError(f"{p}: not a JSON object")
    return model_from_dict(data, str(p))


@functools.lru_cache(maxsize=1)
def house_categories() -> frozenset[str]:
    """The categories the simulator's houses contain (imported late: the catalog is data)."""
    from openfmnav.envs.sim.catalog import CATEGORIES

    return frozenset(CATEGORIES)


def candidate_features(
    pool: Sequence[TargetObject],
    parsed: ParsedInstruction,
    vocab: Vocabulary,
    sims: Sequence[float],
    lexical: Sequence[float],
    patients: set[str] | frozenset[str] = frozenset(),
) -> np.ndarray:
    """(len(pool), len(FEATURES)) float features of the proposer's candidates.

    Parameters
    ----------
    pool : sequence of TargetObject
        The candidates in the proposer's internal order (best first), with its internal scores.
    parsed : ParsedInstruction
        The parser's reading of the instruction (the roles of the objects in it).
    vocab : Vocabulary
    sims, lexical : sequence of float
        Per candidate: its need similarity and its lexical coverage (see :data:`FEATURES`).
    patients : set of str
        Categories the proposer read as what is acted on.
    """
    named = {m.category for m in parsed.targets}
    anchors = {r.anchor for r in parsed.context}
    house = house_categories()
    best = max(sims, default=0.0)
    rows = []
    for r, o in enumerate(pool):
        entry = vocab.get(o.category)
        place = o.reason.startswith("where ")
        rows.append(
            [
                float(o.score),
                float(r == 0),
                1.0 / (1.0 + r),
                float(sims[r]),
                float(best - sims[r]),
                float(lexical[r]),
                float(o.category in named or o.reason.startswith(NAMED_REASON)),
                float(o.category in patients),
                float(place),
                float(place and parsed.where_kept),
                float(o.category in anchors),
                float(o.category in house),
                float(entry is not None and entry.kind in HANDLED_KINDS),
                float(bool(parsed.targets)),
            ]
        )
    return np.asarray(rows, dtype=np.float64).reshape(len(pool), len(FEATURES))
