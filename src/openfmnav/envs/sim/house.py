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

The types live in :mod:`openfmnav.envs.sim.scene` (re-exported here), the layout in
:mod:`openfmnav.envs.sim.layout`, the furniture in :mod:`openfmnav.envs.sim.furnish`; this
module holds the generator, above all three.
"""

from __future__ import annotations

import numpy as np

from openfmnav.envs.sim.furnish import furnish
from openfmnav.envs.sim.layout import doors_for, layout, name_rooms, room_kinds, walls_for
from openfmnav.envs.sim.scene import (
    DOOR_HEIGHT_M,
    HOUSE_SIZES,
    MAX_SEED,
    ROOM_COUNT_P,
    SCENE_FORMAT,
    WALL_HEIGHT_M,
    WALL_THICKNESS_M,
    Door,
    House,
    Room,
    SceneObject,
    Wall,
    check_seed,
    check_size,
    round_m,
    scene_id_for_seed,
    size_entropy,
)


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
        width_m=round_m(width),
        depth_m=round_m(depth),
        rooms=tuple(rooms),
        walls=tuple(walls),
        doors=tuple(doors),
        objects=tuple(objects),
        wall_color=wall_color,
        size=size,
    )


__all__ = [
    "DOOR_HEIGHT_M",
    "HOUSE_SIZES",
    "MAX_SEED",
    "ROOM_COUNT_P",
    "SCENE_FORMAT",
    "WALL_HEIGHT_M",
    "WALL_THICKNESS_M",
    "Door",
    "House",
    "Room",
    "SceneObject",
    "Wall",
    "check_seed",
    "check_size",
    "generate_house",
    "scene_id_for_seed",
    "size_entropy",
]
