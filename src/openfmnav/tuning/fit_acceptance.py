"""``python -m openfmnav.tuning.fit_acceptance``: fit the proposer's acceptance model.

For every item of the labelled dev sets (:data:`DEV_FILES`; unreadable items have no answers
and are skipped) the offline proposer lists its candidates with its internal scores
(:meth:`EmbeddingProposer.candidates`, no model applied) and their features
(:data:`openfmnav.foundation.acceptance.FEATURES`). A candidate is labelled 1 when it satisfies
the item (:func:`openfmnav.bench.propose.object_matches`: an acceptable name, with the colour or
material asked for), else 0; a relation's anchor is never acceptable.

The model is fitted on the **tune** halves only: a logistic regression (L2, ``C`` = :data:`C`,
standardised features, coefficients written back on the raw features), then a Platt step (a
one-feature logistic regression on out-of-fold logits, :data:`FOLDS` folds grouped by
instruction) that corrects the regression's over-confidence on instructions it has not seen.
The frozen halves are only scored: expected calibration error (:data:`BINS` equal-width bins),
Brier score and a reliability plot (``docs/figures/acceptance_reliability.png``, written when
matplotlib is installed). The result is ``tuning/acceptance.json``, read at run time by
:mod:`openfmnav.foundation.acceptance` with numpy only; scikit-learn is needed here only
(``pip install "openfmnav[dev]"``).
"""

from __future__ import annotations

import argparse
import json
import logging
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from openfmnav.eval.devset import DEV_SET_PATH, DevItem, load_dev_set
from openfmnav.foundation.acceptance import ACCEPTANCE_PATH, FEATURES, model_from_dict

log = logging.getLogger(__name__)

_DATA = DEV_SET_PATH.parent
#: The labelled dev sets, by name (dev7, by blind writers, first).
DEV_FILES: dict[str, Path] = {
    "dev7": _DATA / "dev7" / "instructions.jsonl",
    "dev6": _DATA / "dev6" / "instructions.jsonl",
    "dev5": _DATA / "dev5" / "instructions.jsonl",
    "dev": DEV_SET_PATH,
}
#: Inverse L2 strength of the regression (on standardised features). Swept once on the tune
#: halves by 5-fold grouped cross-validated log loss: 0.01 0.3485, 0.1 0.3481, 1 0.3486,
#: 10 0.3487 (a flat optimum); the frozen halves were not looked at for it.
C: float = 0.1
FOLDS: int = 5
BINS: int = 10
FIGURE: Path = Path(__file__).resolve().parents[3] / "docs" / "figures"
FIGURE_NAME = "acceptance_reliability.png"


def collect(items: Sequence[DevItem], proposer: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(X, y, group): features, 0/1 labels and item index of every candidate of ``items``.

    ``proposer`` is an :class:`EmbeddingProposer` built with ``acceptance=None``.
    """
    from openfmnav.bench.propose import object_matches

    canonical = proposer.vocab.canonical
    xs: list[np.ndarray] = []
    ys: list[float] = []
    groups: list[int] = []
    for g, it in enumerate(items):
        if it.kind == "unreadable":
            continue
        parsed, pool, patients = proposer.candidates(it.instruction)
        if parsed.confidence < proposer.config.min_confidence or not pool:
            continue  # proposes nothing: no candidate to score
        xs.append(proposer.candidate_features(parsed.text, parsed, pool, patients))
        for o in pool:
            ok = object_matches(o.category, o.attributes, it.acceptable, it.attributes, canonical)
            ys.append(float(ok))
            groups.append(g)
    x = np.vstack(xs) if xs else np.zeros((0, len(FEATURES)))
    return x, np.asarray(ys), np.asarray(groups)


def ece(p: np.ndarray, y: np.ndarray, bins: int = BINS) -> float:
    """Expected calibration error: the bin-size-weighted mean |mean(y) - mean(p)| over
    ``bins`` equal-width bins of ``p`` in [0, 1] (Guo et al. 2017, "On calibration of modern
    neural networks")."""
    if len(p) == 0:
        return float("nan")
    idx = np.minimum((np.asarray(p) * bins).astype(int), bins - 1)
    total = 0.0
    for b in range(bins):
        sel = idx == b
        if sel.any():
            total += sel.sum() * abs(float(y[sel].mean()) - float(p[sel].mean()))
    return float(total / len(p))


def brier(p: np.ndarray, y: np.ndarray) -> float:
    """Mean squared error of the probabilities ``p`` against the 0/1 labels ``y``."""
    return float(np.mean((np.asarray(p) - np.asarray(y)) ** 2)) if len(p) else float("nan")


def fit(x: np.ndarray, y: np.ndarray, groups: np.ndarray) -> dict[str, Any]:
    """The model's JSON fields (``features``, ``coef``, ``intercept``, ``calibration``) fitted
    on ``x``, ``y`` (a regression, then Platt on grouped out-of-fold logits)."""
    from sklearn.linear_model import LogisticRegression
    from sklearn.model_selection import GroupKFold

    mean, scale = x.mean(axis=0), x.std(axis=0)
    scale[scale == 0] = 1.0

    def regression(xa: np.ndarray, ya: np.ndarray) -> tuple[np.ndarray, float]:
        m = LogisticRegression(C=C, max_iter=2000).fit((xa - mean) / scale, ya)
        coef = m.coef_[0] / scale
        return coef, float(m.intercept_[0] - coef @ mean)

    oof = np.zeros(len(y))
    for train, test in GroupKFold(n_splits=FOLDS).split(x, y, groups):
        coef, b0 = regression(x[train], y[train])
        oof[test] = x[test] @ coef + b0
    platt = LogisticRegression(C=1e6, max_iter=1000).fit(oof[:, None], y)
    final = LogisticRegression(C=C, max_iter=2000).fit((x - mean) / scale, y)
    coef, b0 = regression(x, y)
    # Reference rows for the tests: scikit-learn's own probabilities (standardised regression,
    # then Platt) that the run-time numpy formula on the raw features must reproduce.
    rows = np.linspace(0, len(y) - 1, 12).astype(int)
    logit = final.decision_function((x[rows] - mean) / scale)
    checks = [
        {"x": [round(float(v), 6) for v in x[r]], "p": float(pp)}
        for r, pp in zip(rows, platt.predict_proba(logit[:, None])[:, 1], strict=True)
    ]
    return {
        "features": list(FEATURES),
        "coef": [round(float(c), 6) for c in coef],
        "intercept": round(b0, 6),
        "calibration": {
            "method": "platt",
            "a": round(float(platt.coef_[0][0]), 6),
            "b": round(float(platt.intercept_[0]), 6),
        },
        "checks": checks,
    }


def _commit() -> str:
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            check=True,
            cwd=Path(__file__).parent,
        )
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return out.stdout.strip()


def reliability_plot(
    curves: dict[str, tuple[np.ndarray, np.ndarray]], path: Path, bins: int = BINS
) -> None:
    """A reliability diagram (observed acceptance rate per bin of predicted probability)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 5.0), dpi=120)
    ax.plot([0, 1], [0, 1], color="0.6", lw=1, ls="--", label="perfect calibration")
    for (name, (p, y)), marker in zip(curves.items(), "os^v", strict=False):
        idx = np.minimum((p * bins).astype(int), bins - 1)
        xs, ys, ns = [], [], []
        for b in range(bins):
            sel = idx == b
            if sel.sum() >= 5:  # a bin of fewer candidates says nothing
                xs.append(float(p[sel].mean()))
                ys.append(float(y[sel].mean()))
                ns.append(int(sel.sum()))
        ax.plot(xs, ys, marker=marker, label=f"{name} (ECE {ece(p, y, bins):.3f})")
    ax.set_xlabel("predicted P(accept)")
    ax.set_ylabel("share of candidates accepted")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_title("Proposer acceptance: frozen halves (dev7, dev6, dev5, dev)", fontsize=9)
    ax.legend(loc="upper left", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)


Data = dict[str, dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]]


def _features(proposer: Any, cache: Path | None) -> Data:
    """(X, y, group) per dev set and half; read from / written to ``cache`` (.npz)."""
    data: Data = {}
    if cache is not None and cache.exists():
        with np.load(cache) as z:
            for name in DEV_FILES:
                data[name] = {
                    h: (z[f"{name}.{h}.x"], z[f"{name}.{h}.y"], z[f"{name}.{h}.g"])
                    for h in ("tune", "frozen")
                }
        return data
    for name, path in DEV_FILES.items():
        data[name] = {h: collect(load_dev_set(path, half=h), proposer) for h in ("tune", "frozen")}
        log.info("%s: %s", name, {h: len(v[1]) for h, v in data[name].items()})
    if cache is not None:
        arrays = {
            f"{n}.{h}.{k}": a
            for n, halves in data.items()
            for h, t in halves.items()
            for k, a in zip("xyg", t, strict=True)
        }
        np.savez(cache, **arrays)  # type: ignore[arg-type]
    return data


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m openfmnav.tuning.fit_acceptance")
    ap.add_argument("--out", type=Path, default=ACCEPTANCE_PATH, help="model file to write")
    ap.add_argument("--figure", type=Path, default=FIGURE / FIGURE_NAME, help="reliability PNG")
    ap.add_argument("--no-figure", action="store_true", help="skip the reliability plot")
    ap.add_argument(
        "--features",
        type=Path,
        help="an .npz of the candidates' features: read if it exists, "
        "else written (the proposer's pass over the dev sets takes minutes)",
    )
    args = ap.parse_args(argv)
    # This module's messages only: INFO on the root logger turns on the encoder's progress bars.
    logging.basicConfig(format="%(message)s")
    log.setLevel(logging.INFO)

    from openfmnav.config import load_config
    from openfmnav.foundation.backends.embedding_proposer import EmbeddingProposer

    cfg = load_config()
    store = cfg.foundation.embedding_cache_dir
    proposer = EmbeddingProposer(acceptance=None, cache_dir=Path(store) if store else None)
    data = _features(proposer, args.features)
    tune = [data[n]["tune"] for n in DEV_FILES]
    offsets = np.cumsum([0] + [int(g.max()) + 1 if len(g) else 0 for _x, _y, g in tune])
    x = np.vstack([t[0] for t in tune])
    y = np.concatenate([t[1] for t in tune])
    groups = np.concatenate([t[2] + off for t, off in zip(tune, offsets, strict=False)])
    fields = fit(x, y, groups)
    model = model_from_dict(fields)
    metrics: dict[str, Any] = {}
    for name in DEV_FILES:
        for half, (xh, yh, _g) in data[name].items():
            p = model.probabilities(xh)
            raw = xh[:, FEATURES.index("score")]
            metrics[f"{name}.{half}"] = {
                "candidates": len(yh),
                "accepted": int(yh.sum()),
                "ece": round(float(ece(p, yh)), 4),
                "brier": round(brier(p, yh), 4),
                "ece_internal_score": round(float(ece(raw, yh)), 4),
                "brier_internal_score": round(brier(raw, yh), 4),
            }
    frozen = [data[n]["frozen"] for n in DEV_FILES]
    xf, yf = np.vstack([f[0] for f in frozen]), np.concatenate([f[1] for f in frozen])
    pf = model.probabilities(xf)
    metrics["all.frozen"] = {
        "candidates": len(yf),
        "accepted": int(yf.sum()),
        "ece": round(float(ece(pf, yf)), 4),
        "brier": round(brier(pf, yf), 4),
        "ece_internal_score": round(float(ece(xf[:, 0], yf)), 4),
        "brier_internal_score": round(brier(xf[:, 0], yf), 4),
    }
    out = {
        **fields,
        "fitted_on": {
            "files": {n: str(p.relative_to(_DATA.parent.parent)) for n, p in DEV_FILES.items()},
            "half": "tune",
            "candidates": len(y),
            "accepted": int(y.sum()),
            "instructions": int(len(np.unique(groups))),
            "C": C,
            "folds": FOLDS,
        },
        "commit": _commit(),
        "metrics": metrics,
    }
    args.out.write_text(json.dumps(out, indent=2) + "\n", encoding="utf-8")
    log.info("wrote %s", args.out)
    for key, m in metrics.items():
        log.info("%-14s %s", key, m)
    if not args.no_figure:
        dev7 = data["dev7"]["frozen"]
        reliability_plot(
            {
                "all frozen, P(accept)": (pf, yf),
                "dev7 frozen, P(accept)": (model.probabilities(dev7[0]), dev7[1]),
                "all frozen, internal score": (xf[:, 0], yf),
            },
            args.figure,
        )
        log.info("wrote %s", args.figure)
    return 0


if __name__ == "__main__":
    sys.exit(main())
