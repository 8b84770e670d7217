"""Pictures of the Versatile Semantic Score Map: obstacles, explored area, object scores,
frontiers, the trajectory and the current goal.

North-up: +y points up on screen (rows are flipped), +x right, as in
:mod:`openfmnav.mapping.grid`. Colours:

* light grey: unexplored; white: explored free space; dark grey: obstacles (depth and
  collisions);
* one colour per object label (:data:`PALETTE`, no two alike and none like a fixed colour),
  drawn where its score ≥ ``threshold`` (darker = higher score); the labels the agent is looking
  for are outlined in red in the legend;
* magenta: frontier cells, with their goal points; a red ring: the current goal;
* blue line: the trajectory, a yellow square at the start and a blue arrow at the agent;
* green diamonds: extra markers (``run`` marks the true targets, which the agent never sees).

Text is placed by :class:`LabelPlacer`: never over other text or the markers, joined to its
point by a leader line when moved away, dropped when it fits nowhere (the legend still names
the colour).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np

from openfmnav.config import DETECTION_THRESHOLD

UNEXPLORED = (232, 232, 232)
FREE = (255, 255, 255)
OBSTACLE = (70, 70, 70)
FRONTIER = (220, 0, 200)
TRAJECTORY = (30, 90, 230)
GOAL = (230, 20, 20)
START = (255, 200, 0)
TARGET = (0, 140, 60)
TEXT = (0, 0, 0)

#: Colours of the legend's fixed entries, in legend order.
FIXED_COLORS: dict[str, tuple[int, int, int]] = {
    "unexplored": UNEXPLORED,
    "free (explored)": FREE,
    "obstacle": OBSTACLE,
    "frontier": FRONTIER,
    "trajectory / agent": TRAJECTORY,
    "start": START,
    "current goal": GOAL,
    "true target (reference)": TARGET,
}

# Label colours (RGB), picked once by farthest-point sampling in CIELAB from an HSV grid, away
# from the fixed colours above: every pair here, and every label against every fixed colour, is
# at least 27 ΔE apart (so a bed is never the goal's red). Labels get them in the order they
# were first named, so a label keeps its colour through a video. More than 24 labels on one
# picture repeat colours (an episode names about 15-20).
PALETTE: tuple[tuple[int, int, int], ...] = (
    (153, 15, 70), (45, 229, 45), (153, 88, 15), (45, 168, 229), (205, 242, 133),
    (45, 229, 217), (242, 133, 205), (87, 34, 114), (242, 191, 133), (242, 133, 133),
    (153, 143, 15), (143, 45, 229), (45, 229, 143), (176, 133, 242), (15, 88, 153),
    (34, 114, 87), (168, 229, 45), (153, 15, 15), (229, 45, 143), (52, 15, 153),
    (114, 45, 34), (87, 114, 34), (133, 220, 242), (153, 15, 143),
)  # fmt: skip

FONT = cv2.FONT_HERSHEY_SIMPLEX


def label_color(index: int) -> tuple[int, int, int]:
    """Colour of the ``index``-th label of the map (RGB)."""
    return PALETTE[index % len(PALETTE)]


Box = tuple[int, int, int, int]  # (x0, y0, x1, y1) pixels, exclusive of x1, y1


@dataclass(frozen=True)
class PlacedLabel:
    """A label written on the picture.

    Attributes
    ----------
    text : str
    box : (x0, y0, x1, y1)
        Pixel box of the text (with its outline), in map-part coordinates (before the title
        band and legend are added).
    anchor : (x, y)
        The pixel it names; a leader line joins it to the box when they are apart.
    """

    text: str
    box: Box
    anchor: tuple[int, int]


@dataclass
class MapDrawing:
    """:func:`draw_map`'s result: the picture and what was written on it."""

    image: np.ndarray
    labels: list[PlacedLabel]
    dropped: list[str]
    map_offset_px: tuple[int, int] = (0, 0)


def boxes_overlap(a: Box, b: Box) -> bool:
    """True if pixel boxes ``a`` and ``b`` share any pixel."""
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


class LabelPlacer:
    """Greedy label placement: never text over text, nor over the reserved boxes.

    Each label is tried at eight positions around its anchor, then farther out (joined to the
    anchor by a leader line); a label that fits nowhere inside the picture is dropped (the
    legend still names its colour).
    """

    def __init__(self, width: int, height: int, scale: float, reserved: Sequence[Box] = ()):
        self.width, self.height, self.scale = width, height, scale
        self.boxes: list[Box] = list(reserved)
        self.placed: list[PlacedLabel] = []
        self.dropped: list[str] = []

    def size(self, text: str) -> tuple[int, int, int]:
        (w, h), base = cv2.getTextSize(text, FONT, self.scale, 1)
        return w + 4, h + base + 4, base

    def place(self, text: str, anchor: tuple[int, int], clear_px: int = 4) -> PlacedLabel | None:
        w, h, _ = self.size(text)
        ax, ay = anchor
        for dist in (clear_px, clear_px + 12, clear_px + 26, clear_px + 44):
            for dx, dy in ((1, -1), (1, 1), (-1, -1), (-1, 1), (0, -1), (0, 1), (1, 0), (-1, 0)):
                x0 = ax + dist if dx > 0 else ax - dist - w if dx < 0 else ax - w // 2
                y0 = ay - dist - h if dy < 0 else ay + dist if dy > 0 else ay - h // 2
                box = (x0, y0, x0 + w, y0 + h)
                if box[0] < 0 or box[1] < 0 or box[2] > self.width or box[3] > self.height:
                    continue
                if any(boxes_overlap(box, b) for b in self.boxes):
                    continue
                self.boxes.append(box)
                lab = PlacedLabel(text, box, (ax, ay))
                self.placed.append(lab)
                return lab
        self.dropped.append(text)
        return None

    def draw(self, img: np.ndarray, lab: PlacedLabel, color: Any) -> None:
        x0, y0, x1, y1 = lab.box
        ax, ay = lab.anchor
        near_x = min(max(ax, x0), x1 - 1)
        near_y = min(max(ay, y0), y1 - 1)
        if math.hypot(near_x - ax, near_y - ay) > 8:  # leader line from the box to the anchor
            cv2.line(img, (ax, ay), (near_x, near_y), (90, 90, 90), 1, cv2.LINE_AA)
        _, h, base = self.size(lab.text)
        _text(img, lab.text, (x0 + 2, y1 - 2 - base), self.scale, color)


def fit_text(text: str, width_px: int, scale: float, min_scale: float = 0.38) -> tuple[str, float]:
    """``text`` at the largest scale in [min_scale, scale] that fits ``width_px``, else cut
    with "..." at ``min_scale``."""
    s = scale
    while s >= min_scale:
        if cv2.getTextSize(text, FONT, s, 1)[0][0] <= width_px:
            return text, s
        s -= 0.04
    s = min_scale
    cut = text
    while cut and cv2.getTextSize(cut + "...", FONT, s, 1)[0][0] > width_px:
        cut = cut[:-1]
    return cut.rstrip() + "...", s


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


def render_map(vssm: Any, **kwargs: Any) -> np.ndarray:
    """:func:`draw_map`'s picture only (same arguments); (H, W, 3) uint8."""
    return draw_map(vssm, **kwargs).image


def draw_map(
    vssm: Any,
    *,
    trajectory: Sequence[Sequence[float]] = (),
    frontiers: Sequence[Any] = (),
    goal_xy: tuple[float, float] | None = None,
    goal_text: str | None = None,
    looking_for: Sequence[str] = (),
    threshold: float = DETECTION_THRESHOLD,
    box: tuple[int, int, int, int] | None = None,
    max_px: int = 720,
    legend: bool = True,
    title: str | None = None,
    labels_on_map: bool = True,
    markers: Sequence[tuple[float, float, str]] = (),
    legend_fixed_height: bool = False,
) -> MapDrawing:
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
    legend_fixed_height : bool
        Keep the legend within the map's height (videos: every frame the same size); rows
        that do not fit are summarised as "+N more labels".

    Returns
    -------
    MapDrawing
        ``image`` (H, W, 3) uint8; ``labels`` the texts written with their pixel boxes (no two
        intersect); ``dropped`` the texts that fit nowhere.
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

    # Pixels per cell (not only whole numbers: a video's map fills its height); radii and
    # line widths use the rounded value.
    px_per_cell = max(1.0, max_px / max(h, w))
    scale = max(1, int(round(px_per_cell)))
    if px_per_cell > 1:
        size = (int(round(w * px_per_cell)), int(round(h * px_per_cell)))
        img = cv2.resize(img, size, interpolation=cv2.INTER_NEAREST)
    img = np.ascontiguousarray(img)
    H = img.shape[0]

    def to_px(x: float, y: float) -> tuple[int, int]:
        c = (x - grid.x0_m) / grid.cell_m - c0
        r = (y - grid.y0_m) / grid.cell_m - r0
        return int(round(c * px_per_cell)), int(round(H - r * px_per_cell))

    fs = max(0.38, min(0.5, scale * 0.16))
    W = img.shape[1]
    # Reserve the scale bar and the markers so that no label covers them.
    bar = int(round(1.0 / grid.cell_m * px_per_cell))
    reserved: list[Box] = [(0, H - 30, 16 + max(bar, 30), H)]
    poly = (
        np.array([to_px(p[0], p[1]) for p in trajectory], np.int32)
        if trajectory
        else np.zeros((0, 2), np.int32)
    )
    rad = max(4, scale + 2)
    for q in poly[[0, -1]] if len(poly) else ():
        reserved.append((int(q[0]) - rad, int(q[1]) - rad, int(q[0]) + rad, int(q[1]) + rad))
    g_px = to_px(float(goal_xy[0]), float(goal_xy[1])) if goal_xy is not None else None
    if g_px is not None:
        gr = max(7, 3 * scale) + 2
        reserved.append((g_px[0] - gr, g_px[1] - gr, g_px[0] + gr, g_px[1] + gr))
    placer = LabelPlacer(W, H, fs, reserved)

    for f in frontiers:
        goal = getattr(f, "goal_xy", None)
        if goal is not None:
            px = to_px(float(goal[0]), float(goal[1]))
            cv2.circle(img, px, max(2, scale), FRONTIER, -1, cv2.LINE_AA)
    if len(poly):
        cv2.polylines(img, [poly], False, TRAJECTORY, max(1, scale // 2), cv2.LINE_AA)
        s0 = tuple(int(v) for v in poly[0])
        r = max(4, scale + 1)
        cv2.rectangle(img, (s0[0] - r, s0[1] - r), (s0[0] + r, s0[1] + r), START, -1)
        cv2.rectangle(img, (s0[0] - r, s0[1] - r), (s0[0] + r, s0[1] + r), TEXT, 1)
        last = trajectory[-1]
        tip = tuple(int(v) for v in poly[-1])
        if len(last) > 2:
            yaw = float(last[2])
            L = max(8, 3 * scale)
            end = (int(tip[0] + L * math.cos(yaw)), int(tip[1] - L * math.sin(yaw)))
            cv2.arrowedLine(img, tip, end, TRAJECTORY, 2, cv2.LINE_AA, tipLength=0.45)
        cv2.circle(img, tip, max(3, scale), TRAJECTORY, -1, cv2.LINE_AA)
    if g_px is not None:
        cv2.circle(img, g_px, max(7, 3 * scale), GOAL, 2, cv2.LINE_AA)
        cv2.drawMarker(img, g_px, GOAL, cv2.MARKER_CROSS, max(8, 3 * scale), 2)
    marker_px = []
    for mx, my, mtext in markers:
        m = to_px(float(mx), float(my))
        marker_px.append((m, mtext))
        cv2.drawMarker(img, m, TARGET, cv2.MARKER_DIAMOND, max(10, 3 * scale), 2, cv2.LINE_AA)
    # Text last, most important first: the goal, the reference targets, then object labels.
    if g_px is not None and goal_text:
        lab = placer.place(f"goal: {goal_text}"[:40], g_px, clear_px=max(7, 3 * scale) + 3)
        if lab:
            placer.draw(img, lab, GOAL)
    for m, mtext in marker_px:
        if mtext:
            lab = placer.place(mtext[:30], m, clear_px=max(5, 2 * scale))
            if lab:
                placer.draw(img, lab, TARGET)
    if labels_on_map:
        written: list[tuple[str, tuple[int, int]]] = []
        for _i, label in present:
            insts = sorted(
                vssm.instances(label, threshold), key=lambda q: -float(getattr(q, "score", 0))
            )[:4]
            for inst in insts:
                px = to_px(*inst.center_xy)
                # One label per cluster of a category: "sink" twice side by side reads as
                # "sinksink".
                if any(t == label and math.dist(px, q) < 60 for t, q in written):
                    continue
                lab = placer.place(label, px)
                if lab:
                    placer.draw(img, lab, TEXT)
                    written.append((label, px))
    y = H - 10
    cv2.line(img, (10, y), (10 + bar, y), (0, 0, 0), 2)
    _text(img, "1 m", (12, y - 5), 0.4, (0, 0, 0))

    if legend:
        leg = _legend(present, looking_for, img.shape[0], fixed_height=legend_fixed_height)
        img = np.concatenate([pad_to(img, leg.shape[0]), leg], axis=1)
    top = 0
    if title:
        band = _title_band(title, img.shape[1])
        top = band.shape[0]
        img = np.concatenate([band, img], axis=0)
    return MapDrawing(img, placer.placed, placer.dropped, (0, top))


def _title_band(title: str, width: int) -> np.ndarray:
    """White band with ``title`` on one line, or two (the second cut with "..."), fitting
    ``width`` pixels."""
    usable = width - 12
    text, scale = fit_text(title, usable, 0.55, min_scale=0.45)
    lines = [text]
    if text.endswith("...") and text != title:
        words = title.split()
        first = ""
        for i, wd in enumerate(words):
            trial = (first + " " + wd).strip()
            if cv2.getTextSize(trial, FONT, 0.45, 1)[0][0] > usable:
                lines = [first, fit_text(" ".join(words[i:]), usable, 0.45, 0.45)[0]]
                break
            first = trial
        scale = 0.45
    band = np.full((8 + 20 * len(lines), width, 3), 255, np.uint8)
    for i, line in enumerate(lines):
        _text(band, line, (6, 19 + 20 * i), scale, (0, 0, 0), outline=False)
    return band


def _legend(
    present: Sequence[tuple[int, str]],
    looking_for: Sequence[str],
    height: int,
    *,
    fixed_height: bool = False,
) -> np.ndarray:
    want = {" ".join(s.lower().split()) for s in looking_for}
    rows: list[tuple[str, tuple[int, int, int], str]] = [
        (name, color, "fixed") for name, color in FIXED_COLORS.items()
    ]
    rows += [(label, label_color(i), "want" if label in want else "") for i, label in present]
    width = 200
    per = 19
    if fixed_height:
        fit = max(1, (height - 12) // per)
        if len(rows) > fit:
            more = len(rows) - fit + 1
            rows = rows[: fit - 1] + [(f"+{more} more labels", (255, 255, 255), "more")]
    else:
        height = max(height, 12 + per * len(rows) + 16)
    out = np.full((height, width, 3), 255, np.uint8)
    for j, (name, color, kind) in enumerate(rows):
        y = 8 + j * per
        if kind != "more":
            cv2.rectangle(out, (8, y), (24, y + 14), color, -1)
            star = kind == "want"
            cv2.rectangle(
                out, (8, y), (24, y + 14), GOAL if star else (120, 120, 120), 2 if star else 1
            )
        else:
            star = False
        text, s = fit_text(name + (" *" if star else ""), width - 34, 0.42)
        _text(out, text, (30, y + 12), s, (160, 0, 0) if star else (0, 0, 0), outline=False)
    if any(k == "want" for _, _, k in rows) and (
        not fixed_height or 8 + per * len(rows) + 14 <= height
    ):
        _text(out, "* looked for", (8, 8 + per * len(rows) + 10), 0.38, (160, 0, 0), outline=False)
    return out


def pad_to(img: np.ndarray, height: int) -> np.ndarray:
    """Pad ``img`` with white rows at the bottom to ``height`` (or crop)."""
    if img.shape[0] >= height:
        return img[:height]
    pad = np.full((height - img.shape[0], img.shape[1], 3), 255, np.uint8)
    return np.concatenate([img, pad], axis=0)
