"""Top-down grid geometry: the one place where world coordinates and map cells convert.

A :class:`Grid` covers the rectangle ``[x0, x0 + cols * cell_m) × [y0, y0 + rows * cell_m)`` of
the floor plane. Cell ``(row, col)`` holds the points with
``col = floor((x - x0) / cell_m)`` and ``row = floor((y - y0) / cell_m)``: rows grow with +y,
columns with +x. Pictures flip rows so that +y points up on screen.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

# The sight line is sampled twice per cell of its length so that no cell it crosses is missed
# (sampling geometry, not a tuned number: more samples give the same answer).
SIGHT_SAMPLES_PER_CELL = 2
# The last cell before the target is ignored (projection noise at the object's surface). One
# cell, not more: a painting's cells lie on its wall, and from the far side of that wall the
# line crosses it right before reaching them. Geometry of the map's quantisation, not tuned.
SIGHT_SKIP_END_CELLS = 1.0


@dataclass(frozen=True)
class Grid:
    """A square-celled grid on the floor plane.

    Attributes
    ----------
    cell_m : float
        Cell side in metres (> 0).
    rows, cols : int
        Grid size in cells.
    x0_m, y0_m : float
        World coordinates of the corner of cell (0, 0).
    """

    cell_m: float
    rows: int
    cols: int
    x0_m: float = 0.0
    y0_m: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.cell_m) and self.cell_m > 0):
            raise ValueError(f"cell_m must be a positive number of metres, got {self.cell_m!r}")
        if int(self.rows) <= 0 or int(self.cols) <= 0:
            raise ValueError(f"grid size must be positive, got {self.rows}x{self.cols} cells")
        if not (math.isfinite(self.x0_m) and math.isfinite(self.y0_m)):
            raise ValueError(f"grid origin must be finite, got ({self.x0_m!r}, {self.y0_m!r})")

    @classmethod
    def centered(cls, center_xy: tuple[float, float], size_m: float, cell_m: float) -> Grid:
        """A square grid of side ``size_m`` metres centred on ``center_xy``."""
        if not (math.isfinite(size_m) and size_m > 0):
            raise ValueError(f"size_m must be positive, got {size_m!r}")
        n = int(round(size_m / cell_m))
        return cls(
            cell_m=cell_m,
            rows=n,
            cols=n,
            x0_m=center_xy[0] - n * cell_m / 2.0,
            y0_m=center_xy[1] - n * cell_m / 2.0,
        )

    @property
    def shape(self) -> tuple[int, int]:
        return (self.rows, self.cols)

    @property
    def extent_m(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) in metres."""
        return (
            self.x0_m,
            self.x0_m + self.cols * self.cell_m,
            self.y0_m,
            self.y0_m + self.rows * self.cell_m,
        )

    def world_to_cell(self, x_m: ArrayLike, y_m: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Cells ``(row, col)`` (int64 arrays) holding world points; may lie outside the grid."""
        x = np.asarray(x_m, dtype=np.float64)
        y = np.asarray(y_m, dtype=np.float64)
        col = np.floor((x - self.x0_m) / self.cell_m).astype(np.int64)
        row = np.floor((y - self.y0_m) / self.cell_m).astype(np.int64)
        return row, col

    def cell_to_world(self, row: ArrayLike, col: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """World ``(x, y)`` in metres of the centres of cells ``(row, col)``."""
        r = np.asarray(row, dtype=np.float64)
        c = np.asarray(col, dtype=np.float64)
        return self.x0_m + (c + 0.5) * self.cell_m, self.y0_m + (r + 0.5) * self.cell_m

    def contains(self, row: ArrayLike, col: ArrayLike) -> np.ndarray:
        """Boolean array: which cells lie inside the grid."""
        r = np.asarray(row)
        c = np.asarray(col)
        return (r >= 0) & (r < self.rows) & (c >= 0) & (c < self.cols)

    def point_to_cell(self, x_m: float, y_m: float) -> tuple[int, int]:
        """Scalar version of :meth:`world_to_cell`."""
        r, c = self.world_to_cell(x_m, y_m)
        return int(r), int(c)


def sight_blocked(
    tall: np.ndarray,
    own: np.ndarray,
    r_from: np.ndarray,
    c_from: np.ndarray,
    r_to: np.ndarray,
    c_to: np.ndarray,
    skip_end_cells: float = SIGHT_SKIP_END_CELLS,
) -> np.ndarray:
    """(n,) bool: does a tall obstacle lie between cell pairs (from -> to) of one array?

    Parameters
    ----------
    tall : np.ndarray
        (r, c) bool, cells that block the sight.
    own : np.ndarray
        (r, c) bool, the object's own cells, which never block.
    r_from, c_from, r_to, c_to : np.ndarray
        (n,) int cells of ``tall``: the viewpoints and the object cells they look at.
    skip_end_cells : float
        The last cells before the target that are ignored.
    """
    dr = (r_to - r_from).astype(np.float64)
    dc = (c_to - c_from).astype(np.float64)
    length = np.hypot(dr, dc)
    # Samples along the longest line, plus both end points.
    m = int(np.ceil(length.max() * SIGHT_SAMPLES_PER_CELL)) + 2 if length.size else 2
    t = np.linspace(0.0, 1.0, m)[None, :]
    rr = np.rint(r_from[:, None] + t * dr[:, None]).astype(np.int64)
    cc = np.rint(c_from[:, None] + t * dc[:, None]).astype(np.int64)
    ok = (rr >= 0) & (rr < tall.shape[0]) & (cc >= 0) & (cc < tall.shape[1])
    rr = np.clip(rr, 0, tall.shape[0] - 1)
    cc = np.clip(cc, 0, tall.shape[1] - 1)
    along = t * length[:, None]
    consider = ok & (along < length[:, None] - skip_end_cells) & ~own[rr, cc]
    return (tall[rr, cc] & consider).any(axis=1)
