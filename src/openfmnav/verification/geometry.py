"""Geometry of target verification: where a detection lies in the world, where a world point
falls in the image.

:func:`place_detection` projects a detection's mask through the depth image to a world position
(median of its points, metres, world frame) and an extent; :func:`world_to_pixel` is the inverse
of :func:`openfmnav.mapping.projection.pixels_to_world` for one point. Both read only the
observation's depth, pose and intrinsics.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from openfmnav.labels import normalize_label
from openfmnav.mapping.projection import pixels_to_world
from openfmnav.tuning import tuned
from openfmnav.types import Detection, Observation
from openfmnav.verification.state import Candidate

#: Mask pixels projected per detection to place it (subsampled beyond this).
MAX_POINTS = 400
#: Bounds (m) of a placed detection's radius (80th percentile of its points' spread).
MIN_RADIUS_M = tuned("geometry.min_radius_m")
MAX_RADIUS_M = tuned("geometry.max_radius_m")
#: A candidate is "large enough to be seen" where its expected mask covers this many pixels.
MIN_EXPECTED_PX = tuned("geometry.min_expected_px")
#: In view: inside the image but for these shares of its width and height at each edge, and
#: with no surface this much (m, or the candidate's radius) in front of it.
FRAME_MARGIN_X = tuned("geometry.frame_margin_x_share")
FRAME_MARGIN_Y = tuned("geometry.frame_margin_y_share")
OCCLUSION_M = tuned("geometry.occlusion_tolerance_m")


@dataclass(frozen=True)
class Placed:
    """A detection placed in the world."""

    label: str
    xy: tuple[float, float]
    z_m: float
    radius_m: float
    distance_m: float
    pixels: int
    score: float
    box_xyxy: tuple[float, float, float, float]


def place_detection(det: Detection, obs: Observation) -> Placed | None:
    """World position (median of the mask's depth points) of a detection; None without depth."""
    rr, cc = np.nonzero(det.mask)
    if rr.size == 0:
        return None
    npix = int(rr.size)
    if rr.size > MAX_POINTS:
        step = int(math.ceil(rr.size / MAX_POINTS))
        rr, cc = rr[::step], cc[::step]
    d = obs.depth_m[rr, cc].astype(np.float64)
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(d) & (d > 0)
    if not ok.any():
        return None
    x, y, z = pixels_to_world(
        rr[ok], cc[ok], d[ok], obs.intrinsics, obs.pose, obs.tilt_rad, obs.camera_height_m
    )
    mx, my = float(np.median(x)), float(np.median(y))
    spread = np.hypot(x - mx, y - my)
    radius = float(np.clip(np.percentile(spread, 80), MIN_RADIUS_M, MAX_RADIUS_M))
    dist = math.hypot(mx - obs.pose.x_m, my - obs.pose.y_m)
    box = det.box_xyxy
    if box is None:
        box = (float(cc.min()), float(rr.min()), float(cc.max() + 1), float(rr.max() + 1))
    return Placed(
        normalize_label(det.label),
        (mx, my),
        float(np.median(z)),
        radius,
        dist,
        npix,
        float(det.score),
        tuple(float(v) for v in box),  # type: ignore[arg-type]
    )


def world_to_pixel(
    x_m: float, y_m: float, z_m: float, obs: Observation
) -> tuple[float, float, float] | None:
    """Image ``(u, v)`` (column, row, pixels) and depth along the optical axis (m) of a world
    point, or None behind the camera. Inverse of :func:`pixels_to_world`."""
    dx, dy = x_m - obs.pose.x_m, y_m - obs.pose.y_m
    cyaw, syaw = math.cos(obs.pose.yaw_rad), math.sin(obs.pose.yaw_rad)
    f = dx * cyaw + dy * syaw
    lft = -dx * syaw + dy * cyaw
    h = z_m - obs.camera_height_m
    ct, st = math.cos(obs.tilt_rad), math.sin(obs.tilt_rad)
    zc = f * ct + h * st
    if zc <= 1e-3:
        return None
    yc = f * st - h * ct
    xc = -lft
    k = obs.intrinsics
    return k.cx + k.fx * xc / zc, k.cy + k.fy * yc / zc, zc


def in_view(cand: Candidate, obs: Observation, view_m: float) -> bool:
    """Would the detector have seen ``cand`` in this frame: within ``view_m`` (m), large
    enough (:data:`MIN_EXPECTED_PX` expected mask pixels), in the picture (but for the frame
    margins) and not hidden behind a nearer surface (depth at its projected centre)?"""
    dist = math.hypot(cand.xy[0] - obs.pose.x_m, cand.xy[1] - obs.pose.y_m)
    if dist > view_m:
        return False
    if cand.size_px_m2 / max(dist, 0.3) ** 2 < MIN_EXPECTED_PX:
        return False
    pix = world_to_pixel(cand.xy[0], cand.xy[1], cand.z_m, obs)
    if pix is None:
        return False
    u, v, zc = pix
    k = obs.intrinsics
    if not (FRAME_MARGIN_X * k.width_px <= u <= (1.0 - FRAME_MARGIN_X) * k.width_px):
        return False
    if not (FRAME_MARGIN_Y * k.height_px <= v <= (1.0 - FRAME_MARGIN_Y) * k.height_px):
        return False
    r, c = int(v), int(u)
    patch = obs.depth_m[max(0, r - 3) : r + 4, max(0, c - 3) : c + 4]
    with np.errstate(invalid="ignore"):
        valid = patch[np.isfinite(patch) & (patch > 0)]
    if valid.size == 0:
        return False  # no reading: cannot tell
    return float(np.median(valid)) >= zc - max(OCCLUSION_M, cand.radius_m)


def box_iou(a: tuple[float, float, float, float], b: tuple[float, float, float, float]) -> float:
    """Intersection over union of two ``(x0, y0, x1, y1)`` boxes (pixels); 0 when disjoint."""
    iw = min(a[2], b[2]) - max(a[0], b[0])
    ih = min(a[3], b[3]) - max(a[1], b[1])
    if iw <= 0 or ih <= 0:
        return 0.0
    inter = iw * ih
    union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter
    return inter / union if union > 0 else 0.0


__all__ = [
    "FRAME_MARGIN_X",
    "FRAME_MARGIN_Y",
    "MAX_POINTS",
    "MIN_EXPECTED_PX",
    "OCCLUSION_M",
    "Placed",
    "box_iou",
    "in_view",
    "place_detection",
    "world_to_pixel",
]
