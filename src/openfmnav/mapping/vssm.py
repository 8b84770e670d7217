"""The Versatile Semantic Score Map (VSSM): occupied, explored and one score channel per label.

The map covers ``map_size_m`` (48 m) square around ``center_xy`` at ``cell_m`` (5 cm) cells
(960 × 960). The whole map is kept, but every update and query touches only a crop: a frame
updates the square of ``max_depth_m`` around the camera, queries use per-channel bounding boxes,
and the planner and frontier search work on the explored bounding box. This gives the speed of
the paper's re-centred 480 × 480 local window without moving data when the agent moves;
:meth:`VSSM.local_window` returns that 24 m window around any point for pictures.

Score fusion per label channel (scores in [0, 1]):

* a cell where the label is detected with score ``s`` gets ``max(s, S + (1 - S) * s * r)``
  (``r`` = ``score_reinforce``), so a first detection counts at its own score and repeated
  detections reinforce;
* a cell the camera sees again (a depth point landed there or a ray passed through it) while the
  label was asked for and not detected there is multiplied by ``score_decay``, so a moved or
  wrongly detected object fades below the 0.55 threshold. "Sees" also requires the height at
  which the object was detected to lie inside the vertical field of view at that distance, so
  a clock high on a wall does not fade while the agent stands below it.

Geometry channels: ``occupied`` (obstacle points 0.25 m above the floor up to camera height +
0.5 m), ``tall`` (obstacle points above ``tall_height_m``: walls and tall furniture, which block
the line of sight), ``blocked`` (collision evidence written by the planner), ``explored``
(free-space carving, hits and the agent's footprint). A stale obstacle is cleared after being
seen through ``obstacle_clear_views`` times, never within the camera's blind zone near its feet.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from openfmnav.config import MapConfig
from openfmnav.labels import normalize_label
from openfmnav.mapping.grid import Grid, sight_blocked
from openfmnav.mapping.projection import (
    FrameCells,
    ProjectedFrame,
    check_pose,
    pixels_to_world,
    project_depth,
    rasterize,
)
from openfmnav.types import Detection, Observation

log = logging.getLogger(__name__)

Box = tuple[int, int, int, int]  # (r0, r1, c0, c1), half-open

# Cells of a label tried by VSSM.labels_in_sight (one line in sight is enough).
LABELS_IN_SIGHT_SAMPLES = 12


@dataclass(frozen=True, eq=False)
class MapInstance:
    """One connected blob of a label's cells above a threshold.

    Attributes
    ----------
    label : str
        The channel's label text.
    score : float
        Best cell score of the blob, in [0, 1].
    cells : np.ndarray
        (N, 2) int64 ``(row, col)`` cells of the blob in :attr:`VSSM.grid`.
    center_xy : tuple of float
        Mean world position of the cells, metres.
    """

    label: str
    score: float
    cells: np.ndarray
    center_xy: tuple[float, float]

    @property
    def size_cells(self) -> int:
        return int(self.cells.shape[0])


def _union(a: Box | None, b: Box) -> Box:
    if a is None:
        return b
    return (min(a[0], b[0]), max(a[1], b[1]), min(a[2], b[2]), max(a[3], b[3]))


# Views remembered per label for :meth:`VSSM.view_direction` (the latest ones).
VIEW_MEMORY = 64


def _normalise_label(label: str) -> str:
    if not isinstance(label, str):
        raise ValueError(f"label must be a string, got {label!r}")
    text = normalize_label(label)
    if not text:
        raise ValueError(f"label must not be empty, got {label!r}")
    return text


class VSSM:
    """Top-down score map. See the module docstring for the fusion rule.

    Parameters
    ----------
    config : MapConfig, optional
        Geometry and fusion settings.
    center_xy : tuple of float
        World point at the centre of the map (use the episode's start position).

    Attributes
    ----------
    grid : Grid
        Geometry of every array below.
    occupied : np.ndarray
        (rows, cols) bool, obstacles seen by depth.
    blocked : np.ndarray
        (rows, cols) bool, cells marked by collisions (never cleared by depth).
    explored : np.ndarray
        (rows, cols) bool, cells the camera has seen (hits and carved free space).
    tall : np.ndarray
        (rows, cols) bool, obstacle cells with points at or above ``tall_height_m`` (walls,
        tall furniture): they block the line of sight on the map.
    """

    def __init__(self, config: MapConfig | None = None, center_xy: tuple[float, float] = (0, 0)):
        cfg = config or MapConfig()
        if not (math.isfinite(cfg.cell_m) and cfg.cell_m > 0):
            raise ValueError(f"cell_m must be a positive number of metres, got {cfg.cell_m!r}")
        if cfg.min_depth_m >= cfg.max_depth_m:
            raise ValueError(
                f"min_depth_m {cfg.min_depth_m!r} must be below max_depth_m {cfg.max_depth_m!r}"
            )
        cx, cy = (float(v) for v in center_xy)
        if not (math.isfinite(cx) and math.isfinite(cy)):
            raise ValueError(f"center_xy must be finite, got {center_xy!r}")
        self.config = cfg
        self.grid = Grid.centered((cx, cy), cfg.map_size_m, cfg.cell_m)
        shape = self.grid.shape
        self.occupied = np.zeros(shape, bool)
        self.blocked = np.zeros(shape, bool)
        self.explored = np.zeros(shape, bool)
        self.tall = np.zeros(shape, bool)
        # Height range (metres) of the detection points that landed in each cell (NaN: none),
        # to tell whether a later frame could have seen the object there at all.
        self._det_zmin = np.full(shape, np.nan, np.float32)
        self._det_zmax = np.full(shape, np.nan, np.float32)
        self._clear_votes = np.zeros(shape, np.uint8)
        self._channels: dict[str, np.ndarray] = {}
        self._chan_box: dict[str, Box | None] = {}
        self._explored_box: Box | None = None
        self.steps = 0
        #: Incremented whenever :attr:`occupied` or :attr:`blocked` changes.
        self.obstacle_version = 0
        self.last_frame: ProjectedFrame | None = None
        #: Cells (N, 2) ``(row, col)`` where each label's detections of the latest frame
        #: landed (normalised label -> cells); emptied at every :meth:`update`.
        self.last_detections: dict[str, np.ndarray] = {}
        # Per label, the latest views that detected it: (camera x, camera y, detection centre
        # x, detection centre y), world metres; which side an object was seen from.
        self._views: dict[str, list[tuple[float, float, float, float]]] = {}

    # ------------------------------------------------------------------ channels
    @property
    def labels(self) -> list[str]:
        """Labels with a channel, in the order they were added."""
        return list(self._channels)

    def add_channel(self, label: str) -> np.ndarray:
        """Create the score channel of ``label`` (no-op if it exists) and return it."""
        key = _normalise_label(label)
        if key not in self._channels:
            self._channels[key] = np.zeros(self.grid.shape, np.float32)
            self._chan_box[key] = None
            log.debug("VSSM channel %r added at step %d", key, self.steps)
        return self._channels[key]

    def has_channel(self, label: str) -> bool:
        return _normalise_label(label) in self._channels

    def channel(self, label: str) -> np.ndarray:
        """(rows, cols) float32 scores in [0, 1] of ``label``.

        Raises
        ------
        KeyError
            If the label has no channel (the message lists those that exist).
        """
        key = _normalise_label(label)
        if key not in self._channels:
            raise KeyError(f"no channel {key!r}; labels: {', '.join(self._channels) or 'none'}")
        return self._channels[key]

    @property
    def obstacles(self) -> np.ndarray:
        """(rows, cols) bool, ``occupied | blocked`` (see :meth:`obstacles_in`)."""
        return self.obstacles_in((0, self.grid.rows, 0, self.grid.cols))

    def obstacles_in(self, box: Box) -> np.ndarray:
        """The one obstacle view: cells seen as obstacles by depth or marked by a collision.

        Parameters
        ----------
        box : tuple of int
            ``(r0, r1, c0, c1)`` cell window (end-exclusive).

        Returns
        -------
        np.ndarray
            (r1 - r0, c1 - c0) bool, ``occupied | blocked`` there (a new array).
        """
        r0, r1, c0, c1 = box
        return self.occupied[r0:r1, c0:c1] | self.blocked[r0:r1, c0:c1]

    # ------------------------------------------------------------------ boxes
    @property
    def explored_box(self) -> Box | None:
        """(r0, r1, c0, c1) bounding box of explored cells, or None before the first frame."""
        return self._explored_box

    def refresh(self) -> None:
        """Recompute bounding boxes and versions after editing the arrays by hand."""

        def box_of(mask: np.ndarray) -> Box | None:
            rr = np.flatnonzero(mask.any(axis=1))
            if rr.size == 0:
                return None
            cc = np.flatnonzero(mask.any(axis=0))
            return (int(rr[0]), int(rr[-1]) + 1, int(cc[0]), int(cc[-1]) + 1)

        self._explored_box = box_of(self.explored | self.occupied | self.blocked)
        for key, ch in self._channels.items():
            self._chan_box[key] = box_of(ch > 0)
        self.obstacle_version += 1

    def local_window(self, center_xy: tuple[float, float]) -> tuple[slice, slice]:
        """Row and column slices of the ``local_size_m`` window around ``center_xy``."""
        r, c = self.grid.point_to_cell(*center_xy)
        half = int(round(self.config.local_size_m / self.config.cell_m)) // 2
        r0 = min(max(0, r - half), max(0, self.grid.rows - 2 * half))
        c0 = min(max(0, c - half), max(0, self.grid.cols - 2 * half))
        return slice(r0, min(self.grid.rows, r0 + 2 * half)), slice(
            c0, min(self.grid.cols, c0 + 2 * half)
        )

    # ------------------------------------------------------------------ update
    def update(
        self,
        observation: Observation,
        detections: Sequence[Detection] = (),
        labels: Iterable[str] | None = None,
    ) -> FrameCells | None:
        """Fuse one observation and its detections into the map.

        Parameters
        ----------
        observation : Observation
            Depth, pose, tilt and intrinsics are used.
        detections : sequence of Detection
            Masks of the same size as the depth image. A detection's label gets a channel if it
            has none.
        labels : iterable of str, optional
            The labels the detector was asked for in this frame (they get channels if new).
            Only these channels decay where they were not detected. ``None`` means every
            existing channel was asked for.

        Returns
        -------
        FrameCells or None
            What the frame said about its crop (None if the camera is outside the map).

        Raises
        ------
        ValueError
            Depth or mask of the wrong shape, non-finite pose.
        """
        cfg = self.config
        check_pose(observation.pose)
        frame = project_depth(
            observation.depth_m,
            observation.intrinsics,
            observation.pose,
            observation.tilt_rad,
            observation.camera_height_m,
            min_depth_m=cfg.min_depth_m,
            max_depth_m=cfg.max_depth_m,
            obstacle_min_height_m=cfg.obstacle_min_height_m,
            obstacle_above_camera_m=cfg.obstacle_above_camera_m,
            stride=cfg.depth_stride,
            carve_beyond_range=cfg.carve_beyond_range,
        )
        hw = observation.depth_m.shape
        for det in detections:
            if det.mask.shape != hw:
                raise ValueError(
                    f"detection mask for {det.label!r} has shape {det.mask.shape}, "
                    f"expected the depth shape {hw}"
                )
        asked = set(self._channels)
        if labels is not None:
            asked = {_normalise_label(lb) for lb in labels}
        for lb in sorted(asked):
            self.add_channel(lb)
        for det in detections:
            key = _normalise_label(det.label)
            self.add_channel(key)
            asked.add(key)
        self.steps += 1
        self.last_frame = frame
        self.last_detections = {}
        fc = rasterize(self.grid, frame, cfg.max_depth_m, tall_height_m=cfg.tall_height_m)
        if fc is None:
            log.warning("observation at %s lies outside the map", observation.pose.xy)
            return None
        self._mark_footprint(observation)
        self._fuse_geometry(fc)
        self._fuse_detections(observation, detections, asked, fc)
        return fc

    def _mark_footprint(self, observation: Observation, radius_m: float = 0.18) -> None:
        """The agent stands here: its footprint is explored (seen) floor."""
        r, c = self.grid.point_to_cell(*observation.pose.xy)
        n = int(math.ceil(radius_m / self.grid.cell_m))
        r0, r1 = max(0, r - n), min(self.grid.rows, r + n + 1)
        c0, c1 = max(0, c - n), min(self.grid.cols, c + n + 1)
        if r0 >= r1 or c0 >= c1:
            return
        rr, cc = np.mgrid[r0:r1, c0:c1]
        disc = (rr - r) ** 2 + (cc - c) ** 2 <= (radius_m / self.grid.cell_m) ** 2
        self.explored[r0:r1, c0:c1] |= disc
        self._explored_box = _union(self._explored_box, (r0, r1, c0, c1))

    def _fuse_geometry(self, fc: FrameCells) -> None:
        cfg = self.config
        rs, cs = fc.rows, fc.cols
        self.explored[rs, cs] |= fc.free
        if fc.free.any():
            rr = np.flatnonzero(fc.free.any(axis=1))
            cc = np.flatnonzero(fc.free.any(axis=0))
            box = (rs.start + rr[0], rs.start + rr[-1] + 1, cs.start + cc[0], cs.start + cc[-1] + 1)
            self._explored_box = _union(self._explored_box, box)
        new_obs = fc.obstacle_count >= 1
        occ = self.occupied[rs, cs]
        changed = bool((new_obs & ~occ).any())
        votes = self._clear_votes[rs, cs]
        votes[new_obs] = 0
        if cfg.obstacle_clear_views > 0:
            # Interior of the carved area, away from this frame's obstacles: a stale obstacle
            # there was seen through.
            k = np.ones((3, 3), np.uint8)
            interior = cv2.erode(fc.free.astype(np.uint8), k, iterations=2).astype(bool)
            # Only where the rays covered the whole band down to its bottom: near the camera a
            # low obstacle (a toilet, a stool) may sit under every ray.
            blind = self.last_frame.blind_m if self.last_frame is not None else math.inf
            if math.isfinite(blind):
                xs, ys = self.grid.cell_to_world(
                    np.arange(rs.start, rs.stop)[:, None], np.arange(cs.start, cs.stop)[None, :]
                )
                cx, cy = self.last_frame.camera_xy  # type: ignore[union-attr]
                interior &= (xs - cx) ** 2 + (ys - cy) ** 2 > (blind + self.grid.cell_m) ** 2
            else:
                interior[:] = False
            near_obs = cv2.dilate(new_obs.astype(np.uint8), k, iterations=2).astype(bool)
            seen_through = interior & ~near_obs & occ
            if seen_through.any():
                votes[seen_through] += 1
                clear = seen_through & (votes >= cfg.obstacle_clear_views)
                if clear.any():
                    occ = occ & ~clear
                    votes[clear] = 0
                    changed = True
        self.occupied[rs, cs] = occ | new_obs
        tall = self.tall[rs, cs]
        tall &= occ | new_obs
        tall |= fc.tall_count >= 1
        if changed:
            self.obstacle_version += 1

    def _fuse_detections(
        self,
        observation: Observation,
        detections: Sequence[Detection],
        asked: set[str],
        fc: FrameCells,
    ) -> None:
        cfg = self.config
        rs, cs = fc.rows, fc.cols
        shape = fc.free.shape
        per_label: dict[str, np.ndarray] = {}
        depth = observation.depth_m
        k = np.ones((3, 3), np.uint8)
        for det in detections:
            mask = det.mask.astype(bool)
            if cfg.mask_erode_px > 0 and mask.any():
                eroded = cv2.erode(mask.astype(np.uint8), k, iterations=cfg.mask_erode_px)
                if eroded.any():  # keep tiny masks rather than erase them
                    mask = eroded.astype(bool)
            pr, pc = np.nonzero(mask)
            if pr.size > 4000:
                step = int(math.ceil(pr.size / 4000))
                pr, pc = pr[::step], pc[::step]
            d = depth[pr, pc].astype(np.float64)
            with np.errstate(invalid="ignore"):
                ok = (d >= cfg.min_depth_m) & (d <= cfg.max_depth_m) & (d > 0)
            if not ok.any():
                continue
            x, y, z = pixels_to_world(
                pr[ok],
                pc[ok],
                d[ok],
                observation.intrinsics,
                observation.pose,
                observation.tilt_rad,
                observation.camera_height_m,
            )
            rr, cc = self.grid.world_to_cell(x, y)
            rr -= rs.start
            cc -= cs.start
            inside = (rr >= 0) & (rr < shape[0]) & (cc >= 0) & (cc < shape[1])
            if not inside.any():
                continue
            key = _normalise_label(det.label)
            s_map = per_label.get(key)
            if s_map is None:
                s_map = per_label[key] = np.zeros(shape, np.float32)
            np.maximum.at(s_map, (rr[inside], cc[inside]), np.float32(det.score))
            zr, zc, zz = rr[inside] + rs.start, cc[inside] + cs.start, z[inside].astype(np.float32)
            self._note_view(key, observation, zr, zc)
            np.fmin.at(self._det_zmin, (zr, zc), zz)
            np.fmax.at(self._det_zmax, (zr, zc), zz)
        seen = fc.free & self._could_see_objects(observation, fc)
        for key in asked:
            ch = self._channels[key]
            view = ch[rs, cs]
            s_map = per_label.get(key)
            if s_map is None:
                cb = self._chan_box[key]
                # Only channels with scores inside this crop can fade here.
                if cb is not None and not (
                    cb[1] <= rs.start or cb[0] >= rs.stop or cb[3] <= cs.start or cb[2] >= cs.stop
                ):
                    view[seen] *= np.float32(cfg.score_decay)
                continue
            det_cells = s_map > 0
            decay = seen & ~det_cells
            view[decay] *= np.float32(cfg.score_decay)
            s = s_map[det_cells]
            old = view[det_cells]
            view[det_cells] = np.maximum(s, old + (1.0 - old) * s * np.float32(cfg.score_reinforce))
            np.clip(view, 0.0, 1.0, out=view)
            rr = np.flatnonzero(det_cells.any(axis=1))
            cc = np.flatnonzero(det_cells.any(axis=0))
            box = (rs.start + rr[0], rs.start + rr[-1] + 1, cs.start + cc[0], cs.start + cc[-1] + 1)
            self._chan_box[key] = _union(self._chan_box[key], box)

    def _could_see_objects(self, observation: Observation, fc: FrameCells) -> np.ndarray:
        """(r, c) bool over the frame's crop: would the camera have seen an object detected
        there before? False where its recorded height lies outside the vertical field of view
        at that distance (a clock high on the wall seen from close by), so it does not fade
        merely because it was out of the picture."""
        rs, cs = fc.rows, fc.cols
        zmin = self._det_zmin[rs, cs]
        zmax = self._det_zmax[rs, cs]
        known = np.isfinite(zmin)
        out = np.ones(zmin.shape, bool)
        if not known.any():
            return out
        xs, ys = self.grid.cell_to_world(
            np.arange(rs.start, rs.stop)[:, None], np.arange(cs.start, cs.stop)[None, :]
        )
        pose = observation.pose
        r = np.hypot(xs - pose.x_m, ys - pose.y_m)
        half = math.radians(observation.intrinsics.vfov_deg) / 2.0
        h = observation.camera_height_m
        lo = h + r * math.tan(observation.tilt_rad - half)
        hi = h + r * math.tan(observation.tilt_rad + half)
        mid = np.where(known, 0.5 * (zmin + zmax), 0.0)
        out[known] = (mid[known] >= lo[known]) & (mid[known] <= hi[known])
        return out

    # ------------------------------------------------------------------ collisions
    def mark_blocked(self, x_m: np.ndarray, y_m: np.ndarray) -> int:
        """Mark the cells holding world points as blocked (collision evidence).

        Returns the number of cells newly blocked.
        """
        rr, cc = self.grid.world_to_cell(x_m, y_m)
        inside = self.grid.contains(rr, cc)
        flat = np.unique(rr[inside] * self.grid.cols + cc[inside])
        rr, cc = flat // self.grid.cols, flat % self.grid.cols
        new = int((~self.blocked[rr, cc]).sum())
        if new:
            self.blocked[rr, cc] = True
            self.explored[rr, cc] = True
            self.obstacle_version += 1
        return new

    def clear_collisions_near(
        self, xy: tuple[float, float], radius_m: float = 0.6, body_radius_m: float = 0.15
    ) -> int:
        """Forget collision marks within ``radius_m`` of ``xy`` and depth obstacles under the
        agent's own body (within ``body_radius_m``); returns the number of cells cleared.

        The marks of earlier bumps can close a doorway on the map; the agent calls this (as
        ``NavParts.unstick``) when the planner finds no path to any goal from where it stands.
        """
        grid = self.grid
        x_m, y_m = xy
        n = int(math.ceil(radius_m / grid.cell_m))
        r, c = grid.point_to_cell(x_m, y_m)
        r0, r1 = max(0, r - n), min(grid.rows, r + n + 1)
        c0, c1 = max(0, c - n), min(grid.cols, c + n + 1)
        if r0 >= r1 or c0 >= c1:
            return 0
        xs, ys = grid.cell_to_world(np.arange(r0, r1)[:, None], np.arange(c0, c1)[None, :])
        d2 = (xs - x_m) ** 2 + (ys - y_m) ** 2
        blk = self.blocked[r0:r1, c0:c1]
        occ = self.occupied[r0:r1, c0:c1]
        near_blk = blk & (d2 <= radius_m**2)
        body = occ & (d2 <= body_radius_m**2)
        cleared = int(near_blk.sum() + body.sum())
        if cleared:
            blk[near_blk] = False
            occ[body] = False
            self.obstacle_version += 1
        return cleared

    # ------------------------------------------------------------------ queries
    def _note_view(
        self, key: str, observation: Observation, rr: np.ndarray, cc: np.ndarray
    ) -> None:
        """Remember that ``key`` was detected in this frame on cells ``rr``, ``cc`` (full-map
        indices) and where the camera stood."""
        cells = np.stack([rr, cc], axis=1).astype(np.int64)
        prev = self.last_detections.get(key)
        self.last_detections[key] = cells if prev is None else np.concatenate([prev, cells])
        x, y = self.grid.cell_to_world(rr, cc)
        pose = observation.pose
        views = self._views.setdefault(key, [])
        views.append((float(pose.x_m), float(pose.y_m), float(np.mean(x)), float(np.mean(y))))
        del views[:-VIEW_MEMORY]

    def seen_in_last_frame(self, label: str, cells: np.ndarray) -> bool:
        """Did the latest frame detect ``label`` on (or one cell next to) one of ``cells``?

        Parameters
        ----------
        label : str
        cells : np.ndarray
            (N, 2) int ``(row, col)`` cells of one object instance.
        """
        det = self.last_detections.get(_normalise_label(label))
        cells = np.asarray(cells, np.int64).reshape(-1, 2)
        if det is None or det.size == 0 or cells.size == 0:
            return False
        r0 = int(min(det[:, 0].min(), cells[:, 0].min())) - 1
        c0 = int(min(det[:, 1].min(), cells[:, 1].min())) - 1
        r1 = int(max(det[:, 0].max(), cells[:, 0].max())) + 2
        c1 = int(max(det[:, 1].max(), cells[:, 1].max())) + 2
        mask = np.zeros((r1 - r0, c1 - c0), np.uint8)
        mask[cells[:, 0] - r0, cells[:, 1] - c0] = 1
        grown = cv2.dilate(mask, np.ones((3, 3), np.uint8))
        return bool(grown[det[:, 0] - r0, det[:, 1] - c0].any())

    def view_direction(
        self, label: str, xy: tuple[float, float], radius_m: float
    ) -> tuple[float, float] | None:
        """Mean unit vector (world frame) from ``xy`` towards the cameras that detected
        ``label`` within ``radius_m`` of ``xy`` (the side the object was seen from); None if
        no such view is remembered or the directions cancel out."""
        views = self._views.get(_normalise_label(label), [])
        sx = sy = 0.0
        for cx, cy, dx, dy in views:
            if math.hypot(dx - xy[0], dy - xy[1]) > radius_m:
                continue
            vx, vy = cx - xy[0], cy - xy[1]
            n = math.hypot(vx, vy)
            if n > 0:
                sx += vx / n
                sy += vy / n
        n = math.hypot(sx, sy)
        if n < 1e-9:
            return None
        return (sx / n, sy / n)

    def cells_above(self, label: str, threshold: float = 0.55) -> np.ndarray:
        """(N, 2) int64 ``(row, col)`` cells of ``label`` with score >= ``threshold``."""
        key = _normalise_label(label)
        if key not in self._channels or self._chan_box[key] is None:
            return np.zeros((0, 2), np.int64)
        r0, r1, c0, c1 = self._chan_box[key]  # type: ignore[misc]
        rr, cc = np.nonzero(self._channels[key][r0:r1, c0:c1] >= threshold)
        return np.stack([rr + r0, cc + c0], axis=1).astype(np.int64)

    def instances(self, label: str, threshold: float = 0.55) -> list[MapInstance]:
        """Connected blobs (8-connected, gaps of one cell bridged) of ``label`` above threshold.

        Sorted by best score, highest first. An unknown label has no instances.
        """
        key = _normalise_label(label)
        if key not in self._channels or self._chan_box[key] is None:
            return []
        r0, r1, c0, c1 = self._chan_box[key]  # type: ignore[misc]
        sub = self._channels[key][r0:r1, c0:c1]
        mask = sub >= threshold
        if not mask.any():
            return []
        bridged = cv2.dilate(mask.astype(np.uint8), np.ones((3, 3), np.uint8))
        n, lab = cv2.connectedComponents(bridged, connectivity=8)
        out = []
        lab_m = np.where(mask, lab, 0)
        for i in range(1, n):
            rr, cc = np.nonzero(lab_m == i)
            if rr.size == 0:
                continue
            x, y = self.grid.cell_to_world(rr + r0, cc + c0)
            out.append(
                MapInstance(
                    label=key,
                    score=float(sub[rr, cc].max()),
                    cells=np.stack([rr + r0, cc + c0], axis=1).astype(np.int64),
                    center_xy=(float(x.mean()), float(y.mean())),
                )
            )
        out.sort(key=lambda m: -m.score)
        return out

    def labels_near(
        self, xy: tuple[float, float], radius_m: float, threshold: float = 0.55
    ) -> list[str]:
        """Labels with a cell scoring >= ``threshold`` within ``radius_m`` of the point ``xy``."""
        if not (math.isfinite(radius_m) and radius_m >= 0):
            raise ValueError(f"radius_m must be a non-negative number, got {radius_m!r}")
        r, c = self.grid.point_to_cell(*xy)
        n = int(math.ceil(radius_m / self.grid.cell_m))
        r0, r1 = max(0, r - n), min(self.grid.rows, r + n + 1)
        c0, c1 = max(0, c - n), min(self.grid.cols, c + n + 1)
        if r0 >= r1 or c0 >= c1:
            return []
        x, y = self.grid.cell_to_world(np.arange(r0, r1)[:, None], np.arange(c0, c1)[None, :])
        disc = (x - xy[0]) ** 2 + (y - xy[1]) ** 2 <= radius_m**2
        out = []
        for key, ch in self._channels.items():
            if self._chan_box[key] is None:
                continue
            if (ch[r0:r1, c0:c1][disc] >= threshold).any():
                out.append(key)
        return out

    def labels_in_sight(
        self,
        cells: np.ndarray,
        radius_m: float,
        threshold: float = 0.55,
        samples: int = LABELS_IN_SIGHT_SAMPLES,
    ) -> list[str]:
        """Labels mapped within ``radius_m`` of an object that a straight line from it reaches
        over no tall cell (a wall, a wardrobe): what stands in the same room as it.

        Parameters
        ----------
        cells : np.ndarray
            (N, 2) int ``(row, col)`` cells of the object (a :class:`MapInstance`'s ``cells``);
            its own labels are not left out (the caller drops what it wants).
        radius_m : float
            Distance from the object's mean position, metres.
        threshold : float
            Least cell score of a label.
        samples : int
            Cells of each label tried (spread over its cells in the disc); one line in sight is
            enough.
        """
        if not (math.isfinite(radius_m) and radius_m >= 0):
            raise ValueError(f"radius_m must be a non-negative number, got {radius_m!r}")
        cells = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
        if cells.shape[0] == 0:
            return []
        cr, cc = np.rint(cells.mean(axis=0)).astype(np.int64)
        n = int(math.ceil(radius_m / self.grid.cell_m))
        r0, r1 = max(0, int(cr) - n), min(self.grid.rows, int(cr) + n + 1)
        c0, c1 = max(0, int(cc) - n), min(self.grid.cols, int(cc) + n + 1)
        if r0 >= r1 or c0 >= c1:
            return []
        rr, cg = np.mgrid[r0:r1, c0:c1]
        disc = (rr - cr) ** 2 + (cg - cc) ** 2 <= n * n
        tall = self.tall[r0:r1, c0:c1]
        own = np.zeros(tall.shape, bool)
        inb = (cells[:, 0] >= r0) & (cells[:, 0] < r1) & (cells[:, 1] >= c0) & (cells[:, 1] < c1)
        own[cells[inb, 0] - r0, cells[inb, 1] - c0] = True
        # The line starts from the object's cell nearest to its mean (inside it: never blocked).
        start = cells[int(np.argmin(((cells - [cr, cc]) ** 2).sum(axis=1)))] - [r0, c0]
        out = []
        for key, ch in self._channels.items():
            if self._chan_box[key] is None:
                continue
            hit = (ch[r0:r1, c0:c1] >= threshold) & disc
            if not hit.any():
                continue
            hr, hc = np.nonzero(hit)
            pick = np.unique(np.linspace(0, hr.size - 1, min(samples, hr.size)).astype(np.int64))
            mine = own | hit
            blocked = sight_blocked(
                tall,
                mine,
                np.full(pick.size, start[0]),
                np.full(pick.size, start[1]),
                hr[pick],
                hc[pick],
            )
            if not blocked.all():
                out.append(key)
        return out

    def label_masks(self, threshold: float, box: Box) -> dict[str, np.ndarray]:
        """Per label, the bool mask of cells >= ``threshold`` inside ``box`` (only non-empty)."""
        r0, r1, c0, c1 = box
        out = {}
        for key, ch in self._channels.items():
            cb = self._chan_box[key]
            if cb is None or cb[1] <= r0 or cb[0] >= r1 or cb[3] <= c0 or cb[2] >= c1:
                continue
            m = ch[r0:r1, c0:c1] >= threshold
            if m.any():
                out[key] = m
        return out
