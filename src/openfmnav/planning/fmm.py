"""Geodesic distances with scikit-fmm, and the grid helpers the planner and frontiers share."""

from __future__ import annotations

import math

import cv2
import numpy as np
import skfmm


def disk(radius_cells: float) -> np.ndarray:
    """uint8 structuring element of the cells whose centres lie within ``radius_cells``."""
    r = max(0.0, float(radius_cells))
    n = int(math.floor(r + 1e-9))
    yy, xx = np.mgrid[-n : n + 1, -n : n + 1]
    return ((yy * yy + xx * xx) <= r * r + 1e-9).astype(np.uint8)


def inflate(obstacles: np.ndarray, radius_m: float, cell_m: float) -> np.ndarray:
    """(r, c) bool: cells whose centre is within ``radius_m`` of an obstacle cell's centre."""
    if radius_m < 0 or not math.isfinite(radius_m):
        raise ValueError(f"radius_m must be a non-negative number, got {radius_m!r}")
    k = disk(radius_m / cell_m)
    if k.shape[0] == 1:
        return obstacles.astype(bool, copy=True)
    return cv2.dilate(obstacles.astype(np.uint8), k).astype(bool)


def _block_mean_u8(mask: np.ndarray, k: int, pad_value: bool) -> np.ndarray:
    r, c = mask.shape
    R, C = -(-r // k), -(-c // k)
    img = np.full((R * k, C * k), 255 if pad_value else 0, np.uint8)
    img[:r, :c] = mask.astype(np.uint8) * 255
    # INTER_AREA with an integer factor is the exact block mean (rounded).
    return cv2.resize(img, (C, R), interpolation=cv2.INTER_AREA)


def block_reduce_all(mask: np.ndarray, k: int) -> np.ndarray:
    """Coarse (ceil(r/k), ceil(c/k)) bool: True where every fine cell of the block is True.

    Cells beyond the array edge count as True (so edge blocks are judged by what exists).
    """
    if k == 1:
        return mask.astype(bool, copy=True)
    return _block_mean_u8(mask, k, True) == 255


def block_reduce_any(mask: np.ndarray, k: int) -> np.ndarray:
    """Coarse bool: True where any fine cell of the block is True."""
    if k == 1:
        return mask.astype(bool, copy=True)
    return _block_mean_u8(mask, k, False) > 0


def geodesic_distance(traversible: np.ndarray, sources: np.ndarray, cell_m: float) -> np.ndarray:
    """Fast-marching distance (metres) from ``sources`` through ``traversible`` cells.

    Parameters
    ----------
    traversible : np.ndarray
        (r, c) bool, cells the agent centre may occupy.
    sources : np.ndarray
        (r, c) bool, where the distance is 0 (made traversible).
    cell_m : float
        Cell side in metres.

    Returns
    -------
    np.ndarray
        (r, c) float64 distances, ``inf`` where unreachable or not traversible.
    """
    if traversible.shape != sources.shape:
        raise ValueError(
            f"traversible {traversible.shape} and sources {sources.shape} shapes differ"
        )
    if not (math.isfinite(cell_m) and cell_m > 0):
        raise ValueError(f"cell_m must be positive, got {cell_m!r}")
    src = sources.astype(bool)
    out = np.full(traversible.shape, np.inf)
    if not src.any():
        return out
    trav = traversible.astype(bool) | src
    if src.all():
        out[:] = 0.0
        return out
    phi = np.ones(trav.shape)
    phi[src] = -1.0
    phi_m = np.ma.MaskedArray(phi, ~trav)
    try:
        d = skfmm.distance(phi_m, dx=cell_m)
    except ValueError:  # no zero contour reachable (sources fully masked)
        return out
    dist = np.ma.filled(d.astype(np.float64), np.inf)
    # skfmm measures from the interpolated zero contour (half a cell outside the sources);
    # shift so that cells next to a source are one cell away and sources are 0.
    dist = np.where(src, 0.0, dist + 0.5 * cell_m)
    dist[~trav] = np.inf
    # Regions never reached by the front keep their initial value in some skfmm versions.
    dist[dist > 1e6] = np.inf
    return dist
