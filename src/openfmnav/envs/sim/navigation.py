"""Navigability, collisions, geodesic distances (scikit-fmm) and view points of a house.

The agent is a disc of radius ``agent_radius_m`` on the floor. Obstacles are the footprints of
the walls (below the door lintels) and of the furniture that stands on the floor, as oriented
rectangles. A point is *free* when its distance to every obstacle rectangle exceeds the agent
radius and it lies inside the house; this exact test is what :meth:`NavGrid.move_allowed` uses
for collisions, and the grid of cell centres (``cell_m``, 5 cm by default) that passes it is the
navigability grid. The *reachable* area is the largest connected piece of the cells that keep a
small margin (0.07 m) beyond the radius, so that paths along it can be followed with discrete
0.25 m steps and 30° turns: episodes start there, view points and geodesics lie there.

Geodesic distances are solutions of the eikonal equation on the reachable cells, computed with
``skfmm.distance`` (fast marching) from the zero level set around the goal cells; unreachable
cells get ``inf``.

View points (Batra et al. 2020, Habitat ObjectNav): reachable cells within
``view_point_radius_m`` (1.0 m) of an object's footprint, inside the object's room (so a cell on
the other side of a wall never counts).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np
import skfmm
from scipy import ndimage

from openfmnav.envs.sim.house import House, SceneObject
from openfmnav.mapping.grid import Grid

#: Extra clearance of the reachable area beyond the agent radius (metres).
DEFAULT_MARGIN_M = 0.07

#: Walls whose bottom is above this height (door lintels) do not block the agent.
OBSTACLE_MAX_BOTTOM_M = 1.5


def obstacle_rects(house: House) -> np.ndarray:
    """(N, 5) float64 obstacle rectangles ``[cx, cy, hx, hy, theta]`` in world metres.

    ``theta`` rotates the rectangle's local x axis (half-size ``hx``) from world +x.
    """
    rows: list[tuple[float, float, float, float, float]] = []
    for w in house.walls:
        if w.z0_m >= OBSTACLE_MAX_BOTTOM_M:
            continue
        rows.append(
            (
                (w.x0_m + w.x1_m) / 2,
                (w.y0_m + w.y1_m) / 2,
                (w.x1_m - w.x0_m) / 2,
                (w.y1_m - w.y0_m) / 2,
                0.0,
            )
        )
    for o in house.objects:
        if o.obstacle:
            rows.append(object_rect(o))
    return np.asarray(rows, dtype=np.float64).reshape(-1, 5)


def object_rect(o: SceneObject) -> tuple[float, float, float, float, float]:
    """Footprint of an object as ``(cx, cy, hx, hy, theta)`` (local x along its width)."""
    hx, hy = o.half_extents_xy
    return (o.x_m, o.y_m, hx, hy, o.yaw_rad - math.pi / 2)


def rect_distance(x: np.ndarray, y: np.ndarray, rects: np.ndarray) -> np.ndarray:
    """Euclidean distance from points to rectangles (0 inside).

    Parameters
    ----------
    x, y : np.ndarray
        Point coordinates (any matching shapes), metres.
    rects : np.ndarray
        (N, 5) rectangles as in :func:`obstacle_rects`.

    Returns
    -------
    np.ndarray
        Shape ``x.shape + (N,)``: distance of every point to every rectangle.
    """
    x = np.asarray(x, dtype=np.float64)[..., None]
    y = np.asarray(y, dtype=np.float64)[..., None]
    cx, cy, hx, hy, th = (rects[:, i] for i in range(5))
    c, s = np.cos(th), np.sin(th)
    dx, dy = x - cx, y - cy
    lx = np.abs(c * dx + s * dy) - hx
    ly = np.abs(-s * dx + c * dy) - hy
    return np.hypot(np.maximum(lx, 0.0), np.maximum(ly, 0.0))


@dataclass
class NavGrid:
    """Navigability of one house for a disc agent, with geodesics and view points.

    Build with :func:`build_nav_grid`. Arrays are indexed ``[row, col]`` of :attr:`grid`
    (rows grow with +y).

    Attributes
    ----------
    house : House
    grid : Grid
        Covers the house with a one-cell margin.
    agent_radius_m : float
    free : np.ndarray
        (rows, cols) bool, cell centres the agent disc fits at.
    reachable : np.ndarray
        (rows, cols) bool, the largest connected piece (8-connected) of the cells with a
        clearance of at least the agent radius plus a margin (0.07 m by default).
    rects : np.ndarray
        (N, 5) obstacle rectangles.
    view_point_radius_m : float
    """

    house: House
    grid: Grid
    agent_radius_m: float
    free: np.ndarray
    reachable: np.ndarray
    rects: np.ndarray
    view_point_radius_m: float = 1.0
    _vp_cache: dict[int, np.ndarray] = field(default_factory=dict, repr=False)
    _field_cache: dict[tuple[int, ...], np.ndarray] = field(default_factory=dict, repr=False)

    # -- points and moves ------------------------------------------------------------------

    def clearance(self, x_m: float, y_m: float) -> float:
        """Distance (metres) from a point to the nearest obstacle."""
        if len(self.rects) == 0:
            return math.inf
        return float(rect_distance(np.array(x_m), np.array(y_m), self.rects).min())

    def is_free(self, x_m: float, y_m: float) -> bool:
        """Whether the agent disc fits at the point (inside the house, clear of obstacles)."""
        if not (0.0 <= x_m <= self.house.width_m and 0.0 <= y_m <= self.house.depth_m):
            return False
        return self.clearance(x_m, y_m) > self.agent_radius_m

    def move_allowed(self, start_xy: tuple[float, float], end_xy: tuple[float, float]) -> bool:
        """Whether the disc can slide straight from ``start_xy`` to ``end_xy`` without touching
        an obstacle (checked at points every 5 cm along the segment and at the end)."""
        x0, y0 = start_xy
        x1, y1 = end_xy
        n = max(1, int(math.ceil(math.hypot(x1 - x0, y1 - y0) / 0.05)))
        ts = np.linspace(0.0, 1.0, n + 1)[1:]
        xs = x0 + ts * (x1 - x0)
        ys = y0 + ts * (y1 - y0)
        inside = (xs >= 0) & (xs <= self.house.width_m) & (ys >= 0) & (ys <= self.house.depth_m)
        if not inside.all():
            return False
        if len(self.rects) == 0:
            return True
        d = rect_distance(xs, ys, self.rects).min(axis=-1)
        return bool(np.all(d > self.agent_radius_m))

    def cell_of(self, x_m: float, y_m: float) -> tuple[int, int]:
        """Grid cell of a point, clipped to the grid."""
        r, c = self.grid.point_to_cell(x_m, y_m)
        return (int(np.clip(r, 0, self.grid.rows - 1)), int(np.clip(c, 0, self.grid.cols - 1)))

    # -- view points -----------------------------------------------------------------------

    def view_points(self, instance_id: int) -> np.ndarray:
        """(K, 2) int64 ``[row, col]`` reachable cells within the view radius of the object."""
        if instance_id not in self._vp_cache:
            o = self.house.object(instance_id)
            self._vp_cache[instance_id] = self._compute_view_points(o)
        return self._vp_cache[instance_id]

    def _in_view_radius(self, o: SceneObject, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
        """Bool per point: inside the object's room and within the view radius of it."""
        x0, y0, x1, y1 = self.house.room(o.room_id).interior()
        inside = (xs > x0) & (xs < x1) & (ys > y0) & (ys < y1)
        d = rect_distance(xs, ys, np.array([object_rect(o)]))[..., 0]
        return inside & (d <= self.view_point_radius_m)

    def _compute_view_points(self, o: SceneObject) -> np.ndarray:
        x0, y0, x1, y1 = self.house.room(o.room_id).interior()
        r_lo, c_lo = self.grid.point_to_cell(x0, y0)
        r_hi, c_hi = self.grid.point_to_cell(x1, y1)
        r_lo, c_lo = max(r_lo, 0), max(c_lo, 0)
        r_hi, c_hi = min(r_hi, self.grid.rows - 1), min(c_hi, self.grid.cols - 1)
        rows = np.arange(r_lo, r_hi + 1)
        cols = np.arange(c_lo, c_hi + 1)
        rr, cc = np.meshgrid(rows, cols, indexing="ij")
        xs, ys = self.grid.cell_to_world(rr, cc)
        ok = self._in_view_radius(o, xs, ys) & self.reachable[rr, cc]
        return np.stack([rr[ok], cc[ok]], axis=1).astype(np.int64)

    def view_point_mask(self, targets: Iterable[int]) -> np.ndarray:
        """(rows, cols) bool: view points of any of ``targets``."""
        mask = np.zeros(self.grid.shape, dtype=bool)
        for t in targets:
            vp = self.view_points(int(t))
            mask[vp[:, 0], vp[:, 1]] = True
        return mask

    def has_view_points(self, instance_id: int) -> bool:
        return len(self.view_points(instance_id)) > 0

    # -- geodesics -------------------------------------------------------------------------

    def distance_field(self, goal_mask: np.ndarray) -> np.ndarray:
        """Geodesic distance (metres) from every cell to the nearest ``goal_mask`` cell.

        Parameters
        ----------
        goal_mask : np.ndarray
            (rows, cols) bool; only its reachable cells count.

        Returns
        -------
        np.ndarray
            (rows, cols) float64; 0 on goal cells, ``inf`` on unreachable cells or if no goal
            cell is reachable.
        """
        goal = np.asarray(goal_mask, dtype=bool) & self.reachable
        out = np.full(self.grid.shape, np.inf)
        if not goal.any():
            return out
        phi = np.where(goal, -1.0, 1.0)
        masked = np.ma.MaskedArray(phi, mask=~self.reachable)
        d = skfmm.distance(masked, dx=self.grid.cell_m)
        vals = np.ma.filled(d, np.inf).astype(np.float64)
        # skfmm puts the zero level half a cell outside the goal cells; goal cells are 0.
        vals = np.where(goal, 0.0, np.maximum(vals, 0.0))
        out[self.reachable] = vals[self.reachable]
        return out

    def target_field(self, targets: Sequence[int]) -> np.ndarray:
        """:meth:`distance_field` to the view points of ``targets`` (cached)."""
        key = tuple(sorted(int(t) for t in targets))
        if key not in self._field_cache:
            if len(self._field_cache) > 16:
                self._field_cache.clear()
            self._field_cache[key] = self.distance_field(self.view_point_mask(key))
        return self._field_cache[key]

    def lookup(self, dist_field: np.ndarray, x_m: float, y_m: float) -> float:
        """Geodesic distance at a point from a field of :meth:`distance_field`.

        Uses the point's cell; if that cell is not reachable (the point sits within a cell of
        an obstacle edge), the nearest reachable cell in the 5×5 neighbourhood plus the
        straight distance to it.
        """
        r, c = self.cell_of(x_m, y_m)
        if self.reachable[r, c]:
            return float(dist_field[r, c])
        return self._via_nearby_cell(dist_field, x_m, y_m, 2, math.inf)

    def _via_nearby_cell(
        self, dist_field: np.ndarray, x_m: float, y_m: float, n: int, max_step_m: float
    ) -> float:
        """Best field value plus straight step over the reachable cells of the (2n+1)² window
        around the point's cell, steps up to ``max_step_m``; ``inf`` if there are none."""
        r, c = self.cell_of(x_m, y_m)
        r0, r1 = max(0, r - n), min(self.grid.rows, r + n + 1)
        c0, c1 = max(0, c - n), min(self.grid.cols, c + n + 1)
        rr, cc = np.nonzero(self.reachable[r0:r1, c0:c1])
        if rr.size == 0:
            return math.inf
        rr, cc = rr + r0, cc + c0
        cx, cy = self.grid.cell_to_world(rr, cc)
        step = np.hypot(cx - x_m, cy - y_m)
        vals = np.where(step <= max_step_m, dist_field[rr, cc] + step, np.inf)
        return float(vals.min())

    def agent_distance(
        self, dist_field: np.ndarray, x_m: float, y_m: float, targets: Iterable[int] = ()
    ) -> float:
        """DistanceToGoal of an agent at a point: like :meth:`lookup`, for any free point.

        The agent can stand where the reachable area (which keeps a margin beyond the radius)
        does not reach: squeezed between a couch and a table. A free point within the view
        radius of a target's footprint, in the target's room, is a view point itself (Habitat's
        definition: a navigable point within 1 m) and gets 0. Other points take the nearest
        reachable cell within 0.5 m plus the straight distance to it (``inf`` beyond).
        """
        if self.reachable[self.cell_of(x_m, y_m)]:
            return self.lookup(dist_field, x_m, y_m)
        if self.is_free(x_m, y_m):
            px, py = np.array([x_m]), np.array([y_m])
            for t in targets:
                if self._in_view_radius(self.house.object(int(t)), px, py)[0]:
                    return 0.0
        d = self.lookup(dist_field, x_m, y_m)
        if math.isfinite(d):
            return d
        n = int(round(0.5 / self.grid.cell_m))
        return self._via_nearby_cell(dist_field, x_m, y_m, n, 0.5 + 1e-9)

    def geodesic_distance(self, a_xy: tuple[float, float], b_xy: tuple[float, float]) -> float:
        """Geodesic distance (metres) between two points; ``inf`` if not connected."""
        goal = np.zeros(self.grid.shape, dtype=bool)
        r, c = self.cell_of(*b_xy)
        goal[r, c] = True
        f = self.distance_field(goal)
        cx, cy = self.grid.cell_to_world(r, c)
        return self.lookup(f, *a_xy) + math.hypot(float(cx) - b_xy[0], float(cy) - b_xy[1])

    def reachable_points(self) -> np.ndarray:
        """(K, 2) float64 world ``[x, y]`` of all reachable cell centres."""
        rr, cc = np.nonzero(self.reachable)
        xs, ys = self.grid.cell_to_world(rr, cc)
        return np.stack([xs, ys], axis=1)


def build_nav_grid(
    house: House,
    *,
    agent_radius_m: float = 0.18,
    cell_m: float = 0.05,
    view_point_radius_m: float = 1.0,
    margin_m: float = DEFAULT_MARGIN_M,
) -> NavGrid:
    """Compute the navigability grid of ``house`` for a disc agent.

    Parameters
    ----------
    house : House
    agent_radius_m : float
        Agent disc radius (metres, > 0).
    cell_m : float
        Grid cell side (metres).
    view_point_radius_m : float
        Radius around object footprints that counts as a view point (metres).
    margin_m : float
        Extra clearance (metres) the *reachable* area keeps beyond the agent radius, so that
        geodesic paths, starts and view points leave room for the discrete 0.25 m / 30° moves.
        ``free`` (and collisions) use the exact radius.

    Returns
    -------
    NavGrid
    """
    if not (margin_m >= 0 and math.isfinite(margin_m)):
        raise ValueError(f"margin_m must be >= 0, got {margin_m!r}")
    if not (agent_radius_m > 0 and math.isfinite(agent_radius_m)):
        raise ValueError(f"agent_radius_m must be positive, got {agent_radius_m!r}")
    cols = int(math.ceil(house.width_m / cell_m)) + 2
    rows = int(math.ceil(house.depth_m / cell_m)) + 2
    grid = Grid(cell_m=cell_m, rows=rows, cols=cols, x0_m=-cell_m, y0_m=-cell_m)
    rr, cc = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    xs, ys = grid.cell_to_world(rr, cc)
    free = (xs > 0) & (xs < house.width_m) & (ys > 0) & (ys < house.depth_m)
    rects = obstacle_rects(house)
    reach = agent_radius_m
    comfy = free.copy()
    for rect in rects:
        cx, cy, hx, hy, _ = rect
        ext = math.hypot(hx, hy) + reach + margin_m + cell_m
        r0, c0 = grid.point_to_cell(cx - ext, cy - ext)
        r1, c1 = grid.point_to_cell(cx + ext, cy + ext)
        r0, c0 = max(r0, 0), max(c0, 0)
        r1, c1 = min(r1, rows - 1), min(c1, cols - 1)
        if r1 < r0 or c1 < c0:
            continue
        sub_x = xs[r0 : r1 + 1, c0 : c1 + 1]
        sub_y = ys[r0 : r1 + 1, c0 : c1 + 1]
        d = rect_distance(sub_x, sub_y, rect[None, :])[..., 0]
        free[r0 : r1 + 1, c0 : c1 + 1] &= d > reach
        comfy[r0 : r1 + 1, c0 : c1 + 1] &= d > reach + margin_m
    labels, n = ndimage.label(comfy, structure=np.ones((3, 3), dtype=int))
    if n == 0:
        reachable = np.zeros_like(free)
    else:
        sizes = np.bincount(labels.ravel())
        sizes[0] = 0
        reachable = labels == int(np.argmax(sizes))
    return NavGrid(
        house=house,
        grid=grid,
        agent_radius_m=float(agent_radius_m),
        free=free,
        reachable=reachable,
        rects=rects,
        view_point_radius_m=view_point_radius_m,
    )
