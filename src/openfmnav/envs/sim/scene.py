"""Procedural houses: typed rooms, walls with doorways, and furniture placed by room type.

:func:`generate_house` turns a seed into a :class:`House`: the same house for the same seed on
any machine (all randomness comes from one ``numpy.random.Generator`` seeded with it, and all
stored coordinates are rounded to millimetres).

Layout: the house is a rectangle ``[0, width_m] × [0, depth_m]`` (world frame: x right, y
forward, z up) split by a squarified treemap into 4–9 rooms (``size="standard"``) or 10–14
rooms (``size="large"``, closer to the scale of an HM3D house) whose areas follow their kind
(a living room is larger than a bathroom). Walls run along room boundaries; doorways connect
rooms along a spanning tree of the adjacency graph (plus sometimes one extra door), preferring
doors through the living room and hallway and avoiding doors from a bathroom into the kitchen or
dining room, so every room is reachable.

Furniture follows room-type recipes with commonsense co-occurrence (toilet, sink, bathtub, towel
in a bathroom; bed, nightstands, wardrobe in a bedroom; couch facing a TV with a coffee table in
a living room; a counter run with sink, stove, refrigerator in a kitchen; desk, chair, computer
in an office, ...). Every object has a ``color`` attribute; the generator prefers colours not
yet used by the same category, so "the red chair" has distractors of other colours.

The layout lives in :mod:`openfmnav.envs.sim.layout`, the furniture in
:mod:`openfmnav.envs.sim.furnish`; this module holds the types and the generator.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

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

#: Probability of 4, 5, ..., 9 rooms.
ROOM_COUNT_P: tuple[float, ...] = (0.05, 0.10, 0.15, 0.20, 0.25, 0.25)

#: House sizes: name → (room counts, their probabilities). "standard" is the original
#: generator (sim-val v1); "large" houses have 10-14 rooms, about 1.6 times the floor area
#: (closer to an HM3D house; with perfect detection FBE still finds most targets in 500 steps).
HOUSE_SIZES: dict[str, tuple[tuple[int, ...], tuple[float, ...]]] = {
    "standard": (tuple(range(4, 10)), ROOM_COUNT_P),
    "large": (tuple(range(10, 15)), (0.15, 0.25, 0.25, 0.20, 0.15)),
}


def check_size(size: object) -> str:
    """Validate a house size name; ``ValueError`` listing the known ones."""
    if not isinstance(size, str) or size not in HOUSE_SIZES:
        raise ValueError(f"unknown house size {size!r} (expected one of {', '.join(HOUSE_SIZES)})")
    return size


def size_entropy(size: str) -> list[int]:
    """Extra seed-sequence entropy of a house size: none for "standard" (the original random
    streams, so v1 houses and episodes regenerate byte-identically), one word otherwise."""
    return [] if check_size(size) == "standard" else [1 + list(HOUSE_SIZES).index(size)]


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
    size: str = "standard"

    @property
    def scene_id(self) -> str:
        return scene_id_for_seed(self.seed, self.size)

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
            **({"size": self.size} if self.size != "standard" else {}),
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
                size=check_size(data.get("size", "standard")),
            )
        except (KeyError, TypeError, IndexError) as exc:
            raise ValueError(f"malformed house record: missing or bad field {exc}") from exc


def scene_id_for_seed(seed: int, size: str = "standard") -> str:
    """Scene id of the house generated from ``seed``: ``"house-00007"``, ``"house-large-00007"``."""
    check_size(size)
    if size == "standard":
        return f"house-{int(seed):05d}"
    return f"house-{size}-{int(seed):05d}"


def _r(v: float) -> float:
    return round(float(v), 3) + 0.0  # + 0.0 turns -0.0 into 0.0


def _get(data: Any, key: str) -> Any:
    return data.get(key) if isinstance(data, Mapping) else type(data).__name__


# ----------------------------------------------------------------------------------------------
# The generator


def generate_house(seed: int, size: str = "standard") -> House:
    """Generate the house of ``seed`` (an integer in ``[0, MAX_SEED]``).

    Parameters
    ----------
    seed : int
        House seed; the same seed gives the same house (byte-identical :meth:`House.to_json`).
    size : str
        ``"standard"`` (4-9 rooms) or ``"large"`` (10-14 rooms); see :data:`HOUSE_SIZES`.
        The two sizes draw from independent random streams: ``(7, "large")`` is not an
        enlarged ``(7, "standard")``.

    Returns
    -------
    House

    Raises
    ------
    ValueError
        If ``seed`` is not an integer in range or ``size`` is unknown.
    """
    from openfmnav.envs.sim.furnish import furnish
    from openfmnav.envs.sim.layout import doors_for, layout, name_rooms, room_kinds, walls_for

    seed = check_seed(seed)
    size = check_size(size)
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0x5EED, *size_entropy(size)]))
    # Larger houses more often (blind exploration should be costly in 500 steps).
    counts, probs = HOUSE_SIZES[size]
    n_rooms = int(rng.choice(np.asarray(counts), p=probs))
    kinds = room_kinds(rng, n_rooms)
    for _attempt in range(100):
        width, depth, rects = layout(rng, kinds)
        rooms = name_rooms(rng, rects)
        doors = doors_for(rng, rooms)
        if doors:
            break
    else:  # pragma: no cover - a connected layout comes within a few tries
        raise RuntimeError(f"no connected layout for house seed {seed}")
    walls = walls_for(width, depth, rooms, doors)
    wall_color = ("white", "beige", "white", "gray")[int(rng.integers(4))]

    objects = furnish(rng, rooms, doors)
    return House(
        seed=seed,
        width_m=_r(width),
        depth_m=_r(depth),
        rooms=tuple(rooms),
        walls=tuple(walls),
        doors=tuple(doors),
        objects=tuple(objects),
        wall_color=wall_color,
        size=size,
    )


__all__ = [
    "House",
    "Room",
    "Wall",
    "Door",
    "SceneObject",
    "generate_house",
    "check_seed",
    "check_size",
    "size_entropy",
    "HOUSE_SIZES",
    "scene_id_for_seed",
    "MAX_SEED",
]
