"""The VSSM's score channels: detections projected through the depth and fused per label.

Scores are in [0, 1]. A cell where a label is detected with score ``s`` gets
``max(s, S + (1 - S) * s * r)`` (``r`` = ``score_reinforce``), so a first detection counts at its
own score and repeats reinforce; a cell the camera sees again while the label was asked for
and not detected there is multiplied by ``score_decay``, but only where the height the object
was detected at lies inside the vertical field of view at that distance.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, MutableMapping, Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from openfmnav.config import MapConfig
from openfmnav.mapping.crops import Box, box_of, boxes_overlap, cell_centres, union_box
from openfmnav.mapping.grid import Grid
from openfmnav.mapping.projection import FrameCells, pixels_to_world
from openfmnav.types import Detection, Observation

# Pixels of one mask projected at most (a larger mask is subsampled evenly). A compute budget
# (bounds the work per detection), not a tuned number.
MAX_MASK_PIXELS = 4000


@dataclass(frozen=True, eq=False)
class DetectionHits:
    """Where one detection's pixels landed on the map.

    Attributes
    ----------
    label : str
        Normalised label.
    rows, cols : np.ndarray
        (N,) int full-map cells of the projected pixels (repeats kept).
    z_m : np.ndarray
        (N,) float32 height of each projected pixel above the floor, metres.
    """

    label: str
    rows: np.ndarray
    cols: np.ndarray
    z_m: np.ndarray


def project_detections(
    observation: Observation,
    detections: Sequence[tuple[str, Detection]],
    grid: Grid,
    fc: FrameCells,
    config: MapConfig,
) -> tuple[dict[str, np.ndarray], list[DetectionHits]]:
    """Project each detection's (eroded) mask through the depth onto the frame's crop.

    Parameters
    ----------
    observation : Observation
        Depth, pose, tilt and intrinsics are used.
    detections : sequence of (str, Detection)
        Each detection with its normalised label.
    grid : Grid
    fc : FrameCells
        The frame's crop (``rows``, ``cols``).
    config : MapConfig
        ``mask_erode_px``, ``min_depth_m`` and ``max_depth_m`` are used.

    Returns
    -------
    scores : dict of str to np.ndarray
        Per label, (r, c) float32 over the crop: the best score that landed on each cell.
    hits : list of DetectionHits
        Per detection with a pixel on the crop, in order.
    """
    rs, cs = fc.rows, fc.cols
    shape = fc.free.shape
    depth = observation.depth_m
    k = np.ones((3, 3), np.uint8)
    per_label: dict[str, np.ndarray] = {}
    hits: list[DetectionHits] = []
    for key, det in detections:
        mask = det.mask.astype(bool)
        if config.mask_erode_px > 0 and mask.any():
            eroded = cv2.erode(mask.astype(np.uint8), k, iterations=config.mask_erode_px)
            if eroded.any():  # keep tiny masks rather than erase them
                mask = eroded.astype(bool)
        pr, pc = np.nonzero(mask)
        if pr.size > MAX_MASK_PIXELS:
            step = int(math.ceil(pr.size / MAX_MASK_PIXELS))
            pr, pc = pr[::step], pc[::step]
        d = depth[pr, pc].astype(np.float64)
        with np.errstate(invalid="ignore"):
            ok = (d >= config.min_depth_m) & (d <= config.max_depth_m) & (d > 0)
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
        rr, cc = grid.world_to_cell(x, y)
        rr -= rs.start
        cc -= cs.start
        inside = (rr >= 0) & (rr < shape[0]) & (cc >= 0) & (cc < shape[1])
        if not inside.any():
            continue
        s_map = per_label.get(key)
        if s_map is None:
            s_map = per_label[key] = np.zeros(shape, np.float32)
        np.maximum.at(s_map, (rr[inside], cc[inside]), np.float32(det.score))
        hits.append(
            DetectionHits(
                key, rr[inside] + rs.start, cc[inside] + cs.start, z[inside].astype(np.float32)
            )
        )
    return per_label, hits


def record_heights(
    det_zmin: np.ndarray, det_zmax: np.ndarray, hits: Iterable[DetectionHits]
) -> None:
    """Widen each hit cell's recorded detection height range (NaN: none yet) to its points."""
    for h in hits:
        np.fmin.at(det_zmin, (h.rows, h.cols), h.z_m)
        np.fmax.at(det_zmax, (h.rows, h.cols), h.z_m)


def could_see_objects(
    det_zmin: np.ndarray,
    det_zmax: np.ndarray,
    grid: Grid,
    observation: Observation,
    fc: FrameCells,
) -> np.ndarray:
    """(r, c) bool over the frame's crop: would the camera have seen an object detected
    there before? False where its recorded height lies outside the vertical field of view
    at that distance (a clock high on the wall seen from close by), so it does not fade
    merely because it was out of the picture."""
    rs, cs = fc.rows, fc.cols
    zmin = det_zmin[rs, cs]
    zmax = det_zmax[rs, cs]
    known = np.isfinite(zmin)
    out = np.ones(zmin.shape, bool)
    if not known.any():
        return out
    xs, ys = cell_centres(grid, rs, cs)
    pose = observation.pose
    r = np.hypot(xs - pose.x_m, ys - pose.y_m)
    half = math.radians(observation.intrinsics.vfov_deg) / 2.0
    h = observation.camera_height_m
    lo = h + r * math.tan(observation.tilt_rad - half)
    hi = h + r * math.tan(observation.tilt_rad + half)
    mid = np.where(known, 0.5 * (zmin + zmax), 0.0)
    out[known] = (mid[known] >= lo[known]) & (mid[known] <= hi[known])
    return out


def fuse_scores(
    channels: Mapping[str, np.ndarray],
    boxes: MutableMapping[str, Box | None],
    scores: Mapping[str, np.ndarray],
    seen: np.ndarray,
    asked: Iterable[str],
    fc: FrameCells,
    *,
    decay: float,
    reinforce: float,
) -> None:
    """Fuse one frame's detection scores into the asked labels' channels (in place).

    Parameters
    ----------
    channels : mapping of str to np.ndarray
        Per label, (rows, cols) float32 scores of the whole map.
    boxes : mutable mapping of str to box or None
        Per label, the box of its non-zero cells; grown to this frame's detections.
    scores : mapping of str to np.ndarray
        Per label, (r, c) float32 over the crop (see :func:`project_detections`).
    seen : np.ndarray
        (r, c) bool over the crop: cells seen again where an object could have been seen.
    asked : iterable of str
        Labels the detector was asked for (only these decay).
    fc : FrameCells
        The frame's crop.
    decay, reinforce : float
        ``score_decay`` and ``score_reinforce`` (see the module docstring).
    """
    rs, cs = fc.rows, fc.cols
    crop = (rs.start, rs.stop, cs.start, cs.stop)
    for key in asked:
        view = channels[key][rs, cs]
        s_map = scores.get(key)
        if s_map is None:
            cb = boxes[key]
            # Only channels with scores inside this crop can fade here.
            if cb is not None and boxes_overlap(cb, crop):
                view[seen] *= np.float32(decay)
            continue
        det_cells = s_map > 0
        view[seen & ~det_cells] *= np.float32(decay)
        s = s_map[det_cells]
        old = view[det_cells]
        view[det_cells] = np.maximum(s, old + (1.0 - old) * s * np.float32(reinforce))
        np.clip(view, 0.0, 1.0, out=view)
        boxes[key] = union_box(boxes[key], box_of(det_cells, rs, cs))


# Views remembered per label for :func:`view_direction` (the latest ones). The size of a record
# (bounds memory over a long episode), not a tuned number.
VIEW_MEMORY = 64

View = tuple[float, float, float, float]  # camera x, y; detection centre x, y (world metres)


def note_view(
    views: list[View], camera_xy: tuple[float, float], x_m: np.ndarray, y_m: np.ndarray
) -> None:
    """Remember a view of one detection: where the camera stood and the mean of the world
    points ``x_m, y_m`` it landed on; only the latest :data:`VIEW_MEMORY` are kept."""
    views.append(
        (float(camera_xy[0]), float(camera_xy[1]), float(np.mean(x_m)), float(np.mean(y_m)))
    )
    del views[:-VIEW_MEMORY]


def view_direction(
    views: Iterable[View], xy: tuple[float, float], radius_m: float
) -> tuple[float, float] | None:
    """Mean unit vector (world frame) from ``xy`` towards the cameras of the ``views`` whose
    detection lay within ``radius_m`` of ``xy``; None if there are none or they cancel out."""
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
