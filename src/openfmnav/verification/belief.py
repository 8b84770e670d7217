"""The fitted detector model: per-view likelihoods and a candidate's belief P(it is the label).

:mod:`openfmnav.tuning.fit_detector` fits, on dev houses, how the detector behaves towards an
object that is of the label (a *true* candidate) and towards one that is not but was taken for
it once (a *false* candidate: a look-alike confused for the label, or a random false positive),
and writes :file:`openfmnav/tuning/detector.json`. This module reads that file (pure Python: no
scikit-learn at run time) and turns a view of a candidate into evidence.

A candidate is one of three hypotheses (:data:`HYPOTHESES`): its object is of the label
(``true``), of a look-alike category taken for it (``alike``: confusions are a property of the
object and come back view after view), or anything else taken for it once (``other``: a
random false positive). Its belief P(its object is of its label) is the posterior of ``true``:

* **prior**: at its first detection, ``P(true | score, distance, mask pixels)`` (``first``)
  and ``P(alike | not true, ...)`` (``first_alike``): the shares of such detections on dev
  houses that lay on a true instance and on a look-alike one (so the prior already holds that
  first detection's evidence);
* **each later view** in which it is in sight (detected, a look-alike label detected at its
  place, or in view and not detected) multiplies each hypothesis by ``P(view | H)``, a view
  being (goal label detected?, a look-alike label detected there?), the two independent given
  ``H``: ``hit_H`` by distance and mask pixels, ``alike_H`` by distance and whether a
  look-alike was seen there before (a true couch taken for an armchair once is taken for one
  again).

The verifier keeps two numbers per candidate: ``llr``, the log-odds of ``true`` against the
two others (so ``P(label) = belief(llr)``), and ``shared_llr``, the log-odds of ``alike``
against ``other``. Views are treated as independent given the hypothesis and the look-alike
history; the verifier clamps the log-odds (``verifier.llr_floor_margin``,
``verifier.llr_ceiling_headroom``) because they are not quite.
"""

from __future__ import annotations

import functools
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from openfmnav.tuning import tuned

#: The fitted model's file in the :mod:`openfmnav.tuning` package.
MODEL_FILE = "detector.json"
#: Features of each model, in the order of its coefficients.
FEATURES: dict[str, tuple[str, ...]] = {
    "hit": ("distance_m", "log_pixels"),
    "alike": ("distance_m", "alike_before"),
    "first": ("score", "distance_m", "log_pixels"),
}
#: The hypotheses about a candidate's object (see the module docstring).
HYPOTHESES: tuple[str, ...] = ("true", "alike", "other")
_MODELS = (
    *(f"{kind}_{h}" for kind in ("hit", "alike") for h in HYPOTHESES),
    "first",
    "first_alike",
)
#: Probabilities are kept this far from 0 and 1 (one view never decides alone).
P_EPS = tuned("belief.p_eps")
#: Distance (m) a feature is clipped to: the fits saw 0.3-6 m.
_DIST_RANGE = (tuned("belief.min_distance_m"), tuned("belief.max_distance_m"))


def feature_row(row: Mapping[str, Any], names: Sequence[str]) -> list[float]:
    """Feature values of ``row`` (``distance_m``, ``pixels``, ``score``, ``alike_before``)."""
    out = []
    for name in names:
        if name == "distance_m":
            d = float(row["distance_m"])
            out.append(min(_DIST_RANGE[1], max(_DIST_RANGE[0], d if math.isfinite(d) else 6.0)))
        elif name == "log_pixels":
            out.append(math.log(max(1.0, float(row["pixels"]))))
        elif name in ("score", "alike_before"):
            out.append(float(row[name]))
        else:
            raise ValueError(f"unknown detector-model feature {name!r}")
    return out


@dataclass(frozen=True)
class Logistic:
    """``P = 1 / (1 + exp(-(intercept + coef · x)))`` over named features."""

    features: tuple[str, ...]
    coef: tuple[float, ...]
    intercept: float

    def prob(self, row: Mapping[str, Any]) -> float:
        z = self.intercept + sum(
            c * v for c, v in zip(self.coef, feature_row(row, self.features), strict=True)
        )
        p = 1.0 / (1.0 + math.exp(-max(-50.0, min(50.0, z))))
        return min(1.0 - P_EPS, max(P_EPS, p))


@dataclass(frozen=True)
class DetectorModel:
    """The fitted models of :mod:`openfmnav.tuning.fit_detector` (see the module docstring).

    Attributes
    ----------
    hit, alike : dict of str to Logistic
        Per hypothesis: P(goal label detected) and P(a look-alike label detected at its place)
        in a view where the candidate is in sight.
    first, first_alike : Logistic
        P(true | a first detection) and P(alike | a first detection that is not true).
    fitted_on : dict
        Seeds, commit, sizes and counts of the fit.
    """

    hit: dict[str, Logistic]
    alike: dict[str, Logistic]
    first: Logistic
    first_alike: Logistic
    fitted_on: dict[str, Any]

    def prior(self, score: float, distance_m: float, pixels: float) -> tuple[float, float]:
        """``(llr, split)`` of a new candidate: log-odds of ``true`` against the others and of
        ``alike`` against ``other``, from its first detection."""
        row = {"score": score, "distance_m": distance_m, "pixels": pixels}
        return logit(self.first.prob(row)), logit(self.first_alike.prob(row))

    def loglik(
        self, hit: bool | None, alike: bool, distance_m: float, pixels: float, alike_before: bool
    ) -> dict[str, float]:
        """``log P(view | H)`` per hypothesis of one view of a candidate in sight.

        Parameters
        ----------
        hit : bool or None
            The goal label was detected on it (None: leave the goal label out, as in the first
            view, whose detection the prior holds).
        alike : bool
            A look-alike label was detected at its place.
        distance_m : float
            Agent to candidate, metres.
        pixels : float
            Its mask's pixels (detected) or those expected at this distance (not detected).
        alike_before : bool
            A look-alike label was detected at its place in an earlier view.
        """
        hrow = {"distance_m": distance_m, "pixels": pixels}
        arow = {"distance_m": distance_m, "alike_before": float(alike_before)}
        out = {}
        for h in HYPOTHESES:
            q = self.alike[h].prob(arow)
            ll = math.log(q if alike else 1.0 - q)
            if hit is not None:
                p = self.hit[h].prob(hrow)
                ll += math.log(p if hit else 1.0 - p)
            out[h] = ll
        return out

    def view_llr(
        self,
        hit: bool | None,
        alike: bool,
        distance_m: float,
        pixels: float,
        alike_before: bool,
        split: float = 0.0,
    ) -> float:
        """``log P(view | true) - log P(view | not true)``, the two false hypotheses weighed
        by ``split`` (log-odds of ``alike`` against ``other``); see :meth:`loglik`."""
        ll = self.loglik(hit, alike, distance_m, pixels, alike_before)
        return ll["true"] - _mix(ll["alike"], ll["other"], split)

    def update(
        self,
        llr: float,
        split: float,
        hit: bool | None,
        alike: bool,
        distance_m: float,
        pixels: float,
        alike_before: bool,
    ) -> tuple[float, float]:
        """The candidate's ``(llr, split)`` after one view (Bayes' rule over the three)."""
        ll = self.loglik(hit, alike, distance_m, pixels, alike_before)
        new_split = split + ll["alike"] - ll["other"]
        new_llr = llr + ll["true"] - _mix(ll["alike"], ll["other"], split)
        return new_llr, new_split


def _mix(log_a: float, log_o: float, split: float) -> float:
    """``log(P(alike) a + P(other) o)`` over the false hypotheses with log-odds ``split``."""
    wa = -math.log1p(math.exp(-split)) if split > -30 else split
    wo = -math.log1p(math.exp(split)) if split < 30 else -split
    x, y = wa + log_a, wo + log_o
    m = max(x, y)
    return m + math.log(math.exp(x - m) + math.exp(y - m))


def logit(p: float) -> float:
    """``log(p / (1 - p))``; ``p`` in (0, 1)."""
    return math.log(p / (1.0 - p))


def belief(logodds: float) -> float:
    """The probability of log-odds ``logodds``."""
    return 1.0 / (1.0 + math.exp(-max(-50.0, min(50.0, logodds))))


def _logistic(raw: Any, name: str, where: str) -> Logistic:
    if not isinstance(raw, Mapping):
        raise ValueError(f"detector model {where}: {name} must be a mapping, got {raw!r}")
    want = FEATURES["first" if name.startswith("first") else name.split("_")[0]]
    try:
        feats = tuple(str(f) for f in raw["features"])
        coef = tuple(float(c) for c in raw["coef"])
        intercept = float(raw["intercept"])
    except (KeyError, TypeError, ValueError) as exc:
        raise ValueError(f"detector model {where}: {name} is malformed ({exc!r})") from exc
    if feats != want or len(coef) != len(want):
        raise ValueError(
            f"detector model {where}: {name} needs features {list(want)} with one coefficient "
            f"each, got {list(feats)} and {len(coef)}"
        )
    if not all(math.isfinite(v) for v in (*coef, intercept)):
        raise ValueError(f"detector model {where}: {name} has a non-finite coefficient")
    return Logistic(feats, coef, intercept)


def parse_detector_model(data: Any, where: str = "<data>") -> DetectorModel:
    """A :class:`DetectorModel` from the JSON of :file:`detector.json`.

    Raises
    ------
    ValueError
        Naming ``where`` and what is missing or malformed.
    """
    if not isinstance(data, Mapping):
        raise ValueError(f"detector model {where}: expected a JSON object")
    missing = [m for m in (*_MODELS, "fitted_on") if m not in data]
    if missing:
        raise ValueError(f"detector model {where}: lacks {', '.join(missing)}")
    parts = {m: _logistic(data[m], m, where) for m in _MODELS}
    return DetectorModel(
        hit={h: parts[f"hit_{h}"] for h in HYPOTHESES},
        alike={h: parts[f"alike_{h}"] for h in HYPOTHESES},
        first=parts["first"],
        first_alike=parts["first_alike"],
        fitted_on=dict(data["fitted_on"]),
    )


def load_detector_model(path: str | Path | None = None) -> DetectorModel:
    """Read the fitted model (default: the package's :data:`MODEL_FILE`)."""
    if path is None:
        return _packaged()
    p = Path(path)
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ValueError(f"detector model {p}: cannot read ({exc.strerror})") from exc
    except json.JSONDecodeError as exc:
        raise ValueError(f"detector model {p}: not JSON ({exc})") from exc
    return parse_detector_model(data, str(p))


@functools.lru_cache(maxsize=1)
def _packaged() -> DetectorModel:
    path = resources.files("openfmnav.tuning").joinpath(MODEL_FILE)
    return load_detector_model(str(path))


__all__ = [
    "FEATURES",
    "HYPOTHESES",
    "MODEL_FILE",
    "DetectorModel",
    "Logistic",
    "belief",
    "feature_row",
    "load_detector_model",
    "logit",
    "parse_detector_model",
]
