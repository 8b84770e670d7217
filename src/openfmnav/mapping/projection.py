"""Depth image → world points → top-down cells (obstacles, floor, carved free space).

Frames (see :mod:`openfmnav.types`): the camera frame has x right, y down, z along the optical
axis; the agent frame has f forward, l left, h up (h measured from the floor); the world frame
has x, y on the floor and z up, with yaw counter-clockwise from +x. A camera tilted by
``tilt_rad`` (positive looks up) at height ``camera_height_m`` maps a camera point to

``f = z_c cos t + y_c sin t``, ``l = -x_c``, ``h = camera_height + z_c sin t - y_c cos t``.

Free space is carved per bearing bin (the sampled rays grouped by horizontal bearing, one
sampled column's width per bin; a tilted camera's image column fans out over bearings, so
columns are not used): along a bin's rays the camera saw nothing between itself and the bin's
nearest obstacle point, or its farthest floor point, or the end of the obstacle height band for
rays that left it or returned nothing within range. The polygon spanned by the camera and the
bins' end points is explored; so are obstacle points and points next to it. Floor glimpsed
farther behind an obstacle (under a table) is not: at range the sampled rows land several cells
apart, and each such point would be an explored island among unexplored gaps.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import cv2
import numpy as np

from openfmnav.mapping.grid import Grid
from openfmnav.types import CameraIntrinsics, Pose

_NO_EXTENT = -1.0  # sentinel for a ray with no free-space extent (a flag, not a number)


@dataclass(frozen=True, eq=False)
class ProjectedFrame:
    """One depth image projected to the world frame (every ``stride``-th pixel).

    Attributes
    ----------
    rows_px, cols_px : np.ndarray
        (h, w) int, image coordinates of the sampled pixels.
    x_m, y_m, z_m : np.ndarray
        (h, w) float32, world coordinates of the sampled points (NaN where no reading).
    valid : np.ndarray
        (h, w) bool, a depth reading inside ``[min_depth_m, max_depth_m]``.
    obstacle : np.ndarray
        (h, w) bool, valid and within the obstacle height band.
    end_x_m, end_y_m : np.ndarray
        (n,) float32, per bearing bin that holds a ray (in increasing bearing order), the end
        of the carved free space: the farthest point a ray of the bin certifies, no farther
        than the bin's nearest obstacle (NaN: nothing carved in that bin).
    bins : np.ndarray
        (n,) int64, index of each of those bins (consecutive indices are adjacent bearings).
    camera_xy : tuple of float
        Camera position on the floor plane, world frame.
    blind_m : float
        Horizontal distance within which the lowest image row passes above the obstacle band's
        bottom: closer than this, low obstacles can sit under every ray, so carving there
        must not clear obstacles seen before (``inf`` if the camera looks up).
    """

    rows_px: np.ndarray
    cols_px: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    z_m: np.ndarray
    valid: np.ndarray
    obstacle: np.ndarray
    end_x_m: np.ndarray
    end_y_m: np.ndarray
    bins: np.ndarray
    camera_xy: tuple[float, float]
    blind_m: float = 0.0


def check_pose(pose: Pose) -> None:
    """Raise ValueError if any pose value is not finite (poses may be built without checks)."""
    for name in ("x_m", "y_m", "yaw_rad"):
        v = getattr(pose, name)
        if not math.isfinite(float(v)):
            raise ValueError(f"pose.{name} must be finite, got {v!r}")


def project_depth(
    depth_m: np.ndarray,
    intrinsics: CameraIntrinsics,
    pose: Pose,
    tilt_rad: float,
    camera_height_m: float,
    *,
    min_depth_m: float = 0.5,
    max_depth_m: float = 5.0,
    obstacle_min_height_m: float = 0.25,
    obstacle_above_camera_m: float = 0.5,
    stride: int = 4,
    carve_beyond_range: bool = True,
) -> ProjectedFrame:
    """Project a depth image into world points and the free-space polygon.

    Parameters
    ----------
    depth_m : np.ndarray
        (H, W) metres along the optical axis; 0, NaN or values outside
        ``[min_depth_m, max_depth_m]`` are no reading. Values above ``max_depth_m`` (or +inf)
        mean "nothing within range" and, with ``carve_beyond_range``, carve free space up to
        the range limit (or to where the ray leaves the obstacle height band).
    intrinsics : CameraIntrinsics
        Size must match ``depth_m``.
    pose : Pose
        Agent pose, world frame.
    tilt_rad : float
        Camera pitch, positive looks up.
    camera_height_m : float
        Optical centre above the floor.
    stride : int
        Sample every ``stride``-th row and column.

    Raises
    ------
    ValueError
        Wrong depth shape, non-finite pose/tilt/height, or bad range values.
    """
    depth_m = np.asarray(depth_m)
    expected = (intrinsics.height_px, intrinsics.width_px)
    if depth_m.shape != expected:
        raise ValueError(f"depth_m must have shape {expected}, got {depth_m.shape}")
    check_pose(pose)
    for name, v in (("tilt_rad", tilt_rad), ("camera_height_m", camera_height_m)):
        if not math.isfinite(float(v)):
            raise ValueError(f"{name} must be finite, got {v!r}")
    if not 0.0 <= min_depth_m < max_depth_m:
        raise ValueError(
            f"need 0 <= min_depth_m < max_depth_m, got min_depth_m={min_depth_m!r}, "
            f"max_depth_m={max_depth_m!r}"
        )
    if int(stride) < 1:
        raise ValueError(f"stride must be >= 1, got {stride!r}")
    stride = int(stride)

    rows = np.arange(stride // 2, expected[0], stride)
    cols = np.arange(stride // 2, expected[1], stride)
    d = depth_m[np.ix_(rows, cols)].astype(np.float32, copy=False)
    with np.errstate(invalid="ignore"):
        valid = (d >= min_depth_m) & (d <= max_depth_m) & (d > 0)
        beyond = (d > max_depth_m) & carve_beyond_range
    fx, fy, cx, cy = intrinsics.fx, intrinsics.fy, intrinsics.cx, intrinsics.cy
    # Ray directions per unit optical depth (camera frame), then the agent frame.
    xr = ((cols - cx) / fx).astype(np.float32)[None, :]
    yr = ((rows - cy) / fy).astype(np.float32)[:, None]
    ct, st = math.cos(tilt_rad), math.sin(tilt_rad)
    f_per = ct + yr * st  # (h, 1): forward per unit depth
    l_per = np.broadcast_to(-xr, d.shape)  # (h, w): left per unit depth
    h_per = st - yr * ct  # (h, 1): height gain per unit depth
    f_per = np.broadcast_to(f_per, d.shape)
    h_per = np.broadcast_to(h_per, d.shape)
    r_per = np.sqrt(f_per * f_per + l_per * l_per)  # horizontal distance per unit depth

    dv = np.where(valid, d, np.nan).astype(np.float32)
    z = camera_height_m + dv * h_per
    band_lo = obstacle_min_height_m
    band_hi = camera_height_m + obstacle_above_camera_m
    with np.errstate(invalid="ignore"):
        obstacle = valid & (z >= band_lo) & (z <= band_hi)

    # Free extent (horizontal metres) each ray certifies, -1 where none.
    # Depth at which the ray leaves the band [band_lo, band_hi] (inf for level rays).
    with np.errstate(divide="ignore", invalid="ignore"):
        exit_up = np.where(h_per > 1e-6, (band_hi - camera_height_m) / h_per, np.inf)
        exit_down = np.where(h_per < -1e-6, (camera_height_m - band_lo) / -h_per, np.inf)
    exit_depth = np.minimum(exit_up, exit_down)
    # A valid ray certifies free space up to its hit: an obstacle or floor point is seen, and
    # any band obstacle between would have been hit by a higher ray of the same bearing (the
    # bearing's nearest obstacle bounds the extent below). A ray that left the band upwards
    # (ceiling, wall top) certifies only up to where it left.
    ext_depth = np.where(valid, np.minimum(dv, exit_up), np.nan)
    # A ray with nothing within range certifies up to max range or the band exit; a downward
    # ray with no return would have had to pass below the floor, so it certifies nothing.
    floor_depth = np.where(h_per < -1e-6, camera_height_m / np.maximum(-h_per, 1e-6), np.inf)
    beyond_ok = beyond & (floor_depth > max_depth_m)
    ext_depth = np.where(beyond_ok, np.minimum(max_depth_m, exit_depth), ext_depth)
    extent = np.where(np.isfinite(ext_depth), ext_depth * r_per, _NO_EXTENT)
    r_hit = np.where(obstacle, dv * r_per, np.inf)
    # Per bearing bin (not per image column: a tilted camera's column fans out over bearings):
    # nothing behind the bin's nearest obstacle counts; the bin's carved range is the largest
    # extent left.
    rays = _bearing_bins(intrinsics, float(tilt_rad), stride)
    d_obs = np.minimum.reduceat(r_hit.ravel()[rays.order], rays.starts)
    ext_sorted = extent.ravel()[rays.order]
    ext_sorted = np.where(
        ext_sorted <= np.repeat(d_obs, rays.counts) + 1e-4, ext_sorted, _NO_EXTENT
    )
    e_bin = np.maximum.reduceat(ext_sorted, rays.starts)
    # The ray that reached it (first in the bin's run), then its end point in the world.
    pos = np.arange(ext_sorted.size)
    is_best = (ext_sorted == np.repeat(e_bin, rays.counts)) & (ext_sorted > 0)
    best = np.minimum.reduceat(np.where(is_best, pos, ext_sorted.size), rays.starts)
    has = e_bin > 0
    ang = pose.yaw_rad + rays.bearing_rad[np.minimum(best, ext_sorted.size - 1)]
    e_end = np.where(has, e_bin, np.nan)
    end_x = (pose.x_m + e_end * np.cos(ang)).astype(np.float32)
    end_y = (pose.y_m + e_end * np.sin(ang)).astype(np.float32)

    cyaw, syaw = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
    f = dv * f_per
    lft = dv * l_per
    x = (pose.x_m + f * cyaw - lft * syaw).astype(np.float32)
    y = (pose.y_m + f * syaw + lft * cyaw).astype(np.float32)
    rr, cc = np.meshgrid(rows, cols, indexing="ij")
    return ProjectedFrame(
        rows_px=rr,
        cols_px=cc,
        x_m=x,
        y_m=y,
        z_m=z.astype(np.float32),
        valid=valid,
        obstacle=obstacle,
        end_x_m=end_x,
        end_y_m=end_y,
        bins=rays.bins,
        camera_xy=(pose.x_m, pose.y_m),
        blind_m=_blind_distance(intrinsics, tilt_rad, camera_height_m, obstacle_min_height_m),
    )


@dataclass(frozen=True, eq=False)
class _BearingBins:
    """Sampled rays grouped by horizontal bearing (agent frame) into bins of equal width.

    ``order`` sorts the flattened (h, w) rays by bin; ``starts`` and ``counts`` delimit each
    non-empty bin's run in that order; ``bins`` are their indices; ``bearing_rad`` is each
    sorted ray's bearing (radians, counter-clockwise from forward).
    """

    order: np.ndarray
    starts: np.ndarray
    counts: np.ndarray
    bins: np.ndarray
    bearing_rad: np.ndarray


@functools.lru_cache(maxsize=16)
def _bearing_bins_cached(
    width_px: int, height_px: int, fx: float, cx: float, cy: float, tilt_rad: float, stride: int
) -> _BearingBins:
    rows = np.arange(stride // 2, height_px, stride)
    cols = np.arange(stride // 2, width_px, stride)
    xr = (cols - cx) / fx
    yr = (rows - cy) / fx
    ct, st = math.cos(tilt_rad), math.sin(tilt_rad)
    f = np.broadcast_to((ct + yr * st)[:, None], (rows.size, cols.size))
    lft = np.broadcast_to(-xr[None, :], (rows.size, cols.size))
    bearing = np.arctan2(lft, f).ravel()
    # One bin per sampled column spacing at the image centre: about a 5 cm cell at 5 m.
    width = stride / fx
    b = np.floor((bearing + math.pi) / width).astype(np.int64)
    order = np.argsort(b, kind="stable")
    sb = b[order]
    starts = np.concatenate([[0], np.flatnonzero(np.diff(sb)) + 1]).astype(np.int64)
    counts = np.diff(np.append(starts, sb.size)).astype(np.int64)
    bins = sb[starts]
    out = _BearingBins(order, starts, counts, bins, bearing[order])
    for a in (out.order, out.starts, out.counts, out.bins, out.bearing_rad):
        a.setflags(write=False)
    return out


def _bearing_bins(intrinsics: CameraIntrinsics, tilt_rad: float, stride: int) -> _BearingBins:
    """Bearing bins of the sampled rays (cached: they depend only on camera and tilt)."""
    return _bearing_bins_cached(
        intrinsics.width_px,
        intrinsics.height_px,
        float(intrinsics.fx),
        float(intrinsics.cx),
        float(intrinsics.cy),
        round(float(tilt_rad), 9),
        int(stride),
    )


def _blind_distance(
    intrinsics: CameraIntrinsics, tilt_rad: float, camera_height_m: float, band_lo_m: float
) -> float:
    """Where the lowest ray of the image reaches the obstacle band's bottom (metres)."""
    lowest = tilt_rad - math.radians(intrinsics.vfov_deg) / 2.0
    if lowest >= -1e-6 or camera_height_m <= band_lo_m:
        return math.inf if camera_height_m > band_lo_m else 0.0
    return (camera_height_m - band_lo_m) / math.tan(-lowest)


def pixels_to_world(
    rows_px: np.ndarray,
    cols_px: np.ndarray,
    depth_m: np.ndarray,
    intrinsics: CameraIntrinsics,
    pose: Pose,
    tilt_rad: float,
    camera_height_m: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World ``(x, y, z)`` (float64 arrays, metres) of pixels ``(rows_px, cols_px)`` at depths."""
    d = np.asarray(depth_m, dtype=np.float64)
    xr = (np.asarray(cols_px, np.float64) - intrinsics.cx) / intrinsics.fx
    yr = (np.asarray(rows_px, np.float64) - intrinsics.cy) / intrinsics.fy
    ct, st = math.cos(tilt_rad), math.sin(tilt_rad)
    f = d * (ct + yr * st)
    lft = -d * xr
    z = camera_height_m + d * (st - yr * ct)
    cyaw, syaw = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
    return pose.x_m + f * cyaw - lft * syaw, pose.y_m + f * syaw + lft * cyaw, z


@dataclass(frozen=True, eq=False)
class FrameCells:
    """What one frame says about a crop of the map.

    Attributes
    ----------
    rows, cols : slice
        The crop of the map grid these masks cover.
    free : np.ndarray
        (r, c) bool, carved free space (the camera saw through these cells) and obstacle hits;
        floor and ceiling points outside the carved area are not included.
    hit : np.ndarray
        (r, c) bool, cells where any valid point landed.
    obstacle_count : np.ndarray
        (r, c) int32, obstacle points per cell.
    tall_count : np.ndarray
        (r, c) int32, obstacle points at or above ``tall_height_m`` per cell.
    """

    rows: slice
    cols: slice
    free: np.ndarray
    hit: np.ndarray
    obstacle_count: np.ndarray
    tall_count: np.ndarray


def rasterize(
    grid: Grid,
    frame: ProjectedFrame,
    max_range_m: float,
    margin_cells: int = 2,
    tall_height_m: float = math.inf,
) -> FrameCells | None:
    """Rasterise a projected frame into a crop of ``grid`` around the camera.

    Returns ``None`` when the camera's neighbourhood lies entirely outside the grid.
    """
    r_c, c_c = grid.point_to_cell(*frame.camera_xy)
    half = int(math.ceil(max_range_m / grid.cell_m)) + margin_cells
    r0, r1 = max(0, r_c - half), min(grid.rows, r_c + half + 1)
    c0, c1 = max(0, c_c - half), min(grid.cols, c_c + half + 1)
    if r0 >= r1 or c0 >= c1:
        return None
    shape = (r1 - r0, c1 - c0)
    free = np.zeros(shape, np.uint8)
    ex, ey = frame.end_x_m, frame.end_y_m
    has = np.isfinite(ex)
    if has.any():
        # Polygon vertices in crop pixel coordinates (x = col, y = row), 3 fractional bits;
        # fillPoly takes cell-centre coordinates, hence the half-cell shift.
        scale = 8.0 / grid.cell_m
        cam_px = (
            (frame.camera_xy[0] - grid.x0_m) * scale - c0 * 8 - 4.0,
            (frame.camera_xy[1] - grid.y0_m) * scale - r0 * 8 - 4.0,
        )
        px = (ex - grid.x0_m) * scale - c0 * 8 - 4.0
        py = (ey - grid.y0_m) * scale - r0 * 8 - 4.0
        # One polygon per run of carving bins: the camera, then the bins' end points in bearing
        # order. A bin with rays that carved nothing ends a run; a gap of up to two bins with no
        # ray at all (bearings between the sampled columns of a tilted camera) does not.
        idx = np.flatnonzero(has)
        breaks = np.flatnonzero((np.diff(idx) > 1) | (np.diff(frame.bins[idx]) > 3))
        polys = []
        for run in np.split(idx, breaks + 1):
            pts = np.empty((run.size + 1, 2), np.float64)
            pts[0] = cam_px
            pts[1:, 0] = px[run]
            pts[1:, 1] = py[run]
            polys.append(np.round(pts).astype(np.int32))
        cv2.fillPoly(free, polys, 1, lineType=cv2.LINE_8, shift=3)
        # The outline too: a run of one bin (or a sliver thinner than a cell) still carves
        # its rays.
        cv2.polylines(free, polys, True, 1, 1, cv2.LINE_8, 3)
    hit = np.zeros(shape, bool)
    obstacle_count = np.zeros(shape, np.int32)
    tall_count = np.zeros(shape, np.int32)
    v = frame.valid
    if v.any():
        rr, cc = grid.world_to_cell(frame.x_m[v], frame.y_m[v])
        rr -= r0
        cc -= c0
        inside = (rr >= 0) & (rr < shape[0]) & (cc >= 0) & (cc < shape[1])
        hit[rr[inside], cc[inside]] = True
        obs = frame.obstacle[v][inside]
        flat = rr[inside][obs] * shape[1] + cc[inside][obs]
        obstacle_count = np.bincount(flat, minlength=shape[0] * shape[1]).astype(np.int32)
        obstacle_count = obstacle_count.reshape(shape)
        tall = frame.z_m[v][inside][obs] >= tall_height_m
        if tall.any():
            counts = np.bincount(flat[tall], minlength=shape[0] * shape[1])
            tall_count = counts.astype(np.int32).reshape(shape)
    # Carved cells, obstacle points and the points next to them are seen. Floor points glimpsed
    # farther behind an obstacle (between chair legs, under a table) are too sparse at range to
    # count: each would be an explored island among unexplored gaps, a checkerboard of frontiers.
    seen = free.astype(bool) | (obstacle_count > 0)
    near = cv2.dilate(seen.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    free_b = seen | (hit & near)
    return FrameCells(slice(r0, r1), slice(c0, c1), free_b, hit, obstacle_count, tall_count)
