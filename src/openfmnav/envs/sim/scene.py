"""The types of a procedural house (rooms, walls, doors, objects, :class:`House`) and the
constants and rounding the generator modules share.

The generator is :func:`openfmnav.envs.sim.house.generate_house`, the layout
:mod:`openfmnav.envs.sim.layout` and the furniture :mod:`openfmnav.envs.sim.furnish`; all three
import from here, and this module imports none of them (no import cycle).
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
CLEAR_RADIUS_M = 0.26
#: Cell size of the generator's free-space checks (metres).
CELL_M = 0.05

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
            "width_m": round_m(self.width_m),
            "depth_m": round_m(self.depth_m),
            "wall_color": self.wall_color,
            "wall_height_m": round_m(self.wall_height_m),
            "rooms": [
                {
                    "room_id": r.room_id,
                    "kind": r.kind,
                    "name": r.name,
                    "rect_m": [round_m(r.x0_m), round_m(r.y0_m), round_m(r.x1_m), round_m(r.y1_m)],
                    "floor_color": r.floor_color,
                }
                for r in self.rooms
            ],
            "walls": [
                [
                    round_m(w.x0_m),
                    round_m(w.y0_m),
                    round_m(w.x1_m),
                    round_m(w.y1_m),
                    round_m(w.z0_m),
                    round_m(w.z1_m),
                ]
                for w in self.walls
            ],
            "doors": [
                {
                    "rooms": [d.room_a, d.room_b],
                    "xy_m": [round_m(d.x_m), round_m(d.y_m)],
                    "width_m": round_m(d.width_m),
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
                    "xy_m": [round_m(o.x_m), round_m(o.y_m)],
                    "yaw_rad": round(o.yaw_rad, 6),
                    "size_m": [round_m(v) for v in o.size_m],
                    "base_z_m": round_m(o.base_z_m),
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


def round_m(v: float) -> float:
    """``v`` rounded to millimetres, as every stored coordinate is (never ``-0.0``)."""
    return round(float(v), 3) + 0.0  # + 0.0 turns -0.0 into 0.0


def _get(data: Any, key: str) -> Any:
    return data.get(key) if isinstance(data, Mapping) else type(data).__name__


__all__ = [
    "House",
    "Room",
    "Wall",
    "Door",
    "SceneObject",
    "CELL_M",
    "CLEAR_RADIUS_M",
    "round_m",
    "check_seed",
    "check_size",
    "size_entropy",
    "HOUSE_SIZES",
    "scene_id_for_seed",
    "MAX_SEED",
]
