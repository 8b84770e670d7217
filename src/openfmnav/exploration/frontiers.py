"""Frontiers of the VSSM: where explored free space meets unexplored space.

A frontier cell is explored, not an obstacle, not next to an obstacle, and 4-adjacent to an
unexplored cell. Frontier cells are grouped into 8-connected clusters (gaps of one cell bridged);
clusters smaller than ``min_frontier_cells`` are dropped and clusters longer than
``max_frontier_m`` are split into pieces of about that length. Each frontier gets a goal point
(its reachable cell nearest the cluster's centre), the geodesic distance from the agent to that
point (scikit-fmm on a coarser copy of the traversible map, unexplored space counted as
traversible) and a description of the labels within ``description_radius_m``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import cv2
import numpy as np

from openfmnav.config import DETECTION_THRESHOLD, ExplorationConfig, PlannerConfig
from openfmnav.mapping.search import frontier_explored
from openfmnav.mapping.vssm import VSSM
from openfmnav.planning.fmm import block_reduce_any, geodesic_distance, inflate
from openfmnav.types import AreaDescription, Pose


@dataclass(frozen=True, eq=False)
class Frontier:
    """One frontier region.

    Attributes
    ----------
    id : int
        Index in the list returned by :func:`find_frontiers` (sorted by distance).
    cells : np.ndarray
        (N, 2) int64 ``(row, col)`` cells in ``vssm.grid``.
    goal_xy : tuple of float
        World point (metres) the planner should drive to.
    distance_m : float
        Geodesic distance from the agent to ``goal_xy`` (``inf`` if unreachable).
    size_cells : int
        Number of frontier cells.
    labels : tuple of str
        Labels scoring above the threshold within the description radius.
    area : AreaDescription
        Those labels as the record the Reasoner is given (:attr:`description` is its text).
    """

    id: int
    cells: np.ndarray
    goal_xy: tuple[float, float]
    distance_m: float
    size_cells: int
    labels: tuple[str, ...] = ()
    area: AreaDescription = field(default_factory=AreaDescription)
    center_xy: tuple[float, float] = field(default=(0.0, 0.0))

    @property
    def reachable(self) -> bool:
        return math.isfinite(self.distance_m)

    @property
    def description(self) -> str:
        """``"This area contains A, B and C."`` or ``"This area contains nothing."``."""
        return self.area.text


def describe(labels: Sequence[str]) -> str:
    """``"This area contains A, B and C."`` (order kept, repeats dropped).

    The text of :meth:`openfmnav.types.AreaDescription.of` ``(labels)``.

    >>> describe(["chair", "bed", "tv"])
    'This area contains chair, bed and tv.'
    >>> describe([])
    'This area contains nothing.'
    """
    return AreaDescription.of(labels).text


def enclosed_pockets(explored: np.ndarray, obstacles: np.ndarray, max_cells: int) -> np.ndarray:
    """(r, c) bool unexplored cells in pockets of at most ``max_cells`` that nothing leads on from.

    A pocket is a 4-connected component of unexplored cells that are not obstacles nor next to
    one (an obstacle cell with an unseen gap beside it, as in a sparsely hit wall, is taken as
    closed), not touching the edge of the arrays (it may go on outside them). The pocket's
    unexplored cells next to obstacles belong to it too.

    Parameters
    ----------
    explored, obstacles : np.ndarray
        (r, c) bool crops of the map.
    max_cells : int
        Largest pocket, in cells; 0 finds none.
    """
    out = np.zeros(explored.shape, bool)
    if max_cells <= 0 or explored.size == 0:
        return out
    near_obstacle = cv2.dilate(obstacles.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    open_unknown = ~explored & ~near_obstacle
    n, lab, stats, _ = cv2.connectedComponentsWithStats(
        open_unknown.astype(np.uint8), connectivity=4
    )
    if n <= 1:
        return out
    x, y, w, h, area = (stats[:, i] for i in range(5))
    rows, cols = explored.shape
    touches = (x == 0) | (y == 0) | (x + w >= cols) | (y + h >= rows)
    keep = (area <= max_cells) & ~touches
    keep[0] = False
    if not keep.any():
        return out
    pocket = keep[lab]
    # The pocket's unexplored rim along the obstacles (left out above) goes with it.
    grown = cv2.dilate(pocket.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    return (pocket | (grown & ~explored & near_obstacle)) & ~explored


def frontier_mask(
    vssm: VSSM, box: tuple[int, int, int, int], max_pocket_cells: int = 0
) -> np.ndarray:
    """(r, c) bool frontier cells of ``vssm`` inside ``box`` = (r0, r1, c0, c1).

    Unexplored pockets of at most ``max_pocket_cells`` (:func:`enclosed_pockets`) count as
    explored here. With ``vssm.search_from`` set, only cells seen since that map step count
    as explored (:mod:`openfmnav.mapping.search`).
    """
    # The explored area, or what this goal has searched (a map kept across goals).
    explored = frontier_explored(vssm.explored, vssm.last_seen, vssm.search_from, box)
    obstacles = vssm.obstacles_in(box)
    if max_pocket_cells > 0:
        explored = explored | enclosed_pockets(explored, obstacles, max_pocket_cells)
    unexplored = (~explored).astype(np.uint8)
    cross = cv2.getStructuringElement(cv2.MORPH_CROSS, (3, 3))
    # Cells at the edge of the box touch whatever is outside it: pad with "unexplored" only
    # where the box touches the map edge.
    next_to_unknown = cv2.dilate(unexplored, cross, borderType=cv2.BORDER_REPLICATE).astype(bool)
    near_obstacle = cv2.dilate(obstacles.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    return explored & ~near_obstacle & next_to_unknown


def _split(rr: np.ndarray, cc: np.ndarray, max_cells: float) -> list[np.ndarray]:
    """Split a cluster's cell indices into pieces no longer than about ``max_cells``."""
    pts = np.stack([rr, cc], axis=1).astype(np.float64)
    extent = float(np.ptp(pts, axis=0).max()) if len(pts) > 1 else 0.0
    n = int(math.ceil(extent / max_cells)) if max_cells > 0 else 1
    if n <= 1:
        return [np.arange(len(rr))]
    # Order along the principal axis and cut into n equal parts.
    centred = pts - pts.mean(axis=0)
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    t = centred @ vt[0]
    order = np.argsort(t)
    return [p for p in np.array_split(order, n) if len(p)]


def agent_distance_field(
    vssm: VSSM,
    pose: Pose,
    box: tuple[int, int, int, int],
    agent_radius_m: float,
    downsample: int,
) -> tuple[np.ndarray, int]:
    """Coarse geodesic distance (metres) from the agent over ``box``; returns (field, k)."""
    r0, r1, c0, c1 = box
    cell = vssm.grid.cell_m
    obstacles = vssm.obstacles_in(box)
    trav = ~inflate(obstacles, agent_radius_m, cell)
    # The agent's own footprint is traversible: it stands there, even if close to a wall.
    ar, ac = vssm.grid.point_to_cell(pose.x_m, pose.y_m)
    n = int(math.ceil(agent_radius_m / cell))
    trav[
        max(0, ar - r0 - n) : max(0, ar - r0 + n + 1), max(0, ac - c0 - n) : max(0, ac - c0 + n + 1)
    ] = True
    k = max(1, int(downsample))
    coarse = block_reduce_any(trav, k)
    src = np.zeros_like(coarse)
    cr, cc_ = (ar - r0) // k, (ac - c0) // k
    if 0 <= cr < src.shape[0] and 0 <= cc_ < src.shape[1]:
        src[cr, cc_] = True
    return geodesic_distance(coarse, src, cell * k), k


def find_frontiers(
    vssm: VSSM,
    pose: Pose,
    config: ExplorationConfig | None = None,
    *,
    agent_radius_m: float | None = None,
    threshold: float | None = None,
    margin_m: float = 1.0,
) -> list[Frontier]:
    """Frontier regions of ``vssm`` seen from ``pose``, nearest (geodesic) first.

    Parameters
    ----------
    vssm : VSSM
        The map.
    pose : Pose
        Agent pose (world frame); distances are measured from its position.
    config : ExplorationConfig, optional
        Sizes, description radius, distance downsampling.
    agent_radius_m : float, optional
        Obstacle inflation for the distance field (default: ``PlannerConfig().agent_radius_m``).
    threshold : float, optional
        Score threshold for the description labels (default the agent's
        ``detection_threshold`` default, :data:`openfmnav.config.DETECTION_THRESHOLD`).

    Returns
    -------
    list of Frontier
        Reachable frontiers first, by distance; unreachable ones last.
    """
    cfg = config or ExplorationConfig()
    thr = DETECTION_THRESHOLD if threshold is None else float(threshold)
    radius = PlannerConfig().agent_radius_m if agent_radius_m is None else float(agent_radius_m)
    box0 = vssm.explored_box
    if box0 is None:
        return []
    grid = vssm.grid
    cell = grid.cell_m
    pad = int(math.ceil(margin_m / cell))
    ar, ac = grid.point_to_cell(pose.x_m, pose.y_m)
    r0 = max(0, min(box0[0], ar) - pad)
    r1 = min(grid.rows, max(box0[1], ar + 1) + pad)
    c0 = max(0, min(box0[2], ac) - pad)
    c1 = min(grid.cols, max(box0[3], ac + 1) + pad)
    box = (r0, r1, c0, c1)
    fmask = frontier_mask(vssm, box, int(round(cfg.max_pocket_m2 / (cell * cell))))
    if not fmask.any():
        return []
    bridged = cv2.dilate(fmask.astype(np.uint8), np.ones((3, 3), np.uint8))
    n, lab, stats, _ = cv2.connectedComponentsWithStats(bridged, connectivity=8)
    lab = np.where(fmask, lab, 0)

    dist, k = agent_distance_field(vssm, pose, box, radius, cfg.distance_downsample)
    # Frontier cells often sit in non-traversible coarse cells (next to unexplored space that
    # is not inflated); take the best 3x3 neighbour.
    finite = np.where(np.isfinite(dist), dist, 1e9).astype(np.float32)
    near = cv2.erode(finite, np.ones((3, 3), np.uint8))
    near = np.where(near >= 1e9, np.inf, near.astype(np.float64) + cell * k)
    near = np.minimum(near, dist)

    # Labels near a frontier: distance to each label's cells on the coarse grid (the
    # description radius is about a metre, so 20 cm cells are plenty).
    masks = vssm.label_masks(thr, box)
    kd = max(1, int(cfg.distance_downsample))
    rad_coarse = cfg.description_radius_m / (cell * kd) + 0.5
    label_dt = {}
    for key, m in masks.items():
        mc = block_reduce_any(m, kd)
        label_dt[key] = cv2.distanceTransform((~mc).astype(np.uint8), cv2.DIST_L2, 5)

    max_cells = cfg.max_frontier_m / cell
    found: list[tuple[float, Frontier]] = []
    for i in range(1, n):
        x0, y0, w, h = (int(v) for v in stats[i, :4])
        rr_all, cc_all = np.nonzero(lab[y0 : y0 + h, x0 : x0 + w] == i)
        rr_all += y0
        cc_all += x0
        if rr_all.size < cfg.min_frontier_cells:
            continue
        for part in _split(rr_all, cc_all, max_cells):
            rr, cc = rr_all[part], cc_all[part]
            if rr.size < cfg.min_frontier_cells:
                continue
            d = near[rr // k, cc // k]
            mr, mc = rr.mean(), cc.mean()
            ok = np.isfinite(d)
            if ok.any():
                d2 = (rr - mr) ** 2 + (cc - mc) ** 2
                d2 = np.where(ok, d2, np.inf)
                j = int(np.argmin(d2))
                dist_m = float(d[j])
            else:
                j = int(np.argmin((rr - mr) ** 2 + (cc - mc) ** 2))
                dist_m = math.inf
            gx, gy = grid.cell_to_world(rr[j] + r0, cc[j] + c0)
            cx, cy = grid.cell_to_world(mr + r0, mc + c0)
            labels = tuple(
                key
                for key, dt in label_dt.items()
                if float(dt[rr // kd, cc // kd].min()) <= rad_coarse
            )
            cells = np.stack([rr + r0, cc + c0], axis=1).astype(np.int64)
            f = Frontier(
                id=-1,
                cells=cells,
                goal_xy=(float(gx), float(gy)),
                distance_m=dist_m,
                size_cells=int(rr.size),
                labels=labels,
                area=AreaDescription.of(labels),
                center_xy=(float(cx), float(cy)),
            )
            found.append((dist_m, f))
    found.sort(key=lambda t: (not math.isfinite(t[0]), t[0]))
    out = []
    for idx, (_, f) in enumerate(found):
        object.__setattr__(f, "id", idx)
        out.append(f)
    return out


def frontier_is_open(vssm: VSSM, frontier: Frontier, min_cells: int = 3) -> bool:
    """Whether at least ``min_cells`` of ``frontier``'s cells still border unexplored space.

    Cheap (looks only at the frontier's bounding box): use it to decide whether a frontier goal
    chosen earlier is still worth driving to.
    """
    cells = frontier.cells
    if cells.shape[0] == 0:
        return False
    g = vssm.grid
    r0 = max(0, int(cells[:, 0].min()) - 1)
    r1 = min(g.rows, int(cells[:, 0].max()) + 2)
    c0 = max(0, int(cells[:, 1].min()) - 1)
    c1 = min(g.cols, int(cells[:, 1].max()) + 2)
    m = frontier_mask(vssm, (r0, r1, c0, c1))
    return int(m[cells[:, 0] - r0, cells[:, 1] - c0].sum()) >= min(min_cells, cells.shape[0])
