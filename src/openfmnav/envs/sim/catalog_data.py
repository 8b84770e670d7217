"""Data: the catalog's category table (sizes, colours, placement and shape of each category).

A Python table rather than JSON because every row names its shape function.
"""

from __future__ import annotations

from openfmnav.envs.sim.parts import CategorySpec
from openfmnav.envs.sim.shapes import (
    _armchair,
    _bathtub,
    _bed,
    _bookshelf,
    _chair,
    _coffee_table,
    _computer,
    _couch,
    _counter,
    _desk,
    _dishwasher,
    _dresser,
    _lamp,
    _microwave,
    _nightstand,
    _painting,
    _plant,
    _refrigerator,
    _shower,
    _sink,
    _stairs,
    _stove,
    _table,
    _toilet,
    _towel,
    _trashcan,
    _tv,
    _wardrobe,
)
from openfmnav.envs.sim.shapes_more import (
    _aquarium,
    _bench,
    _cabinet,
    _clock,
    _coat_rack,
    _crib,
    _dryer,
    _exercise_bike,
    _fan,
    _filing_cabinet,
    _fireplace,
    _globe,
    _guitar,
    _ironing_board,
    _kitchen_island,
    _laundry_basket,
    _mirror,
    _oven,
    _piano,
    _printer,
    _rug,
    _shoe_rack,
    _toaster,
    _treadmill,
    _tv_stand,
    _vase,
    _washing_machine,
)
from openfmnav.labels import BASIC_COLORS

_ALL = BASIC_COLORS
_SOFT = (
    "red",
    "blue",
    "green",
    "yellow",
    "orange",
    "purple",
    "gray",
    "beige",
    "brown",
    "black",
    "white",
    "pink",
)
_WOODS = ("brown", "white", "black", "beige", "gray")
_APPLIANCE = ("white", "gray", "black")
_BATH = ("white", "beige", "gray", "blue", "pink")

_SPECS: tuple[CategorySpec, ...] = (
    CategorySpec("chair", (0.46, 0.48, 0.95), _ALL, "free", _chair, ("darkwood", "metal")),
    CategorySpec("couch", (2.1, 0.9, 0.85), _SOFT, "wall", _couch, ("white", "beige", "gray")),
    CategorySpec("bed", (1.6, 2.05, 1.05), _SOFT, "wall", _bed, ("wood", "darkwood", "white")),
    CategorySpec(
        "plant", (0.5, 0.5, 1.2), ("green",), "corner", _plant, ("pot", "white", "gray", "black")
    ),
    CategorySpec(
        "toilet",
        (0.42, 0.68, 0.82),
        ("white", "beige", "gray"),
        "wall",
        _toilet,
        ("white", "black", "wood"),
    ),
    CategorySpec("tv", (1.15, 0.22, 0.68), ("black", "gray", "white"), "on", _tv),
    CategorySpec("desk", (1.3, 0.65, 0.75), _WOODS, "wall", _desk, ("darkwood", "metal", "white")),
    CategorySpec(
        "refrigerator", (0.78, 0.72, 1.85), ("white", "gray", "black", "red"), "wall", _refrigerator
    ),
    CategorySpec(
        "sink", (0.8, 0.52, 1.0), ("white", "brown", "gray", "blue", "black"), "wall", _sink
    ),
    CategorySpec("bathtub", (1.7, 0.78, 0.58), _BATH, "wall", _bathtub),
    CategorySpec("shower", (0.95, 0.95, 2.05), ("white", "gray", "black"), "corner", _shower),
    CategorySpec(
        "towel",
        (0.55, 0.1, 0.75),
        _ALL,
        "wall_mounted",
        _towel,
        ("white", "gray", "blue"),
        mount_z=0.55,
        obstacle=False,
    ),
    CategorySpec(
        "painting",
        (0.9, 0.04, 0.65),
        ("gold", "black", "white", "brown"),
        "wall_mounted",
        _painting,
        mount_z=1.2,
        obstacle=False,
    ),
    CategorySpec(
        "trashcan",
        (0.34, 0.34, 0.5),
        ("gray", "black", "white", "green", "blue"),
        "corner",
        _trashcan,
        ("black", "gray", "white"),
    ),
    CategorySpec(
        "stairs",
        (1.0, 2.6, 2.4),
        ("brown", "gray", "white", "beige"),
        "wall",
        _stairs,
        ("darkmetal", "darkwood"),
    ),
    CategorySpec(
        "dining table", (1.6, 0.95, 0.76), _WOODS, "free", _table, ("darkwood", "metal", "wood")
    ),
    CategorySpec(
        "coffee table", (1.1, 0.6, 0.42), _WOODS, "free", _coffee_table, ("darkwood", "metal")
    ),
    CategorySpec(
        "nightstand",
        (0.48, 0.42, 0.58),
        _WOODS,
        "wall",
        _nightstand,
        ("beige", "white", "darkwood"),
    ),
    CategorySpec("wardrobe", (1.2, 0.6, 2.05), _WOODS, "wall", _wardrobe, ("darkwood", "gray")),
    CategorySpec(
        "dresser", (1.2, 0.5, 0.85), _WOODS, "wall", _dresser, ("beige", "white", "darkwood")
    ),
    CategorySpec(
        "lamp", (0.36, 0.36, 1.55), ("white", "beige", "yellow", "red", "blue"), "corner", _lamp
    ),
    CategorySpec("bookshelf", (1.0, 0.35, 1.9), _WOODS, "wall", _bookshelf),
    CategorySpec(
        "computer",
        (0.55, 0.35, 0.45),
        ("black", "gray", "white"),
        "on",
        _computer,
        ("black", "gray", "white"),
    ),
    CategorySpec(
        "stove",
        (0.76, 0.65, 0.9),
        ("white", "gray", "black"),
        "wall",
        _stove,
        ("metal", "darkmetal"),
    ),
    CategorySpec(
        "microwave", (0.5, 0.38, 0.3), ("white", "black", "gray", "red"), "on", _microwave
    ),
    CategorySpec(
        "dishwasher", (0.6, 0.62, 0.88), _APPLIANCE, "wall", _dishwasher, ("metal", "darkmetal")
    ),
    CategorySpec(
        "counter",
        (1.2, 0.62, 0.92),
        ("white", "brown", "gray", "beige", "blue", "green"),
        "wall",
        _counter,
        ("stone", "darkwood", "black"),
    ),
    CategorySpec(
        "washing machine",
        (0.62, 0.62, 0.88),
        ("white", "gray"),
        "wall",
        _washing_machine,
        ("darkmetal", "gray"),
    ),
    CategorySpec(
        "dryer", (0.62, 0.62, 0.88), ("white", "gray"), "wall", _dryer, ("darkmetal", "black")
    ),
    CategorySpec("piano", (1.5, 0.62, 1.25), ("black", "brown", "white"), "wall", _piano),
    CategorySpec(
        "fireplace",
        (1.5, 0.45, 1.15),
        ("red", "gray", "white", "beige"),
        "wall",
        _fireplace,
        ("darkwood", "white", "stone"),
    ),
    CategorySpec(
        "treadmill",
        (0.85, 1.8, 1.35),
        ("black", "gray"),
        "wall",
        _treadmill,
        ("red", "blue", "gray"),
    ),
    CategorySpec("aquarium", (1.2, 0.5, 1.35), ("black", "brown", "white"), "wall", _aquarium),
    CategorySpec(
        "mirror",
        (0.6, 0.03, 0.9),
        ("gold", "black", "white", "brown"),
        "wall_mounted",
        _mirror,
        mount_z=1.05,
        obstacle=False,
    ),
    CategorySpec(
        "clock",
        (0.4, 0.04, 0.4),
        ("black", "white", "brown", "red"),
        "wall_mounted",
        _clock,
        mount_z=1.8,
        obstacle=False,
    ),
    CategorySpec(
        "armchair", (0.9, 0.85, 0.9), _SOFT, "corner", _armchair, ("white", "beige", "gray")
    ),
    CategorySpec(
        "tv stand", (1.5, 0.45, 0.5), _WOODS, "wall", _tv_stand, ("darkwood", "gray", "white")
    ),
    CategorySpec(
        "rug",
        (2.0, 1.4, 0.01),
        ("red", "blue", "beige", "gray", "green", "purple"),
        "floor",
        _rug,
        ("white", "beige", "brown"),
        obstacle=False,
    ),
    CategorySpec(
        "shoe rack", (0.9, 0.35, 0.55), _WOODS, "wall", _shoe_rack, ("brown", "white", "red")
    ),
    CategorySpec(
        "coat rack",
        (0.45, 0.45, 1.8),
        ("black", "brown", "white"),
        "corner",
        _coat_rack,
        ("black", "darkwood"),
    ),
    CategorySpec(
        "laundry basket",
        (0.5, 0.38, 0.45),
        ("white", "blue", "beige", "gray"),
        "corner",
        _laundry_basket,
        ("white", "beige", "pink"),
    ),
    CategorySpec(
        "ironing board",
        (1.25, 0.38, 0.88),
        ("blue", "gray", "white", "green"),
        "wall",
        _ironing_board,
        ("blue", "white"),
    ),
    CategorySpec(
        "exercise bike",
        (0.55, 1.1, 1.25),
        ("black", "gray", "red"),
        "wall",
        _exercise_bike,
        ("gray", "red", "blue"),
    ),
    CategorySpec(
        "guitar",
        (0.4, 0.14, 1.02),
        ("brown", "black", "red", "white"),
        "corner",
        _guitar,
        ("black", "white"),
    ),
    CategorySpec(
        "filing cabinet",
        (0.5, 0.6, 1.3),
        ("gray", "black", "beige"),
        "wall",
        _filing_cabinet,
        ("darkmetal", "metal"),
    ),
    CategorySpec("printer", (0.45, 0.38, 0.25), ("white", "black", "gray"), "on", _printer),
    CategorySpec("bench", (1.3, 0.4, 0.46), _WOODS, "wall", _bench, ("darkwood", "metal")),
    CategorySpec(
        "fan",
        (0.45, 0.3, 1.3),
        ("white", "black", "gray", "blue"),
        "corner",
        _fan,
        ("white", "gray"),
    ),
    CategorySpec(
        "vase", (0.22, 0.22, 0.32), ("blue", "white", "red", "yellow", "green"), "on", _vase
    ),
    CategorySpec("toaster", (0.3, 0.2, 0.2), ("white", "black", "red", "gray"), "on", _toaster),
    CategorySpec(
        "cabinet", (0.9, 0.45, 0.85), _WOODS, "wall", _cabinet, ("darkwood", "beige", "white")
    ),
    CategorySpec(
        "kitchen island",
        (1.5, 0.85, 0.92),
        ("white", "gray", "brown", "blue", "green"),
        "free",
        _kitchen_island,
        ("stone", "darkwood", "black"),
    ),
    CategorySpec("crib", (1.25, 0.7, 0.95), ("white", "brown", "pink", "blue"), "wall", _crib),
    CategorySpec("globe", (0.32, 0.32, 0.45), ("blue",), "on", _globe),
    CategorySpec("oven", (0.6, 0.5, 0.5), ("black", "gray", "white"), "on", _oven),
)

#: Category name → spec.
