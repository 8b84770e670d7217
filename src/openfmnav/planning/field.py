"""The distance field to the goal region: computing it, reading it, and when to recompute it.

Fast marching (scikit-fmm) runs from the goal region over the traversible map (obstacles
inflated, unexplored space counted as free) on cells ``plan_downsample`` times coarser than the
map (a coarse cell is free if any fine cell is, so narrow passages stay open), inside a crop
around the explored area, agent and goal. A field is reused while the goal and crop stay the
same and no newly blocked cell touches the current descent path from the agent: such cells
cannot lie on any shortest path from the agent, so the reused field is exact where it matters.

Fine cells are ``(row, col)`` of ``vssm.grid``; coarse cells index :attr:`DistanceField.dist`.
Distances in metres.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from openfmnav.config import PlannerConfig
from openfmnav.mapping.grid import Grid
from openfmnav.mapping.vssm import VSSM
from openfmnav.planning.fmm import block_reduce_any, geodesic_distance, inflate
from openfmnav.planning.goals import Goal, ObjectGoal
from openfmnav.planning.sight import sight_blocked
from openfmnav.tuning import tuned, tuned_int
from openfmnav.types import Pose

Box = tuple[int, int, int, int]  # (r0, r1, c0, c1) fine cells, half-open
Disc = tuple[float, float, float]  # (x, y, radius) metres

# The goal region lies this far inside the stop distance, so that arriving at its edge passes
# the (euclidean) stop test despite cell rounding.
SOURCE_INSET_M = tuned("field.source_inset_m")
# A point goal's region is this fraction of its reach distance, for the same reason.
POINT_REGION_FRACTION = tuned("field.point_region_fraction")
# The agent may stand in an inflated cell (close to a wall): its distance is then read from the
# best coarse cell within this many cells (plus one coarse cell).
AGENT_WINDOW_CELLS = tuned_int("field.agent_window_cells")
# The field "reaches the agent" when its coarse cell or one of the 8 neighbours is finite.
START_NEIGHBOURHOOD_CELLS = 1
# A newly blocked cell matters only if its distance is below the agent's plus this many coarse
# cells (the agent's own cell value is read from a neighbour).
PATH_SLACK_COARSE_CELLS = tuned_int("field.path_slack_coarse_cells")
# A field computed with less than full clearance is replaced once the agent is this far from
# where it was computed (out of the tight spot).
CLEARANCE_RESTORE_M = tuned("field.clearance_restore_m")
# A remembered view belongs to the goal object when its detection's centre lies within the
# object's extent plus this margin (metres) of the object's centre.
VIEW_MATCH_MARGIN_M = tuned("field.view_match_margin_m")
# Descent walks strictly downhill; this bound (per cell of the field's height plus width) only
# guards against a malformed field.
DESCENT_MAX_STEPS_PER_CELL = 4


@dataclass
class DistanceField:
    """One fast-marching field to a goal region.

    Attributes
    ----------
    key : object
        :func:`openfmnav.planning.goals.field_key` of the goal it was computed for.
    box : tuple of int
        ``(r0, r1, c0, c1)`` crop of the map, fine cells (``r0``, ``c0`` multiples of ``k``).
    k : int
        Coarse cell side in fine cells.
    trav : np.ndarray
        (R, C) bool coarse traversible map the field was computed on.
    dist : np.ndarray
        (R, C) float64 coarse distance to the goal region, metres (``inf``: unreachable).
    sources : np.ndarray
        (r1 - r0, c1 - c0) bool fine goal region.
    forced : bool
        No traversible cell lay in the goal region: the region itself was used.
    sighted : bool
        The region's cells see the object over the map's tall cells (object goals; False when
        none of them does and the whole region was used, or for a point goal).
    inflation_m : float
        Obstacle inflation the field was computed with, metres.
    origin_xy : tuple of float
        Agent position when it was computed, world metres.
    """

    key: object
    box: Box
    k: int
    trav: np.ndarray
    dist: np.ndarray
    sources: np.ndarray
    forced: bool
    inflation_m: float = 0.0
    origin_xy: tuple[float, float] = (0.0, 0.0)
    sighted: bool = False


def full_inflation_m(config: PlannerConfig) -> float:
    """Obstacle inflation for planning: the agent radius plus the margin, metres."""
    return config.agent_radius_m + config.inflation_margin_m


def clearance_radii(config: PlannerConfig) -> list[float]:
    """Obstacle inflations tried in turn, metres: full, the body radius, then
    ``squeeze_inflation_m`` less (the map's obstacle cells are up to a cell larger than the
    objects)."""
    return [
        full_inflation_m(config),
        config.agent_radius_m,
        config.agent_radius_m - config.squeeze_inflation_m,
    ]


def crop_box(vssm: VSSM, pose: Pose, goal_cells: np.ndarray, margin_m: float, k: int) -> Box:
    """Crop around the agent, the goal cells and the explored box, ``margin_m`` wide, with its
    top-left corner aligned to ``k``-cell blocks (coarse cells stay put when it grows)."""
    grid = vssm.grid
    pad = int(math.ceil(margin_m / grid.cell_m))
    ar, ac = grid.point_to_cell(pose.x_m, pose.y_m)
    rows = [ar, int(goal_cells[:, 0].min()), int(goal_cells[:, 0].max())]
    cols = [ac, int(goal_cells[:, 1].min()), int(goal_cells[:, 1].max())]
    eb = vssm.explored_box
    if eb is not None:
        rows += [eb[0], eb[1] - 1]
        cols += [eb[2], eb[3] - 1]
    r0 = max(0, min(rows) - pad)
    r1 = min(grid.rows, max(rows) + pad + 1)
    c0 = max(0, min(cols) - pad)
    c1 = min(grid.cols, max(cols) + pad + 1)
    r0 -= r0 % k
    c0 -= c0 % k
    return (r0, r1, c0, c1)


def traversible(vssm: VSSM, box: Box, inflation_m: float, avoid: Sequence[Disc] = ()) -> np.ndarray:
    """(r1 - r0, c1 - c0) bool fine cells the agent centre may occupy: not within
    ``inflation_m`` of an occupied or blocked cell, nor inside an ``avoid`` disc."""
    r0, r1, c0, c1 = box
    cell = vssm.grid.cell_m
    obs = vssm.obstacles_in(box)
    trav = ~inflate(obs, inflation_m, cell)
    if avoid:
        xs, ys = vssm.grid.cell_to_world(np.arange(r0, r1)[:, None], np.arange(c0, c1)[None, :])
        for ax, ay, rad in avoid:
            trav &= (xs - ax) ** 2 + (ys - ay) ** 2 > rad**2
    return trav


def goal_region(
    vssm: VSSM,
    goal: Goal,
    box: Box,
    trav: np.ndarray,
    stop_m: float,
    point_reach_m: float,
    bad_sources: Sequence[tuple[float, float]] = (),
    bad_source_radius_m: float = 0.0,
) -> tuple[np.ndarray, bool, bool]:
    """The goal region in the crop: (sources, forced, sighted).

    An object's region is the cells within ``stop_m - SOURCE_INSET_M`` of its cells that see it
    over the map's tall obstacles (all traversible cells of the region if none sees it, so the
    agent does not stop behind the wall the object stands against); a point's region is within
    ``POINT_REGION_FRACTION`` of its reach. Cells within ``bad_source_radius_m`` of a
    ``bad_sources`` point (world metres) are left out, and so are an object's
    :func:`unseen_far_side` cells. ``forced``: no traversible cell is in the
    region, the untraversible region is returned. ``sighted``: the returned cells are those
    that see the object (False when none does and the whole region is returned).
    """
    r0, r1, c0, c1 = box
    grid = vssm.grid
    shape = (r1 - r0, c1 - c0)
    cell = grid.cell_m
    target = np.zeros(shape, np.uint8)
    if isinstance(goal, ObjectGoal):
        rr = goal.cells[:, 0] - r0
        cc = goal.cells[:, 1] - c0
        ok = (rr >= 0) & (rr < shape[0]) & (cc >= 0) & (cc < shape[1])
        target[rr[ok], cc[ok]] = 1
        radius = max(cell, stop_m - SOURCE_INSET_M)
    else:
        r, c = grid.point_to_cell(*goal.xy)
        if 0 <= r - r0 < shape[0] and 0 <= c - c0 < shape[1]:
            target[r - r0, c - c0] = 1
        radius = max(cell, goal.reach_m or point_reach_m) * POINT_REGION_FRACTION
    if not target.any():
        return target.astype(bool), False, False
    dt, lab = cv2.distanceTransformWithLabels(
        1 - target, cv2.DIST_L2, 5, labelType=cv2.DIST_LABEL_PIXEL
    )
    region = dt * cell <= radius
    if bad_sources:
        xs, ys = grid.cell_to_world(np.arange(r0, r1)[:, None], np.arange(c0, c1)[None, :])
        for bx, by in bad_sources:
            region &= (xs - bx) ** 2 + (ys - by) ** 2 > bad_source_radius_m**2
    if isinstance(goal, ObjectGoal):
        region &= ~unseen_far_side(vssm, goal, box)
    src = region & trav
    if isinstance(goal, ObjectGoal) and src.any():
        tr, tc = np.nonzero(target)
        rr, cc = np.nonzero(src)
        # labels number the zero pixels in row-major order (int32; cv2's stubs say int or float)
        nearest = lab[rr, cc].astype(np.intp) - 1
        blocked = sight_blocked(
            vssm.tall[r0:r1, c0:c1], target.astype(bool), rr, cc, tr[nearest], tc[nearest]
        )
        if (~blocked).any():
            vis = np.zeros_like(src)
            vis[rr[~blocked], cc[~blocked]] = True
            return vis, False, True
    if src.any():
        return src, False, False
    return region, True, False


def unseen_far_side(vssm: VSSM, goal: ObjectGoal, box: Box) -> np.ndarray:
    """(r1 - r0, c1 - c0) bool: unexplored cells on the far side of the object from the
    cameras that detected it.

    The map holds only the face of the wall a painting hangs on; the unexplored space behind
    it (another room, outside the house) looks free and in sight of the painting. Such cells
    are no place to stop: those whose offset from the object's centre points away from the
    mean direction to the cameras that saw it (:meth:`VSSM.view_direction`) are returned.
    Explored cells are never returned (the far side of a chair, once seen, is a fine place),
    nor any cell when no view of the object is remembered.
    """
    r0, r1, c0, c1 = box
    grid = vssm.grid
    out = np.zeros((r1 - r0, c1 - c0), bool)
    gx, gy = grid.cell_to_world(goal.cells[:, 0], goal.cells[:, 1])
    cx, cy = float(np.mean(gx)), float(np.mean(gy))
    extent = float(np.hypot(gx - cx, gy - cy).max())
    u = vssm.view_direction(goal.label, (cx, cy), extent + VIEW_MATCH_MARGIN_M)
    if u is None:
        return out
    xs, ys = grid.cell_to_world(np.arange(r0, r1)[:, None], np.arange(c0, c1)[None, :])
    known = vssm.explored[r0:r1, c0:c1] | vssm.occupied[r0:r1, c0:c1]
    return ~known & ((xs - cx) * u[0] + (ys - cy) * u[1] < 0.0)


def agent_distance(f: DistanceField, grid: Grid, pose: Pose) -> tuple[float, int, int]:
    """(distance to the goal region in metres, coarse row, coarse col) of the agent."""
    r0, _, c0, _ = f.box
    ar, ac = grid.point_to_cell(pose.x_m, pose.y_m)
    cr, cc = (ar - r0) // f.k, (ac - c0) // f.k
    R, C = f.dist.shape
    if not (0 <= cr < R and 0 <= cc < C):
        return math.inf, cr, cc
    d = f.dist[cr, cc]
    if math.isfinite(d):
        return float(d), cr, cc
    w = AGENT_WINDOW_CELLS
    win = f.dist[max(0, cr - w) : cr + w + 1, max(0, cc - w) : cc + w + 1]
    return float(win.min()) + f.k * grid.cell_m, cr, cc


def field_at(f: DistanceField, grid: Grid, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Distance-to-goal (metres) at world points ``x``, ``y`` (same shape) from the field.

    A point in a non-traversible coarse cell takes its best 8-neighbour plus the step to it, so
    positions close to walls still get a value.
    """
    r0, _, c0, _ = f.box
    rr, cc = grid.world_to_cell(x, y)
    cr = (rr - r0) // f.k
    ccol = (cc - c0) // f.k
    R, C = f.dist.shape
    out = np.full(np.shape(x), np.inf)
    step = f.k * grid.cell_m
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            r = cr + dr
            c = ccol + dc
            ok = (r >= 0) & (r < R) & (c >= 0) & (c < C)
            vals = np.full(np.shape(x), np.inf)
            vals[ok] = f.dist[r[ok], c[ok]]
            if dr or dc:
                vals = vals + step * math.hypot(dr, dc)
            out = np.minimum(out, vals)
    return out


def compute_field(
    vssm: VSSM,
    pose: Pose,
    goal: Goal,
    key: object,
    box: Box,
    config: PlannerConfig,
    levels: Sequence[float],
    start_level: int,
    avoid: Sequence[Disc] = (),
    bad_sources: Sequence[tuple[float, float]] = (),
    start_clearance: int = 0,
) -> tuple[DistanceField, int, int]:
    """Distance field to the goal region; relaxes the stop distance, then the inflation.

    Stop distances ``levels[start_level:]`` are tried nearest first until the agent reaches the
    region (for an object goal also by a path no longer than ``detour_check_m`` and with region
    cells in sight of the object); of those tried, the nearest whose path is within
    ``detour_slack_m`` of the shortest wins, one with cells in sight first. If the
    agent cannot reach any, the inflation is shrunk (to ``agent_radius_m``, then
    ``squeeze_inflation_m`` less) before giving up: the agent often stands in an inflated zone
    after squeezing past furniture, and the map's obstacle cells are up to a cell larger than
    the objects. ``start_clearance`` skips the first inflations of :func:`clearance_radii` (the
    planner relaxes it when the agent makes no progress at full clearance).

    Returns
    -------
    (DistanceField, int, int)
        The field, the stop level chosen (index into ``levels``), and how many fast-marching
        runs it took.
    """
    k = config.plan_downsample
    r0, r1, c0, c1 = box
    ar, ac = vssm.grid.point_to_cell(pose.x_m, pose.y_m)
    n = int(math.ceil(config.agent_radius_m / vssm.grid.cell_m))
    ra, rb = max(0, ar - r0 - n), max(0, ar - r0 + n + 1)
    ca, cb = max(0, ac - c0 - n), max(0, ac - c0 + n + 1)
    cr, cc = (ar - r0) // k, (ac - c0) // k
    n_levels = len(levels) if isinstance(goal, ObjectGoal) else 1
    all_radii = clearance_radii(config)
    radii = all_radii[min(max(0, start_clearance), len(all_radii) - 1) :]
    s = START_NEIGHBOURHOOD_CELLS
    level = start_level
    runs = 0
    field: DistanceField | None = None
    for radius in radii:
        trav_f = traversible(vssm, box, radius, avoid)
        # The agent's own footprint is traversible (it is standing there).
        trav_plan = trav_f.copy()
        trav_plan[ra:rb, ca:cb] = True
        # A coarse cell is traversible if any of its fine cells is: narrow passages stay
        # open (the fine forward check keeps the body off obstacles), and inflated walls
        # are wider than two coarse cells, so nothing leaks through them.
        coarse = block_reduce_any(trav_plan, k)
        level = start_level
        # (level, sources, forced, dist, agent distance, sighted) of each stop distance tried.
        tried: list[tuple[int, np.ndarray, bool, np.ndarray, float, bool]] = []
        while True:
            stop_m = levels[level] if isinstance(goal, ObjectGoal) else 0.0
            src_f, forced, sighted = goal_region(
                vssm,
                goal,
                box,
                trav_f,
                stop_m,
                config.point_reach_m,
                bad_sources,
                config.bad_source_radius_m,
            )
            src_c = block_reduce_any(src_f, k)
            dist = geodesic_distance(coarse, src_c, vssm.grid.cell_m * k)
            runs += 1
            inside = 0 <= cr < dist.shape[0] and 0 <= cc < dist.shape[1]
            near = (
                dist[max(0, cr - s) : cr + s + 1, max(0, cc - s) : cc + s + 1]
                if inside
                else np.full(1, np.inf)
            )
            ok = bool(np.isfinite(near).any())
            d_here = float(near.min()) if ok else math.inf
            tried.append((level, src_f, forced, dist, d_here if not forced else math.inf, sighted))
            if level + 1 >= n_levels:
                break
            obj = isinstance(goal, ObjectGoal)
            # A region none of whose cells sees the object (the far side removed, the rest
            # behind tall cells) is a last resort: a farther stop may have cells in sight.
            if ok and not forced and not (obj and (d_here > config.detour_check_m or not sighted)):
                break
            level += 1  # nothing reachable that close (far round, out of sight): relax the stop
        if len(tried) > 1:
            # A nearer stop that is reached only by a long way round (the object stands
            # behind furniture: a TV on its stand) loses to a farther stop reached much
            # sooner: take the nearest stop whose path is within detour_slack_m of the best,
            # the nearest with cells in sight of the object if there is one.
            best = min(t[4] for t in tried)
            if math.isfinite(best):
                fine = [t for t in tried if t[4] <= best + config.detour_slack_m]
                pick = next((t for t in fine if t[5]), fine[0])
                level, src_f, forced, dist, sighted = pick[0], pick[1], pick[2], pick[3], pick[5]
                ok = True
        field = DistanceField(
            key,
            box,
            k,
            block_reduce_any(trav_f, k),
            dist,
            src_f,
            forced,
            radius,
            (pose.x_m, pose.y_m),
            sighted,
        )
        if ok:
            break
    assert field is not None
    return field, level, runs


def needs_replan(
    f: DistanceField | None,
    vssm: VSSM,
    pose: Pose,
    key: object,
    config: PlannerConfig,
    avoid: Sequence[Disc] = (),
    start_inflation_m: float | None = None,
) -> bool:
    """Must the field be recomputed (no field, another goal, the agent near the crop's edge or
    cut off, clearance to restore, or a new obstacle on the current path)?

    ``start_inflation_m``: the inflation a new field would start from (default the full one);
    a field with less is replaced once the agent is out of the tight spot.
    """
    if f is None or f.key != key:
        return True
    grid = vssm.grid
    r0, r1, c0, c1 = f.box
    ar, ac = grid.point_to_cell(pose.x_m, pose.y_m)
    m = int(round(config.replan_edge_m / grid.cell_m))
    if not (r0 + m <= ar < r1 - m and c0 + m <= ac < c1 - m):
        return True
    # The explored area growing past the crop is not by itself a reason: the crop already
    # holds the agent, the goal and crop_margin_m around what was explored; if new walls cut
    # every path inside it, the agent's distance becomes infinite and that triggers a replan.
    d_agent, _, _ = agent_distance(f, grid, pose)
    if not math.isfinite(d_agent):
        return True
    start = full_inflation_m(config) if start_inflation_m is None else start_inflation_m
    if (
        f.inflation_m < start - 1e-9
        and math.hypot(pose.x_m - f.origin_xy[0], pose.y_m - f.origin_xy[1]) > CLEARANCE_RESTORE_M
    ):
        return True  # out of the tight spot: plan with the full clearance again
    trav_now = block_reduce_any(traversible(vssm, f.box, f.inflation_m, avoid), f.k)
    newly = f.trav & ~trav_now
    if not newly.any():
        return False
    # Cells with distance above the agent's cannot be on its shortest path.
    d_new = f.dist[newly]
    if not bool((d_new <= d_agent + PATH_SLACK_COARSE_CELLS * f.k * grid.cell_m).any()):
        return False
    # Nor can cells off the current path: it is still free, new obstacles only lengthen
    # other paths, so it stays shortest. Replan only if one touches the path.
    rr, cc = np.nonzero(newly)
    path = descent_path(f, grid, pose)
    if not path:
        return True
    pr = np.array([p[0] for p in path])
    pc = np.array([p[1] for p in path])
    near = (np.abs(rr[:, None] - pr[None, :]) <= 1) & (np.abs(cc[:, None] - pc[None, :]) <= 1)
    return bool(near.any())


def descent_path(f: DistanceField, grid: Grid, pose: Pose) -> list[tuple[int, int]]:
    """Coarse cells from the agent down the distance field to the goal (8-neighbour)."""
    _, r, c = agent_distance(f, grid, pose)
    dist = f.dist
    R, C = dist.shape
    if not (0 <= r < R and 0 <= c < C):
        return []
    path = [(r, c)]
    cur = float(dist[r, c])
    if not math.isfinite(cur):
        # Start from the best neighbour (the agent may stand in an inflated cell).
        w = AGENT_WINDOW_CELLS
        win = dist[max(0, r - w) : r + w + 1, max(0, c - w) : c + w + 1]
        i, j = np.unravel_index(int(np.argmin(win)), win.shape)
        r, c = max(0, r - w) + int(i), max(0, c - w) + int(j)
        cur = float(dist[r, c])
        if not math.isfinite(cur):
            return []
        path.append((r, c))
    for _ in range(DESCENT_MAX_STEPS_PER_CELL * (R + C)):
        if cur <= 0.0:
            break
        best = (cur, r, c)
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                rr, cc = r + dr, c + dc
                if (dr or dc) and 0 <= rr < R and 0 <= cc < C:
                    v = float(dist[rr, cc])
                    if v < best[0]:
                        best = (v, rr, cc)
        if best[1] == r and best[2] == c:
            break
        cur, r, c = best
        path.append((r, c))
    return path
