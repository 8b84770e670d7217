import math

import pytest

from openfmnav.eval.metrics import (
    aggregate,
    distance_to_goal,
    episode_metrics,
    path_length,
    soft_spl,
    spl,
    success,
)


def test_success_needs_stop_and_threshold() -> None:
    assert success(True, 0.05) == 1.0
    assert success(True, 0.1) == 0.0  # strictly below 0.1 m, as Habitat
    assert success(False, 0.0) == 0.0
    assert success(True, 0.6, threshold_m=1.0) == 1.0


def test_spl_on_hand_made_trajectories() -> None:
    # Shortest path 4 m; the agent walks an L of 3 m + 2 m = 5 m and stops at the goal.
    path = [(0.0, 0.0), (3.0, 0.0), (3.0, 2.0)]
    p = path_length(path)
    assert p == pytest.approx(5.0)
    assert spl(1.0, 4.0, p) == pytest.approx(0.8)
    # A path shorter than d0 (cannot happen geodesically, but the formula caps at 1).
    assert spl(1.0, 4.0, 3.0) == pytest.approx(1.0)
    assert spl(0.0, 4.0, 5.0) == 0.0
    with pytest.raises(ValueError, match="success must be 0 or 1"):
        spl(0.5, 4.0, 5.0)


def test_soft_spl_on_hand_made_trajectories() -> None:
    # Started 4 m away, walked 6 m, ended 1 m away: progress 0.75, efficiency 4/6.
    assert soft_spl(1.0, 4.0, 6.0) == pytest.approx(0.75 * 4.0 / 6.0)
    # Ended further than it started: no credit.
    assert soft_spl(5.0, 4.0, 6.0) == 0.0
    # Reached exactly along the shortest path: 1.
    assert soft_spl(0.0, 4.0, 4.0) == pytest.approx(1.0)
    # Never moved: progress 0.
    assert soft_spl(4.0, 4.0, 0.0) == 0.0


def test_distance_to_goal_is_the_nearest_view_point() -> None:
    assert distance_to_goal([3.0, 1.5, math.inf]) == 1.5
    assert distance_to_goal([]) == math.inf


def test_episode_metrics_and_aggregate() -> None:
    m = episode_metrics(
        called_stop=True, final_distance_m=0.5, shortest_m=4.0, path_m=5.0, steps=40, collisions=2
    )
    assert m["success"] == 0.0 and m["success_1m"] == 1.0
    assert m["spl"] == 0.0
    assert m["soft_spl"] == pytest.approx((1 - 0.5 / 4.0) * 4.0 / 5.0)
    m2 = episode_metrics(
        called_stop=True, final_distance_m=0.0, shortest_m=4.0, path_m=8.0, steps=60
    )
    agg = aggregate([m, m2])
    assert agg["success"] == 0.5 and agg["spl"] == pytest.approx(0.25)
    assert agg["episodes"] == 2


@pytest.mark.parametrize("bad", [float("nan"), -1.0, "x"])
def test_bad_distances(bad: object) -> None:
    with pytest.raises(ValueError):
        success(True, bad)  # type: ignore[arg-type]
