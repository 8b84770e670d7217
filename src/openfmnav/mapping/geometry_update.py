"""The VSSM's geometry channels (explored, occupied, tall, blocked): one frame's update and
the planner's collision marks.

Functions over the full-map bool arrays of :class:`~openfmnav.mapping.vssm.VSSM`, which they
change in place; each returns what the map needs to keep its bounding box and obstacle version
current. A stale obstacle is cleared after being seen through ``obstacle_clear_views`` times,
never within the camera's blind zone near its feet.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from openfmnav.mapping.crops import Box, box_of, cell_centres, square_box
from openfmnav.mapping.grid import Grid
from openfmnav.mapping.projection import FrameCells, ProjectedFrame


def mark_footprint(
    explored: np.ndarray, grid: Grid, xy: tuple[float, float], radius_m: float
) -> Box | None:
    """Mark the disc of ``radius_m`` around the agent at ``xy`` explored (the agent stands on
    seen floor); return the disc's square crop, or None if it is off the map.

    Parameters
    ----------
    explored : np.ndarray
        (rows, cols) bool of ``grid``, changed in place.
    grid : Grid
    xy : tuple of float
        Agent position, world metres.
    radius_m : float
        The agent's radius (``robot.agent_radius_m``), metres.
    """
    r, c = grid.point_to_cell(*xy)
    box = square_box(grid, r, c, radius_m)
    if box is None:
        return None
    r0, r1, c0, c1 = box
    rr, cc = np.mgrid[r0:r1, c0:c1]
    disc = (rr - r) ** 2 + (cc - c) ** 2 <= (radius_m / grid.cell_m) ** 2
    explored[r0:r1, c0:c1] |= disc
    return box


def fuse_geometry(
    *,
    occupied: np.ndarray,
    tall: np.ndarray,
    explored: np.ndarray,
    clear_votes: np.ndarray,
    grid: Grid,
    fc: FrameCells,
    frame: ProjectedFrame | None,
    obstacle_clear_views: int,
) -> tuple[bool, Box | None]:
    """Fuse one frame's cells into the geometry channels (all changed in place).

    Free space and hits become explored; obstacle points become occupied (and tall where high
    enough); an occupied cell in the interior of this frame's carved area, away from its
    obstacles and beyond the camera's blind zone, gets a clear vote, and loses its mark after
    ``obstacle_clear_views`` votes (0: never).

    Parameters
    ----------
    occupied, tall, explored : np.ndarray
        (rows, cols) bool of ``grid``.
    clear_votes : np.ndarray
        (rows, cols) uint8, the seen-through count of each occupied cell.
    grid : Grid
    fc : FrameCells
        The frame rasterised on its crop.
    frame : ProjectedFrame or None
        The projected frame (its blind zone and camera position); None: nothing is cleared.
    obstacle_clear_views : int

    Returns
    -------
    changed : bool
        Whether ``occupied`` changed (the obstacle version must move).
    free_box : tuple of int or None
        Full-map box of the cells this frame made explored (None: none).
    """
    rs, cs = fc.rows, fc.cols
    explored[rs, cs] |= fc.free
    free_box = box_of(fc.free, rs, cs)
    new_obs = fc.obstacle_count >= 1
    occ = occupied[rs, cs]
    changed = bool((new_obs & ~occ).any())
    votes = clear_votes[rs, cs]
    votes[new_obs] = 0
    if obstacle_clear_views > 0:
        # Interior of the carved area, away from this frame's obstacles: a stale obstacle
        # there was seen through.
        k = np.ones((3, 3), np.uint8)
        interior = cv2.erode(fc.free.astype(np.uint8), k, iterations=2).astype(bool)
        # Only where the rays covered the whole band down to its bottom: near the camera a
        # low obstacle (a toilet, a stool) may sit under every ray.
        blind = frame.blind_m if frame is not None else math.inf
        if frame is not None and math.isfinite(blind):
            xs, ys = cell_centres(grid, rs, cs)
            cx, cy = frame.camera_xy
            interior &= (xs - cx) ** 2 + (ys - cy) ** 2 > (blind + grid.cell_m) ** 2
        else:
            interior[:] = False
        near_obs = cv2.dilate(new_obs.astype(np.uint8), k, iterations=2).astype(bool)
        seen_through = interior & ~near_obs & occ
        if seen_through.any():
            votes[seen_through] += 1
            clear = seen_through & (votes >= obstacle_clear_views)
            if clear.any():
                occ = occ & ~clear
                votes[clear] = 0
                changed = True
    occupied[rs, cs] = occ | new_obs
    tall_view = tall[rs, cs]
    tall_view &= occ | new_obs
    tall_view |= fc.tall_count >= 1
    return changed, free_box


def mark_blocked(
    blocked: np.ndarray, explored: np.ndarray, grid: Grid, x_m: np.ndarray, y_m: np.ndarray
) -> int:
    """Mark the cells holding the world points ``x_m, y_m`` (metres) blocked and explored
    (collision evidence; both arrays changed in place). Returns the number newly blocked."""
    rr, cc = grid.world_to_cell(x_m, y_m)
    inside = grid.contains(rr, cc)
    flat = np.unique(rr[inside] * grid.cols + cc[inside])
    rr, cc = flat // grid.cols, flat % grid.cols
    new = int((~blocked[rr, cc]).sum())
    if new:
        blocked[rr, cc] = True
        explored[rr, cc] = True
    return new


def clear_collisions_near(
    blocked: np.ndarray,
    occupied: np.ndarray,
    grid: Grid,
    xy: tuple[float, float],
    radius_m: float,
    body_radius_m: float,
) -> int:
    """Clear the blocked cells within ``radius_m`` of ``xy`` and the occupied cells within
    ``body_radius_m`` (metres, world frame; arrays changed in place). Returns the number of
    cells cleared."""
    x_m, y_m = xy
    box = square_box(grid, *grid.point_to_cell(x_m, y_m), radius_m)
    if box is None:
        return 0
    r0, r1, c0, c1 = box
    xs, ys = cell_centres(grid, slice(r0, r1), slice(c0, c1))
    d2 = (xs - x_m) ** 2 + (ys - y_m) ** 2
    blk = blocked[r0:r1, c0:c1]
    occ = occupied[r0:r1, c0:c1]
    near_blk = blk & (d2 <= radius_m**2)
    body = occ & (d2 <= body_radius_m**2)
    cleared = int(near_blk.sum() + body.sum())
    if cleared:
        blk[near_blk] = False
        occ[body] = False
    return cleared
