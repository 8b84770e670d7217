"""Object catalog of the embedded simulator: categories, sizes, colours and primitive shapes.

Every category is a :class:`CategorySpec`: a nominal footprint and height, the colours it comes
in (its ``color`` attribute), where it goes in a room (against a wall, in a corner, free-standing,
on top of another object, or hung on a wall), and a shape function that builds it out of a few
boxes, cylinders and spheres in the object's local frame.

Local object frame: origin at the centre of the footprint on the floor, local +x along the
object's width, local +y towards its *front* (the side facing into the room), +z up. A shape is a
list of :class:`Part`; parts of the same colour are merged into one mesh when the MuJoCo model is
built, so a piece of furniture costs one draw call per colour.

The paper's prior objects (chair, bed, plant, toilet, tv, couch, desk, refrigerator, sink,
bathtub, shower, towel, painting, trashcan, stairs) use exactly these names.

Layout: the colour tables and the two record types are in :mod:`~openfmnav.envs.sim.parts`,
the shape functions in :mod:`~openfmnav.envs.sim.shapes` and
:mod:`~openfmnav.envs.sim.shapes_more`, and the category table (data) in
:mod:`~openfmnav.envs.sim.catalog_data`; this module is the catalog's interface.
"""

from __future__ import annotations

from openfmnav.envs.sim.catalog_data import _SPECS
from openfmnav.envs.sim.parts import COLORS, FIXED, CategorySpec, Part, ShapeFn

SPECS: dict[str, CategorySpec] = {s.name: s for s in _SPECS}

#: All category names, in catalog order.
CATEGORIES: tuple[str, ...] = tuple(s.name for s in _SPECS)

#: The six HM3D ObjectNav goal categories (Habitat names: chair, couch, potted plant, bed,
#: toilet, tv_monitor).
HM3D_CATEGORIES: tuple[str, ...] = ("chair", "couch", "plant", "bed", "toilet", "tv")

#: Room kinds the generator knows.
ROOM_KINDS: tuple[str, ...] = (
    "living room",
    "kitchen",
    "dining room",
    "bedroom",
    "bathroom",
    "office",
    "hallway",
    "laundry room",
    "gym",
)


def check_category(name: object) -> str:
    """Return ``name`` if it is a catalog category, else raise ``ValueError`` naming it.

    Raises
    ------
    ValueError
        If ``name`` is not in :data:`CATEGORIES`; the message suggests close names.
    """
    if isinstance(name, str) and name in SPECS:
        return name
    import difflib

    close = difflib.get_close_matches(str(name), CATEGORIES, n=3)
    hint = f" (did you mean {', '.join(map(repr, close))}?)" if close else ""
    raise ValueError(f"unknown category {name!r}{hint}; known: {len(CATEGORIES)} categories")


def color_rgb(name: str) -> tuple[float, float, float]:
    """RGB in [0, 1] of a colour name from :data:`COLORS` or :data:`FIXED`."""
    if name in COLORS:
        return COLORS[name]
    if name in FIXED:
        return FIXED[name]
    raise ValueError(f"unknown colour {name!r}")


__all__ = [
    "CATEGORIES",
    "COLORS",
    "FIXED",
    "HM3D_CATEGORIES",
    "ROOM_KINDS",
    "SPECS",
    "CategorySpec",
    "Part",
    "ShapeFn",
    "check_category",
    "color_rgb",
]
