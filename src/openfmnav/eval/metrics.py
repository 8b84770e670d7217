"""ObjectNav metrics: re-exported from :mod:`openfmnav.nav_metrics` for compatibility.

The metric functions live below ``envs`` and ``eval`` (the simulator computes them per episode
and must not depend on the evaluation harness); import them from :mod:`openfmnav.nav_metrics`.
"""

from openfmnav.nav_metrics import (
    SUCCESS_DISTANCE_1M,
    SUCCESS_DISTANCE_M,
    aggregate,
    distance_to_goal,
    episode_metrics,
    path_length,
    soft_spl,
    spl,
    success,
)

__all__ = [
    "SUCCESS_DISTANCE_1M",
    "SUCCESS_DISTANCE_M",
    "aggregate",
    "distance_to_goal",
    "episode_metrics",
    "path_length",
    "soft_spl",
    "spl",
    "success",
]
