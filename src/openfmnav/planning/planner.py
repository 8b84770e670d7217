"""Fast-marching planner and discrete controller.

Each call to :meth:`Planner.act` does:

1. **Collision check**: if the last action was MOVE_FORWARD and the pose moved less than
   ``collision_move_m``, the cells just ahead of the agent are marked blocked in the VSSM (they
   stay obstacles for every later plan): a narrow strip if the map already showed an obstacle
   touching the step, the body's full width if not (an unseen obstacle).
2. **Distance field**: fast marching (scikit-fmm) from the goal region over the traversible
   map (obstacles inflated by ``agent_radius_m + inflation_margin_m``, unexplored space counted
   as free) on cells ``plan_downsample`` times coarser than the map (a coarse cell is free if
   any fine cell is, so narrow passages stay open), inside a crop around the explored area,
   agent and goal. The field is **reused** while the goal and crop stay the same and no newly
   blocked cell touches the current descent path from the agent: such cells cannot lie on any
   shortest path from the agent, so the reused field is exact where it matters. If the agent
   cannot reach the goal region, the inflation is shrunk in steps before "no path" is reported.
3. **Action**: a forward step is evaluated at each of the 12 headings (field value at the end
   of the step plus a small price per turn needed); the agent turns towards the best heading or
   steps along it. A step whose body would overlap a known obstacle or blocked cell is never
   commanded. Stuck in one spot with repeated collisions, the agent retraces its own last
   successful steps (a loop-erased trail) and avoids that spot for the current goal.
4. **Goal handling**: a point goal is reached within ``point_reach_m``. An object goal is
   reached (STOP) when the agent is within ``stop_distance_m`` of the object's nearest cell,
   with a line of sight over the map's tall obstacles and the object inside the field of view
   (the planner turns to face it first); the approach region keeps only places that see the
   object, and the stop distance is relaxed in steps up to ``max_stop_distance_m`` when nothing
   closer is reachable or the approach stalls. A goal with no path, or with no progress for
   ``stuck_steps`` steps, is reported unreachable.
5. **Camera tilt**: LOOK_DOWN (once per ``look_cooldown_steps``) just before stepping onto
   floor the map has never seen, LOOK_UP back to level on the next step.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from openfmnav.config import PlannerConfig
from openfmnav.mapping.vssm import VSSM, MapInstance
from openfmnav.planning.fmm import (
    block_reduce_any,
    geodesic_distance,
    inflate,
)
from openfmnav.types import Action, Observation, Pose

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class PointGoal:
    """Drive to a world point (a frontier's goal), reached within ``reach_m``.

    Attributes
    ----------
    xy : tuple of float
        World point, metres.
    reach_m : float or None
        Reach distance; None uses ``PlannerConfig.point_reach_m``.
    """

    xy: tuple[float, float]
    reach_m: float | None = None

    def __post_init__(self) -> None:
        x, y = (float(v) for v in self.xy)
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ValueError(f"PointGoal.xy must be finite, got {self.xy!r}")
        object.__setattr__(self, "xy", (x, y))


@dataclass(frozen=True, eq=False)
class ObjectGoal:
    """Drive to an object on the map and STOP next to it.

    Attributes
    ----------
    label : str
        The object's label (for records).
    cells : np.ndarray
        (N, 2) int ``(row, col)`` cells of the object in ``vssm.grid``.
    stop_distance_m : float or None
        Fixed stop distance; None uses ``PlannerConfig.stop_distance_m`` relaxed in steps up to
        ``max_stop_distance_m`` when closer is not reachable.
    """

    label: str
    cells: np.ndarray
    stop_distance_m: float | None = None

    def __post_init__(self) -> None:
        cells = np.asarray(self.cells, dtype=np.int64).reshape(-1, 2)
        if cells.shape[0] == 0:
            raise ValueError(f"ObjectGoal {self.label!r} needs at least one cell")
        object.__setattr__(self, "cells", cells)

    @classmethod
    def from_instance(cls, inst: MapInstance) -> ObjectGoal:
        return cls(inst.label, inst.cells)


Goal = PointGoal | ObjectGoal


@dataclass
class PlanResult:
    """What the planner decided at one step.

    Attributes
    ----------
    action : Action
        The discrete action to take (always valid; STOP only for a reached object goal).
    reached : bool
        The goal is reached (point goal: within reach, pick a new one; object goal: STOP).
    unreachable : bool
        No path to the goal, or no progress for ``stuck_steps``: pick another goal.
    waypoint_xy : tuple of float or None
        Short-term waypoint, world frame.
    distance_m : float
        Geodesic distance from the agent to the goal region (``inf`` if none).
    collision : bool
        The last MOVE_FORWARD was blocked.
    replanned : bool
        The distance field was recomputed this step.
    reason : str
        Short explanation (``"forward"``, ``"turn to waypoint"``, ``"no path"``, ...).
    """

    action: Action
    reached: bool = False
    unreachable: bool = False
    waypoint_xy: tuple[float, float] | None = None
    distance_m: float = math.inf
    collision: bool = False
    replanned: bool = False
    reason: str = ""
    timings_ms: dict[str, float] = field(default_factory=dict)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


@dataclass
class _Field:
    key: object
    box: tuple[int, int, int, int]
    k: int
    trav: np.ndarray  # coarse traversible used
    dist: np.ndarray  # coarse distance, metres
    sources: np.ndarray  # fine sources (crop)
    forced: bool
    inflation_m: float = 0.0  # obstacle inflation the field was computed with
    origin_xy: tuple[float, float] = (0.0, 0.0)  # agent position at computation


class Planner:
    """FMM planner and discrete controller; one instance per episode (call :meth:`reset`).

    Parameters
    ----------
    config : PlannerConfig, optional
    hfov_deg : float
        Camera field of view, used to check an object is in sight before STOP (the
        observation's intrinsics override it when given).
    """

    def __init__(self, config: PlannerConfig | None = None, hfov_deg: float = 79.0):
        self.config = config or PlannerConfig()
        self.hfov_deg = float(hfov_deg)
        self.reset()

    def reset(self) -> None:
        """Forget everything about the previous episode."""
        self._field: _Field | None = None
        self._last_pose: Pose | None = None
        self._last_action: Action | None = None
        self._last_turn: Action | None = None
        self._current: object = None
        self._level = 0
        # Poses from which a forward step succeeded (for backtracking), newest last.
        self._trail: list[Pose] = []
        self._recent: list[tuple[float, float, bool]] = []  # (x, y, collided) per step
        self._backtrack = 0  # forward steps still to retrace
        self._avoid: list[tuple[float, float, float]] = []  # (x, y, radius) for this goal
        self.n_backtracks = 0
        self._best_dist = math.inf
        self._since_progress = 0
        self._bad_sources: list[tuple[float, float]] = []
        self._last_look_step = -(10**9)
        self._step = 0
        self._collisions = 0
        self._consecutive_collisions = 0
        self.n_replans = 0

    # ------------------------------------------------------------------ helpers
    @staticmethod
    def _identity(goal: Goal) -> object:
        """Which goal this is, for progress bookkeeping (an object keeps its identity while
        its cells grow)."""
        if isinstance(goal, PointGoal):
            return ("point", round(goal.xy[0] / 0.25), round(goal.xy[1] / 0.25))
        c = goal.cells.mean(axis=0)
        return ("object", goal.label, round(c[0] / 20.0), round(c[1] / 20.0))

    @staticmethod
    def _field_key(goal: Goal) -> object:
        """When this changes, the distance field is recomputed."""
        if isinstance(goal, PointGoal):
            return ("point", round(goal.xy[0], 2), round(goal.xy[1], 2), goal.reach_m)
        # Cells grow and jitter as the object is seen again: replan when its size changes by
        # about a fifth or its centre moves by a quarter metre (in 5 cm cells), not each step.
        c = goal.cells
        m = c.mean(axis=0)
        size = int(round(4 * math.log2(max(1, c.shape[0]))))
        return ("object", goal.label, size, int(round(m[0] / 5)), int(round(m[1] / 5)))

    def _detect_collision(self, vssm: VSSM, pose: Pose) -> bool:
        cfg = self.config
        if self._last_action is not Action.MOVE_FORWARD or self._last_pose is None:
            return False
        lp = self._last_pose
        moved = math.hypot(pose.x_m - lp.x_m, pose.y_m - lp.y_m)
        if moved >= cfg.collision_move_m:
            return False
        # Mark a strip of cells just ahead of the body as blocked. If the map already shows an
        # obstacle touching the step, that explains the collision: a narrow strip is enough to
        # change the plan. Otherwise the obstacle is unseen (too low, thin, or transparent):
        # block the body's whole width so the next try goes well around it.
        r = cfg.agent_radius_m
        cell = vssm.grid.cell_m
        known = bool(self._moves_blocked(vssm, lp, np.array([lp.yaw_rad]), margin_m=cell)[0])
        width = 0.5 * r if known else 1.0 * r
        depth = 2.0 * cell if known else 3.0 * cell
        ahead = np.arange(r + cell * 0.5, r + depth + 1e-9, cell * 0.5)
        side = np.arange(-width, width + 1e-9, cell * 0.5)
        a, s = np.meshgrid(ahead, side, indexing="ij")
        cy, sy = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
        xs = pose.x_m + a * cy - s * sy
        ys = pose.y_m + a * sy + s * cy
        vssm.mark_blocked(xs.ravel(), ys.ravel())
        return True

    def _crop(self, vssm: VSSM, pose: Pose, goal_cells: np.ndarray, margin_m: float) -> tuple:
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
        k = self.config.plan_downsample
        # Align the crop to the coarse blocks so coarse cells stay put when it grows.
        r0 -= r0 % k
        c0 -= c0 % k
        return (r0, r1, c0, c1)

    def _goal_cells(self, vssm: VSSM, goal: Goal) -> np.ndarray:
        if isinstance(goal, ObjectGoal):
            return goal.cells
        r, c = vssm.grid.point_to_cell(*goal.xy)
        return np.array([[r, c]], np.int64)

    @property
    def _inflation_m(self) -> float:
        return self.config.agent_radius_m + self.config.inflation_margin_m

    def _traversible(
        self, vssm: VSSM, box: tuple[int, int, int, int], inflation_m: float | None = None
    ) -> np.ndarray:
        r0, r1, c0, c1 = box
        cell = vssm.grid.cell_m
        obs = vssm.occupied[r0:r1, c0:c1] | vssm.blocked[r0:r1, c0:c1]
        radius = self._inflation_m if inflation_m is None else inflation_m
        trav = ~inflate(obs, radius, cell)
        if self._avoid:
            xs, ys = vssm.grid.cell_to_world(np.arange(r0, r1)[:, None], np.arange(c0, c1)[None, :])
            for ax, ay, rad in self._avoid:
                trav &= (xs - ax) ** 2 + (ys - ay) ** 2 > rad**2
        return trav

    def _sources(
        self, vssm: VSSM, goal: Goal, box: tuple[int, int, int, int], trav: np.ndarray
    ) -> tuple[np.ndarray, bool]:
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
            radius = max(cell, self._stop_levels(goal)[self._level] - 0.1)
        else:
            r, c = grid.point_to_cell(*goal.xy)
            if 0 <= r - r0 < shape[0] and 0 <= c - c0 < shape[1]:
                target[r - r0, c - c0] = 1
            radius = max(cell, goal.reach_m or self.config.point_reach_m) * 0.8
        if not target.any():
            return target.astype(bool), False
        dt, lab = cv2.distanceTransformWithLabels(
            1 - target, cv2.DIST_L2, 5, labelType=cv2.DIST_LABEL_PIXEL
        )
        region = dt * cell <= radius
        if self._bad_sources:
            xs, ys = grid.cell_to_world(np.arange(r0, r1)[:, None], np.arange(c0, c1)[None, :])
            for bx, by in self._bad_sources:
                region &= (xs - bx) ** 2 + (ys - by) ** 2 > 0.6**2
        src = region & trav
        if isinstance(goal, ObjectGoal) and src.any():
            # Keep the places that see the object over the map's tall obstacles, so the agent
            # does not stop behind the wall the object stands against.
            tr, tc = np.nonzero(target)
            rr, cc = np.nonzero(src)
            nearest = lab[rr, cc] - 1  # labels number the zero pixels in row-major order
            blocked = self._sight_blocked(
                vssm.tall[r0:r1, c0:c1], target.astype(bool), rr, cc, tr[nearest], tc[nearest]
            )
            if (~blocked).any():
                vis = np.zeros_like(src)
                vis[rr[~blocked], cc[~blocked]] = True
                return vis, False
        if src.any():
            return src, False
        return region, True

    def _agent_dist(self, f: _Field, vssm: VSSM, pose: Pose) -> tuple[float, int, int]:
        r0, _, c0, _ = f.box
        ar, ac = vssm.grid.point_to_cell(pose.x_m, pose.y_m)
        cr, cc = (ar - r0) // f.k, (ac - c0) // f.k
        R, C = f.dist.shape
        if not (0 <= cr < R and 0 <= cc < C):
            return math.inf, cr, cc
        d = f.dist[cr, cc]
        if math.isfinite(d):
            return float(d), cr, cc
        # The agent may stand in an inflated cell (close to a wall): use the best neighbour.
        win = f.dist[max(0, cr - 2) : cr + 3, max(0, cc - 2) : cc + 3]
        return float(win.min()) + f.k * vssm.grid.cell_m, cr, cc

    def _stop_levels(self, goal: ObjectGoal) -> list[float]:
        """Stop distances to try, nearest first."""
        if goal.stop_distance_m:
            return [float(goal.stop_distance_m)]
        lo = self.config.stop_distance_m
        hi = max(lo, self.config.max_stop_distance_m)
        return sorted({round(lo, 3), round((lo + hi) / 2, 3), round(hi, 3)})

    def _compute_field(
        self, vssm: VSSM, pose: Pose, goal: Goal, key: object, box: tuple[int, int, int, int]
    ) -> _Field:
        """Distance field to the goal region; relaxes the stop distance, then the inflation.

        If the agent cannot reach the goal region with the full inflation, the inflation is
        shrunk (down to 4 cm below the agent radius) before giving up: the agent often stands
        in an inflated zone after squeezing past furniture, and the map's obstacle cells are up
        to a cell larger than the objects.
        """
        k = self.config.plan_downsample
        r0, r1, c0, c1 = box
        ar, ac = vssm.grid.point_to_cell(pose.x_m, pose.y_m)
        n = int(math.ceil(self.config.agent_radius_m / vssm.grid.cell_m))
        ra, rb = max(0, ar - r0 - n), max(0, ar - r0 + n + 1)
        ca, cb = max(0, ac - c0 - n), max(0, ac - c0 + n + 1)
        cr, cc = (ar - r0) // k, (ac - c0) // k
        n_levels = len(self._stop_levels(goal)) if isinstance(goal, ObjectGoal) else 1
        radii = [self._inflation_m, self.config.agent_radius_m, self.config.agent_radius_m - 0.04]
        start_level = self._level
        field: _Field | None = None
        for radius in radii:
            trav_f = self._traversible(vssm, box, radius)
            # The agent's own footprint is traversible (it is standing there).
            trav_plan = trav_f.copy()
            trav_plan[ra:rb, ca:cb] = True
            # A coarse cell is traversible if any of its fine cells is: narrow passages stay
            # open (the fine forward check keeps the body off obstacles), and inflated walls
            # are wider than two coarse cells, so nothing leaks through them.
            coarse = block_reduce_any(trav_plan, k)
            self._level = start_level
            # (level, sources, forced, dist, agent distance) of each stop distance tried.
            tried: list[tuple[int, np.ndarray, bool, np.ndarray, float]] = []
            while True:
                src_f, forced = self._sources(vssm, goal, box, trav_f)
                src_c = block_reduce_any(src_f, k)
                dist = geodesic_distance(coarse, src_c, vssm.grid.cell_m * k)
                self.n_replans += 1
                inside = 0 <= cr < dist.shape[0] and 0 <= cc < dist.shape[1]
                near = (
                    dist[max(0, cr - 1) : cr + 2, max(0, cc - 1) : cc + 2]
                    if inside
                    else np.full(1, np.inf)
                )
                ok = bool(np.isfinite(near).any())
                d_here = float(near.min()) if ok else math.inf
                tried.append((self._level, src_f, forced, dist, d_here if not forced else math.inf))
                if self._level + 1 >= n_levels:
                    break
                if (
                    ok
                    and not forced
                    and not (isinstance(goal, ObjectGoal) and d_here > self.config.detour_check_m)
                ):
                    break
                self._level += 1  # nothing reachable that close (or far round): relax the stop
            if len(tried) > 1:
                # A nearer stop that is reached only by a long way round (the object stands
                # behind furniture: a TV on its stand) loses to a farther stop reached much
                # sooner: take the nearest stop whose path is within detour_slack_m of the best.
                best = min(t[4] for t in tried)
                if math.isfinite(best):
                    pick = next(t for t in tried if t[4] <= best + self.config.detour_slack_m)
                    self._level, src_f, forced, dist = pick[0], pick[1], pick[2], pick[3]
                    ok = True
            field = _Field(
                key,
                box,
                k,
                block_reduce_any(trav_f, k),
                dist,
                src_f,
                forced,
                radius,
                (pose.x_m, pose.y_m),
            )
            if ok:
                break
        assert field is not None
        return field

    def _needs_replan(self, vssm: VSSM, pose: Pose, key: object, goal_cells: np.ndarray) -> bool:
        f = self._field
        if f is None or f.key != key:
            return True
        grid = vssm.grid
        r0, r1, c0, c1 = f.box
        ar, ac = grid.point_to_cell(pose.x_m, pose.y_m)
        m = int(round(0.5 / grid.cell_m))
        if not (r0 + m <= ar < r1 - m and c0 + m <= ac < c1 - m):
            return True
        # The explored area growing past the crop is not by itself a reason: the crop already
        # holds the agent, the goal and 2 m around what was explored; if new walls cut every
        # path inside it, the agent's distance becomes infinite and that triggers a replan.
        d_agent, _, _ = self._agent_dist(f, vssm, pose)
        if not math.isfinite(d_agent):
            return True
        if (
            f.inflation_m < self._inflation_m - 1e-9
            and math.hypot(pose.x_m - f.origin_xy[0], pose.y_m - f.origin_xy[1]) > 0.5
        ):
            return True  # out of the tight spot: plan with the full clearance again
        trav_now = block_reduce_any(self._traversible(vssm, f.box, f.inflation_m), f.k)
        newly = f.trav & ~trav_now
        if not newly.any():
            return False
        # Cells with distance above the agent's cannot be on its shortest path.
        d_new = f.dist[newly]
        if not bool((d_new <= d_agent + 2 * f.k * grid.cell_m).any()):
            return False
        # Nor can cells off the current path: it is still free, new obstacles only lengthen
        # other paths, so it stays shortest. Replan only if one touches the path.
        rr, cc = np.nonzero(newly)
        path = self._descent_path(f, vssm, pose)
        if not path:
            return True
        pr = np.array([p[0] for p in path])
        pc = np.array([p[1] for p in path])
        near = (np.abs(rr[:, None] - pr[None, :]) <= 1) & (np.abs(cc[:, None] - pc[None, :]) <= 1)
        return bool(near.any())

    def _descent_path(self, f: _Field, vssm: VSSM, pose: Pose) -> list[tuple[int, int]]:
        """Coarse cells from the agent down the distance field to the goal (8-neighbour)."""
        _, r, c = self._agent_dist(f, vssm, pose)
        dist = f.dist
        R, C = dist.shape
        if not (0 <= r < R and 0 <= c < C):
            return []
        path = [(r, c)]
        cur = float(dist[r, c])
        if not math.isfinite(cur):
            # Start from the best neighbour (the agent may stand in an inflated cell).
            win = dist[max(0, r - 2) : r + 3, max(0, c - 2) : c + 3]
            i, j = np.unravel_index(int(np.argmin(win)), win.shape)
            r, c = max(0, r - 2) + int(i), max(0, c - 2) + int(j)
            cur = float(dist[r, c])
            if not math.isfinite(cur):
                return []
            path.append((r, c))
        for _ in range(4 * (R + C)):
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

    @staticmethod
    def _sight_blocked(
        tall: np.ndarray,
        own: np.ndarray,
        r_from: np.ndarray,
        c_from: np.ndarray,
        r_to: np.ndarray,
        c_to: np.ndarray,
        skip_end_cells: float = 1.0,
    ) -> np.ndarray:
        """(n,) bool: does a tall obstacle lie between cell pairs (from -> to) of one array?

        ``own`` marks the object's own cells, which never block. The last ``skip_end_cells``
        before the target are ignored (projection noise at the object's surface). One cell,
        not more: a painting's cells lie on its wall, and from the far side of that wall the
        line crosses it right before reaching them.
        """
        dr = (r_to - r_from).astype(np.float64)
        dc = (c_to - c_from).astype(np.float64)
        length = np.hypot(dr, dc)
        m = int(np.ceil(length.max() * 2)) + 2 if length.size else 2
        t = np.linspace(0.0, 1.0, m)[None, :]
        rr = np.rint(r_from[:, None] + t * dr[:, None]).astype(np.int64)
        cc = np.rint(c_from[:, None] + t * dc[:, None]).astype(np.int64)
        ok = (rr >= 0) & (rr < tall.shape[0]) & (cc >= 0) & (cc < tall.shape[1])
        rr = np.clip(rr, 0, tall.shape[0] - 1)
        cc = np.clip(cc, 0, tall.shape[1] - 1)
        along = t * length[:, None]
        consider = ok & (along < length[:, None] - skip_end_cells) & ~own[rr, cc]
        return (tall[rr, cc] & consider).any(axis=1)

    def _line_of_sight(self, vssm: VSSM, pose: Pose, goal: ObjectGoal) -> tuple[bool, float, int]:
        """(clear, euclidean distance to the nearest object cell, index of that cell).

        Only tall obstacle cells (walls, wardrobes) block the sight: the camera looks over low
        furniture such as the stand a TV sits on.
        """
        grid = vssm.grid
        x, y = grid.cell_to_world(goal.cells[:, 0], goal.cells[:, 1])
        d = np.hypot(x - pose.x_m, y - pose.y_m)
        j = int(np.argmin(d))
        dist = float(d[j])
        ar, ac = grid.point_to_cell(pose.x_m, pose.y_m)
        gr, gc = int(goal.cells[j, 0]), int(goal.cells[j, 1])
        r0, r1 = max(0, min(ar, gr) - 2), min(grid.rows, max(ar, gr) + 3)
        c0, c1 = max(0, min(ac, gc) - 2), min(grid.cols, max(ac, gc) + 3)
        if r0 >= r1 or c0 >= c1:
            return True, dist, j
        tall = vssm.tall[r0:r1, c0:c1]
        own = np.zeros(tall.shape, bool)
        inb = (
            (goal.cells[:, 0] >= r0)
            & (goal.cells[:, 0] < r1)
            & (goal.cells[:, 1] >= c0)
            & (goal.cells[:, 1] < c1)
        )
        own[goal.cells[inb, 0] - r0, goal.cells[inb, 1] - c0] = True
        blocked = self._sight_blocked(
            tall,
            own,
            np.array([ar - r0]),
            np.array([ac - c0]),
            np.array([gr - r0]),
            np.array([gc - c0]),
        )
        return (not bool(blocked[0])), dist, j

    def _turn_towards(self, angle: float) -> Action:
        want = Action.TURN_LEFT if angle > 0 else Action.TURN_RIGHT
        # Do not flip direction right after a turn the other way (no oscillation).
        if (
            self._last_turn is not None
            and self._last_action in (Action.TURN_LEFT, Action.TURN_RIGHT)
            and want != self._last_turn
            and abs(angle) < math.radians(45)
        ):
            want = self._last_turn
        return want

    def _tilt_action(self, obs: Observation) -> Action | None:
        """Bring the camera back to level (a look down lasts one frame: it is mapped)."""
        half = math.radians(self.config.tilt_deg) * 0.5
        if obs.tilt_rad > half:
            return Action.LOOK_DOWN
        if obs.tilt_rad < -half:
            return Action.LOOK_UP
        return None

    def _should_look_down(self, vssm: VSSM, pose: Pose) -> bool:
        """About to step onto floor nobody has seen (not even carved)? Look down once."""
        cfg = self.config
        if self._step - self._last_look_step < cfg.look_cooldown_steps:
            return False
        grid = vssm.grid
        cy, sy = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
        for dist in (cfg.forward_step_m, 2 * cfg.forward_step_m):
            r, c = grid.point_to_cell(pose.x_m + dist * cy, pose.y_m + dist * sy)
            if grid.contains(r, c) and not vssm.explored[r, c]:
                self._last_look_step = self._step
                return True
        return False

    # ------------------------------------------------------------------ main
    def act(self, vssm: VSSM, observation: Observation, goal: Goal | None) -> PlanResult:
        """Choose the next action towards ``goal``.

        Parameters
        ----------
        vssm : VSSM
            The map, already updated with ``observation``; collision evidence is written to it.
        observation : Observation
            The current frame (pose, tilt, intrinsics).
        goal : PointGoal, ObjectGoal or None
            None: no goal (the planner turns in place).

        Returns
        -------
        PlanResult
        """
        pose = observation.pose
        for name in ("x_m", "y_m", "yaw_rad"):
            v = getattr(pose, name)
            if not math.isfinite(float(v)):
                raise ValueError(f"pose.{name} must be finite, got {v!r}")
        hfov = observation.intrinsics.hfov_deg if observation.intrinsics else self.hfov_deg
        collision = self._detect_collision(vssm, pose)
        if collision:
            self._collisions += 1
            self._consecutive_collisions += 1
            self._backtrack = 0  # retracing should never collide; if it does, stop retracing
        elif self._last_action is Action.MOVE_FORWARD:
            self._consecutive_collisions = 0
            if self._last_pose is not None and self._backtrack == 0:
                self._extend_trail(self._last_pose)
        self._recent.append((pose.x_m, pose.y_m, collision))
        del self._recent[:-16]
        res = None
        if goal is not None and not (
            isinstance(goal, ObjectGoal) and self._near_object(vssm, pose, goal)
        ):
            res = self._maybe_backtrack(pose)
        if res is None:
            res = self._decide(vssm, observation, goal, hfov)
        res.collision = collision
        self._step += 1
        self._last_pose = pose
        self._last_action = res.action
        if res.action in (Action.TURN_LEFT, Action.TURN_RIGHT):
            self._last_turn = res.action
        elif res.action is Action.MOVE_FORWARD:
            self._last_turn = None
        return res

    def _decide(
        self, vssm: VSSM, obs: Observation, goal: Goal | None, hfov_deg: float
    ) -> PlanResult:
        cfg = self.config
        pose = obs.pose
        if goal is None:
            return PlanResult(Action.TURN_LEFT, reason="no goal")
        ident = self._identity(goal)
        if ident != self._current:
            self._new_goal(ident)
        key = self._field_key(goal)
        goal_cells = self._goal_cells(vssm, goal)

        # Object goal: STOP when close, in sight and facing it.
        if isinstance(goal, ObjectGoal):
            stop = self._stop_levels(goal)[self._level]
            clear, dist, j = self._line_of_sight(vssm, pose, goal)
            if dist <= stop and clear:
                gx, gy = vssm.grid.cell_to_world(goal.cells[j, 0], goal.cells[j, 1])
                bearing = _wrap(math.atan2(gy - pose.y_m, gx - pose.x_m) - pose.yaw_rad)
                limit = math.radians(max(5.0, hfov_deg / 2 - 10.0))
                if cfg.face_object_on_stop and abs(bearing) > limit:
                    return PlanResult(
                        self._turn_towards(bearing), distance_m=0.0, reason="face object"
                    )
                tilt = obs.tilt_rad
                if tilt > math.radians(cfg.tilt_deg) * 0.5:
                    return PlanResult(Action.LOOK_DOWN, distance_m=0.0, reason="level camera")
                return PlanResult(Action.STOP, reached=True, distance_m=0.0, reason="at object")
        else:
            d = math.hypot(goal.xy[0] - pose.x_m, goal.xy[1] - pose.y_m)
            if d <= (goal.reach_m or cfg.point_reach_m):
                return PlanResult(Action.TURN_LEFT, reached=True, distance_m=d, reason="at point")

        tilt_act = self._tilt_action(obs)
        if tilt_act is not None:
            return PlanResult(tilt_act, reason="level camera")

        replanned = False
        if self._needs_replan(vssm, pose, key, goal_cells):
            box = self._crop(vssm, pose, goal_cells, margin_m=2.0)
            self._field = self._compute_field(vssm, pose, goal, key, box)
            replanned = True
        f = self._field
        assert f is not None
        d_agent, _, _ = self._agent_dist(f, vssm, pose)
        if not math.isfinite(d_agent):
            return PlanResult(
                Action.TURN_LEFT, unreachable=True, replanned=replanned, reason="no path"
            )
        # Progress bookkeeping: give up on goals we do not get closer to. A recomputed field
        # that puts the goal much farther away is new knowledge (a wall found), not a lack of
        # progress: measure from there.
        found_wall = replanned and d_agent > self._best_dist + 0.5
        if found_wall or d_agent < self._best_dist - 0.2:
            self._best_dist = d_agent
            self._since_progress = 0
        else:
            self._since_progress += 1
        if (
            self._since_progress > cfg.stuck_steps
            and isinstance(goal, ObjectGoal)
            and self._level + 1 < len(self._stop_levels(goal))
        ):
            self._level += 1  # cannot get that close: accept a farther stop
            self._since_progress = 0
            self._field = None
            return PlanResult(
                Action.TURN_LEFT, distance_m=d_agent, replanned=replanned, reason="relax stop"
            )
        if self._since_progress > cfg.stuck_steps:
            return PlanResult(
                Action.TURN_LEFT,
                unreachable=True,
                distance_m=d_agent,
                replanned=replanned,
                reason="no progress",
            )
        if d_agent <= 1e-9:
            # Inside the goal region but the goal test above did not pass (object behind a
            # wall or out of the stop radius): exclude this part of the region and replan.
            if isinstance(goal, ObjectGoal):
                self._bad_sources.append((pose.x_m, pose.y_m))
                self._field = None
                return PlanResult(
                    Action.TURN_LEFT,
                    distance_m=d_agent,
                    replanned=replanned,
                    reason="goal region without sight",
                )
            return PlanResult(
                Action.TURN_LEFT, reached=True, distance_m=d_agent, reason="in goal region"
            )
        return self._choose_motion(vssm, pose, f, d_agent, replanned)

    def _field_at(self, f: _Field, vssm: VSSM, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Distance-to-goal (metres) at world points from the coarse field.

        A point in a non-traversible coarse cell takes its best 8-neighbour plus one cell, so
        positions close to walls still get a value.
        """
        r0, _, c0, _ = f.box
        rr, cc = vssm.grid.world_to_cell(x, y)
        cr = (rr - r0) // f.k
        ccol = (cc - c0) // f.k
        R, C = f.dist.shape
        out = np.full(np.shape(x), np.inf)
        step = f.k * vssm.grid.cell_m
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

    def _moves_blocked(
        self, vssm: VSSM, pose: Pose, yaws: np.ndarray, margin_m: float = 0.0
    ) -> np.ndarray:
        """(n,) bool: would a forward step at each heading put the body on a known obstacle?

        The body (``agent_radius_m``) may not overlap an occupied or blocked cell (the cell's
        square, approximated by its centre plus half a cell) at the middle or the end of the
        step; cells already behind the agent's centre are ignored so that an obstacle touching
        the body from behind cannot freeze it.
        """
        cfg = self.config
        grid = vssm.grid
        cell = grid.cell_m
        reach = cfg.forward_step_m
        clearance = self._inflation_m if self._field is None else self._field.inflation_m
        r_hit = min(clearance, self._inflation_m) + margin_m
        n = int(math.ceil((reach + r_hit) / cell)) + 2
        ar, ac = grid.point_to_cell(pose.x_m, pose.y_m)
        r0, r1 = max(0, ar - n), min(grid.rows, ar + n + 1)
        c0, c1 = max(0, ac - n), min(grid.cols, ac + n + 1)
        out = np.zeros(len(yaws), bool)
        if r0 >= r1 or c0 >= c1:
            return out
        obs = vssm.occupied[r0:r1, c0:c1] | vssm.blocked[r0:r1, c0:c1]
        rr, cc = np.nonzero(obs)
        if rr.size == 0:
            return out
        ox, oy = grid.cell_to_world(rr + r0, cc + c0)
        for i, yaw in enumerate(yaws):
            cy, sy = math.cos(yaw), math.sin(yaw)
            ahead = (ox - pose.x_m) * cy + (oy - pose.y_m) * sy > 0
            if not ahead.any():
                continue
            for t in (0.5, 1.0):
                px, py = pose.x_m + t * reach * cy, pose.y_m + t * reach * sy
                d2 = (ox[ahead] - px) ** 2 + (oy[ahead] - py) ** 2
                if (d2 < r_hit**2).any():
                    out[i] = True
                    break
        return out

    def _near_object(self, vssm: VSSM, pose: Pose, goal: ObjectGoal) -> bool:
        x, y = vssm.grid.cell_to_world(goal.cells[:, 0], goal.cells[:, 1])
        return bool(np.hypot(x - pose.x_m, y - pose.y_m).min() <= self.config.max_stop_distance_m)

    def _extend_trail(self, pose: Pose) -> None:
        """Append a breadcrumb, erasing loops (coming back near an older one cuts the trail
        there), so that retracing never goes back and forth."""
        for i, old in enumerate(self._trail):
            if math.hypot(old.x_m - pose.x_m, old.y_m - pose.y_m) < 0.1:
                del self._trail[i:]
                break
        self._trail.append(pose)
        del self._trail[:-30]

    def _maybe_backtrack(self, pose: Pose) -> PlanResult | None:
        """Retrace the last forward steps when stuck in a tight spot.

        Stuck: two collisions within the last 16 steps while not getting out of a 0.4 m disc.
        Reversing a step that succeeded is always free (the same segment backwards), so this
        escapes squeezes that the map cannot explain (an unseen low obstacle, a gap barely
        wider than the body). The spot is then avoided while the goal lasts.
        """
        if self._backtrack == 0:
            recent = self._recent
            if len(recent) < 8 or not self._trail:
                return None
            xs = np.array([r[0] for r in recent])
            ys = np.array([r[1] for r in recent])
            hits = sum(r[2] for r in recent)
            spread = float(np.hypot(xs - xs.mean(), ys - ys.mean()).max())
            if hits < 2 or spread > 0.4:
                return None
            self._backtrack = min(4, len(self._trail))
            self.n_backtracks += 1
            self._avoid.append((pose.x_m, pose.y_m, 0.3))
            self._field = None
            self._recent.clear()
            log.debug("backtracking %d steps from %s", self._backtrack, pose.xy)
        target = self._trail[-1]
        dx, dy = target.x_m - pose.x_m, target.y_m - pose.y_m
        if math.hypot(dx, dy) < 0.05:  # arrived at this breadcrumb: on to the previous one
            self._trail.pop()
            self._backtrack -= 1
            if self._backtrack == 0 or not self._trail:
                self._backtrack = 0
                return None
            target = self._trail[-1]
            dx, dy = target.x_m - pose.x_m, target.y_m - pose.y_m
        angle = _wrap(math.atan2(dy, dx) - pose.yaw_rad)
        if abs(angle) <= math.radians(self.config.turn_deg) / 2:
            return PlanResult(Action.MOVE_FORWARD, waypoint_xy=target.xy, reason="backtrack")
        action = Action.TURN_LEFT if angle > 0 else Action.TURN_RIGHT
        return PlanResult(action, waypoint_xy=target.xy, reason="backtrack")

    def _choose_motion(
        self, vssm: VSSM, pose: Pose, f: _Field, d_agent: float, replanned: bool
    ) -> PlanResult:
        """Evaluate a forward step at every reachable heading; turn to or step along the best.

        Each heading ``yaw + i * turn`` costs the field value at the end of its step plus a
        small price per turn needed, so the choice is stable while turning (no oscillation)
        and never a step into a known obstacle.
        """
        cfg = self.config
        turn = math.radians(cfg.turn_deg)
        n_head = max(1, int(round(2 * math.pi / turn)))
        offsets = np.array([((i + n_head // 2) % n_head) - n_head // 2 for i in range(n_head)])
        yaws = pose.yaw_rad + offsets * turn
        px = pose.x_m + cfg.forward_step_m * np.cos(yaws)
        py = pose.y_m + cfg.forward_step_m * np.sin(yaws)
        value = self._field_at(f, vssm, px, py)
        blocked = self._moves_blocked(vssm, pose, yaws)
        # A turn costs a step: price it at a fraction of a step's progress.
        cost = value + 0.15 * cfg.forward_step_m * np.abs(offsets)
        cost = np.where(blocked, np.inf, cost)
        i = int(np.argmin(cost))
        if not math.isfinite(cost[i]):
            # Hemmed in at full clearance (often between an unseen obstacle's collision marks
            # and furniture): accept 6 cm less clearance rather than freeze; a collision, if
            # any, marks the real obstacle.
            tight = self._moves_blocked(vssm, pose, yaws, margin_m=-0.06)
            cost = np.where(tight, np.inf, value + 0.15 * cfg.forward_step_m * np.abs(offsets))
            i = int(np.argmin(cost))
        if not math.isfinite(cost[i]):
            return PlanResult(
                self._turn_towards(1.0),
                unreachable=self._consecutive_collisions >= 3,
                distance_m=d_agent,
                replanned=replanned,
                reason="boxed in",
            )
        wp = (float(px[i]), float(py[i]))
        if offsets[i] == 0:
            if self._should_look_down(vssm, pose):
                return PlanResult(
                    Action.LOOK_DOWN,
                    waypoint_xy=wp,
                    distance_m=d_agent,
                    replanned=replanned,
                    reason="floor ahead unexplored",
                )
            return PlanResult(
                Action.MOVE_FORWARD,
                waypoint_xy=wp,
                distance_m=d_agent,
                replanned=replanned,
                reason="forward",
            )
        action = Action.TURN_LEFT if offsets[i] > 0 else Action.TURN_RIGHT
        if abs(offsets[i]) == n_head // 2 and self._last_turn is not None:
            action = self._last_turn  # exactly behind: keep turning the same way
        return PlanResult(
            action,
            waypoint_xy=wp,
            distance_m=d_agent,
            replanned=replanned,
            reason="turn to heading",
        )

    def _new_goal(self, ident: object) -> None:
        self._current = ident
        self._level = 0
        self._avoid = []
        self._best_dist = math.inf
        self._since_progress = 0
        self._bad_sources = []
        self._field = None
