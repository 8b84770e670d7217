"""Procedural houses: typed rooms, walls with doorways, and furniture placed by room type.

:func:`generate_house` turns a seed into a :class:`House`: the same house for the same seed on
any machine (all randomness comes from one ``numpy.random.Generator`` seeded with it, and all
stored coordinates are rounded to millimetres).

Layout: the house is a rectangle ``[0, width_m] × [0, depth_m]`` (world frame: x right, y
forward, z up) split by a squarified treemap into 4–9 rooms whose areas follow their kind
(a living room is larger than a bathroom). Walls run along room boundaries; doorways connect
rooms along a spanning tree of the adjacency graph (plus sometimes one extra door), preferring
doors through the living room and hallway and avoiding doors from a bathroom into the kitchen or
dining room, so every room is reachable.

Furniture follows room-type recipes with commonsense co-occurrence (toilet, sink, bathtub, towel
in a bathroom; bed, nightstands, wardrobe in a bedroom; couch facing a TV with a coffee table in
a living room; a counter run with sink, stove, refrigerator in a kitchen; desk, chair, computer
in an office, ...). Every object has a ``color`` attribute; the generator prefers colours not
yet used by the same category, so "the red chair" has distractors of other colours.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import ndimage

from openfmnav.envs.sim import catalog
from openfmnav.envs.sim.catalog import SPECS
from openfmnav.types import ObjectLabel

#: Largest accepted house seed (seeds are 31-bit non-negative integers).
MAX_SEED = 2**31 - 1

WALL_THICKNESS_M = 0.1
WALL_HEIGHT_M = 2.6
DOOR_HEIGHT_M = 2.1
#: Clearance the generator keeps room interiors connected for (0.18 m radius + 0.08 m margin).
_CLEAR_RADIUS_M = 0.26
_CELL_M = 0.05

SCENE_FORMAT = "openfmnav-house-v1"


def check_seed(seed: object) -> int:
    """Return ``seed`` as an int if it is a valid house seed, else raise ``ValueError``.

    Raises
    ------
    ValueError
        If ``seed`` is not an integer in ``[0, MAX_SEED]``.
    """
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise ValueError(f"house seed must be an integer in [0, {MAX_SEED}], got {seed!r}")
    if not 0 <= int(seed) <= MAX_SEED:
        raise ValueError(f"house seed out of range [0, {MAX_SEED}]: {seed!r}")
    return int(seed)


# ----------------------------------------------------------------------------------------------
# Types


@dataclass(frozen=True)
class Room:
    """A rectangular room; ``x0_m..x1_m`` × ``y0_m..y1_m`` are its wall centre lines (metres)."""

    room_id: int
    kind: str
    name: str
    x0_m: float
    y0_m: float
    x1_m: float
    y1_m: float
    floor_color: str = "beige"

    @property
    def center_xy(self) -> tuple[float, float]:
        return ((self.x0_m + self.x1_m) / 2, (self.y0_m + self.y1_m) / 2)

    @property
    def area_m2(self) -> float:
        return (self.x1_m - self.x0_m) * (self.y1_m - self.y0_m)

    def interior(self, margin_m: float = WALL_THICKNESS_M / 2) -> tuple[float, float, float, float]:
        """(x0, y0, x1, y1) of the floor inside the walls, shrunk by ``margin_m``."""
        return (
            self.x0_m + margin_m,
            self.y0_m + margin_m,
            self.x1_m - margin_m,
            self.y1_m - margin_m,
        )

    def contains(self, x_m: float, y_m: float) -> bool:
        return self.x0_m <= x_m <= self.x1_m and self.y0_m <= y_m <= self.y1_m


@dataclass(frozen=True)
class Wall:
    """An axis-aligned wall box: footprint ``x0..x1`` × ``y0..y1``, from ``z0_m`` to ``z1_m``."""

    x0_m: float
    y0_m: float
    x1_m: float
    y1_m: float
    z0_m: float = 0.0
    z1_m: float = WALL_HEIGHT_M


@dataclass(frozen=True)
class Door:
    """A doorway (an opening, no door leaf) between two rooms.

    ``axis`` is the direction the wall runs: ``"x"`` (a wall of constant y) or ``"y"``.
    """

    room_a: int
    room_b: int
    x_m: float
    y_m: float
    width_m: float
    axis: str


@dataclass(frozen=True)
class SceneObject:
    """One object instance in a house.

    Attributes
    ----------
    instance_id : int
        Unique, ≥ 0 (the id that appears in segmentation frames).
    category : str
        A catalog category.
    attributes : Mapping[str, str]
        At least ``{"color": ...}``.
    room_id : int
        Room it stands in.
    x_m, y_m : float
        Centre of the footprint, world frame.
    yaw_rad : float
        Direction its front faces, counter-clockwise from +x.
    size_m : tuple of float
        (width, depth, height).
    base_z_m : float
        Height of its base above the floor (0 on the floor; support top for objects on others;
        mount height for wall-mounted ones).
    accent : str
        Colour of its ``"accent"`` parts.
    support_id : int or None
        Instance it stands on, if any.
    """

    instance_id: int
    category: str
    attributes: Mapping[str, str]
    room_id: int
    x_m: float
    y_m: float
    yaw_rad: float
    size_m: tuple[float, float, float]
    base_z_m: float = 0.0
    accent: str = "wood"
    support_id: int | None = None

    def __hash__(self) -> int:  # ``attributes`` is a dict: hash the identity fields
        return hash((self.instance_id, self.category, self.x_m, self.y_m))

    @property
    def label(self) -> ObjectLabel:
        return ObjectLabel(self.category, dict(self.attributes))

    @property
    def color(self) -> str:
        return str(self.attributes.get("color", ""))

    @property
    def obstacle(self) -> bool:
        """Whether it blocks the agent on the floor."""
        return SPECS[self.category].obstacle and self.support_id is None

    @property
    def half_extents_xy(self) -> tuple[float, float]:
        """Half-sizes (along its width, along its depth) of the footprint."""
        return (self.size_m[0] / 2, self.size_m[1] / 2)

    def footprint_corners(self) -> np.ndarray:
        """(4, 2) float64 corners of the footprint in world metres, counter-clockwise."""
        hx, hy = self.half_extents_xy
        local = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
        c, s = math.cos(self.yaw_rad - math.pi / 2), math.sin(self.yaw_rad - math.pi / 2)
        rot = np.array([[c, -s], [s, c]])
        return local @ rot.T + np.array([self.x_m, self.y_m])


@dataclass(frozen=True, eq=False)
class House:
    """A generated house: rooms, walls, doorways and objects (see :func:`generate_house`)."""

    seed: int
    width_m: float
    depth_m: float
    rooms: tuple[Room, ...]
    walls: tuple[Wall, ...]
    doors: tuple[Door, ...]
    objects: tuple[SceneObject, ...]
    wall_color: str = "white"
    wall_height_m: float = WALL_HEIGHT_M

    @property
    def scene_id(self) -> str:
        return scene_id_for_seed(self.seed)

    @property
    def labels(self) -> dict[int, ObjectLabel]:
        """Instance id → label of every object."""
        return {o.instance_id: o.label for o in self.objects}

    def object(self, instance_id: int) -> SceneObject:
        """The object with ``instance_id``; ``ValueError`` naming it if there is none."""
        for o in self.objects:
            if o.instance_id == instance_id:
                return o
        raise ValueError(f"house {self.scene_id} has no object with instance id {instance_id!r}")

    def objects_of(self, category: str) -> list[SceneObject]:
        """All objects of ``category`` (which must be a catalog category)."""
        catalog.check_category(category)
        return [o for o in self.objects if o.category == category]

    def room(self, room_id: int) -> Room:
        for r in self.rooms:
            if r.room_id == room_id:
                return r
        raise ValueError(f"house {self.scene_id} has no room {room_id!r}")

    def room_at(self, x_m: float, y_m: float) -> Room | None:
        """The room containing the point, or None outside the house."""
        for r in self.rooms:
            if r.contains(x_m, y_m):
                return r
        return None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready record (floats rounded to millimetres)."""
        return {
            "format": SCENE_FORMAT,
            "scene_id": self.scene_id,
            "seed": self.seed,
            "width_m": _r(self.width_m),
            "depth_m": _r(self.depth_m),
            "wall_color": self.wall_color,
            "wall_height_m": _r(self.wall_height_m),
            "rooms": [
                {
                    "room_id": r.room_id,
                    "kind": r.kind,
                    "name": r.name,
                    "rect_m": [_r(r.x0_m), _r(r.y0_m), _r(r.x1_m), _r(r.y1_m)],
                    "floor_color": r.floor_color,
                }
                for r in self.rooms
            ],
            "walls": [
                [_r(w.x0_m), _r(w.y0_m), _r(w.x1_m), _r(w.y1_m), _r(w.z0_m), _r(w.z1_m)]
                for w in self.walls
            ],
            "doors": [
                {
                    "rooms": [d.room_a, d.room_b],
                    "xy_m": [_r(d.x_m), _r(d.y_m)],
                    "width_m": _r(d.width_m),
                    "axis": d.axis,
                }
                for d in self.doors
            ],
            "objects": [
                {
                    "instance_id": o.instance_id,
                    "category": o.category,
                    "attributes": dict(sorted(o.attributes.items())),
                    "room_id": o.room_id,
                    "xy_m": [_r(o.x_m), _r(o.y_m)],
                    "yaw_rad": round(o.yaw_rad, 6),
                    "size_m": [_r(v) for v in o.size_m],
                    "base_z_m": _r(o.base_z_m),
                    "accent": o.accent,
                    "support_id": o.support_id,
                }
                for o in self.objects
            ],
        }

    def to_json(self) -> str:
        """Canonical JSON text (sorted keys, 1-space indent, trailing newline)."""
        return json.dumps(self.to_dict(), sort_keys=True, indent=1) + "\n"

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> House:
        """Rebuild a house from :meth:`to_dict` output."""
        if not isinstance(data, Mapping) or data.get("format") != SCENE_FORMAT:
            raise ValueError(f"not an {SCENE_FORMAT} record: format={_get(data, 'format')!r}")
        try:
            rooms = tuple(
                Room(
                    int(r["room_id"]),
                    str(r["kind"]),
                    str(r["name"]),
                    float(r["rect_m"][0]),
                    float(r["rect_m"][1]),
                    float(r["rect_m"][2]),
                    float(r["rect_m"][3]),
                    floor_color=str(r["floor_color"]),
                )
                for r in data["rooms"]
            )
            walls = tuple(Wall(*map(float, w)) for w in data["walls"])
            doors = tuple(
                Door(
                    int(d["rooms"][0]),
                    int(d["rooms"][1]),
                    float(d["xy_m"][0]),
                    float(d["xy_m"][1]),
                    float(d["width_m"]),
                    str(d["axis"]),
                )
                for d in data["doors"]
            )
            objects = tuple(
                SceneObject(
                    instance_id=int(o["instance_id"]),
                    category=catalog.check_category(o["category"]),
                    attributes={str(k): str(v) for k, v in o["attributes"].items()},
                    room_id=int(o["room_id"]),
                    x_m=float(o["xy_m"][0]),
                    y_m=float(o["xy_m"][1]),
                    yaw_rad=float(o["yaw_rad"]),
                    size_m=tuple(float(v) for v in o["size_m"]),  # type: ignore[arg-type]
                    base_z_m=float(o["base_z_m"]),
                    accent=str(o["accent"]),
                    support_id=None if o["support_id"] is None else int(o["support_id"]),
                )
                for o in data["objects"]
            )
            return cls(
                seed=check_seed(data["seed"]),
                width_m=float(data["width_m"]),
                depth_m=float(data["depth_m"]),
                rooms=rooms,
                walls=walls,
                doors=doors,
                objects=objects,
                wall_color=str(data["wall_color"]),
                wall_height_m=float(data["wall_height_m"]),
            )
        except (KeyError, TypeError, IndexError) as exc:
            raise ValueError(f"malformed house record: missing or bad field {exc}") from exc


def scene_id_for_seed(seed: int) -> str:
    """Scene id of the house generated from ``seed``: ``"house-00007"``."""
    return f"house-{int(seed):05d}"


def _r(v: float) -> float:
    return round(float(v), 3) + 0.0  # + 0.0 turns -0.0 into 0.0


def _get(data: Any, key: str) -> Any:
    return data.get(key) if isinstance(data, Mapping) else type(data).__name__


# ----------------------------------------------------------------------------------------------
# Layout

_ROOM_AREA_M2: dict[str, float] = {
    "living room": 30.0,
    "kitchen": 15.0,
    "dining room": 15.0,
    "bedroom": 15.0,
    "bathroom": 8.0,
    "office": 12.0,
    "hallway": 10.0,
    "laundry room": 7.5,
    "gym": 14.0,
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


def _room_kinds(rng: np.random.Generator, n: int) -> list[str]:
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


def _layout(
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


def _doors(rng: np.random.Generator, rooms: list[Room]) -> list[Door]:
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


def _walls(width: float, depth: float, rooms: list[Room], doors: list[Door]) -> list[Wall]:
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


# ----------------------------------------------------------------------------------------------
# Furniture placement


@dataclass
class _Placed:
    category: str
    color: str
    accent: str
    x: float
    y: float
    yaw: float
    size: tuple[float, float, float]
    base_z: float = 0.0
    support: int | None = None  # index into the room's placed list


class _RoomPlanner:
    """Places objects in one room, keeping doorways clear and the floor connected."""

    def __init__(
        self,
        house_rng: np.random.Generator,
        room: Room,
        doors: list[Door],
        used_colors: dict[str, list[str]],
    ) -> None:
        self.rng = house_rng
        self.room = room
        self.used_colors = used_colors
        self.placed: list[_Placed] = []
        x0, y0, x1, y1 = room.interior()
        self.ix0, self.iy0, self.ix1, self.iy1 = x0, y0, x1, y1
        # Door keep-out zones (inside this room) and wall intervals blocked by doors.
        self.keepout: list[tuple[float, float, float, float]] = []
        self.door_points: list[tuple[float, float]] = []
        self.blocked: dict[str, list[tuple[float, float]]] = {"S": [], "N": [], "W": [], "E": []}
        for d in doors:
            if room.room_id not in (d.room_a, d.room_b):
                continue
            half = d.width_m / 2 + 0.15
            if d.axis == "y":  # wall at x = const
                side = "W" if abs(d.x_m - room.x0_m) < 1e-6 else "E"
                sgn = 1.0 if side == "W" else -1.0
                xa, xb = sorted((d.x_m, d.x_m + sgn * 1.1))
                self.keepout.append((xa, d.y_m - half, xb, d.y_m + half))
                self.door_points.append((d.x_m + sgn * 0.45, d.y_m))
                self.blocked[side].append((d.y_m - half, d.y_m + half))
            else:
                side = "S" if abs(d.y_m - room.y0_m) < 1e-6 else "N"
                sgn = 1.0 if side == "S" else -1.0
                ya, yb = sorted((d.y_m, d.y_m + sgn * 1.1))
                self.keepout.append((d.x_m - half, ya, d.x_m + half, yb))
                self.door_points.append((d.x_m, d.y_m + sgn * 0.45))
                self.blocked[side].append((d.x_m - half, d.x_m + half))
        self._grid_shape = (
            max(1, int(math.ceil((self.iy1 - self.iy0) / _CELL_M))),
            max(1, int(math.ceil((self.ix1 - self.ix0) / _CELL_M))),
        )

    # -- colours ---------------------------------------------------------------------------

    def pick_color(self, category: str, prefer: str | None = None) -> str:
        allowed = SPECS[category].colors
        if prefer is not None and prefer in allowed:
            return prefer
        used = self.used_colors.setdefault(category, [])
        fresh = [c for c in allowed if c not in used]
        pool = fresh or list(allowed)
        c = pool[int(self.rng.integers(len(pool)))]
        return c

    def pick_accent(self, category: str) -> str:
        acc = SPECS[category].accent
        return acc[int(self.rng.integers(len(acc)))]

    def _commit_color(self, category: str, color: str) -> None:
        used = self.used_colors.setdefault(category, [])
        if color not in used:
            used.append(color)

    # -- geometry --------------------------------------------------------------------------

    @staticmethod
    def _aabb(p: _Placed, grow: float = 0.0) -> tuple[float, float, float, float]:
        w, d = p.size[0], p.size[1]
        # Yaws are multiples of 90 degrees: width runs along x when facing ±y.
        if abs(math.sin(p.yaw)) > 0.5:
            hx, hy = w / 2, d / 2
        else:
            hx, hy = d / 2, w / 2
        return (p.x - hx - grow, p.y - hy - grow, p.x + hx + grow, p.y + hy + grow)

    @staticmethod
    def _overlap(
        a: tuple[float, float, float, float], b: tuple[float, float, float, float]
    ) -> bool:
        return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]

    def _fits(self, p: _Placed) -> bool:
        spec = SPECS[p.category]
        box = self._aabb(p)
        eps = 1e-6
        if (
            box[0] < self.ix0 - eps
            or box[1] < self.iy0 - eps
            or box[2] > self.ix1 + eps
            or box[3] > self.iy1 + eps
        ):
            return False
        if spec.placement == "floor":
            return all(not self._overlap(box, k) for k in self.keepout) and all(
                SPECS[q.category].placement != "floor" or not self._overlap(box, self._aabb(q))
                for q in self.placed
            )
        if spec.placement == "wall_mounted":
            top = p.base_z
            for q in self.placed:
                qs = SPECS[q.category]
                if qs.placement == "floor":
                    continue
                q_top = q.base_z + q.size[2]
                q_bottom = q.base_z
                if self._overlap(box, self._aabb(q, 0.05)) and (
                    (qs.placement == "wall_mounted") or q_top > top - 0.05 or q_bottom > top
                ):
                    return False
            return True
        if any(self._overlap(box, k) for k in self.keepout):
            return False
        for q in self.placed:
            qs = SPECS[q.category]
            if qs.placement in ("floor", "wall_mounted") or q.support is not None:
                continue
            if self._overlap(box, self._aabb(q, 0.03)):
                return False
        return True

    def _connected(self, extra: _Placed) -> bool:
        """Whether the room floor stays one connected piece reaching every doorway, with every
        object on the floor still approachable from it (within about 0.8 m)."""
        rows, cols = self._grid_shape
        occ = np.zeros((rows, cols), dtype=bool)
        boxes = []
        for q in [*self.placed, extra]:
            qs = SPECS[q.category]
            if not qs.obstacle or q.support is not None:
                continue
            x0, y0, x1, y1 = self._aabb(q)
            c0 = max(0, int(math.floor((x0 - self.ix0) / _CELL_M)))
            c1 = min(cols, int(math.ceil((x1 - self.ix0) / _CELL_M)))
            r0 = max(0, int(math.floor((y0 - self.iy0) / _CELL_M)))
            r1 = min(rows, int(math.ceil((y1 - self.iy0) / _CELL_M)))
            occ[r0:r1, c0:c1] = True
            boxes.append((r0, r1, c0, c1))
        padded = np.pad(occ, 1, constant_values=True)
        dist = ndimage.distance_transform_edt(~padded)[1:-1, 1:-1] * _CELL_M
        free = dist > _CLEAR_RADIUS_M
        labels, n = ndimage.label(free)
        if n == 0:
            return False
        sizes = np.bincount(labels.ravel())[1:]
        main = int(np.argmax(sizes)) + 1
        if sizes.sum() - sizes[main - 1] > 0.08 * sizes.sum():
            return False
        k = int(0.8 / _CELL_M)
        main_mask = labels == main
        for r0, r1, c0, c1 in boxes:
            if not main_mask[max(0, r0 - k) : r1 + k, max(0, c0 - k) : c1 + k].any():
                return False
        for px, py in self.door_points:
            c = int(np.clip((px - self.ix0) / _CELL_M, 0, cols - 1))
            r = int(np.clip((py - self.iy0) / _CELL_M, 0, rows - 1))
            window = labels[max(0, r - 3) : r + 4, max(0, c - 3) : c + 4]
            if not np.any(window == main):
                return False
        return True

    def _accept(self, p: _Placed) -> int | None:
        if not self._fits(p):
            return None
        spec = SPECS[p.category]
        blocks = spec.obstacle and p.support is None
        if blocks and spec.placement not in ("wall_mounted", "floor") and not self._connected(p):
            return None
        self.placed.append(p)
        self._commit_color(p.category, p.color)
        return len(self.placed) - 1

    # -- placement primitives --------------------------------------------------------------

    def _scaled(self, category: str) -> tuple[float, float, float]:
        w, d, h = SPECS[category].size
        s = float(self.rng.uniform(0.95, 1.06))
        return (_r(w * s), _r(d * s), _r(h * float(self.rng.uniform(0.97, 1.03))))

    def _side_frame(self, side: str) -> tuple[float, float, float, float, float]:
        """For a wall side: (lo, hi) along the wall, the wall line, inward sign, facing yaw."""
        if side == "S":
            return self.ix0, self.ix1, self.iy0, 1.0, math.pi / 2
        if side == "N":
            return self.ix0, self.ix1, self.iy1, -1.0, -math.pi / 2
        if side == "W":
            return self.iy0, self.iy1, self.ix0, 1.0, 0.0
        return self.iy0, self.iy1, self.ix1, -1.0, math.pi

    def _at_wall(
        self,
        category: str,
        side: str,
        t: float,
        size: tuple[float, float, float],
        color: str,
        accent: str,
        offset: float = 0.0,
        base_z: float = 0.0,
    ) -> _Placed:
        lo, hi, line, sgn, yaw = self._side_frame(side)
        w, d = size[0], size[1]
        along = lo + w / 2 + t * max(0.0, (hi - lo) - w)
        out = line + sgn * (d / 2 + 0.01 + offset)
        if side in ("S", "N"):
            return _Placed(category, color, accent, along, out, yaw, size, base_z)
        return _Placed(category, color, accent, out, along, yaw, size, base_z)

    def wall(
        self,
        category: str,
        *,
        sides: str = "SNWE",
        color: str | None = None,
        tries: int = 24,
        t: float | None = None,
        offset: float = 0.0,
    ) -> int | None:
        """Place ``category`` with its back against one of ``sides``; index or None."""
        size = self._scaled(category)
        col = self.pick_color(category, color)
        acc = self.pick_accent(category)
        spec = SPECS[category]
        for _ in range(tries):
            side = sides[int(self.rng.integers(len(sides)))]
            tt = float(self.rng.random()) if t is None else t
            base = spec.mount_z if spec.placement == "wall_mounted" else 0.0
            p = self._at_wall(category, side, tt, size, col, acc, offset, base)
            if spec.placement == "wall_mounted":
                lo, hi = self._wall_span(side, p)
                if any(lo < b and a < hi for a, b in self.blocked[side]):
                    continue
            idx = self._accept(p)
            if idx is not None:
                return idx
        return None

    def _wall_span(self, side: str, p: _Placed) -> tuple[float, float]:
        if side in ("S", "N"):
            return p.x - p.size[0] / 2, p.x + p.size[0] / 2
        return p.y - p.size[0] / 2, p.y + p.size[0] / 2

    def corner(self, category: str, color: str | None = None) -> int | None:
        """Place ``category`` in a free corner."""
        return self._corner(category, color)

    def _corner(self, category: str, color: str | None) -> int | None:
        size = self._scaled(category)
        col = self.pick_color(category, color)
        acc = self.pick_accent(category)
        order = self.rng.permutation(8)
        combos = [(s, t) for s in "SNWE" for t in (0.0, 1.0)]
        for i in order:
            side, t = combos[int(i)]
            p = self._at_wall(category, side, t, size, col, acc, 0.02)
            idx = self._accept(p)
            if idx is not None:
                return idx
        return None

    def near(
        self,
        category: str,
        anchor: int,
        where: str,
        *,
        color: str | None = None,
        gap: float = 0.05,
        yaw: float | None = None,
        dist: float = 0.0,
    ) -> int | None:
        """Place ``category`` next to placed object ``anchor``.

        ``where``: ``"left"``/``"right"`` (beside it, same facing, backs aligned), ``"front"``
        (in front, facing it, ``dist`` metres away), ``"behind_wall"`` is not supported.
        """
        a = self.placed[anchor]
        size = self._scaled(category)
        col = self.pick_color(category, color)
        acc = self.pick_accent(category)
        fx, fy = math.cos(a.yaw), math.sin(a.yaw)  # anchor's front
        rx, ry = fy, -fx  # anchor's right (local +x)
        if where in ("left", "right"):
            sgn = 1.0 if where == "right" else -1.0
            off = a.size[0] / 2 + gap + size[0] / 2
            back = -a.size[1] / 2 + size[1] / 2
            x = a.x + sgn * off * rx + back * fx
            y = a.y + sgn * off * ry + back * fy
            p = _Placed(category, col, acc, x, y, a.yaw if yaw is None else yaw, size)
        elif where == "front":
            off = a.size[1] / 2 + dist + size[1] / 2
            x, y = a.x + off * fx, a.y + off * fy
            p = _Placed(category, col, acc, x, y, a.yaw + math.pi if yaw is None else yaw, size)
        else:  # pragma: no cover - programming error
            raise ValueError(f"unknown placement {where!r}")
        return self._accept(p)

    def on(
        self, category: str, support: int, *, color: str | None = None, along: float | None = None
    ) -> int | None:
        """Place ``category`` on top of placed object ``support``."""
        s = self.placed[support]
        size = self._scaled(category)
        if size[0] > s.size[0] or size[1] > s.size[1] + 0.05:
            return None
        col = self.pick_color(category, color)
        acc = self.pick_accent(category)
        room = (s.size[0] - size[0]) / 2
        u = float(self.rng.uniform(-room, room)) if along is None else along * room
        rx, ry = math.sin(s.yaw), -math.cos(s.yaw)
        bx, by = math.cos(s.yaw), math.sin(s.yaw)
        back = -(s.size[1] - size[1]) / 2 + 0.02
        if SPECS[category].placement != "on":
            back = 0.0
        x = s.x + u * rx + back * bx
        y = s.y + u * ry + back * by
        for q in self.placed:
            if q.support == support and self._overlap(
                self._aabb(_Placed(category, col, acc, x, y, s.yaw, size)), self._aabb(q)
            ):
                return None
        p = _Placed(category, col, acc, x, y, s.yaw, size, s.base_z + s.size[2], support)
        self.placed.append(p)
        self._commit_color(category, col)
        return len(self.placed) - 1

    def center(
        self,
        category: str,
        *,
        color: str | None = None,
        jitter: float = 0.3,
        yaw: float | None = None,
    ) -> int | None:
        size = self._scaled(category)
        col = self.pick_color(category, color)
        acc = self.pick_accent(category)
        cx = (self.ix0 + self.ix1) / 2
        cy = (self.iy0 + self.iy1) / 2
        if yaw is None:
            yaw = math.pi / 2 if (self.ix1 - self.ix0) >= (self.iy1 - self.iy0) else 0.0
        for _ in range(10):
            x = cx + float(self.rng.uniform(-jitter, jitter))
            y = cy + float(self.rng.uniform(-jitter, jitter))
            idx = self._accept(_Placed(category, col, acc, x, y, yaw, size))
            if idx is not None:
                return idx
        return None

    def maybe(self, p: float) -> bool:
        return bool(self.rng.random() < p)


# ---- room recipes ------------------------------------------------------------------------------


def _recipe_living(rp: _RoomPlanner) -> None:
    couch = rp.wall("couch")
    if couch is not None:
        c = rp.placed[couch]
        # TV stand on the opposite wall, facing the couch.
        side = _opposite_side(c.yaw)
        stand = rp.wall("tv stand", sides=side, t=_fraction_along(rp, c, side))
        if stand is None:
            stand = rp.wall("tv stand", sides=side)
        if stand is None:
            stand = rp.wall("tv stand", tries=40)
        if stand is not None:
            rp.on("tv", stand, along=0.0)
            if rp.maybe(0.3):
                rp.on("vase", stand, along=0.9)
        table = rp.near("coffee table", couch, "front", dist=0.45, yaw=c.yaw)
        if rp.maybe(0.6):
            rp.near("rug", couch, "front", dist=0.15, yaw=c.yaw)
        if table is not None and rp.maybe(0.25):
            rp.on("vase", table)
        if rp.maybe(0.5):
            rp.near("lamp", couch, str(rp.rng.choice(["left", "right"])))
        if rp.maybe(0.6):
            rp.wall("painting")
    else:
        stand = rp.wall("tv stand", tries=40)
        if stand is not None:
            rp.on("tv", stand, along=0.0)
    if rp.maybe(0.6):
        rp.corner("armchair")
    if rp.maybe(0.3):
        rp.corner("chair")
    if rp.maybe(0.85):
        rp.corner("plant")
    if rp.maybe(0.4):
        rp.corner("plant")
    if rp.maybe(0.45):
        rp.wall("bookshelf")
    if rp.maybe(0.3):
        rp.wall("fireplace")
    if rp.maybe(0.25):
        rp.wall("piano")
    if rp.maybe(0.2):
        rp.wall("aquarium")
    if rp.maybe(0.15):
        rp.corner("guitar")
    if rp.maybe(0.15):
        rp.wall("stairs")
    if rp.maybe(0.4):
        rp.wall("clock")
    if rp.maybe(0.3):
        rp.corner("lamp")


def _recipe_kitchen(rp: _RoomPlanner, has_dining: bool) -> None:
    # A counter run along one wall: refrigerator, counters, sink, stove, dishwasher.
    sides = list("SNWE")
    rp.rng.shuffle(sides)
    run_side = max(sides, key=lambda s: _side_length(rp, s))
    fridge = rp.wall("refrigerator", sides=run_side, t=0.0)
    if fridge is None:
        fridge = rp.wall("refrigerator", sides=run_side, t=1.0)
    anchor = fridge
    chain = ["counter", "sink", "counter", "stove", "counter"]
    if rp.maybe(0.6):
        chain.insert(2, "dishwasher")
    last_counter = None
    counters: list[int] = []
    # One kitchen, one counter colour (and one sink colour for the run).
    counter_color = rp.pick_color("counter")
    for cat in chain:
        col = counter_color if cat == "counter" else None
        if anchor is None:
            anchor = rp.wall(cat, sides=run_side, t=0.0, color=col)
            got = anchor
        else:
            got = rp.near(cat, anchor, "right", color=col)
            if got is None:
                others = "".join(s for s in "SNWE" if s != run_side)
                got = rp.wall(cat, sides=others, color=col)
        if got is not None:
            anchor = got
            if cat == "counter":
                counters.append(got)
                last_counter = got
    if counters and rp.maybe(0.85):
        rp.on("microwave", counters[0])
    if counters and rp.maybe(0.4):
        rp.on("toaster", counters[-1])
    if last_counter is not None and rp.maybe(0.2):
        rp.on("oven", last_counter)
    if fridge is None:
        rp.wall("refrigerator")
    if rp.maybe(0.8):
        rp.corner("trashcan")
    if rp.room.area_m2 > 14 and rp.maybe(0.4):
        rp.center("kitchen island")
    elif not has_dining and rp.maybe(0.7):
        table = rp.center("dining table", jitter=0.4)
        if table is not None:
            _chairs_around(rp, table, 2)
    if rp.maybe(0.3):
        rp.corner("plant")
    if rp.maybe(0.3):
        rp.wall("clock")


def _chairs_around(rp: _RoomPlanner, table: int, n: int) -> None:
    t = rp.placed[table]
    color = rp.pick_color("chair")
    fx, fy = math.cos(t.yaw), math.sin(t.yaw)
    rx, ry = fy, -fx
    spots = []
    for sgn in (1.0, -1.0):
        for u in (-0.4, 0.4) if t.size[0] > 1.4 else (0.0,):
            # Chairs along the long sides, facing the table.
            off = t.size[1] / 2 + 0.28
            spots.append(
                (
                    t.x + u * rx + sgn * off * fx,
                    t.y + u * ry + sgn * off * fy,
                    t.yaw + (math.pi if sgn > 0 else 0.0),
                )
            )
    for sgn in (1.0, -1.0):
        off = t.size[0] / 2 + 0.28
        spots.append(
            (
                t.x + sgn * off * rx,
                t.y + sgn * off * ry,
                t.yaw + (math.pi / 2 if sgn > 0 else -math.pi / 2) + math.pi,
            )
        )
    placed = 0
    for x, y, yaw in spots:
        if placed >= n:
            break
        size = rp._scaled("chair")
        p = _Placed("chair", color, rp.pick_accent("chair"), x, y, _wrap(yaw), size)
        if rp._accept(p) is not None:
            placed += 1


def _recipe_dining(rp: _RoomPlanner) -> None:
    table = rp.center("dining table", jitter=0.2)
    if table is not None:
        _chairs_around(rp, table, 6 if rp.room.area_m2 > 12 else 4)
        if rp.maybe(0.5):
            rp.on("vase", table, along=0.0)
    if rp.maybe(0.6):
        rp.wall("cabinet")
    if rp.maybe(0.6):
        rp.corner("plant")
    if rp.maybe(0.7):
        rp.wall("painting")
    if rp.maybe(0.3):
        rp.wall("clock")
    if rp.maybe(0.2):
        rp.wall("piano")
    if rp.maybe(0.15):
        rp.wall("aquarium")


def _recipe_bedroom(rp: _RoomPlanner, first: bool) -> None:
    bed = rp.wall("bed", t=0.5)
    if bed is None:
        bed = rp.wall("bed")
    if bed is not None:
        for where in ("left", "right"):
            if rp.maybe(0.8):
                ns = rp.near("nightstand", bed, where)
                if ns is not None and rp.maybe(0.6):
                    _lamp_on(rp, ns)
        if rp.maybe(0.45):
            b = rp.placed[bed]
            rp.wall("painting", sides=_opposite_side(_opposite_yaw(b.yaw)), t=0.5)
        if rp.maybe(0.3):
            rp.near("rug", bed, "front", dist=-0.9, yaw=rp.placed[bed].yaw)
    if rp.maybe(0.8):
        rp.wall("wardrobe")
    if rp.maybe(0.5):
        dresser = rp.wall("dresser")
        if dresser is not None:
            if rp.maybe(0.5):
                d = rp.placed[dresser]
                _mirror_above(rp, d)
            elif rp.maybe(0.4):
                rp.on("tv", dresser, along=0.0)
    if rp.maybe(0.3):
        rp.corner("plant")
    if rp.maybe(0.25):
        desk = rp.wall("desk")
        if desk is not None:
            rp.near("chair", desk, "front", dist=-0.25)
    elif rp.maybe(0.3):
        rp.corner("chair")
    if not first and rp.maybe(0.15):
        rp.wall("crib")
    if rp.maybe(0.2):
        rp.corner("laundry basket")
    if rp.maybe(0.15):
        rp.corner("guitar")
    if rp.maybe(0.2):
        rp.wall("clock")


def _lamp_on(rp: _RoomPlanner, support: int) -> None:
    # A small table lamp (the "lamp" category scaled down) on a nightstand.
    s = rp.placed[support]
    size = (0.3, 0.3, 0.55)
    col = rp.pick_color("lamp")
    p = _Placed("lamp", col, "darkmetal", s.x, s.y, s.yaw, size, s.base_z + s.size[2], support)
    rp.placed.append(p)
    rp._commit_color("lamp", col)


def _mirror_above(rp: _RoomPlanner, d: _Placed) -> None:
    size = rp._scaled("mirror")
    fx, fy = math.cos(d.yaw), math.sin(d.yaw)
    back = d.size[1] / 2 - 0.02
    x, y = d.x - back * fx, d.y - back * fy
    p = _Placed(
        "mirror",
        rp.pick_color("mirror"),
        "black",
        x,
        y,
        d.yaw,
        size,
        max(SPECS["mirror"].mount_z, d.base_z + d.size[2] + 0.15),
    )
    rp._accept(p)


def _recipe_bathroom(rp: _RoomPlanner) -> None:
    tub = None
    if rp.maybe(0.65):
        tub = rp.wall("bathtub", t=float(rp.rng.choice([0.0, 1.0])))
    if tub is None or (rp.room.area_m2 > 7.5 and rp.maybe(0.3)):
        rp.corner("shower")
    sink = rp.wall("sink")
    if sink is not None and rp.maybe(0.8):
        _mirror_above(rp, rp.placed[sink])
    if rp.wall("toilet") is None:
        rp.wall("toilet", tries=60)
    towel_color = None
    for _ in range(1 if rp.maybe(0.6) else 2):
        got = rp.wall("towel", color=towel_color)
        if got is not None:
            towel_color = rp.placed[got].color
    if rp.maybe(0.7):
        rp.corner("trashcan")
    if rp.maybe(0.2):
        rp.corner("plant")
    if rp.maybe(0.2):
        rp.corner("laundry basket")
    if rp.maybe(0.15):
        rp.wall("cabinet")


def _recipe_office(rp: _RoomPlanner) -> None:
    desk = rp.wall("desk")
    if desk is not None:
        if rp.maybe(0.9):
            rp.on("computer", desk, along=0.0)
        rp.near("chair", desk, "front", dist=-0.25)
        if rp.maybe(0.25):
            rp.on("globe", desk, along=0.9)
    if rp.maybe(0.75):
        rp.wall("bookshelf")
    if rp.maybe(0.5):
        fc = rp.wall("filing cabinet")
        if fc is not None and rp.maybe(0.5):
            rp.on("printer", fc)
    if rp.maybe(0.5):
        rp.corner("plant")
    if rp.maybe(0.4):
        rp.corner("lamp")
    if rp.maybe(0.4):
        rp.wall("painting")
    if rp.maybe(0.6):
        rp.corner("trashcan")
    if rp.maybe(0.3):
        rp.wall("clock")
    if rp.maybe(0.2):
        rp.wall("couch")
    if rp.maybe(0.15):
        rp.corner("guitar")


def _recipe_hallway(rp: _RoomPlanner) -> None:
    if rp.maybe(0.6):
        rp.wall("shoe rack")
    if rp.maybe(0.6):
        rp.corner("coat rack")
    if rp.maybe(0.4):
        rp.wall("bench")
    if rp.maybe(0.6):
        rp.wall("painting")
    if rp.maybe(0.4):
        rp.corner("plant")
    if rp.maybe(0.4):
        rp.wall("stairs")
    if rp.maybe(0.3):
        rp.wall("mirror")
    if rp.maybe(0.3):
        rp.wall("clock")
    if rp.maybe(0.3):
        rp.center("rug", jitter=0.1)


def _recipe_laundry(rp: _RoomPlanner) -> None:
    wm = rp.wall("washing machine")
    if wm is not None and rp.maybe(0.8):
        if rp.near("dryer", wm, str(rp.rng.choice(["left", "right"]))) is None:
            rp.wall("dryer")
    elif rp.maybe(0.5):
        rp.wall("dryer")
    if rp.maybe(0.8):
        rp.corner("laundry basket")
    if rp.maybe(0.5):
        rp.wall("ironing board")
    if rp.maybe(0.35):
        rp.wall("sink")
    if rp.maybe(0.4):
        rp.wall("cabinet")
    if rp.maybe(0.3):
        rp.corner("trashcan")
    if rp.maybe(0.3):
        rp.wall("towel")


def _recipe_gym(rp: _RoomPlanner) -> None:
    if rp.wall("treadmill") is None:
        rp.wall("treadmill", tries=60)
    if rp.maybe(0.7):
        rp.wall("exercise bike")
    if rp.maybe(0.4):
        rp.wall("bench")
    if rp.maybe(0.5):
        rp.wall("mirror")
    if rp.maybe(0.6):
        rp.corner("fan")
    if rp.maybe(0.3):
        rp.corner("plant")
    if rp.maybe(0.3):
        stand = rp.wall("tv stand")
        if stand is not None:
            rp.on("tv", stand, along=0.0)
    if rp.maybe(0.3):
        rp.wall("towel")


def _opposite_side(yaw: float) -> str:
    """Wall side an object facing ``yaw`` looks at."""
    c, s = math.cos(yaw), math.sin(yaw)
    if abs(s) > abs(c):
        return "N" if s > 0 else "S"
    return "E" if c > 0 else "W"


def _opposite_yaw(yaw: float) -> float:
    return _wrap(yaw + math.pi)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def _side_length(rp: _RoomPlanner, side: str) -> float:
    lo, hi, *_ = rp._side_frame(side)
    free = hi - lo - sum(b - a for a, b in rp.blocked[side])
    return free


def _fraction_along(rp: _RoomPlanner, p: _Placed, side: str) -> float:
    lo, hi, *_ = rp._side_frame(side)
    v = p.x if side in ("S", "N") else p.y
    span = max(1e-6, (hi - lo) - 1.5)
    return float(np.clip((v - lo - 0.75) / span, 0.0, 1.0))


# ----------------------------------------------------------------------------------------------
# The generator


def _name_rooms(rng: np.random.Generator, rects: list[tuple[str, _Rect]]) -> list[Room]:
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
        rooms.append(Room(i, kind, name, _r(r.x0), _r(r.y0), _r(r.x1), _r(r.y1), floor))
    return rooms


def generate_house(seed: int) -> House:
    """Generate the house of ``seed`` (an integer in ``[0, MAX_SEED]``).

    Parameters
    ----------
    seed : int
        House seed; the same seed gives the same house (byte-identical :meth:`House.to_json`).

    Returns
    -------
    House

    Raises
    ------
    ValueError
        If ``seed`` is not an integer in range.
    """
    seed = check_seed(seed)
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0x5EED]))
    n_rooms = int(rng.integers(4, 10))
    kinds = _room_kinds(rng, n_rooms)
    for _attempt in range(100):
        width, depth, rects = _layout(rng, kinds)
        rooms = _name_rooms(rng, rects)
        doors = _doors(rng, rooms)
        if doors:
            break
    else:  # pragma: no cover - a connected layout comes within a few tries
        raise RuntimeError(f"no connected layout for house seed {seed}")
    walls = _walls(width, depth, rooms, doors)
    wall_color = ("white", "beige", "white", "gray")[int(rng.integers(4))]

    used_colors: dict[str, list[str]] = {}
    objects: list[SceneObject] = []
    has_dining = any(r.kind == "dining room" for r in rooms)
    first_bedroom = True
    for room in rooms:
        rp = _RoomPlanner(rng, room, doors, used_colors)
        if room.kind == "living room":
            _recipe_living(rp)
        elif room.kind == "kitchen":
            _recipe_kitchen(rp, has_dining)
        elif room.kind == "dining room":
            _recipe_dining(rp)
        elif room.kind == "bedroom":
            _recipe_bedroom(rp, first_bedroom)
            first_bedroom = False
        elif room.kind == "bathroom":
            _recipe_bathroom(rp)
        elif room.kind == "office":
            _recipe_office(rp)
        elif room.kind == "hallway":
            _recipe_hallway(rp)
        elif room.kind == "laundry room":
            _recipe_laundry(rp)
        elif room.kind == "gym":
            _recipe_gym(rp)
        base = len(objects)
        for p in rp.placed:
            objects.append(
                SceneObject(
                    instance_id=len(objects),
                    category=p.category,
                    attributes={"color": p.color},
                    room_id=room.room_id,
                    x_m=_r(p.x),
                    y_m=_r(p.y),
                    yaw_rad=round(_wrap(p.yaw), 6),
                    size_m=p.size,
                    base_z_m=_r(p.base_z),
                    accent=p.accent,
                    support_id=None if p.support is None else base + p.support,
                )
            )
    return House(
        seed=seed,
        width_m=_r(width),
        depth_m=_r(depth),
        rooms=tuple(rooms),
        walls=tuple(walls),
        doors=tuple(doors),
        objects=tuple(objects),
        wall_color=wall_color,
    )


__all__ = [
    "House",
    "Room",
    "Wall",
    "Door",
    "SceneObject",
    "generate_house",
    "check_seed",
    "scene_id_for_seed",
    "MAX_SEED",
]
