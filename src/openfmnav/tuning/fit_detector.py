"""Calibrate a detector confusion model on dev houses: ``python -m openfmnav.tuning.fit_detector``.

As one calibrates a real detector on a validation set: the perceiver of a perception profile
(``realistic`` by default) is run on frames of new dev houses (seeds 1100-1119, never those of a
split), from poses an agent has (on the reachable floor, half of them facing an object from
0.6-4.5 m, half in a random direction), and each detection is compared with the simulator's
truth (the frame's instance channel, which only this script and the evaluation read). The fitted
models, written to :file:`detector.json` next to this module, are all the agent's verifier
(:mod:`openfmnav.verification.belief`) knows about the detector; it never reads the profile.

Per (house, goal label, visible instance) the views form one "episode" (the perceiver is reset
once per house, as per episode in a run, so a look-alike confused for a label stays confused).
A view's outcome for goal label ``L`` at instance ``i``: ``hit`` (a detection of ``L`` at or
above the agent's detection threshold whose mask lies mostly on ``i``) and ``alike`` (one of
``L``'s look-alike labels, from the agent's own table, detected on ``i``). Fitted (scikit-learn
logistic regressions, coefficients stored; no scikit-learn at run time):

Each candidate is one of three hypotheses: ``true`` (an instance of the label), ``alike`` (an
instance of a look-alike category of it, by the agent's own table, taken for it) or ``other``
(anything else taken for it once: a random false positive). For each ``H``:

* ``hit_H``: P(hit | ``H``; distance, mask pixels), from the first detection on for the false
  ones (before it no candidate exists): for ``true`` the miss model, for ``alike`` how often a
  confusion comes back (confusions are a property of the object, so they come in runs);
* ``alike_H``: P(alike | ``H``; distance, whether a look-alike label was seen on it before);
* ``first``: P(``true`` | a detection of the label; score, distance, pixels) and
  ``first_alike``: P(``alike`` | a false one; the same): the prior of a new candidate;
* ``confusions``: for each label, the categories its false detections fell on (counts).
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import subprocess
import time
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from openfmnav.verification.belief import FEATURES, HYPOTHESES, MODEL_FILE, load_detector_model

log = logging.getLogger(__name__)

#: Dev houses (never a split's seeds, never 5000-9999): sizes mixed as in the dev episode set.
DEV_SEEDS: tuple[int, ...] = tuple(range(1100, 1120))
#: Frames rendered per house (half facing an object, half in a random direction).
FRAMES_PER_HOUSE = 150
#: A detection belongs to an instance when this share of its mask lies on it.
OWN_SHARE = 0.5


def house_size(seed: int) -> str:
    """Size of dev house ``seed``: large (as sim-val v2/v3) but every fifth standard."""
    return "standard" if seed % 5 == 4 else "large"


def _commit() -> str:
    try:
        out = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            check=True,
            cwd=Path(__file__).parent,
        )
        return out.stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def _poses(env: Any, rng: np.random.Generator, n: int) -> list[tuple[float, float, float]]:
    """``n`` agent poses (x, y, yaw) on the reachable floor of the loaded house."""
    pts = env.nav.reachable_points()
    objs = list(env.house.objects)
    out: list[tuple[float, float, float]] = []
    tries = 0
    while len(out) < n and tries < 50 * n:
        tries += 1
        if len(out) % 2 == 0 and objs:
            o = objs[int(rng.integers(len(objs)))]
            near = np.hypot(pts[:, 0] - o.x_m, pts[:, 1] - o.y_m)
            ok = np.flatnonzero((near > 0.6) & (near < 4.5))
            if ok.size == 0:
                continue
            x, y = pts[int(ok[int(rng.integers(ok.size))])]
            yaw = math.atan2(o.y_m - y, o.x_m - x) + float(rng.normal(0.0, 0.25))
        else:
            x, y = pts[int(rng.integers(len(pts)))]
            yaw = float(rng.uniform(-math.pi, math.pi))
        out.append((float(x), float(y), yaw))
    return out


def collect(
    seeds: Sequence[int], frames: int, profile: str, threshold: float
) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """Views (one row per goal label and visible instance per frame) and detections.

    Returns
    -------
    (views, detections)
        ``views`` rows: ``key`` (house, label, instance), ``frame``, ``true`` (the instance is
        of the label's category), ``hit``, ``alike``, ``distance_m``, ``pixels``.
        ``detections`` rows: ``label``, ``score``, ``distance_m``, ``pixels``, ``true``,
        ``category`` (what it fell on; ``"background"`` for none).
    """
    from openfmnav.config import OraclePerceptConfig, SimConfig
    from openfmnav.envs.sim.env import SimEnv
    from openfmnav.foundation.backends.oracle import OraclePerceiver, visible_instances
    from openfmnav.foundation.lookalikes import lookalikes
    from openfmnav.language.vocabulary import load_vocabulary

    vocab = load_vocabulary()
    perceiver = OraclePerceiver(OraclePerceptConfig(profile=profile), vocabulary=vocab)
    env = SimEnv(SimConfig(), episodes=[])
    views: list[dict[str, Any]] = []
    dets: list[dict[str, Any]] = []
    try:
        for seed in seeds:
            house = env.load_house(int(seed), house_size(int(seed)))
            perceiver.reset(int(seed))
            cat_of = {o.instance_id: vocab.canonical(o.category) for o in house.objects}
            goals = sorted(set(cat_of.values()))
            alike = {g: set(lookalikes(g, vocab)) for g in goals}
            asked = sorted(set(goals) | {x for g in goals for x in alike[g]})
            rng = np.random.default_rng([int(seed), 0xCA1])
            taken: set[tuple[str, int]] = set()
            for k, (x, y, yaw) in enumerate(_poses(env, rng, frames)):
                obs = env.render_view(x, y, yaw)
                sem = obs.semantic
                assert sem is not None  # render_view draws the instance channel by default
                ids = np.asarray(sem.instance_ids)
                depth = np.asarray(obs.depth_m)
                vis = visible_instances(sem, perceiver.config.min_pixels)
                info: dict[int, tuple[float, int]] = {}
                for inst, n in vis:
                    d = depth[ids == inst]
                    d = d[np.isfinite(d) & (d > 0)]
                    info[inst] = (float(np.median(d)) if d.size else 6.0, n)
                on: dict[str, set[int]] = defaultdict(set)  # label -> instances detected as it
                for det in perceiver.detect(obs, asked):
                    if det.score < threshold:
                        continue
                    own = ids[det.mask]
                    own = own[own >= 0]
                    inst = -1
                    if own.size:
                        vals, counts = np.unique(own, return_counts=True)
                        j = int(np.argmax(counts))
                        if counts[j] >= OWN_SHARE * det.mask.sum() and int(vals[j]) in info:
                            inst = int(vals[j])
                    lab = vocab.canonical(det.label)
                    if inst >= 0:
                        on[lab].add(inst)
                        dist, npx = info[inst]
                    else:
                        d = depth[det.mask]
                        d = d[np.isfinite(d) & (d > 0)]
                        dist, npx = (float(np.median(d)) if d.size else 6.0), int(det.mask.sum())
                    dets.append(
                        {
                            "label": lab,
                            "score": float(det.score),
                            "distance_m": dist,
                            "pixels": npx,
                            "true": inst >= 0 and cat_of[inst] == lab,
                            "category": cat_of[inst] if inst >= 0 else "background",
                        }
                    )
                for g in goals:
                    for inst, (dist, npx) in info.items():
                        # A view of a non-target counts from its first detection as the label
                        # on (no candidate exists before): the rest would only fill memory.
                        hit = inst in on[g]
                        if cat_of[inst] != g:
                            if hit:
                                taken.add((g, inst))
                            elif (g, inst) not in taken:
                                continue
                        views.append(
                            {
                                "key": (int(seed), g, inst),
                                "frame": k,
                                "true": cat_of[inst] == g,
                                "category": cat_of[inst],
                                "hit": hit,
                                "alike": any(inst in on[m] for m in alike[g]),
                                "distance_m": dist,
                                "pixels": npx,
                            }
                        )
            log.info("house %d: %d views, %d detections so far", seed, len(views), len(dets))
    finally:
        env.close()
    return views, dets


def _features(rows: Sequence[dict[str, Any]], names: Sequence[str]) -> np.ndarray:
    from openfmnav.verification.belief import feature_row

    return np.array([feature_row(r, names) for r in rows], dtype=np.float64)


def _logistic(rows: Sequence[dict[str, Any]], target: str, names: Sequence[str]) -> dict[str, Any]:
    """A logistic regression of ``row[target]`` on the named features, as JSON."""
    from sklearn.linear_model import LogisticRegression

    if len(rows) < 20 or len({bool(r[target]) for r in rows}) < 2:
        raise ValueError(f"too few rows ({len(rows)}) or one outcome only to fit {target!r}")
    x = _features(rows, names)
    y = np.array([bool(r[target]) for r in rows])
    m = LogisticRegression(C=10.0, max_iter=1000).fit(x, y)
    p = m.predict_proba(x)[:, 1]
    return {
        "features": list(names),
        "coef": [round(float(c), 5) for c in m.coef_[0]],
        "intercept": round(float(m.intercept_[0]), 5),
        "rows": len(rows),
        "rate": round(float(y.mean()), 4),
        "brier": round(float(np.mean((p - y) ** 2)), 4),
    }


def _sequence_rows(
    views: list[dict[str, Any]], alike_of: dict[str, set[str]]
) -> dict[str, list[dict[str, Any]]]:
    """Split views into the sets the hit / alike models are fitted on: of ``true`` instances
    (all views), and of ``alike`` (a look-alike category of the label, by the agent's table,
    either way round) and ``other`` instances from their first detection as the label on."""
    by_key: dict[tuple[int, str, int], list[dict[str, Any]]] = defaultdict(list)
    for v in views:
        by_key[v["key"]].append(v)
    out: dict[str, list[dict[str, Any]]] = {h: [] for h in HYPOTHESES}
    for (_seed, label, _inst), seq in by_key.items():
        seq.sort(key=lambda r: r["frame"])
        kind = _kind(label, seq[0]["category"], alike_of)
        first_hit = next((i for i, r in enumerate(seq) if r["hit"]), None)
        if kind != "true" and first_hit is None:
            continue  # never taken for the label: no candidate would exist
        # A false candidate exists from its first detection on: views after it.
        start = 0 if kind == "true" else first_hit + 1  # type: ignore[operator]
        seen = any(r["alike"] for r in seq[:start])
        for r in seq[start:]:
            out[kind].append({**r, "alike_before": float(seen)})
            seen = seen or r["alike"]
    return out


def _kind(label: str, category: str, alike_of: dict[str, set[str]]) -> str:
    """``true``, ``alike`` or ``other``: what an instance of ``category`` is to ``label``."""
    if category == label:
        return "true"
    if category in alike_of.get(label, set()) or label in alike_of.get(category, set()):
        return "alike"
    return "other"


def fit(views: list[dict[str, Any]], dets: list[dict[str, Any]]) -> dict[str, Any]:
    """The models (JSON-able) from :func:`collect`'s rows."""
    from openfmnav.foundation.lookalikes import lookalikes

    labels = {v["key"][1] for v in views} | {d["label"] for d in dets}
    labels |= {v["category"] for v in views} | {d["category"] for d in dets}
    alike_of = {lab: set(lookalikes(lab)) for lab in labels if lab != "background"}
    sets = _sequence_rows(views, alike_of)
    confusions: dict[str, dict[str, int]] = defaultdict(lambda: defaultdict(int))
    for d in dets:
        if not d["true"]:
            confusions[d["label"]][d["category"]] += 1
    table = {
        lab: dict(sorted(c.items(), key=lambda kv: (-kv[1], kv[0]))[:6])
        for lab, c in sorted(confusions.items())
    }
    false_dets = [
        {**d, "alike": _kind(d["label"], d["category"], alike_of) == "alike"}
        for d in dets
        if not d["true"]
    ]
    out: dict[str, Any] = {}
    for h in HYPOTHESES:
        out[f"hit_{h}"] = _logistic(sets[h], "hit", FEATURES["hit"])
        out[f"alike_{h}"] = _logistic(sets[h], "alike", FEATURES["alike"])
    out["first"] = _logistic(dets, "true", FEATURES["first"])
    out["first_alike"] = _logistic(false_dets, "alike", FEATURES["first"])
    out["confusions"] = table
    return out


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--profile", default="realistic")
    p.add_argument("--seeds", default=f"{DEV_SEEDS[0]}-{DEV_SEEDS[-1]}", help="e.g. 1100-1119")
    p.add_argument("--frames", type=int, default=FRAMES_PER_HOUSE, help="frames per house")
    p.add_argument("--out", default=None, help=f"output JSON (default: the package's {MODEL_FILE})")
    args = p.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    lo, _, hi = args.seeds.partition("-")
    seeds = list(range(int(lo), int(hi or lo) + 1))
    if any(5000 <= s <= 9999 for s in seeds):
        raise SystemExit(f"--seeds {args.seeds}: 5000-9999 are reserved for outside checks")
    from openfmnav.config import AgentConfig

    threshold = AgentConfig().detection_threshold
    t0 = time.monotonic()
    views, dets = collect(seeds, args.frames, args.profile, threshold)
    model = fit(views, dets)
    seconds = time.monotonic() - t0
    model["fitted_on"] = {
        "profile": args.profile,
        "house_seeds": f"{seeds[0]}-{seeds[-1]}",
        "house_sizes": "large, every seed = 4 mod 5 standard",
        "frames_per_house": args.frames,
        "views": len(views),
        "detections": len(dets),
        "detection_threshold": threshold,
        "commit": _commit(),
        "seconds": round(seconds, 1),
        "command": "python -m openfmnav.tuning.fit_detector",
    }
    model["version"] = 1
    out = Path(args.out) if args.out else Path(__file__).parent / MODEL_FILE
    out.write_text(json.dumps(model, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    load_detector_model(out)  # what was written must load
    log.info("wrote %s (%d views, %d detections, %.0f s)", out, len(views), len(dets), seconds)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
