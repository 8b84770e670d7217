"""Cell boxes and crops (mapping/crops.py), and the footprint radius read from robot.*."""

import math

import numpy as np
import pytest

from openfmnav.config import config_from_dict
from openfmnav.mapping import VSSM
from openfmnav.mapping.crops import (
    box_of,
    boxes_overlap,
    cell_centres,
    local_window,
    square_box,
    union_box,
)
from openfmnav.mapping.grid import Grid
from openfmnav.types import CameraIntrinsics, Observation, Pose

GRID = Grid.centered((0.0, 0.0), 2.0, 0.1)  # 20 x 20 cells of 10 cm


def test_square_box_is_the_disc_crop_clipped_to_the_map():
    # 0.25 m is 2.5 cells: rounded up to 3 on each side of the centre cell.
    assert square_box(GRID, 10, 10, 0.25) == (7, 14, 7, 14)
    # Clipped at the map's corner, empty when wholly off the map.
    assert square_box(GRID, 1, 18, 0.25) == (0, 5, 15, 20)
    assert square_box(GRID, -10, 5, 0.25) is None
    assert square_box(GRID, 5, 25, 0.25) is None
    # A zero radius is the one cell.
    assert square_box(GRID, 4, 6, 0.0) == (4, 5, 6, 7)


def test_box_of_and_union_in_full_map_cells():
    mask = np.zeros((5, 6), bool)
    assert box_of(mask) is None
    mask[1, 2] = mask[3, 4] = True
    assert box_of(mask) == (1, 4, 2, 5)
    # A crop starting at row 10, column 20 of the map.
    assert box_of(mask, slice(10, 15), slice(20, 26)) == (11, 14, 22, 25)
    assert union_box(None, (1, 2, 3, 4)) == (1, 2, 3, 4)
    assert union_box((1, 2, 3, 4), None) == (1, 2, 3, 4)
    assert union_box((1, 3, 5, 6), (2, 8, 0, 4)) == (1, 8, 0, 6)
    assert union_box(None, None) is None


def test_boxes_overlap_only_when_they_share_a_cell():
    assert boxes_overlap((0, 4, 0, 4), (3, 6, 3, 6))
    assert not boxes_overlap((0, 4, 0, 4), (4, 6, 0, 4))  # half-open: touching rows only
    assert not boxes_overlap((0, 4, 0, 4), (0, 4, 4, 8))


def test_cell_centres_and_local_window():
    xs, ys = cell_centres(GRID, slice(0, 2), slice(3, 6))
    assert xs.shape in ((2, 1), (1, 3)) and (xs + ys).shape == (2, 3)
    x, y = GRID.cell_to_world(1, 5)
    assert (np.broadcast_to(xs, (2, 3))[1, 2], np.broadcast_to(ys, (2, 3))[1, 2]) == (x, y)
    # A 1 m window around the corner cell (19, 19) is shifted to lie inside the map, full size.
    assert GRID.point_to_cell(0.95, 0.95) == (19, 19)
    assert local_window(GRID, (0.95, 0.95), 1.0) == (slice(10, 20), slice(10, 20))
    assert local_window(GRID, (0.0, 0.0), 1.0) == (slice(5, 15), slice(5, 15))


def _footprint_cells(radius_m: float) -> int:
    cfg = config_from_dict({"robot": {"agent_radius_m": radius_m}})
    v = VSSM(cfg.map, center_xy=(0.0, 0.0))
    k = CameraIntrinsics(64, 48, 79.0)
    blind = np.zeros((48, 64), np.float32)  # no reading: only the footprint is explored
    v.update(Observation(np.zeros((48, 64, 3), np.uint8), blind, Pose(0.0, 0.0, 0.0), 0.0, k))
    return int(v.explored.sum())


@pytest.mark.parametrize("radius_m", [0.18, 0.3])
def test_footprint_is_the_robot_agent_radius(radius_m):
    cells = _footprint_cells(radius_m)
    disc = math.pi * (radius_m / 0.05) ** 2
    assert abs(cells - disc) < 0.15 * disc, (cells, disc)


def test_map_config_refuses_its_own_agent_radius_key():
    with pytest.raises(ValueError, match="robot.agent_radius_m"):
        config_from_dict({"map": {"agent_radius_m": 0.3}})
