"""The scan matcher: a frame that lands off the mapped walls is shifted back onto them; a frame
that fits every shift (one straight wall, open floor) moves nothing."""

from __future__ import annotations

import numpy as np
import pytest

from openfmnav.mapping.grid import Grid
from openfmnav.mapping.projection import ProjectedFrame
from openfmnav.mapping.relocalize import ScanMatcher

CELL = 0.05


def frame_of(points_xy: np.ndarray, camera_xy=(0.0, 0.0)) -> ProjectedFrame:
    """A projected frame whose obstacle points are ``points_xy`` (n, 2)."""
    n = len(points_xy)
    x = points_xy[:, 0].astype(np.float32).reshape(1, n)
    y = points_xy[:, 1].astype(np.float32).reshape(1, n)
    ones = np.ones((1, n), bool)
    empty = np.zeros(0, np.float32)
    return ProjectedFrame(
        rows_px=np.zeros((1, n), np.int64),
        cols_px=np.arange(n).reshape(1, n),
        x_m=x,
        y_m=y,
        z_m=np.full((1, n), 1.5, np.float32),  # wall height: matched
        valid=ones,
        obstacle=ones,
        end_x_m=empty,
        end_y_m=empty,
        bins=np.zeros(0, np.int64),
        camera_xy=camera_xy,
    )


def corner(shift_xy=(0.0, 0.0)) -> np.ndarray:
    """Points of two walls meeting at a corner, 2 m each, one point per 2 cm."""
    t = np.arange(0.0, 2.0, 0.02)
    wall_x = np.stack([t, np.full_like(t, 1.5)], axis=1)  # along x at y = 1.5
    wall_y = np.stack([np.full_like(t, 1.5), t - 0.5], axis=1)  # along y at x = 1.5
    return np.concatenate([wall_x, wall_y]) + 0.0001 + np.asarray(shift_xy)


def matcher_with(points: np.ndarray, views: int = 5) -> ScanMatcher:
    m = ScanMatcher(Grid.centered((0.0, 0.0), 8.0, CELL), window_cells=3)
    for _ in range(views):  # the same frame seen several times: strong evidence
        assert m.observe(frame_of(points)).shift_rc == (0, 0)
    return m


def test_a_frame_off_the_mapped_corner_is_shifted_back():
    m = matcher_with(corner())
    result = m.observe(frame_of(corner(shift_xy=(2 * CELL, -CELL))))
    # Rows are y, columns x: back towards the walls, at most a cell per step and axis.
    assert result.shift_rc == (1, -1)
    assert m.offset_xy == pytest.approx((-CELL, CELL))
    assert result.score_best > result.score_zero
    assert m.corrections == 1


def test_the_correction_stays_for_later_frames():
    m = matcher_with(corner())
    assert m.observe(frame_of(corner(shift_xy=(CELL, -CELL)))).shift_rc == (1, -1)
    # The next frame, projected with the correction (as the agent does), fits as it is.
    assert m.observe(frame_of(corner())).shift_rc == (0, 0)
    assert m.offset_xy == pytest.approx((-CELL, CELL))


def test_along_a_straight_wall_nothing_moves_but_across_it_does():
    t = np.arange(0.0, 3.0, 0.02)
    wall = np.stack([t - 1.5, np.full_like(t, 1.0)], axis=1) + 0.0001

    def mapped() -> ScanMatcher:
        m = ScanMatcher(Grid.centered((0.0, 0.0), 8.0, CELL), window_cells=3)
        for _ in range(5):
            m.observe(frame_of(wall))
        return m

    # Short of its ends, a wall shifted along itself fits no shift as well as any other.
    inner = wall[20:-20]
    assert mapped().observe(frame_of(inner + [2 * CELL, 0.0])).shift_rc == (0, 0)
    assert mapped().observe(frame_of(inner + [0.0, 2 * CELL])).shift_rc == (-1, 0)


def test_open_floor_and_a_first_frame_change_nothing():
    m = ScanMatcher(Grid.centered((0.0, 0.0), 8.0, CELL))
    assert m.observe(None) is None
    assert m.observe(frame_of(corner())).shift_rc == (0, 0)  # nothing mapped to match
    assert m.offset_xy == (0.0, 0.0)


def test_points_beyond_the_range_are_not_matched():
    m = ScanMatcher(Grid.centered((0.0, 0.0), 8.0, CELL), max_range_m=1.0)
    assert m.observe(frame_of(corner(), camera_xy=(1.0, 1.0))) is not None
    assert m.observe(frame_of(corner(), camera_xy=(-1.0, -1.0))) is None  # all over 1 m away


def test_seeded_from_a_map_it_matches_at_once():
    m = ScanMatcher(Grid.centered((0.0, 0.0), 8.0, CELL), window_cells=3)
    occupied = np.zeros((m.grid.rows, m.grid.cols), bool)
    r, c = m.grid.world_to_cell(corner()[:, 0], corner()[:, 1])
    occupied[r, c] = True
    m.seed_from(occupied)
    assert m.observe(frame_of(corner(shift_xy=(0.0, 2 * CELL)))).shift_rc == (-1, 0)
    with pytest.raises(ValueError, match="shape"):
        m.seed_from(occupied[:-1])
