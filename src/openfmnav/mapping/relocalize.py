"""Relocalization: keep a drifting odometry pose on the robot's own map.

Dead reckoning drifts (the simulator's ``realistic`` profile: 2% of the distance travelled).
Within one short episode that costs little; a map kept across many goals of a session
(:meth:`~openfmnav.agent.core.OpenFMNavAgent.new_task`) is drawn in poses that drift further
and further apart, until walls are doubled and remembered objects lie a metre from where they
are. :class:`ScanMatcher` matches every frame's obstacle points to the obstacles mapped before
and shifts the pose by the offset that fits them best (scan-to-map matching, as in the
correlative scan matchers of 2-D SLAM, on the map's own cells).

How it works, per step:

* the evidence grid ``hits`` counts, per map cell, the frames whose obstacle points fell in it
  (after correction), capped at ``cap``: a wall seen from many frames weighs more than the one
  frame that put it a cell off;
* the frame just fused (its points shifted by the current offset) is scored at every
  whole-cell shift within ``window_cells``: the score of a shift is the blurred evidence under
  the shifted points;
* only the points already near evidence without a shift are scored, and only if there are at
  least ``min_points`` and ``min_fraction`` of them: a frame of mostly new ground is not
  matched, and a wall seen further along than before cannot pull the pose along itself;
* the best shift moves the offset only if it beats no shift by ``margin`` (a fraction of the
  no-shift score), and by at most a cell per axis and step (drift is slow; a jump is a
  mismatch): a corridor that fits every shift along it changes nothing;
* the frame's cells are then added to the evidence at the corrected place.

The correction is a translation in whole cells: the simulator's odometry drifts in position,
not heading. A robot whose heading drifts needs a rotation search as well (not built; the
README says so). The correction found on one frame is used from the next step on, so one
frame is fused a cell off at most.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import cv2
import numpy as np

from openfmnav.mapping.grid import Grid
from openfmnav.mapping.projection import ProjectedFrame
from openfmnav.tuning import tuned

if TYPE_CHECKING:
    from openfmnav.mapping.vssm import VSSM

#: A cell counts as on mapped evidence where the blurred field is at least this: within about
#: a cell of a cell that one frame hit (the 5x5 Gaussian of sigma 1 cell gives its
#: neighbours about 0.1 of a hit).
NEAR_EVIDENCE = tuned("relocalize.near_evidence")

#: Most points of a frame that are matched (every k-th beyond this): the step time stays flat.
MAX_POINTS = 600


@dataclass(frozen=True)
class MatchResult:
    """One frame's match: the shift chosen (cells), the scores of no shift and of the best."""

    shift_rc: tuple[int, int]
    score_zero: float
    score_best: float
    n_points: int


class ScanMatcher:
    """Scan-to-map matcher of one map (see the module docstring).

    Parameters
    ----------
    grid : Grid
        The map's grid (fixed for its life).
    window_cells : int
        Largest shift tried per axis, in cells, per step.
    margin : float
        How much better than no shift the best shift must score (fraction of the no-shift
        score).
    min_points : int
        Least number of the frame's points near mapped evidence for the frame to be matched.
    min_fraction : float
        Least fraction of the frame's points near mapped evidence: a frame that sees mostly
        new ground is not matched.
    cap : int
        Most frames a cell's evidence counts.
    max_range_m : float
        Points farther than this from the camera are not matched (depth noise grows with
        range).
    min_height_m : float
        Only obstacle points at least this high are matched: walls and tall furniture, whose
        faces stand where they are from every side. The top of a bed or a table is seen
        further in the closer the camera comes, and would pull the pose along.
    """

    def __init__(
        self,
        grid: Grid,
        *,
        window_cells: int = 2,
        margin: float = 0.2,
        min_points: int = 20,
        min_fraction: float = 0.5,
        cap: int = 8,
        max_range_m: float = 3.0,
        min_height_m: float = 1.1,
    ) -> None:
        if window_cells < 0:
            raise ValueError(f"window_cells must be >= 0, got {window_cells}")
        self.grid = grid
        self.window_cells = int(window_cells)
        self.margin = float(margin)
        self.min_points = int(min_points)
        self.min_fraction = float(min_fraction)
        self.cap = int(cap)
        self.max_range_m = float(max_range_m)
        self.min_height_m = float(min_height_m)
        self.hits = np.zeros((grid.rows, grid.cols), np.uint8)
        self.offset_rc = np.zeros(2, np.int64)  # the correction, in cells (row, col)
        self.corrections = 0  # how many times the offset changed

    @classmethod
    def for_map(cls, vssm: VSSM) -> ScanMatcher:
        """The matcher of ``vssm`` as its config (``map.relocalize_*``) sets it, its evidence
        started from the map's obstacles (a loaded map's, an earlier goal's, or none yet)."""
        m = cls(
            vssm.grid,
            window_cells=vssm.config.relocalize_window_cells,
            margin=vssm.config.relocalize_margin,
        )
        m.seed_from(vssm.occupied)
        return m

    @property
    def offset_xy(self) -> tuple[float, float]:
        """The correction added to the odometry position, world metres (x, y)."""
        return (
            float(self.offset_rc[1]) * self.grid.cell_m,
            float(self.offset_rc[0]) * self.grid.cell_m,
        )

    def restore(self, hits: np.ndarray, offset_rc: object) -> None:
        """Take the evidence and offset of a saved matcher (``hits`` and ``offset_rc`` as
        written by ``save_map``).

        Raises
        ------
        ValueError
            Evidence of another shape or dtype, or an offset that is not two integers.
        """
        if hits.shape != self.hits.shape or hits.dtype != np.uint8:
            raise ValueError(
                f"relocalization evidence is {hits.dtype} {hits.shape}, "
                f"expected uint8 {self.hits.shape}"
            )
        if not (
            isinstance(offset_rc, list)
            and len(offset_rc) == 2
            and all(isinstance(v, int) for v in offset_rc)
        ):
            raise ValueError(f"relocalization offset must be [row, col] cells, got {offset_rc!r}")
        self.hits = np.minimum(hits, self.cap).astype(np.uint8)
        self.offset_rc = np.array(offset_rc, np.int64)

    def seed_from(self, occupied: np.ndarray) -> None:
        """Start the evidence from a map's obstacles (a loaded map, an earlier goal's)."""
        if occupied.shape != self.hits.shape:
            raise ValueError(f"occupied has shape {occupied.shape}, expected {self.hits.shape}")
        self.hits = np.where(occupied, self.cap, 0).astype(np.uint8)

    def _points(self, frame: ProjectedFrame) -> tuple[np.ndarray, np.ndarray]:
        """The frame's obstacle points within range, as continuous cell coordinates
        ``(v, u)`` (row, column; a cell's centre is a whole number), inside the grid."""
        obs = frame.obstacle & (frame.z_m >= self.min_height_m)
        x, y = frame.x_m[obs].astype(np.float64), frame.y_m[obs].astype(np.float64)
        cx, cy = frame.camera_xy
        near = (x - cx) ** 2 + (y - cy) ** 2 <= self.max_range_m**2
        g = self.grid
        u = (x[near] - g.x0_m) / g.cell_m - 0.5
        v = (y[near] - g.y0_m) / g.cell_m - 0.5
        inside = (v >= 0) & (v <= g.rows - 1) & (u >= 0) & (u <= g.cols - 1)
        v, u = v[inside], u[inside]
        step = max(1, -(-v.size // MAX_POINTS))  # every step-th point: at most MAX_POINTS
        return v[::step], u[::step]

    def observe(self, frame: ProjectedFrame | None) -> MatchResult | None:
        """Match the frame just fused (projected at the corrected pose), update the offset and
        add the frame to the evidence. Returns the match, or None for a frame without obstacle
        points in range."""
        if frame is None:
            return None
        v, u = self._points(frame)
        if v.size == 0:
            return None
        w = self.window_cells
        rows, cols = self.grid.rows, self.grid.cols
        # The evidence near the frame, blurred and read between cell centres: depth is sampled
        # every few pixels, so two frames of one wall hit alternate cells along it, and a
        # surface on a cell boundary falls on either side. The blurred field is flat along a
        # wall and peaks across it.
        vi, ui = np.floor(v).astype(np.int64), np.floor(u).astype(np.int64)
        fv, fu = v - vi, u - ui
        pad = w + 3
        r0, r1 = max(int(vi.min()) - pad, 0), min(int(vi.max()) + pad + 2, rows)
        c0, c1 = max(int(ui.min()) - pad, 0), min(int(ui.max()) + pad + 2, cols)
        field = cv2.GaussianBlur(self.hits[r0:r1, c0:c1].astype(np.float32), (5, 5), 1.0)
        fr, fc = field.shape
        a, b = vi - r0, ui - c0
        w00, w01 = (1 - fv) * (1 - fu), (1 - fv) * fu
        w10, w11 = fv * (1 - fu), fv * fu

        def sample(dr: int, dc: int) -> np.ndarray:
            rr = np.clip(a + dr, 0, fr - 2)
            cc = np.clip(b + dc, 0, fc - 2)
            return (
                w00 * field[rr, cc]
                + w01 * field[rr, cc + 1]
                + w10 * field[rr + 1, cc]
                + w11 * field[rr + 1, cc + 1]
            )

        # Only the points already near evidence without a shift are scored: a point on new
        # ground could only gain by a shift, so a wall seen further along than before would
        # pull the pose along itself. A scored point loses by a shift along a wall and gains
        # by one across it.
        zero = sample(0, 0)
        on = zero >= NEAR_EVIDENCE
        n_on = int(np.count_nonzero(on))
        shift = (0, 0)
        best, best_score, zero_score = (0, 0), float(zero[on].sum()), float(zero[on].sum())
        if n_on >= max(self.min_points, self.min_fraction * v.size):
            for dr in range(-w, w + 1):
                for dc in range(-w, w + 1):
                    if dr == 0 and dc == 0:
                        continue
                    score = float(sample(dr, dc)[on].sum())
                    # Ties go to the smaller shift: no move without evidence for it.
                    if score > best_score + 1e-9 or (
                        abs(score - best_score) <= 1e-9
                        and abs(dr) + abs(dc) < abs(best[0]) + abs(best[1])
                    ):
                        best, best_score = (dr, dc), score
            if best != (0, 0) and best_score > zero_score * (1.0 + self.margin):
                # At most a cell per step and axis: drift is slow, a jump is a mismatch.
                shift = (int(np.sign(best[0])), int(np.sign(best[1])))
                self.offset_rc += np.array(shift, np.int64)
                self.corrections += 1
        r = np.rint(v).astype(np.int64)
        c = np.rint(u).astype(np.int64)
        rr, cc = r + shift[0], c + shift[1]
        ok = (rr >= 0) & (rr < rows) & (cc >= 0) & (cc < cols)
        flat = np.unique(rr[ok] * cols + cc[ok])
        hr, hc = flat // cols, flat % cols
        self.hits[hr, hc] = np.minimum(self.hits[hr, hc] + 1, self.cap)
        return MatchResult(shift, zero_score, best_score, int(v.size))
