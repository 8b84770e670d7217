"""Queries on the VSSM's score channels: the cells, blobs and labels above a threshold.

Functions over ``channels`` (per normalised label, the (rows, cols) float32 scores of the whole
map) and ``boxes`` (per label, the box of its non-zero cells, or None); each reads only the
crop it needs. :class:`~openfmnav.mapping.vssm.VSSM` exposes them as methods.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import cv2
import numpy as np

from openfmnav.mapping.crops import Box, boxes_overlap, cell_centres, square_box
from openfmnav.mapping.grid import Grid, sight_blocked

Channels = Mapping[str, np.ndarray]
ChannelBoxes = Mapping[str, Box | None]

# Cells of a label tried by labels_in_sight (one line in sight is enough). A compute budget,
# not a tuned number: evenly spread over the label's cells, more would rarely change the answer.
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


def _check_radius(radius_m: float) -> None:
    if not (math.isfinite(radius_m) and radius_m >= 0):
        raise ValueError(f"radius_m must be a non-negative number, got {radius_m!r}")


def cells_above(channel: np.ndarray, box: Box | None, threshold: float) -> np.ndarray:
    """(N, 2) int64 ``(row, col)`` cells of ``channel`` (its non-zero cells in ``box``) with
    score >= ``threshold``."""
    if box is None:
        return np.zeros((0, 2), np.int64)
    r0, r1, c0, c1 = box
    rr, cc = np.nonzero(channel[r0:r1, c0:c1] >= threshold)
    return np.stack([rr + r0, cc + c0], axis=1).astype(np.int64)


def instances(
    label: str, channel: np.ndarray, box: Box | None, grid: Grid, threshold: float
) -> list[MapInstance]:
    """Connected blobs (8-connected, gaps of one cell bridged) of ``channel`` above
    ``threshold``, best score first."""
    if box is None:
        return []
    r0, r1, c0, c1 = box
    sub = channel[r0:r1, c0:c1]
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
        x, y = grid.cell_to_world(rr + r0, cc + c0)
        out.append(
            MapInstance(
                label=label,
                score=float(sub[rr, cc].max()),
                cells=np.stack([rr + r0, cc + c0], axis=1).astype(np.int64),
                center_xy=(float(x.mean()), float(y.mean())),
            )
        )
    out.sort(key=lambda m: -m.score)
    return out


def labels_near(
    channels: Channels,
    boxes: ChannelBoxes,
    grid: Grid,
    xy: tuple[float, float],
    radius_m: float,
    threshold: float,
) -> list[str]:
    """Labels with a cell scoring >= ``threshold`` within ``radius_m`` (metres) of ``xy``."""
    _check_radius(radius_m)
    box = square_box(grid, *grid.point_to_cell(*xy), radius_m)
    if box is None:
        return []
    r0, r1, c0, c1 = box
    x, y = cell_centres(grid, slice(r0, r1), slice(c0, c1))
    disc = (x - xy[0]) ** 2 + (y - xy[1]) ** 2 <= radius_m**2
    out = []
    for key, ch in channels.items():
        if boxes[key] is None:
            continue
        if (ch[r0:r1, c0:c1][disc] >= threshold).any():
            out.append(key)
    return out


def labels_in_sight(
    channels: Channels,
    boxes: ChannelBoxes,
    grid: Grid,
    tall: np.ndarray,
    cells: np.ndarray,
    radius_m: float,
    threshold: float,
    samples: int = LABELS_IN_SIGHT_SAMPLES,
) -> list[str]:
    """Labels mapped within ``radius_m`` of an object that a straight line from it reaches
    over no ``tall`` cell; see :meth:`openfmnav.mapping.vssm.VSSM.labels_in_sight`."""
    _check_radius(radius_m)
    cells = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
    if cells.shape[0] == 0:
        return []
    cr, cc = np.rint(cells.mean(axis=0)).astype(np.int64)
    box = square_box(grid, int(cr), int(cc), radius_m)
    if box is None:
        return []
    r0, r1, c0, c1 = box
    n = int(math.ceil(radius_m / grid.cell_m))
    rr, cg = np.mgrid[r0:r1, c0:c1]
    disc = (rr - cr) ** 2 + (cg - cc) ** 2 <= n * n
    tall = tall[r0:r1, c0:c1]
    own = np.zeros(tall.shape, bool)
    inb = (cells[:, 0] >= r0) & (cells[:, 0] < r1) & (cells[:, 1] >= c0) & (cells[:, 1] < c1)
    own[cells[inb, 0] - r0, cells[inb, 1] - c0] = True
    # The line starts from the object's cell nearest to its mean (inside it: never blocked).
    start = cells[int(np.argmin(((cells - [cr, cc]) ** 2).sum(axis=1)))] - [r0, c0]
    out = []
    for key, ch in channels.items():
        if boxes[key] is None:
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


def label_masks(
    channels: Channels, boxes: ChannelBoxes, threshold: float, box: Box
) -> dict[str, np.ndarray]:
    """Per label, the bool mask of cells >= ``threshold`` inside ``box`` (only non-empty)."""
    r0, r1, c0, c1 = box
    out = {}
    for key, ch in channels.items():
        cb = boxes[key]
        if cb is None or not boxes_overlap(cb, box):
            continue
        m = ch[r0:r1, c0:c1] >= threshold
        if m.any():
            out[key] = m
    return out


def cells_touch(det: np.ndarray | None, cells: np.ndarray) -> bool:
    """Whether one of the (N, 2) ``det`` cells is on, or one cell next to, one of the (M, 2)
    ``cells`` (both ``(row, col)``; None or empty: False)."""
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
