"""Aggregate episode records into a summary (means with 95% confidence intervals) and tables.

Conventions:

* ``n`` counts every episode of the run, errors included; an episode that errored counts as a
  failure (success, success_1m, SPL and SoftSPL 0) and has no distance to goal.
* Success rates get Wilson score intervals; SPL, SoftSPL and distance get Student-t intervals
  of the mean.
* Model usage is per episode: the mean over episodes of each role's calls, tokens, cost and
  cache hits; the table's "LLM calls/ep" counts propose, discover and reason calls (perception
  runs every step by design); ``reason_calls_vs_schedule`` divides the Reasoner calls by the
  paper's schedule (one call every δ steps, ``ceil(steps / δ)``).
* ``detection_split`` counts the ``detection`` failures by kind
  (:func:`openfmnav.eval.failures.detection_kind`: look-alike, random false positive, target
  missed in view, other).
* A run of goal sequences (records with ``sequence_id``) gets a ``sequence`` section: per-goal
  success and SPL, goals 2 and later, seen-before vs never-seen goals, per position
  (:mod:`openfmnav.eval.sequence_summary`); every other figure counts goals as episodes.
* The summary depends only on the records (in episode-id order), not on timing, so a killed and
  resumed run has the same summary as an uninterrupted one; wall-clock figures sit apart under
  ``timing``.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from openfmnav.eval.failures import CATEGORIES, DETECTION_KINDS, categorize, detection_kind
from openfmnav.eval.stats import (  # noqa: F401 - mean_interval, wilson_interval: public here
    _fmt_mean,
    _fmt_rate,
    _stat,
    mean_interval,
    wilson_interval,
)

RATE_METRICS: tuple[str, ...] = ("success", "success_1m")
MEAN_METRICS: tuple[str, ...] = ("spl", "soft_spl", "distance_to_goal_m")


def _metric(rec: Mapping[str, Any], key: str) -> float | None:
    if rec.get("status") != "ok":
        return None
    v = (rec.get("metrics") or {}).get(key)
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def summarize(
    records: Iterable[Mapping[str, Any]],
    *,
    episode_ids: Sequence[str] | None = None,
    run: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """Summary of a run's records.

    Parameters
    ----------
    records : iterable of mapping
        Episode records (:func:`openfmnav.eval.runner.run_episode`).
    episode_ids : sequence of str, optional
        Restrict to these episodes (the run's list); a later record of an episode replaces an
        earlier one.
    run : mapping, optional
        Copied into the summary as ``run`` (agent, ablations, episode source).
    """
    by_id: dict[str, Mapping[str, Any]] = {}
    for rec in records:
        by_id[str(rec["episode_id"])] = rec
    ids = list(episode_ids) if episode_ids is not None else sorted(by_id)
    recs = [by_id[i] for i in ids if i in by_id]
    n = len(recs)
    out: dict[str, Any] = {"run": dict(run or {}), "n": n}
    out["n_errors"] = sum(1 for r in recs if r.get("status") != "ok")
    out["n_missing"] = len(ids) - n
    metrics: dict[str, Any] = {}
    for key in RATE_METRICS:
        k = sum(1 for r in recs if (_metric(r, key) or 0.0) > 0.5)
        lo, hi = wilson_interval(k, n)
        metrics[key] = _stat(k / n if n else math.nan, lo, hi)
    for key in MEAN_METRICS:
        if key == "distance_to_goal_m":
            vals = [v for r in recs if (v := _metric(r, key)) is not None]
        else:
            vals = [_metric(r, key) or 0.0 for r in recs]
        m, lo, hi = mean_interval(vals)
        # All of these are non-negative (SPL and SoftSPL at most 1): clip the interval.
        lo = max(0.0, lo) if math.isfinite(lo) else lo
        if key != "distance_to_goal_m" and math.isfinite(hi):
            hi = min(1.0, hi)
        metrics[key] = _stat(m, lo, hi)
    out["metrics"] = metrics
    out["steps_mean"] = round(sum(int(r.get("steps") or 0) for r in recs) / n, 2) if n else None

    failures = Counter(r.get("failure") or categorize(r) for r in recs)
    out["failures"] = {c: failures.get(c, 0) for c in CATEGORIES}
    split = Counter(kind for r in recs if (kind := detection_kind(r)) is not None)
    out["detection_split"] = {k: split.get(k, 0) for k in DETECTION_KINDS}

    out["models"] = _model_usage(recs)
    kinds: dict[str, list[Mapping[str, Any]]] = {}
    for r in recs:
        kinds.setdefault(str(r.get("kind") or "unknown"), []).append(r)
    out["by_kind"] = {
        k: {
            "n": len(v),
            "success": round(sum(1 for r in v if (_metric(r, "success") or 0) > 0.5) / len(v), 4),
            "spl": round(sum(_metric(r, "spl") or 0.0 for r in v) / len(v), 4),
        }
        for k, v in sorted(kinds.items())
    }
    from openfmnav.eval.sequence_summary import is_sequence_run, sequence_summary

    if is_sequence_run(recs):
        out["sequence"] = sequence_summary(recs)
    return out


def _model_usage(recs: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    n = len(recs)
    if n == 0:
        return {}
    roles: dict[str, dict[str, float]] = {}
    calls: dict[str, float] = {}
    fallbacks: dict[str, int] = {}
    for r in recs:
        agent = r.get("agent") or {}
        for role, usage in (agent.get("usage") or {}).items():
            if role == "total":  # the roles' own sum; recomputed below
                continue
            c = roles.setdefault(role, {})
            for k, v in (usage or {}).items():
                if isinstance(v, (int, float)) and not isinstance(v, bool):
                    c[k] = c.get(k, 0.0) + v
        for k, v in (agent.get("calls") or {}).items():
            if isinstance(v, (int, float)):
                calls[k] = calls.get(k, 0.0) + v
        for k, v in (agent.get("fallbacks") or {}).items():
            fallbacks[k] = fallbacks.get(k, 0) + int(v)
    out: dict[str, Any] = {
        "per_episode": {
            role: {k: round(v / n, 4) for k, v in sorted(c.items())}
            for role, c in sorted(roles.items())
        },
        "agent_calls_per_episode": {k: round(v / n, 3) for k, v in sorted(calls.items())},
        "fallbacks_per_episode": {k: round(v / n, 3) for k, v in sorted(fallbacks.items())},
    }
    tokens = sum(c.get("prompt_tokens", 0) + c.get("completion_tokens", 0) for c in roles.values())
    out["tokens_per_episode"] = round(tokens / n, 2)
    out["cost_usd_per_episode"] = round(sum(c.get("cost_usd", 0.0) for c in roles.values()) / n, 6)
    out["model_calls_per_episode"] = round(sum(c.get("calls", 0) for c in roles.values()) / n, 3)
    # Calls of the language roles (propose, discover, reason): what costs money with an API
    # (perception runs every step by design).
    out["language_calls_per_episode"] = round(
        sum(c.get("calls", 0) for role, c in roles.items() if role not in ("percept",)) / n, 3
    )
    sched = calls.get("reason_schedule", 0)
    out["reason_calls_vs_schedule"] = round(calls.get("reason", 0) / sched, 4) if sched else None
    return out


# ----------------------------------------------------------------------------------------------
# Tables


def run_name(summary: Mapping[str, Any]) -> str:
    """``openfmnav``, ``openfmnav w/o discovery``, ``fbe``, ... from a summary's run info."""
    run = summary.get("run") or {}
    name = str(run.get("agent") or "?")
    abl = run.get("ablations") or []
    if abl:
        name += " w/o " + "+".join(abl)
    return name


#: Episode kinds in table order, with their column names.
KIND_NAMES: dict[str, str] = {
    "objectnav": "ObjectNav",
    "demand": "demand",
    "attribute": "attribute",
}

#: Failure categories with the words the table uses.
FAILURE_NAMES: dict[str, str] = {
    "collision": "collision",
    "exploration": "exploration",
    "detection": "detection",
    "stop_too_far": "stopped too far",
    "error": "error",
}

#: Detection failures split by what the agent stopped at (``detection_split``).
DETECTION_NAMES: dict[str, str] = {
    "lookalike": "detection: stopped at a look-alike",
    "false_positive": "detection: stopped at a random false positive",
    "missed_in_view": "detection: target missed in view",
    "other": "detection: other",
}


def _grid(lines: list[list[str]]) -> list[str]:
    widths = [max(len(row[i]) for row in lines) for i in range(len(lines[0]))]
    out = []
    for j, row in enumerate(lines):
        out.append(
            "  ".join(
                c.ljust(w) if i == 0 else c.rjust(w)
                for i, (c, w) in enumerate(zip(row, widths, strict=True))
            ).rstrip()
        )
        if j == 0:
            out.append("  ".join("-" * w for w in widths))
    return out


def summary_cells(s: Mapping[str, Any]) -> list[str]:
    """One run's cells of the main table (after its name), as text: episodes, SR [CI], SR
    within 1 m, SPL [CI], SoftSPL, distance to target [CI], LLM calls per episode, Reasoner
    calls per scheduled call. Shared by the text table and the HTML report."""
    m = s.get("metrics") or {}
    models = s.get("models") or {}
    ratio = models.get("reason_calls_vs_schedule")
    return [
        str(s.get("n", 0)),
        _fmt_rate(m.get("success", {})),
        _fmt_rate(m.get("success_1m", {})).split(" ")[0],
        _fmt_mean(m.get("spl", {})),
        _fmt_mean(m.get("soft_spl", {})),
        _fmt_mean(m.get("distance_to_goal_m", {}), 2),
        f"{models.get('language_calls_per_episode', 0):.1f}" if models else "-",
        f"{ratio:.2f}" if isinstance(ratio, (int, float)) else "-",
    ]


def format_table(rows: Sequence[tuple[str, Mapping[str, Any]]]) -> str:
    """Text tables of several runs: the paper's Table 1/2 shape with 95% intervals, then
    success and SPL per episode kind and the failure categories.

    Every interval is written ``mean [low, high]`` (Wilson for rates, Student-t for means,
    clipped to the metric's range, so not always symmetric). Runs of goal sequences add the
    sequence tables (:func:`openfmnav.eval.sequence_summary.sequence_tables`).

    Parameters
    ----------
    rows : sequence of (name, summary)
    """
    header = [
        "run",
        "episodes",
        "SR % [95% CI]",
        "SR within 1 m %",
        "SPL [95% CI]",
        "SoftSPL",
        "distance to target m [95% CI]",
        "LLM calls / episode",
        "Reasoner calls / schedule",
    ]
    lines = [header]
    for name, s in rows:
        lines.append([name, *summary_cells(s)])
    kinds = [k for k in KIND_NAMES if any(k in (s.get("by_kind") or {}) for _, s in rows)]
    kinds += sorted({k for _, s in rows for k in (s.get("by_kind") or {})} - set(kinds))
    header2 = ["run"]
    for k in kinds:
        header2 += [f"{KIND_NAMES.get(k, k)} n", f"{KIND_NAMES.get(k, k)} SR %", "SPL"]
    header2 += list(FAILURE_NAMES.values())
    split = any(s.get("detection_split") for _, s in rows)
    if split:
        header2 += list(DETECTION_NAMES.values())
    lines2 = [header2]
    for name, s in rows:
        bk = s.get("by_kind") or {}
        f = s.get("failures") or {}
        row = [name]
        for k in kinds:
            e = bk.get(k)
            row += (
                [str(e["n"]), f"{100 * e['success']:.1f}", f"{e['spl']:.3f}"]
                if e
                else ["0", "-", "-"]
            )
        row += [str(f.get(k, 0)) for k in FAILURE_NAMES]
        if split:
            d = s.get("detection_split") or {}
            row += [str(d.get(k, 0)) if d else "-" for k in DETECTION_NAMES]
        lines2.append(row)
    from openfmnav.eval.sequence_summary import sequence_tables

    return "\n".join(
        _grid(lines)
        + ["", "Per episode kind (episodes, SR %, SPL), then failures (episodes per category):"]
        + _grid(lines2)
        + sequence_tables(rows, _grid)
    )
