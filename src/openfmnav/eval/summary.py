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
* The summary depends only on the records (in episode-id order), not on timing, so a killed and
  resumed run has the same summary as an uninterrupted one; wall-clock figures sit apart under
  ``timing``.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from scipy import stats

from openfmnav.eval.failures import CATEGORIES, DETECTION_KINDS, categorize, detection_kind

RATE_METRICS: tuple[str, ...] = ("success", "success_1m")
MEAN_METRICS: tuple[str, ...] = ("spl", "soft_spl", "distance_to_goal_m")


def wilson_interval(k: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """Wilson score interval of a proportion ``k / n`` (95% for the default ``z``)."""
    if n <= 0:
        return (math.nan, math.nan)
    p = k / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


def mean_interval(values: Sequence[float], level: float = 0.95) -> tuple[float, float, float]:
    """Mean and Student-t confidence interval; ``(nan, nan, nan)`` for no values."""
    n = len(values)
    if n == 0:
        return (math.nan, math.nan, math.nan)
    m = math.fsum(values) / n
    if n == 1:
        return (m, m, m)
    var = math.fsum((v - m) ** 2 for v in values) / (n - 1)
    half = float(stats.t.ppf(0.5 + level / 2, n - 1)) * math.sqrt(var / n)
    return (m, m - half, m + half)


def _metric(rec: Mapping[str, Any], key: str) -> float | None:
    if rec.get("status") != "ok":
        return None
    v = (rec.get("metrics") or {}).get(key)
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def _stat(m: float, lo: float, hi: float) -> dict[str, Any]:
    def r(x: float) -> float | None:
        return None if not math.isfinite(x) else round(x, 4)

    return {"mean": r(m), "ci95": [r(lo), r(hi)]}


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


def _fmt_rate(stat: Mapping[str, Any]) -> str:
    m = stat.get("mean")
    lo, hi = stat.get("ci95", [None, None])
    if m is None:
        return "-"
    if lo is None or hi is None:
        return f"{100 * m:.1f}"
    return f"{100 * m:.1f} [{100 * lo:.0f},{100 * hi:.0f}]"


def _fmt_mean(stat: Mapping[str, Any], digits: int = 3) -> str:
    m = stat.get("mean")
    lo, hi = stat.get("ci95", [None, None])
    if m is None:
        return "-"
    if lo is None or hi is None or lo == hi:
        return f"{m:.{digits}f}"
    return f"{m:.{digits}f}±{(hi - lo) / 2:.{digits}f}"


def run_name(summary: Mapping[str, Any]) -> str:
    """``openfmnav``, ``openfmnav w/o discovery``, ``fbe``, ... from a summary's run info."""
    run = summary.get("run") or {}
    name = str(run.get("agent") or "?")
    abl = run.get("ablations") or []
    if abl:
        name += " w/o " + "+".join(abl)
    return name


def format_table(rows: Sequence[tuple[str, Mapping[str, Any]]]) -> str:
    """One text table of several runs: the paper's Table 1/2 shape plus CIs and usage.

    Parameters
    ----------
    rows : sequence of (name, summary)
    """
    header = [
        "run",
        "n",
        "SR % [95% CI]",
        "SR@1m %",
        "SPL",
        "SoftSPL",
        "DTG m",
        "LLM calls/ep",
        "reason/sched",
        "failures (coll/expl/det/far/err)",
        "det (alike/fp/miss/other)",
    ]
    lines = [header]
    for name, s in rows:
        m = s.get("metrics") or {}
        f = s.get("failures") or {}
        d = s.get("detection_split") or {}
        models = s.get("models") or {}
        ratio = models.get("reason_calls_vs_schedule")
        lines.append(
            [
                name,
                str(s.get("n", 0)),
                _fmt_rate(m.get("success", {})),
                _fmt_rate(m.get("success_1m", {})).split(" ")[0],
                _fmt_mean(m.get("spl", {})),
                _fmt_mean(m.get("soft_spl", {})),
                _fmt_mean(m.get("distance_to_goal_m", {}), 2),
                f"{models.get('language_calls_per_episode', 0):.1f}" if models else "-",
                f"{ratio:.2f}" if isinstance(ratio, (int, float)) else "-",
                "/".join(
                    str(f.get(k, 0))
                    for k in ("collision", "exploration", "detection", "stop_too_far", "error")
                ),
                "/".join(str(d.get(k, 0)) for k in DETECTION_KINDS) if d else "-",
            ]
        )
    widths = [max(len(row[i]) for row in lines) for i in range(len(header))]
    out = []
    for j, row in enumerate(lines):
        out.append(
            "  ".join(
                c.ljust(w) if i == 0 else c.rjust(w)
                for i, (c, w) in enumerate(zip(row, widths, strict=True))
            )
        )
        if j == 0:
            out.append("  ".join("-" * w for w in widths))
    return "\n".join(out)
