"""Cell boxes and crops of the VSSM's arrays: every update and query works on one of these.

A box is ``(r0, r1, c0, c1)``, half-open, in the cells of one :class:`~openfmnav.mapping.grid.Grid`
(rows first). These are the only places that clip a crop to the map or move a crop's bounding
box back into full-map cells.
"""

from __future__ import annotations

import math

import numpy as np

from openfmnav.mapping.grid import Grid

Box = tuple[int, int, int, int]  # (r0, r1, c0, c1), half-open


def union_box(a: Box | None, b: Box | None) -> Box | None:
    """Smallest box holding both boxes (None stands for no box)."""
    if a is None:
        return b
    if b is None:
        return a
    return (min(a[0], b[0]), max(a[1], b[1]), min(a[2], b[2]), max(a[3], b[3]))


def boxes_overlap(a: Box, b: Box) -> bool:
    """Whether two half-open boxes share a cell."""
    return not (a[1] <= b[0] or a[0] >= b[1] or a[3] <= b[2] or a[2] >= b[3])


def box_of(
    mask: np.ndarray, rows: slice = slice(0, None), cols: slice = slice(0, None)
) -> Box | None:
    """Bounding box of the True cells of ``mask``, or None if there are none.

    Parameters
    ----------
    mask : np.ndarray
        (r, c) bool, a crop of the map (or the whole map).
    rows, cols : slice
        Where the crop lies in the map (``start`` is used; default: at the origin), so the box
        is in full-map cells.
    """
    rr = np.flatnonzero(mask.any(axis=1))
    if rr.size == 0:
        return None
    cc = np.flatnonzero(mask.any(axis=0))
    r, c = rows.start or 0, cols.start or 0
    return (r + int(rr[0]), r + int(rr[-1]) + 1, c + int(cc[0]), c + int(cc[-1]) + 1)


def square_box(grid: Grid, row: int, col: int, radius_m: float) -> Box | None:
    """The square of cells within ``radius_m`` (rounded up to whole cells) of cell
    ``(row, col)`` on either axis, clipped to the map; None if nothing of it is on the map.

    The crop of a disc query (the agent's footprint, the cells near a point or an object).
    """
    n = int(math.ceil(radius_m / grid.cell_m))
    r0, r1 = max(0, row - n), min(grid.rows, row + n + 1)
    c0, c1 = max(0, col - n), min(grid.cols, col + n + 1)
    if r0 >= r1 or c0 >= c1:
        return None
    return (r0, r1, c0, c1)


def cell_centres(grid: Grid, rows: slice, cols: slice) -> tuple[np.ndarray, np.ndarray]:
    """World ``x, y`` (metres) of the centres of a crop's cells, broadcast to (r, 1) and (1, c)
    (their sum broadcasts to the crop's shape)."""
    return grid.cell_to_world(
        np.arange(rows.start, rows.stop)[:, None], np.arange(cols.start, cols.stop)[None, :]
    )


def local_window(grid: Grid, center_xy: tuple[float, float], size_m: float) -> tuple[slice, slice]:
    """Row and column slices of the ``size_m`` square around ``center_xy``, shifted to lie
    inside the map where the map is large enough."""
    r, c = grid.point_to_cell(*center_xy)
    half = int(round(size_m / grid.cell_m)) // 2
    r0 = min(max(0, r - half), max(0, grid.rows - 2 * half))
    c0 = min(max(0, c - half), max(0, grid.cols - 2 * half))
    return slice(r0, min(grid.rows, r0 + 2 * half)), slice(c0, min(grid.cols, c0 + 2 * half))
