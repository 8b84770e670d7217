"""ObjectNav metrics with Habitat's definitions.

References
----------
* Anderson et al., "On Evaluation of Embodied Navigation Agents", arXiv:1807.06757 (2018):
  Success and SPL.
* Batra et al., "ObjectNav Revisited: On Evaluation of Embodied Agents Navigating to Objects",
  arXiv:2006.13171 (2020): view points, DistanceToGoal to the nearest view point, success
  threshold 0.1 m.
* habitat-lab, ``habitat/tasks/nav/nav.py``: ``DistanceToGoal``, ``Success``, ``SPL``,
  ``SoftSPL`` measures (the formulas below are theirs).

``success_1m`` (success with a 1.0 m threshold, as OpenFMNav's public code used) is reported
beside the official 0.1 m success, never instead of it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

#: Habitat ObjectNav success distance to the nearest view point (metres).
SUCCESS_DISTANCE_M = 0.1
#: The looser threshold of OpenFMNav's public code (metres), reported as ``success_1m``.
SUCCESS_DISTANCE_1M = 1.0


def _finite(name: str, value: float, *, nonneg: bool = True) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    if math.isnan(v) or (nonneg and v < 0):
        raise ValueError(f"{name} must be a non-negative number, got {value!r}")
    return v


def distance_to_goal(distances_to_view_points_m: Sequence[float]) -> float:
    """Habitat ``DistanceToGoal``: the geodesic distance to the nearest view point of any goal.

    Parameters
    ----------
    distances_to_view_points_m : sequence of float
        Geodesic distances (metres) from the agent to each view point of every goal instance;
        ``inf`` for unreachable ones.

    Returns
    -------
    float
        The minimum, ``inf`` if the sequence is empty or none is reachable.
    """
    vals = [_finite("distance", d) for d in distances_to_view_points_m]
    return min(vals) if vals else math.inf


def success(called_stop: bool, distance_m: float, threshold_m: float = SUCCESS_DISTANCE_M) -> float:
    """Habitat ``Success``: 1.0 if the agent called STOP within ``threshold_m`` of a view point.

    Parameters
    ----------
    called_stop : bool
        Whether the episode ended with the STOP action (not by running out of steps).
    distance_m : float
        DistanceToGoal (metres) when the episode ended.
    threshold_m : float
        Success distance; Habitat ObjectNav uses 0.1 m.

    Returns
    -------
    float
        1.0 or 0.0.
    """
    d = _finite("distance_m", distance_m)
    t = _finite("threshold_m", threshold_m)
    return 1.0 if (bool(called_stop) and d < t) else 0.0


def spl(success: float, shortest_m: float, path_m: float) -> float:
    """Habitat ``SPL`` (Anderson et al. 2018): ``S · d0 / max(d0, p)``.

    Parameters
    ----------
    success : float
        1.0 or 0.0 (or a bool).
    shortest_m : float
        ``d0``, the geodesic distance from the start to the nearest view point (metres, > 0).
    path_m : float
        ``p``, the length of the path the agent actually moved (metres).

    Returns
    -------
    float
        In [0, 1].
    """
    s = float(success)
    if s not in (0.0, 1.0):
        raise ValueError(f"success must be 0 or 1, got {success!r}")
    d0 = _finite("shortest_m", shortest_m)
    p = _finite("path_m", path_m)
    if not math.isfinite(d0):
        raise ValueError(f"shortest_m must be finite, got {shortest_m!r}")
    if s == 0.0:
        return 0.0
    denom = max(d0, p)
    return 1.0 if denom == 0.0 else s * d0 / denom


def soft_spl(final_distance_m: float, shortest_m: float, path_m: float) -> float:
    """Habitat ``SoftSPL``: ``max(0, 1 - dT / d0) · d0 / max(d0, p)``.

    Success is replaced by progress towards the goal, so an episode that ends close to the goal
    earns partial credit whether or not STOP was called.

    Parameters
    ----------
    final_distance_m : float
        ``dT``, DistanceToGoal at the end (metres).
    shortest_m : float
        ``d0``, DistanceToGoal at the start (metres).
    path_m : float
        ``p``, length of the path actually moved (metres).

    Returns
    -------
    float
        In [0, 1].
    """
    dt = _finite("final_distance_m", final_distance_m)
    d0 = _finite("shortest_m", shortest_m)
    p = _finite("path_m", path_m)
    if not math.isfinite(d0):
        raise ValueError(f"shortest_m must be finite, got {shortest_m!r}")
    if d0 == 0.0:
        return 1.0 if dt == 0.0 else 0.0
    progress = max(0.0, 1.0 - dt / d0)
    return progress * d0 / max(d0, p)


def path_length(positions_xy: Sequence[tuple[float, float]]) -> float:
    """Sum of the straight segments between consecutive positions (metres)."""
    total = 0.0
    for (x0, y0), (x1, y1) in zip(positions_xy[:-1], positions_xy[1:], strict=True):
        total += math.hypot(float(x1) - float(x0), float(y1) - float(y0))
    return total


def episode_metrics(
    *,
    called_stop: bool,
    final_distance_m: float,
    shortest_m: float,
    path_m: float,
    steps: int,
    collisions: int = 0,
    threshold_m: float = SUCCESS_DISTANCE_M,
) -> dict[str, Any]:
    """All per-episode metrics in one dict (the ``info["metrics"]`` of a finished episode).

    Keys: ``success``, ``success_1m``, ``spl``, ``soft_spl``, ``distance_to_goal_m``,
    ``path_length_m``, ``steps``, ``collisions``, ``called_stop``, ``shortest_m``.
    """
    s = success(called_stop, final_distance_m, threshold_m)
    s1 = success(called_stop, final_distance_m, SUCCESS_DISTANCE_1M)
    return {
        "success": s,
        "success_1m": s1,
        "spl": spl(s, shortest_m, path_m),
        "soft_spl": soft_spl(final_distance_m, shortest_m, path_m),
        "distance_to_goal_m": float(final_distance_m),
        "path_length_m": float(path_m),
        "steps": int(steps),
        "collisions": int(collisions),
        "called_stop": bool(called_stop),
        "shortest_m": float(shortest_m),
    }


def aggregate(records: Sequence[Mapping[str, Any]]) -> dict[str, float]:
    """Mean of each numeric metric over episodes (``success``, ``spl``, ... → their means)."""
    keys = (
        "success",
        "success_1m",
        "spl",
        "soft_spl",
        "distance_to_goal_m",
        "path_length_m",
        "steps",
        "collisions",
    )
    out: dict[str, float] = {"episodes": float(len(records))}
    for k in keys:
        vals = [float(r[k]) for r in records if r.get(k) is not None and math.isfinite(float(r[k]))]
        out[k] = sum(vals) / len(vals) if vals else math.nan
    return out
