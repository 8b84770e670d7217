"""Intervals and their text: shared by the episode summary and the sequence summary."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from scipy import stats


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


def _stat(m: float, lo: float, hi: float) -> dict[str, Any]:
    def r(x: float) -> float | None:
        return None if not math.isfinite(x) else round(x, 4)

    return {"mean": r(m), "ci95": [r(lo), r(hi)]}


def _fmt_rate(stat: Mapping[str, Any]) -> str:
    """``"66.7 [30.0, 90.3]"``: a rate in percent with its interval in the same notation as
    every other interval of the table."""
    m = stat.get("mean")
    lo, hi = stat.get("ci95", [None, None])
    if m is None:
        return "-"
    if lo is None or hi is None:
        return f"{100 * m:.1f}"
    return f"{100 * m:.1f} [{100 * lo:.1f}, {100 * hi:.1f}]"


def _fmt_mean(stat: Mapping[str, Any], digits: int = 3) -> str:
    """``"0.412 [0.301, 0.523]"``: a mean with its (possibly asymmetric, clipped) interval."""
    m = stat.get("mean")
    lo, hi = stat.get("ci95", [None, None])
    if m is None:
        return "-"
    if lo is None or hi is None or lo == hi:
        return f"{m:.{digits}f}"
    return f"{m:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"
