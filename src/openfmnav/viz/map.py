"""Pictures of the Versatile Semantic Score Map: obstacles, explored area, object scores,
frontiers, the trajectory and the current goal.

North-up: +y points up on screen (rows are flipped), +x right, as in
:mod:`openfmnav.mapping.grid`. Colours:

* light grey: unexplored; white: explored free space; dark grey: obstacles (depth and
  collisions);
* one colour per object label, drawn where its score ≥ ``threshold`` (darker = higher score),
  with the label written at each instance; the labels the agent is looking for are outlined in
  red in the legend;
* magenta: frontier cells, with their goal points; a red ring: the current goal;
* blue line: the trajectory, a green dot at the start and a blue arrow at the agent;
* green diamonds: extra markers (``run`` marks the true targets, which the agent never sees).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import cv2
import numpy as np

UNEXPLORED = (232, 232, 232)
FREE = (255, 255, 255)
OBSTACLE = (70, 70, 70)
FRONTIER = (220, 0, 200)
TRAJECTORY = (30, 90, 230)
GOAL = (230, 20, 20)
START = (20, 170, 60)
TARGET = (0, 140, 60)

# Distinct colours for labels (tab20-like, RGB), picked in the order labels appear.
PALETTE: tuple[tuple[int, int, int], ...] = (
    (31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189),
    (140, 86, 75), (227, 119, 194), (188, 189, 34), (23, 190, 207), (174, 199, 232),
    (255, 187, 120), (152, 223, 138), (255, 152, 150), (197, 176, 213), (196, 156, 148),
    (247, 182, 210), (219, 219, 141), (158, 218, 229), (127, 127, 127), (57, 59, 121),
)  # fmt: skip


def label_color(index: int) -> tuple[int, int, int]:
    return PALETTE[index % len(PALETTE)]


def view_box(
    vssm: Any,
    points_xy: Sequence[tuple[float, float]] = (),
    *,
    margin_m: float = 1.0,
    min_size_m: float = 6.0,
) -> tuple[int, int, int, int]:
    """(r0, r1, c0, c1) cells covering the explored area and ``points_xy``, padded, clipped."""
    grid = vssm.grid
    box = vssm.explored_box
    rows: list[int] = []
    cols: list[int] = []
    if box is not None:
        rows += [box[0], box[1]]
        cols += [box[2], box[3]]
    for x, y in points_xy:
        r, c = grid.point_to_cell(x, y)
        rows.append(r)
        cols.append(c)
    if not rows:
        r, c = grid.rows // 2, grid.cols // 2
        rows, cols = [r], [c]
    pad = int(math.ceil(margin_m / grid.cell_m))
    r0, r1 = min(rows) - pad, max(rows) + pad
    c0, c1 = min(cols) - pad, max(cols) + pad
    need = int(math.ceil(min_size_m / grid.cell_m))
    if r1 - r0 < need:
        extra = need - (r1 - r0)
        r0, r1 = r0 - extra // 2, r1 + extra - extra // 2
    if c1 - c0 < need:
        extra = need - (c1 - c0)
        c0, c1 = c0 - extra // 2, c1 + extra - extra // 2
    r0, c0 = max(0, r0), max(0, c0)
    r1, c1 = min(grid.rows, r1), min(grid.cols, c1)
    return (r0, r1, c0, c1)


def union_box(a: tuple[int, int, int, int] | None, b: tuple[int, int, int, int]) -> tuple:
    if a is None:
        return b
    return (min(a[0], b[0]), max(a[1], b[1]), min(a[2], b[2]), max(a[3], b[3]))


def _text(
    img: np.ndarray,
    text: str,
    org: tuple[int, int],
    scale: float,
    color: Any,
    thickness: int = 1,
    outline: bool = True,
) -> None:
    if outline:
        cv2.putText(
            img,
            text,
            org,
            cv2.FONT_HERSHEY_SIMPLEX,
            scale,
            (255, 255, 255),
            thickness + 2,
            cv2.LINE_AA,
        )
    cv2.putText(img, text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, color, thickness, cv2.LINE_AA)


def render_map(
    vssm: Any,
    *,
    trajectory: Sequence[Sequence[float]] = (),
    frontiers: Sequence[Any] = (),
    goal_xy: tuple[float, float] | None = None,
    goal_text: str | None = None,
    looking_for: Sequence[str] = (),
    threshold: float = 0.55,
    box: tuple[int, int, int, int] | None = None,
    max_px: int = 720,
    legend: bool = True,
    title: str | None = None,
    labels_on_map: bool = True,
    markers: Sequence[tuple[float, float, str]] = (),
) -> np.ndarray:
    """An RGB picture of ``vssm`` with the trajectory, frontiers and goal.

    Parameters
    ----------
    vssm : VSSM
        The map (``grid``, ``occupied``, ``explored``, ``labels``, ``channel``, ``instances``).
    trajectory : sequence of (x, y[, yaw])
        Agent poses, world metres (and radians).
    frontiers : sequence of Frontier
        Drawn with their cells and goal points.
    goal_xy : (x, y), optional
        The current goal, world metres.
    goal_text : str, optional
        Written next to the goal.
    looking_for : sequence of str
        Labels the agent is looking for (highlighted in the legend).
    threshold : float
        Score from which an object cell is drawn.
    box : (r0, r1, c0, c1), optional
        Cells to show; default :func:`view_box` of the explored area and the trajectory.
    max_px : int
        Longest side of the map part of the picture, pixels.
    legend : bool
        Add a legend column on the right.
    title : str, optional
        A line of text above the map.
    markers : sequence of (x, y, text)
        Extra points (world metres) drawn as green diamonds with their text, e.g. the true
        targets of a simulator episode for reference.

    Returns
    -------
    np.ndarray
        (H, W, 3) uint8.
    """
    grid = vssm.grid
    pts = [(float(p[0]), float(p[1])) for p in trajectory]
    if goal_xy is not None:
        pts.append((float(goal_xy[0]), float(goal_xy[1])))
    if box is None:
        box = view_box(vssm, pts)
    r0, r1, c0, c1 = box
    h, w = r1 - r0, c1 - c0
    img: np.ndarray = np.empty((h, w, 3), np.uint8)
    img[:] = UNEXPLORED
    explored = np.asarray(vssm.explored[r0:r1, c0:c1]).astype(bool)
    img[explored] = FREE
    # Obstacles first, object scores on top (objects are obstacles too; their colour says more).
    obstacles = np.asarray(vssm.occupied[r0:r1, c0:c1]).astype(bool)
    blocked = getattr(vssm, "blocked", None)
    if blocked is not None:
        obstacles |= np.asarray(blocked[r0:r1, c0:c1]).astype(bool)
    img[obstacles] = OBSTACLE
    labels = list(vssm.labels)
    present: list[tuple[int, str]] = []
    for i, label in enumerate(labels):
        ch = vssm.channel(label)[r0:r1, c0:c1]
        m = ch >= threshold
        if not m.any():
            continue
        present.append((i, label))
        col = np.array(label_color(i), np.float32)
        # Darker with score: from 0.55 (light) to 1.0 (full colour).
        a = (0.45 + 0.55 * np.clip((ch[m] - threshold) / max(1e-6, 1 - threshold), 0, 1))[:, None]
        img[m] = (a * col + (1 - a) * 255).astype(np.uint8)
    for f in frontiers:
        cells = np.asarray(getattr(f, "cells", np.zeros((0, 2))), np.int64).reshape(-1, 2)
        rr, cc = cells[:, 0] - r0, cells[:, 1] - c0
        ok = (rr >= 0) & (rr < h) & (cc >= 0) & (cc < w)
        img[rr[ok], cc[ok]] = FRONTIER
    img = img[::-1]  # north up

    scale = max(1, int(max_px // max(h, w)))
    if scale > 1:
        img = cv2.resize(img, (w * scale, h * scale), interpolation=cv2.INTER_NEAREST)
    img = np.ascontiguousarray(img)
    H = img.shape[0]

    def to_px(x: float, y: float) -> tuple[int, int]:
        c = (x - grid.x0_m) / grid.cell_m - c0
        r = (y - grid.y0_m) / grid.cell_m - r0
        return int(round(c * scale)), int(round(H - r * scale))

    fs = max(0.35, min(0.6, scale * 0.18))
    for f in frontiers:
        goal = getattr(f, "goal_xy", None)
        if goal is not None:
            px = to_px(float(goal[0]), float(goal[1]))
            cv2.circle(img, px, max(2, scale), FRONTIER, -1, cv2.LINE_AA)
    if labels_on_map:
        for _i, label in present:
            for inst in list(vssm.instances(label, threshold))[:4]:
                px = to_px(*inst.center_xy)
                _text(img, label, (px[0] + 3, px[1] - 3), fs, (0, 0, 0))
    if len(pts) and trajectory:
        poly = np.array([to_px(p[0], p[1]) for p in trajectory], np.int32)
        cv2.polylines(img, [poly], False, TRAJECTORY, max(1, scale // 2), cv2.LINE_AA)
        cv2.circle(img, tuple(poly[0]), max(3, scale + 1), START, -1, cv2.LINE_AA)
        last = trajectory[-1]
        tip = poly[-1]
        if len(last) > 2:
            yaw = float(last[2])
            L = max(8, 3 * scale)
            end = (int(tip[0] + L * math.cos(yaw)), int(tip[1] - L * math.sin(yaw)))
            cv2.arrowedLine(
                img, tuple(int(v) for v in tip), end, TRAJECTORY, 2, cv2.LINE_AA, tipLength=0.45
            )
        cv2.circle(img, tuple(int(v) for v in tip), max(3, scale), TRAJECTORY, -1, cv2.LINE_AA)
    if goal_xy is not None:
        g = to_px(float(goal_xy[0]), float(goal_xy[1]))
        cv2.circle(img, g, max(7, 3 * scale), GOAL, 2, cv2.LINE_AA)
        cv2.drawMarker(img, g, GOAL, cv2.MARKER_CROSS, max(8, 3 * scale), 2)
        if goal_text:
            _text(img, f"goal: {goal_text}"[:40], (g[0] + 10, g[1] + 14), fs, GOAL)
    for mx, my, mtext in markers:
        m = to_px(float(mx), float(my))
        cv2.drawMarker(img, m, TARGET, cv2.MARKER_DIAMOND, max(10, 3 * scale), 2, cv2.LINE_AA)
        if mtext:
            _text(img, mtext[:30], (m[0] + 8, m[1] + 16), fs, TARGET)
    # Scale bar: 1 m.
    bar = int(round(1.0 / grid.cell_m * scale))
    y = img.shape[0] - 10
    cv2.line(img, (10, y), (10 + bar, y), (0, 0, 0), 2)
    _text(img, "1 m", (12, y - 5), 0.4, (0, 0, 0))

    if title:
        band = np.full((26, img.shape[1], 3), 255, np.uint8)
        _text(band, title[:110], (6, 18), 0.5, (0, 0, 0), outline=False)
        img = np.concatenate([band, img], axis=0)
    if legend:
        leg = _legend(present, looking_for, img.shape[0])
        img = np.concatenate([pad_to(img, leg.shape[0]), leg], axis=1)
    return img


def _legend(
    present: Sequence[tuple[int, str]], looking_for: Sequence[str], height: int
) -> np.ndarray:
    rows = [
        ("unexplored", UNEXPLORED, False),
        ("free (explored)", FREE, False),
        ("obstacle", OBSTACLE, False),
        ("frontier", FRONTIER, False),
        ("trajectory", TRAJECTORY, False),
        ("goal", GOAL, False),
        ("true target (marker)", TARGET, False),
    ]
    want = {" ".join(s.lower().split()) for s in looking_for}
    rows += [(label, label_color(i), label in want) for i, label in present]
    width = 190
    per = 20
    height = max(height, 12 + per * len(rows))
    out = np.full((height, width, 3), 255, np.uint8)
    for j, (name, color, star) in enumerate(rows):
        y = 10 + j * per
        cv2.rectangle(out, (8, y), (24, y + 14), color, -1)
        cv2.rectangle(
            out, (8, y), (24, y + 14), GOAL if star else (120, 120, 120), 2 if star else 1
        )
        _text(
            out,
            (name + (" *" if star else ""))[:24],
            (30, y + 12),
            0.42,
            (160, 0, 0) if star else (0, 0, 0),
            outline=False,
        )
    return out


def pad_to(img: np.ndarray, height: int) -> np.ndarray:
    """Pad ``img`` with white rows at the bottom to ``height`` (or crop)."""
    if img.shape[0] >= height:
        return img[:height]
    pad = np.full((height - img.shape[0], img.shape[1], 3), 255, np.uint8)
    return np.concatenate([img, pad], axis=0)
