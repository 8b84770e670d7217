"""Goal identity and field keys: which changes of a goal count as a new goal or a new field."""

import math

import numpy as np
import pytest

from openfmnav.mapping.grid import Grid
from openfmnav.planning.goals import (
    ObjectGoal,
    PointGoal,
    field_key,
    goal_cells,
    goal_identity,
    wrap_angle,
)


def test_point_goal_identity_is_coarse_and_its_field_key_fine():
    a, b = PointGoal((1.0, 2.0)), PointGoal((1.04, 2.0))
    assert goal_identity(a) == goal_identity(b)  # same frontier, drifted 4 cm
    assert field_key(a) != field_key(b)  # but a new field
    assert goal_identity(a) != goal_identity(PointGoal((1.5, 2.0)))
    assert field_key(a) != field_key(PointGoal((1.0, 2.0), reach_m=0.3))


def test_object_identity_survives_growth_and_key_changes_with_size():
    small = ObjectGoal("chair", np.array([[100, 100], [100, 101]]))
    grown = ObjectGoal("chair", np.array([[r, c] for r in range(99, 103) for c in range(99, 103)]))
    assert goal_identity(small) == goal_identity(grown)
    assert field_key(small) != field_key(grown)  # 2 -> 16 cells: three doublings
    assert field_key(small) == field_key(ObjectGoal("chair", small.cells.copy()))
    assert goal_identity(small) != goal_identity(ObjectGoal("tv", small.cells))


def test_goal_validation_and_cells():
    with pytest.raises(ValueError, match="finite"):
        PointGoal((math.nan, 0.0))
    with pytest.raises(ValueError, match="at least one cell"):
        ObjectGoal("x", np.zeros((0, 2)))
    grid = Grid.centered((0.0, 0.0), 10.0, 0.05)
    (cell,) = goal_cells(grid, PointGoal((0.3, -0.2)))
    assert tuple(cell) == grid.point_to_cell(0.3, -0.2)


def test_wrap_angle():
    assert wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    assert wrap_angle(-3 * math.pi / 2) == pytest.approx(math.pi / 2)
    assert wrap_angle(0.25) == pytest.approx(0.25)
