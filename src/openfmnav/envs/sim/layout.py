"""Room layout of a generated house: room kinds, a squarified treemap of the house rectangle,
doorways along a spanning tree of the room adjacency graph, and wall boxes with door openings.

Used by :func:`openfmnav.envs.sim.house.generate_house`; all randomness comes from its generator.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from openfmnav.envs.sim.scene import (
    DOOR_HEIGHT_M,
    WALL_HEIGHT_M,
    WALL_THICKNESS_M,
    Door,
    Room,
    Wall,
    round_m,
)

_ROOM_AREA_M2: dict[str, float] = {
    "living room": 36.0,
    "kitchen": 18.0,
    "dining room": 18.0,
    "bedroom": 18.0,
    "bathroom": 9.0,
    "office": 14.0,
    "hallway": 12.0,
    "laundry room": 8.5,
    "gym": 16.0,
}

_FLOORS: dict[str, tuple[str, ...]] = {
    "living room": ("brown", "beige"),
    "kitchen": ("gray", "white"),
    "dining room": ("brown", "beige"),
    "bedroom": ("beige", "blue", "pink"),
    "bathroom": ("white", "blue"),
    "office": ("gray", "brown"),
    "hallway": ("brown", "gray"),
    "laundry room": ("white", "gray"),
    "gym": ("black", "gray"),
}

_EXTRA_KINDS: tuple[tuple[str, float], ...] = (
    ("bedroom", 3.0),
    ("bathroom", 1.5),
    ("dining room", 1.5),
    ("office", 1.5),
    ("hallway", 1.0),
    ("laundry room", 1.0),
    ("gym", 0.7),
)


def room_kinds(rng: np.random.Generator, n: int) -> list[str]:
    kinds = ["living room", "kitchen", "bathroom", "bedroom"]
    limit = {
        "bedroom": 3,
        "bathroom": 2,
        "dining room": 1,
        "office": 1,
        "hallway": 1,
        "laundry room": 1,
        "gym": 1,
    }
    if n > 9:  # large houses: more bedrooms and bathrooms, hallways between the wings
        limit.update({"bedroom": 5, "bathroom": 3, "office": 2, "hallway": 3})
    while len(kinds) < n:
        names = [k for k, _ in _EXTRA_KINDS if kinds.count(k) < limit[k]]
        weights = np.array([w for k, w in _EXTRA_KINDS if k in names])
        kinds.append(names[int(rng.choice(len(names), p=weights / weights.sum()))])
    return kinds


@dataclass
class _Rect:
    x0: float
    y0: float
    x1: float
    y1: float

    @property
    def w(self) -> float:
        return self.x1 - self.x0

    @property
    def h(self) -> float:
        return self.y1 - self.y0


def _treemap(
    rect: _Rect,
    items: list[tuple[str, float]],
    rng: np.random.Generator,
    out: list[tuple[str, _Rect]],
) -> None:
    """Split ``rect`` among ``items`` (kind, area) along its longer side, recursively."""
    if len(items) == 1:
        out.append((items[0][0], rect))
        return
    total = sum(a for _, a in items)
    horizontal = rect.w >= rect.h
    # Choose the split point that keeps the two sides well shaped (a single room close to
    # square, a group of m rooms no longer than about m:1), in the items' random order.
    best_k, best_err = 1, math.inf
    acc = 0.0
    for k in range(1, len(items)):
        acc += items[k - 1][1]
        frac = acc / total
        err = 0.0
        for m, f in ((k, frac), (len(items) - k, 1.0 - frac)):
            a, b = (rect.w * f, rect.h) if horizontal else (rect.w, rect.h * f)
            ratio = abs(math.log(max(a, 1e-6) / max(b, 1e-6)))
            err += ratio if m == 1 else max(0.0, ratio - math.log(m))
        err += 0.05 * float(rng.random())
        if err < best_err:
            best_k, best_err = k, err
    left, right = items[:best_k], items[best_k:]
    frac = sum(a for _, a in left) / total
    if horizontal:
        xs = _snap(rect.x0 + frac * rect.w)
        _treemap(_Rect(rect.x0, rect.y0, xs, rect.y1), left, rng, out)
        _treemap(_Rect(xs, rect.y0, rect.x1, rect.y1), right, rng, out)
    else:
        ys = _snap(rect.y0 + frac * rect.h)
        _treemap(_Rect(rect.x0, rect.y0, rect.x1, ys), left, rng, out)
        _treemap(_Rect(rect.x0, ys, rect.x1, rect.y1), right, rng, out)


def _snap(v: float) -> float:
    """Snap to 5 cm so that walls fall on grid lines and JSON stays short."""
    return round(v / 0.05) * 0.05


def layout(
    rng: np.random.Generator, kinds: list[str]
) -> tuple[float, float, list[tuple[str, _Rect]]]:
    for _attempt in range(1000):
        areas = [(k, _ROOM_AREA_M2[k] * float(rng.uniform(0.85, 1.2))) for k in kinds]
        order = rng.permutation(len(areas))
        items = [areas[int(i)] for i in order]
        total = sum(a for _, a in items)
        aspect = float(rng.uniform(1.0, 1.6))
        width = _snap(math.sqrt(total * aspect))
        depth = _snap(total / width)
        out: list[tuple[str, _Rect]] = []
        _treemap(_Rect(0.0, 0.0, width, depth), items, rng, out)
        ok = True
        for kind, r in out:
            short, long_ = min(r.w, r.h), max(r.w, r.h)
            min_short = {"hallway": 1.6, "bathroom": 2.0, "laundry room": 2.0}.get(kind, 2.3)
            max_aspect = 4.5 if kind == "hallway" else 2.4
            if short < min_short or long_ / short > max_aspect:
                ok = False
                break
        if ok:
            return width, depth, out
    raise RuntimeError("could not lay out rooms")  # pragma: no cover - 1000 tries always suffice


def _shared_edges(rooms: list[Room]) -> list[tuple[int, int, str, float, float, float]]:
    """(room_a, room_b, axis, line, lo, hi) for every pair of rooms sharing a wall ≥ 1.7 m."""
    eps = 1e-6
    out = []
    for i, a in enumerate(rooms):
        for b in rooms[i + 1 :]:
            for line_a, line_b in ((a.x1_m, b.x0_m), (a.x0_m, b.x1_m)):
                if abs(line_a - line_b) < eps:
                    lo, hi = max(a.y0_m, b.y0_m), min(a.y1_m, b.y1_m)
                    if hi - lo >= 1.7:
                        out.append((a.room_id, b.room_id, "y", line_a, lo, hi))
            for line_a, line_b in ((a.y1_m, b.y0_m), (a.y0_m, b.y1_m)):
                if abs(line_a - line_b) < eps:
                    lo, hi = max(a.x0_m, b.x0_m), min(a.x1_m, b.x1_m)
                    if hi - lo >= 1.7:
                        out.append((a.room_id, b.room_id, "x", line_a, lo, hi))
    return out


_HUBS = ("living room", "hallway")
_AVOID = {
    frozenset(("bathroom", "kitchen")),
    frozenset(("bathroom", "dining room")),
    frozenset(("bathroom", "bathroom")),
    frozenset(("laundry room", "bedroom")),
}


def doors_for(rng: np.random.Generator, rooms: list[Room]) -> list[Door]:
    edges = _shared_edges(rooms)
    kind = {r.room_id: r.kind for r in rooms}
    weighted = []
    for e in edges:
        ka, kb = kind[e[0]], kind[e[1]]
        w = float(rng.random())
        if ka in _HUBS or kb in _HUBS:
            w -= 1.0
        if frozenset((ka, kb)) in _AVOID:
            w += 2.0
        if "bathroom" in (ka, kb) and not ({ka, kb} & {"hallway", "bedroom", "living room"}):
            w += 1.0
        weighted.append((w, e))
    weighted.sort(key=lambda t: t[0])
    parent = {r.room_id: r.room_id for r in rooms}

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    chosen = []
    rest = []
    for w, e in weighted:
        ra, rb = find(e[0]), find(e[1])
        if ra != rb:
            parent[ra] = rb
            chosen.append(e)
        else:
            rest.append((w, e))
    roots = {find(r.room_id) for r in rooms}
    if len(roots) != 1:
        return []
    # One extra door for a loop, between non-bathroom rooms, sometimes.
    loops = [e for w, e in rest if w < 0.5 and "bathroom" not in (kind[e[0]], kind[e[1]])]
    if loops and rng.random() < 0.5:
        chosen.append(loops[0])
    doors = []
    for a, b, axis, line, lo, hi in chosen:
        width = 0.9 if rng.random() < 0.6 else 1.0
        margin = 0.3 + width / 2
        c = _snap(float(rng.uniform(lo + margin, hi - margin)))
        if axis == "y":
            doors.append(Door(a, b, line, c, width, "y"))
        else:
            doors.append(Door(a, b, c, line, width, "x"))
    return doors


def walls_for(width: float, depth: float, rooms: list[Room], doors: list[Door]) -> list[Wall]:
    t = WALL_THICKNESS_M
    # Collect wall lines: axis "y" (x = const, running along y) and "x" (y = const).
    lines: dict[tuple[str, float], list[tuple[float, float]]] = {}
    for r in rooms:
        for x in (r.x0_m, r.x1_m):
            lines.setdefault(("y", round(x, 4)), []).append((r.y0_m, r.y1_m))
        for y in (r.y0_m, r.y1_m):
            lines.setdefault(("x", round(y, 4)), []).append((r.x0_m, r.x1_m))
    openings: dict[tuple[str, float], list[tuple[float, float]]] = {}
    for d in doors:
        if d.axis == "y":
            openings.setdefault(("y", round(d.x_m, 4)), []).append(
                (d.y_m - d.width_m / 2, d.y_m + d.width_m / 2)
            )
        else:
            openings.setdefault(("x", round(d.y_m, 4)), []).append(
                (d.x_m - d.width_m / 2, d.x_m + d.width_m / 2)
            )
    walls: list[Wall] = []
    for key in sorted(lines):
        axis, c = key
        spans = _union(lines[key])
        holes = sorted(openings.get(key, []))
        for lo, hi in spans:
            pieces = _subtract((lo - t / 2, hi + t / 2), holes)
            for a, b in pieces:
                if b - a < 1e-6:
                    continue
                if axis == "y":
                    walls.append(Wall(c - t / 2, a, c + t / 2, b))
                else:
                    walls.append(Wall(a, c - t / 2, b, c + t / 2))
        for a, b in holes:  # lintels above the doorways
            if axis == "y":
                walls.append(Wall(c - t / 2, a, c + t / 2, b, DOOR_HEIGHT_M, WALL_HEIGHT_M))
            else:
                walls.append(Wall(a, c - t / 2, b, c + t / 2, DOOR_HEIGHT_M, WALL_HEIGHT_M))
    return walls


def _union(spans: Iterable[tuple[float, float]]) -> list[tuple[float, float]]:
    out: list[list[float]] = []
    for lo, hi in sorted(spans):
        if out and lo <= out[-1][1] + 1e-6:
            out[-1][1] = max(out[-1][1], hi)
        else:
            out.append([lo, hi])
    return [(a, b) for a, b in out]


def _subtract(
    span: tuple[float, float], holes: list[tuple[float, float]]
) -> list[tuple[float, float]]:
    pieces = [span]
    for h0, h1 in holes:
        nxt = []
        for a, b in pieces:
            if h1 <= a or h0 >= b:
                nxt.append((a, b))
                continue
            if h0 > a:
                nxt.append((a, h0))
            if h1 < b:
                nxt.append((h1, b))
        pieces = nxt
    return pieces


def name_rooms(rng: np.random.Generator, rects: list[tuple[str, _Rect]]) -> list[Room]:
    counts: dict[str, int] = {}
    for kind, _ in rects:
        counts[kind] = counts.get(kind, 0) + 1
    seen: dict[str, int] = {}
    rooms: list[Room] = []
    for i, (kind, r) in enumerate(rects):
        floors = _FLOORS[kind]
        floor = floors[int(rng.integers(len(floors)))]
        name = kind
        if counts[kind] > 1:
            seen[kind] = seen.get(kind, 0) + 1
            name = f"{kind} {seen[kind]}"
        rooms.append(
            Room(i, kind, name, round_m(r.x0), round_m(r.y0), round_m(r.x1), round_m(r.y1), floor)
        )
    return rooms
