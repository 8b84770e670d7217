"""Summary figures of a run of goal sequences (GOAT-Bench's per-goal view) and their tables.

:func:`sequence_summary` is the ``sequence`` section of ``summary.json``
(:func:`openfmnav.eval.summary.summarize` adds it when the records carry ``sequence_id``,
:mod:`openfmnav.eval.sequence_run`). Every goal is one record and counts once; an errored or
not-run goal counts as a failure (success and SPL 0), as errored episodes do. SPL is the
simulator's, from where the goal before ended (the goal's own start). Groups, each
``{"n", "success", "spl", "path_ratio", "n_path_ratio"}`` with a mean and 95% interval per
figure (Wilson for success, Student-t for SPL and the path ratio)::

    sequence.goals          every goal
    sequence.later_goals    goals 2 and later (goal_index >= 1)
    sequence.seen_before    goals a target of which was in view near during an earlier goal
    sequence.never_seen     goals that ran and whose targets were never seen near before
    sequence.repeats        goals asking again for an earlier goal's targets
    sequence.by_position    {"1": ..., "2": ...}: per position in the sequence (1 = first)

``path_ratio`` is path length over shortest path (``metrics.path_length_m /
shortest_path_m``, at least 1, lower is better) over the *successful* goals of the group whose
shortest path is positive (``n_path_ratio`` counts them): for a failed goal the ratio says
nothing about efficiency (a goal given up early has a ratio below 1). Also ``n_sequences``,
``n_goals``, ``sequences_all_success`` (share of sequences with every goal a success),
``goals_with_memory`` (goals begun with the map of the goals before) and ``failures``
(categories counted per goal).

The names ``sequence.goals.success.mean``, ``sequence.goals.spl.mean``,
``sequence.later_goals.spl.mean`` and ``sequence.seen_before.path_ratio.mean`` are read by
other tools: keep them.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Mapping, Sequence
from typing import Any

from openfmnav.eval.failures import CATEGORIES, categorize

#: Groups of the ``sequence`` section, in table order, with the names the tables use.
GROUPS: dict[str, str] = {
    "goals": "all goals",
    "later_goals": "goals 2+",
    "seen_before": "seen before",
    "never_seen": "never seen",
    "repeats": "repeats",
}


def is_sequence_run(records: Sequence[Mapping[str, Any]]) -> bool:
    """Whether records are the goals of sequences (they carry ``sequence_id``)."""
    return any(r.get("sequence_id") is not None for r in records)


def _ok(rec: Mapping[str, Any]) -> bool:
    return rec.get("status") == "ok"


def _value(rec: Mapping[str, Any], key: str) -> float:
    """A per-goal metric, 0 for an errored goal or a missing or non-finite value."""
    if not _ok(rec):
        return 0.0
    v = (rec.get("metrics") or {}).get(key)
    if v is None:
        return 0.0
    v = float(v)
    return v if math.isfinite(v) else 0.0


def path_ratio(rec: Mapping[str, Any]) -> float | None:
    """Path length over shortest path of one successful goal; None if it failed or errored,
    has no positive shortest path (it started at a view point of its target) or no path
    length."""
    if not _ok(rec) or _value(rec, "success") <= 0.5:
        return None
    shortest = rec.get("shortest_path_m")
    length = (rec.get("metrics") or {}).get("path_length_m")
    if shortest is None or length is None:
        return None
    shortest, length = float(shortest), float(length)
    if not (math.isfinite(shortest) and shortest > 0 and math.isfinite(length)):
        return None
    return length / shortest


def group_stats(recs: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """``n``, ``success``, ``spl``, ``path_ratio`` (each mean and ci95) and ``n_path_ratio``."""
    from openfmnav.eval.stats import _stat, mean_interval, wilson_interval

    n = len(recs)
    k = sum(1 for r in recs if _value(r, "success") > 0.5)
    lo, hi = wilson_interval(k, n)
    m, slo, shi = mean_interval([_value(r, "spl") for r in recs])
    ratios = [q for r in recs if (q := path_ratio(r)) is not None]
    pm, plo, phi = mean_interval(ratios)
    return {
        "n": n,
        "success": _stat(k / n if n else math.nan, lo, hi),
        "spl": _stat(m, max(0.0, slo) if math.isfinite(slo) else slo, min(1.0, shi)),
        "path_ratio": _stat(pm, max(0.0, plo) if math.isfinite(plo) else plo, phi),
        "n_path_ratio": len(ratios),
    }


def sequence_summary(records: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The ``sequence`` section of a summary (module docstring), from goal records."""
    goals = [r for r in records if r.get("sequence_id") is not None]
    index = [int(r.get("goal_index") or 0) for r in goals]
    groups: dict[str, list[Mapping[str, Any]]] = {
        "goals": goals,
        "later_goals": [r for r, i in zip(goals, index, strict=True) if i >= 1],
        "seen_before": [r for r in goals if r.get("seen_before") is True],
        "never_seen": [r for r in goals if r.get("seen_before") is False],
        "repeats": [r for r in goals if r.get("repeat_of") is not None],
    }
    out: dict[str, Any] = {name: group_stats(v) for name, v in groups.items()}
    by_seq: dict[str, list[Mapping[str, Any]]] = {}
    for r in goals:
        by_seq.setdefault(str(r["sequence_id"]), []).append(r)
    out["n_sequences"] = len(by_seq)
    out["n_goals"] = len(goals)
    all_ok = sum(1 for v in by_seq.values() if all(_value(r, "success") > 0.5 for r in v))
    out["sequences_all_success"] = round(all_ok / len(by_seq), 4) if by_seq else None
    out["goals_with_memory"] = sum(1 for r in goals if r.get("memory"))
    positions = sorted(set(index))
    out["by_position"] = {
        str(p + 1): group_stats([r for r, i in zip(goals, index, strict=True) if i == p])
        for p in positions
    }
    failures = Counter(r.get("failure") or categorize(r) for r in goals)
    out["failures"] = {c: failures.get(c, 0) for c in CATEGORIES}
    return out


# ----------------------------------------------------------------------------------------------
# Tables


def _cell(stat: Mapping[str, Any] | None, rate: bool, digits: int = 3) -> str:
    from openfmnav.eval.stats import _fmt_mean, _fmt_rate

    if not stat:
        return "-"
    return _fmt_rate(stat) if rate else _fmt_mean(stat, digits)


def sequence_rows(s: Mapping[str, Any]) -> list[str]:
    """One run's cells of the sequence table (after its name); ``-`` for a run of episodes."""
    seq = s.get("sequence")
    n_cols = 2 + 2 + 1 + 4 * 2
    if not isinstance(seq, Mapping):
        return ["-"] * n_cols
    g, later = seq.get("goals") or {}, seq.get("later_goals") or {}
    cells = [str(seq.get("n_sequences", 0)), str(seq.get("n_goals", 0))]
    cells += [_cell(g.get("success"), True), _cell(g.get("spl"), False)]
    cells += [_cell(later.get("spl"), False)]
    for name in ("seen_before", "never_seen"):
        e = seq.get(name) or {}
        cells += [
            str(e.get("n", 0)),
            _cell(e.get("success"), True).split(" ")[0],
            _cell(e.get("spl"), False).split(" ")[0],
            _cell(e.get("path_ratio"), False, 2),
        ]
    return cells


SEQUENCE_HEADER: tuple[str, ...] = (
    "run",
    "sequences",
    "goals",
    "goal SR % [95% CI]",
    "goal SPL [95% CI]",
    "goals 2+ SPL [95% CI]",
    "seen before n",
    "SR %",
    "SPL",
    "path / shortest [95% CI]",
    "never seen n",
    "SR %",
    "SPL",
    "path / shortest [95% CI]",
)


def position_header(rows: Sequence[tuple[str, Mapping[str, Any]]]) -> list[str]:
    """Column names of the per-position table: ``goal 1`` ... up to the longest sequence."""
    longest = max(
        (len((s.get("sequence") or {}).get("by_position") or {}) for _, s in rows), default=0
    )
    return ["run", *(f"goal {p}" for p in range(1, longest + 1))]


def position_cells(s: Mapping[str, Any], n_positions: int) -> list[str]:
    """``SR % / SPL (n)`` per position of one run (``-`` where it has no such goal)."""
    by_pos = (s.get("sequence") or {}).get("by_position") or {}
    cells = []
    for p in range(1, n_positions + 1):
        e = by_pos.get(str(p))
        if not e or not e.get("n"):
            cells.append("-")
            continue
        sr, spl = (e.get("success") or {}).get("mean"), (e.get("spl") or {}).get("mean")
        sr_text = "-" if sr is None else f"{100 * sr:.0f}"
        spl_text = "-" if spl is None else f"{spl:.2f}"
        cells.append(f"{sr_text} / {spl_text} ({e['n']})")
    return cells


def sequence_tables(rows: Sequence[tuple[str, Mapping[str, Any]]], grid: Any) -> list[str]:
    """Text lines of the sequence tables of ``rows`` (none if no run is of sequences).

    ``grid`` lays out a header row and data rows (:func:`openfmnav.eval.summary._grid`).
    """
    if not any(isinstance(s.get("sequence"), Mapping) for _, s in rows):
        return []
    lines = [list(SEQUENCE_HEADER)] + [[name, *sequence_rows(s)] for name, s in rows]
    head = position_header(rows)
    pos = [head] + [[name, *position_cells(s, len(head) - 1)] for name, s in rows]
    return (
        [
            "",
            "Goal sequences (per goal; SPL from where the goal before ended; seen before: a "
            "target was in view within 3 m during an earlier goal; path / shortest: successful "
            "goals):",
        ]
        + grid(lines)
        + ["", "Per position in the sequence (SR % / SPL (goals)):"]
        + grid(pos)
    )
