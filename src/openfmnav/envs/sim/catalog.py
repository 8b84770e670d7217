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
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

# ----------------------------------------------------------------------------------------------
# Colours

#: Named colours (linear-ish RGB in [0, 1]) used for the ``color`` attribute and for fixed parts.
COLORS: dict[str, tuple[float, float, float]] = {
    "red": (0.80, 0.12, 0.12),
    "blue": (0.15, 0.30, 0.80),
    "green": (0.15, 0.60, 0.20),
    "yellow": (0.92, 0.80, 0.15),
    "orange": (0.95, 0.50, 0.10),
    "purple": (0.50, 0.20, 0.65),
    "pink": (0.95, 0.55, 0.70),
    "white": (0.93, 0.93, 0.91),
    "black": (0.10, 0.10, 0.11),
    "gray": (0.50, 0.50, 0.52),
    "brown": (0.45, 0.28, 0.14),
    "beige": (0.85, 0.76, 0.58),
}

#: Colours of fixed (non-attribute) parts.
FIXED: dict[str, tuple[float, float, float]] = {
    "wood": (0.55, 0.38, 0.22),
    "darkwood": (0.32, 0.20, 0.11),
    "metal": (0.70, 0.71, 0.73),
    "darkmetal": (0.25, 0.26, 0.28),
    "porcelain": (0.96, 0.96, 0.97),
    "screen": (0.03, 0.04, 0.06),
    "glass": (0.55, 0.80, 0.90),
    "water": (0.20, 0.50, 0.85),
    "leaf": (0.12, 0.55, 0.15),
    "pot": (0.70, 0.35, 0.20),
    "soil": (0.30, 0.20, 0.12),
    "fire": (1.00, 0.45, 0.05),
    "stone": (0.55, 0.52, 0.50),
    "linen": (0.98, 0.98, 0.96),
    "rubber": (0.12, 0.12, 0.12),
    "gold": (0.85, 0.68, 0.20),
    "canvas_a": (0.20, 0.45, 0.75),
    "canvas_b": (0.95, 0.75, 0.25),
    "canvas_c": (0.85, 0.25, 0.20),
    "fish": (1.00, 0.55, 0.05),
    "key_white": (0.97, 0.97, 0.95),
    "sand": (0.90, 0.82, 0.60),
}

# ----------------------------------------------------------------------------------------------
# Parts and specs


@dataclass(frozen=True)
class Part:
    """One primitive of an object's shape, in the object's local frame (metres).

    Attributes
    ----------
    kind : str
        ``"box"``, ``"cylinder"`` (axis along local z) or ``"sphere"``.
    center : tuple of float
        (x, y, z) of the primitive's centre.
    half : tuple of float
        Box: half-sizes (hx, hy, hz). Cylinder: (radius, radius, half-height). Sphere:
        (radius, radius, radius).
    color : str
        ``"main"`` (the object's colour attribute), ``"accent"`` (its second colour) or a key of
        :data:`FIXED`.
    """

    kind: str
    center: tuple[float, float, float]
    half: tuple[float, float, float]
    color: str = "main"


ShapeFn = Callable[[float, float, float], list[Part]]


@dataclass(frozen=True)
class CategorySpec:
    """What the catalog knows about one category.

    Attributes
    ----------
    name : str
        Lowercase category name (``"washing machine"``).
    size : tuple of float
        Nominal (width, depth, height) in metres; the generator scales it by a few per cent.
    colors : tuple of str
        Colours (keys of :data:`COLORS`) the ``color`` attribute may take.
    placement : str
        ``"wall"`` (back against a wall), ``"corner"``, ``"free"`` (anywhere with clearance),
        ``"on"`` (on top of a supporting object), ``"wall_mounted"`` (hung on a wall, no
        footprint on the floor), ``"floor"`` (flat, walkable, e.g. a rug).
    shape : callable
        ``shape(width, depth, height) -> list[Part]``.
    accent : tuple of str
        Colours the ``"accent"`` parts may take (a key of :data:`COLORS` or :data:`FIXED`).
    mount_z : float
        For ``wall_mounted``/``on``: height of the object's base above the floor (``on``: above
        its support's top, usually 0).
    obstacle : bool
        Whether the object blocks the agent (False for rugs and wall-mounted things).
    """

    name: str
    size: tuple[float, float, float]
    colors: tuple[str, ...]
    placement: str
    shape: ShapeFn
    accent: tuple[str, ...] = ("wood",)
    mount_z: float = 0.0
    obstacle: bool = True


def _box(cx: float, cy: float, cz: float, hx: float, hy: float, hz: float, c: str = "main") -> Part:
    return Part("box", (cx, cy, cz), (hx, hy, hz), c)


def _cyl(cx: float, cy: float, cz: float, r: float, hz: float, c: str = "main") -> Part:
    return Part("cylinder", (cx, cy, cz), (r, r, hz), c)


def _sph(cx: float, cy: float, cz: float, r: float, c: str = "main") -> Part:
    return Part("sphere", (cx, cy, cz), (r, r, r), c)


def _legs(w: float, d: float, h: float, t: float, c: str, inset: float = 0.0) -> list[Part]:
    """Four square legs of height ``h`` under a ``w`` × ``d`` top."""
    out = []
    for sx in (-1, 1):
        for sy in (-1, 1):
            x = sx * (w / 2 - t / 2 - inset)
            y = sy * (d / 2 - t / 2 - inset)
            out.append(_box(x, y, h / 2, t / 2, t / 2, h / 2, c))
    return out


# ---- shapes (w = width along x, d = depth along y (front is +y), h = height) ----------------


def _chair(w: float, d: float, h: float) -> list[Part]:
    seat = 0.46
    return [
        *_legs(w, d, seat - 0.04, 0.04, "accent", 0.02),
        _box(0, 0, seat - 0.02, w / 2, d / 2, 0.03),
        _box(0, -d / 2 + 0.03, (seat + h) / 2, w / 2, 0.03, (h - seat) / 2),
    ]


def _armchair(w: float, d: float, h: float) -> list[Part]:
    return [
        _box(0, 0.05, 0.22, w / 2 - 0.12, d / 2 - 0.05, 0.22),
        _box(0, -d / 2 + 0.1, h / 2, w / 2, 0.1, h / 2),
        _box(-w / 2 + 0.06, 0, 0.32, 0.06, d / 2, 0.32),
        _box(w / 2 - 0.06, 0, 0.32, 0.06, d / 2, 0.32),
        _box(0, 0.05, 0.47, w / 2 - 0.14, d / 2 - 0.12, 0.04, "accent"),
    ]


def _couch(w: float, d: float, h: float) -> list[Part]:
    arm = 0.18
    parts = [
        _box(0, 0.05, 0.21, w / 2 - arm, d / 2 - 0.05, 0.21),
        _box(0, -d / 2 + 0.12, h / 2, w / 2, 0.12, h / 2),
        _box(-w / 2 + arm / 2, 0, 0.31, arm / 2, d / 2, 0.31),
        _box(w / 2 - arm / 2, 0, 0.31, arm / 2, d / 2, 0.31),
    ]
    n = 3 if w > 1.9 else 2
    cw = (w - 2 * arm) / n
    for i in range(n):
        x = -w / 2 + arm + cw * (i + 0.5)
        parts.append(_box(x, 0.08, 0.45, cw / 2 - 0.02, d / 2 - 0.2, 0.04, "accent"))
    return parts


def _bed(w: float, d: float, h: float) -> list[Part]:
    # Headboard at the back (-y), against the wall.
    return [
        _box(0, 0, 0.15, w / 2, d / 2, 0.15, "accent"),
        _box(0, 0.05, 0.38, w / 2 - 0.03, d / 2 - 0.08, 0.08, "linen"),
        _box(0, 0.25, 0.47, w / 2 - 0.02, d / 2 - 0.3, 0.03),
        _box(0, -d / 2 + 0.04, h / 2, w / 2, 0.04, h / 2, "accent"),
        _box(-w / 4, -d / 2 + 0.3, 0.5, w / 4 - 0.08, 0.15, 0.06, "linen"),
        _box(w / 4, -d / 2 + 0.3, 0.5, w / 4 - 0.08, 0.15, 0.06, "linen"),
    ]


def _plant(w: float, d: float, h: float) -> list[Part]:
    r = min(w, d) / 2
    return [
        _cyl(0, 0, 0.15, r * 0.55, 0.15, "accent"),
        _cyl(0, 0, 0.31, r * 0.5, 0.01, "soil"),
        _cyl(0, 0, (0.3 + h * 0.55) / 2, 0.025, (h * 0.55 - 0.3) / 2, "darkwood"),
        _sph(0, 0, h * 0.62, r * 0.95, "leaf"),
        _sph(r * 0.35, r * 0.2, h - r * 0.6, r * 0.6, "leaf"),
        _sph(-r * 0.3, -r * 0.25, h * 0.8, r * 0.65, "leaf"),
    ]


def _toilet(w: float, d: float, h: float) -> list[Part]:
    return [
        _box(0, -d / 2 + 0.09, 0.6, w / 2, 0.09, 0.2),
        _cyl(0, 0.06, 0.2, w / 2 - 0.04, 0.2),
        _cyl(0, 0.06, 0.41, w / 2 - 0.02, 0.015, "accent"),
        _box(0, -d / 2 + 0.09, 0.81, w / 2 + 0.01, 0.1, 0.015, "accent"),
    ]


def _tv(w: float, d: float, h: float) -> list[Part]:
    # A flat screen on a foot, stands on a TV stand ("on").
    return [
        _box(0, 0, 0.015, 0.18, 0.1, 0.015, "darkmetal"),
        _box(0, 0, 0.08, 0.03, 0.02, 0.06, "darkmetal"),
        _box(0, 0, h / 2 + 0.06, w / 2, 0.03, h / 2 - 0.04),
        _box(0, 0.031, h / 2 + 0.06, w / 2 - 0.03, 0.001, h / 2 - 0.07, "screen"),
    ]


def _table(w: float, d: float, h: float) -> list[Part]:
    return [*_legs(w, d, h - 0.04, 0.06, "accent", 0.04), _box(0, 0, h - 0.02, w / 2, d / 2, 0.02)]


def _round_table(w: float, d: float, h: float) -> list[Part]:
    return [
        _cyl(0, 0, h - 0.02, w / 2, 0.02),
        _cyl(0, 0, h / 2, 0.05, h / 2 - 0.02, "accent"),
        _cyl(0, 0, 0.02, 0.25, 0.02, "accent"),
    ]


def _desk(w: float, d: float, h: float) -> list[Part]:
    return [
        _box(0, 0, h - 0.02, w / 2, d / 2, 0.02),
        _box(-w / 2 + 0.2, 0, (h - 0.04) / 2, 0.2, d / 2 - 0.02, (h - 0.04) / 2, "accent"),
        _box(w / 2 - 0.03, 0, (h - 0.04) / 2, 0.03, d / 2 - 0.02, (h - 0.04) / 2, "accent"),
        _box(-w / 2 + 0.2, d / 2 - 0.015, h * 0.7, 0.05, 0.01, 0.012, "metal"),
    ]


def _refrigerator(w: float, d: float, h: float) -> list[Part]:
    return [
        _box(0, 0, h / 2, w / 2, d / 2, h / 2),
        _box(0, d / 2 + 0.004, h * 0.62, w / 2 - 0.01, 0.004, 0.006, "darkmetal"),
        _box(w / 2 - 0.08, d / 2 + 0.02, h * 0.8, 0.015, 0.02, 0.18, "metal"),
        _box(w / 2 - 0.08, d / 2 + 0.02, h * 0.42, 0.015, 0.02, 0.12, "metal"),
    ]


def _sink(w: float, d: float, h: float) -> list[Part]:
    # A vanity cabinet with a white basin and a tap.
    return [
        _box(0, 0, 0.4, w / 2, d / 2, 0.4),
        _box(0, 0, 0.82, w / 2 + 0.01, d / 2 + 0.01, 0.02, "porcelain"),
        _box(0, 0.03, 0.845, w / 2 - 0.1, d / 2 - 0.1, 0.006, "water"),
        _cyl(0, -d / 2 + 0.08, 0.92, 0.02, 0.08, "metal"),
        _box(0, -d / 2 + 0.14, 0.99, 0.015, 0.07, 0.015, "metal"),
        _box(0, d / 2 + 0.005, 0.55, 0.1, 0.005, 0.015, "metal"),
    ]


def _bathtub(w: float, d: float, h: float) -> list[Part]:
    t = 0.07
    return [
        _box(0, 0, 0.06, w / 2, d / 2, 0.06),
        _box(0, -d / 2 + t / 2, h / 2, w / 2, t / 2, h / 2),
        _box(0, d / 2 - t / 2, h / 2, w / 2, t / 2, h / 2),
        _box(-w / 2 + t / 2, 0, h / 2, t / 2, d / 2, h / 2),
        _box(w / 2 - t / 2, 0, h / 2, t / 2, d / 2, h / 2),
        _box(0, 0, h * 0.6, w / 2 - t, d / 2 - t, 0.005, "water"),
        _cyl(-w / 2 + 0.15, -d / 2 + 0.05, h + 0.1, 0.02, 0.1, "metal"),
    ]


def _shower(w: float, d: float, h: float) -> list[Part]:
    return [
        _box(0, 0, 0.05, w / 2, d / 2, 0.05, "porcelain"),
        _box(-w / 2 + 0.01, 0, h / 2, 0.01, d / 2, h / 2, "glass"),
        _box(w / 2 - 0.01, 0, h / 2, 0.01, d / 2, h / 2, "glass"),
        _box(-w / 4, d / 2 - 0.01, h / 2, w / 4, 0.01, h / 2, "glass"),
        _cyl(0, -d / 2 + 0.04, h * 0.55, 0.015, h * 0.45, "metal"),
        _cyl(0, -d / 2 + 0.14, h - 0.1, 0.1, 0.015, "main"),
        _box(0, -d / 2 + 0.09, h - 0.1, 0.015, 0.06, 0.015, "metal"),
    ]


def _towel(w: float, d: float, h: float) -> list[Part]:
    # Hung on a wall rack; base at mount_z.
    return [
        _cyl(0, 0.04, h, 0.015, w / 2 + 0.05, "metal"),
        _box(0, 0.05, h / 2, w / 2, 0.02, h / 2),
        _box(0, 0.072, h * 0.3, w / 2, 0.002, 0.03, "accent"),
    ]


def _painting(w: float, d: float, h: float) -> list[Part]:
    return [
        _box(0, 0.015, h / 2, w / 2, 0.015, h / 2),
        _box(0, 0.031, h / 2, w / 2 - 0.05, 0.001, h / 2 - 0.05, "canvas_a"),
        _box(-w / 8, 0.033, h * 0.4, w / 5, 0.001, h / 5, "canvas_b"),
        _sph(w / 5, 0.032, h * 0.65, min(w, h) / 7, "canvas_c"),
    ]


def _trashcan(w: float, d: float, h: float) -> list[Part]:
    return [
        _cyl(0, 0, h / 2, w / 2, h / 2),
        _cyl(0, 0, h + 0.015, w / 2 + 0.01, 0.015, "accent"),
        _box(0, 0, h + 0.04, 0.05, 0.012, 0.012, "accent"),
    ]


def _stairs(w: float, d: float, h: float) -> list[Part]:
    # Steps rising towards the back (-y); the front (+y) is the first step.
    n = 10
    rise = h / n
    run = d / n
    parts = []
    for i in range(n):
        y = d / 2 - (i + 0.5) * run
        parts.append(_box(0, y, rise * (i + 1) / 2, w / 2, run / 2, rise * (i + 1) / 2))
    parts.append(_box(-w / 2 - 0.02, 0, h / 2 + 0.45, 0.02, d / 2, 0.02, "accent"))
    return parts


def _coffee_table(w: float, d: float, h: float) -> list[Part]:
    return [
        _box(0, 0, h - 0.025, w / 2, d / 2, 0.025),
        *_legs(w, d, h - 0.05, 0.05, "accent", 0.03),
        _box(0, 0, 0.1, w / 2 - 0.05, d / 2 - 0.05, 0.01, "accent"),
    ]


def _nightstand(w: float, d: float, h: float) -> list[Part]:
    return [
        _box(0, 0, h / 2, w / 2, d / 2, h / 2),
        _box(0, d / 2 + 0.003, h * 0.7, w / 2 - 0.03, 0.003, h * 0.12, "accent"),
        _box(0, d / 2 + 0.012, h * 0.7, 0.04, 0.01, 0.01, "metal"),
    ]


def _wardrobe(w: float, d: float, h: float) -> list[Part]:
    return [
        _box(0, 0, h / 2, w / 2, d / 2, h / 2),
        _box(0, d / 2 + 0.003, h / 2, 0.006, 0.003, h / 2 - 0.03, "accent"),
        _box(-0.06, d / 2 + 0.015, h * 0.55, 0.01, 0.012, 0.12, "metal"),
        _box(0.06, d / 2 + 0.015, h * 0.55, 0.01, 0.012, 0.12, "metal"),
    ]


def _dresser(w: float, d: float, h: float) -> list[Part]:
    parts = [_box(0, 0, h / 2, w / 2, d / 2, h / 2)]
    for i in range(3):
        z = h * (0.2 + 0.3 * i)
        parts.append(_box(0, d / 2 + 0.003, z, w / 2 - 0.03, 0.003, h * 0.12, "accent"))
        parts.append(_box(0, d / 2 + 0.012, z, 0.08, 0.01, 0.01, "metal"))
    return parts


def _lamp(w: float, d: float, h: float) -> list[Part]:
    return [
        _cyl(0, 0, 0.02, w / 3, 0.02, "darkmetal"),
        _cyl(0, 0, h * 0.4, 0.015, h * 0.4, "darkmetal"),
        _cyl(0, 0, h * 0.85, w / 2, h * 0.15),
    ]


def _bookshelf(w: float, d: float, h: float) -> list[Part]:
    t = 0.03
    parts = [
        _box(-w / 2 + t / 2, 0, h / 2, t / 2, d / 2, h / 2),
        _box(w / 2 - t / 2, 0, h / 2, t / 2, d / 2, h / 2),
        _box(0, -d / 2 + 0.01, h / 2, w / 2, 0.01, h / 2),
    ]
    n = 5
    for i in range(n + 1):
        z = t / 2 + i * (h - t) / n
        parts.append(_box(0, 0, z, w / 2, d / 2, t / 2))
    book_colors = ("canvas_a", "canvas_b", "canvas_c", "leaf")
    for i in range(n):
        z0 = t + i * (h - t) / n
        bh = (h - t) / n * 0.7
        for j, c in enumerate(book_colors):
            x = -w / 2 + t + (j + 0.5) * (w - 2 * t) / 4
            parts.append(_box(x, 0, z0 + bh / 2, (w - 2 * t) / 8 - 0.02, d / 2 - 0.04, bh / 2, c))
    return parts


def _computer(w: float, d: float, h: float) -> list[Part]:
    # A monitor and keyboard, on a desk.
    return [
        _box(0, -0.05, 0.01, 0.1, 0.07, 0.01, "darkmetal"),
        _box(0, -0.08, 0.1, 0.025, 0.015, 0.09, "darkmetal"),
        _box(0, -0.06, h / 2 + 0.1, w / 2, 0.02, h / 2 - 0.05),
        _box(0, -0.039, h / 2 + 0.1, w / 2 - 0.02, 0.001, h / 2 - 0.07, "screen"),
        _box(0, d / 2 - 0.08, 0.012, w / 2 - 0.05, 0.07, 0.012, "accent"),
    ]


def _stove(w: float, d: float, h: float) -> list[Part]:
    parts = [
        _box(0, 0, h / 2, w / 2, d / 2, h / 2),
        _box(0, d / 2 + 0.004, h * 0.45, w / 2 - 0.05, 0.004, h * 0.25, "screen"),
        _box(0, d / 2 + 0.02, h * 0.75, w / 2 - 0.08, 0.015, 0.012, "metal"),
        _box(0, 0, h + 0.005, w / 2, d / 2, 0.005, "black"),
        _box(0, -d / 2 + 0.03, h + 0.08, w / 2, 0.03, 0.08, "accent"),
    ]
    for sx in (-1, 1):
        for sy in (-1, 1):
            parts.append(_cyl(sx * w / 4.5, sy * d / 4.5, h + 0.012, 0.08, 0.006, "darkmetal"))
    return parts


def _microwave(w: float, d: float, h: float) -> list[Part]:
    return [
        _box(0, 0, h / 2, w / 2, d / 2, h / 2),
        _box(-w / 8, d / 2 + 0.002, h / 2, w * 0.3, 0.002, h / 2 - 0.04, "screen"),
        _box(w / 2 - 0.07, d / 2 + 0.002, h / 2, 0.04, 0.002, h / 2 - 0.05, "darkmetal"),
    ]


def _dishwasher(w: float, d: float, h: float) -> list[Part]:
    return [
        _box(0, 0, h / 2, w / 2, d / 2, h / 2),
        _box(0, d / 2 + 0.003, h * 0.45, w / 2 - 0.02, 0.003, h * 0.4, "accent"),
        _box(0, d / 2 + 0.02, h * 0.88, w / 2 - 0.1, 0.012, 0.012, "metal"),
    ]


def _counter(w: float, d: float, h: float) -> list[Part]:
    parts = [
        _box(0, -0.02, (h - 0.04) / 2, w / 2, d / 2 - 0.02, (h - 0.04) / 2),
        _box(0, 0, h - 0.02, w / 2 + 0.01, d / 2, 0.02, "accent"),
    ]
    n = max(1, int(round(w / 0.6)))
    for i in range(n):
        x = -w / 2 + (i + 0.5) * w / n
        parts.append(_box(x, d / 2 - 0.035, h * 0.75, 0.06, 0.01, 0.01, "metal"))
    return parts


def _washing_machine(w: float, d: float, h: float) -> list[Part]:
    # A front loader: white body, a square porthole frame with a glass window, a control strip.
    return [
        _box(0, 0, h / 2, w / 2, d / 2, h / 2),
        _box(0, d / 2 + 0.008, h * 0.45, w * 0.32, 0.008, w * 0.32, "darkmetal"),
        _box(0, d / 2 + 0.018, h * 0.45, w * 0.24, 0.004, w * 0.24, "glass"),
        _box(0, d / 2 + 0.003, h * 0.88, w / 2 - 0.03, 0.003, 0.04, "accent"),
    ]


def _dryer(w: float, d: float, h: float) -> list[Part]:
    return [
        _box(0, 0, h / 2, w / 2, d / 2, h / 2),
        _box(0, d / 2 + 0.008, h * 0.45, w * 0.34, 0.008, w * 0.34, "accent"),
        _box(0, d / 2 + 0.003, h * 0.88, w / 2 - 0.03, 0.003, 0.04, "darkmetal"),
    ]


def _piano(w: float, d: float, h: float) -> list[Part]:
    # An upright piano: tall body at the back, keyboard shelf at the front.
    parts = [
        _box(0, -0.12, h / 2, w / 2, d / 2 - 0.12, h / 2),
        _box(0, d / 2 - 0.12, 0.72, w / 2 - 0.05, 0.12, 0.03),
        _box(0, d / 2 - 0.12, 0.757, w / 2 - 0.1, 0.1, 0.008, "key_white"),
        _box(-w / 2 + 0.05, d / 2 - 0.12, 0.35, 0.04, 0.04, 0.35),
        _box(w / 2 - 0.05, d / 2 - 0.12, 0.35, 0.04, 0.04, 0.35),
    ]
    n = 14
    for i in range(n):
        if i % 7 in (2, 6):
            continue
        x = -w / 2 + 0.1 + (i + 1) * (w - 0.2) / (n + 1)
        parts.append(_box(x, d / 2 - 0.16, 0.772, 0.01, 0.05, 0.008, "black"))
    return parts


def _fireplace(w: float, d: float, h: float) -> list[Part]:
    return [
        _box(-w / 2 + 0.12, 0, h / 2, 0.12, d / 2, h / 2),
        _box(w / 2 - 0.12, 0, h / 2, 0.12, d / 2, h / 2),
        _box(0, 0, h - 0.12, w / 2, d / 2, 0.12),
        _box(0, 0.03, h + 0.02, w / 2 + 0.08, d / 2 + 0.03, 0.02, "accent"),
        _box(0, -d / 2 + 0.03, h / 2 - 0.1, w / 2 - 0.24, 0.03, h / 2 - 0.1, "black"),
        _box(0, 0, 0.03, w / 2 - 0.24, d / 2, 0.03, "stone"),
        _sph(0, -0.02, 0.14, 0.13, "fire"),
        _sph(-0.12, 0.0, 0.1, 0.08, "fire"),
        _box(0, 0.0, 0.07, 0.22, 0.06, 0.03, "darkwood"),
    ]


def _treadmill(w: float, d: float, h: float) -> list[Part]:
    # Running belt along y; console at the front (+y).
    return [
        _box(0, -0.1, 0.1, w / 2, d / 2 - 0.1, 0.1),
        _box(0, -0.1, 0.205, w / 2 - 0.08, d / 2 - 0.15, 0.006, "rubber"),
        _box(-w / 2 + 0.03, d / 2 - 0.15, h / 2, 0.025, 0.025, h / 2, "darkmetal"),
        _box(w / 2 - 0.03, d / 2 - 0.15, h / 2, 0.025, 0.025, h / 2, "darkmetal"),
        _box(0, d / 2 - 0.12, h - 0.06, w / 2, 0.1, 0.06, "accent"),
        _box(0, d / 2 - 0.2, h - 0.03, w / 4, 0.02, 0.04, "screen"),
    ]


def _aquarium(w: float, d: float, h: float) -> list[Part]:
    # A glass tank on a cabinet, with fish.
    return [
        _box(0, 0, 0.35, w / 2, d / 2, 0.35),
        _box(0, 0, 0.72 + (h - 0.72) / 2, w / 2 - 0.02, d / 2 - 0.02, (h - 0.72) / 2, "water"),
        _box(0, 0, h + 0.015, w / 2, d / 2, 0.015),
        _box(0, 0, 0.74, w / 2 - 0.03, d / 2 - 0.03, 0.02, "sand"),
        _sph(-w / 5, d / 2 - 0.015, 0.95, 0.05, "fish"),
        _sph(w / 6, d / 2 - 0.015, 1.05, 0.04, "fish"),
        _sph(w / 3, d / 2 - 0.015, 0.88, 0.035, "fish"),
        _cyl(-w / 3, 0, 0.8 + 0.12, 0.02, 0.12, "leaf"),
    ]


def _mirror(w: float, d: float, h: float) -> list[Part]:
    return [
        _box(0, 0.01, h / 2, w / 2, 0.01, h / 2),
        _box(0, 0.021, h / 2, w / 2 - 0.04, 0.001, h / 2 - 0.04, "glass"),
    ]


def _clock(w: float, d: float, h: float) -> list[Part]:
    r = w / 2
    return [
        _box(0, 0.015, r, r, 0.015, r),
        _box(0, 0.031, r, r - 0.03, 0.001, r - 0.03, "white"),
        _box(0, 0.033, r + r * 0.3, 0.008, 0.001, r * 0.35, "black"),
        _box(r * 0.2, 0.033, r, r * 0.25, 0.001, 0.008, "black"),
    ]


def _tv_stand(w: float, d: float, h: float) -> list[Part]:
    return [
        _box(0, 0, h / 2 + 0.04, w / 2, d / 2, h / 2 - 0.04),
        _box(-w / 4, d / 2 + 0.003, h / 2 + 0.04, w / 4 - 0.03, 0.003, h / 2 - 0.08, "accent"),
        _box(w / 4, d / 2 + 0.003, h / 2 + 0.04, w / 4 - 0.03, 0.003, h / 2 - 0.08, "accent"),
        *_legs(w, d, 0.04, 0.04, "darkmetal", 0.02),
    ]


def _rug(w: float, d: float, h: float) -> list[Part]:
    return [
        _box(0, 0, 0.004, w / 2, d / 2, 0.004),
        _box(0, 0, 0.0085, w / 2 - 0.12, d / 2 - 0.12, 0.0005, "accent"),
    ]


def _shoe_rack(w: float, d: float, h: float) -> list[Part]:
    parts = []
    for i in range(3):
        z = 0.05 + i * (h - 0.05) / 2.2
        parts.append(_box(0, 0, z, w / 2, d / 2, 0.015))
    parts += [
        _box(-w / 2 + 0.015, 0, h / 2, 0.015, d / 2, h / 2),
        _box(w / 2 - 0.015, 0, h / 2, 0.015, d / 2, h / 2),
    ]
    for i in range(3):
        x = -w / 3 + i * w / 3
        parts.append(_box(x, 0, 0.1, 0.05, 0.12, 0.035, "accent"))
        parts.append(_box(x + 0.04, 0.02, 0.1 + (h - 0.05) / 2.2, 0.05, 0.11, 0.035, "black"))
    return parts


def _coat_rack(w: float, d: float, h: float) -> list[Part]:
    return [
        _cyl(0, 0, 0.02, w / 2, 0.02, "accent"),
        _cyl(0, 0, h / 2, 0.025, h / 2),
        _sph(0, 0, h, 0.05),
        _box(0, 0.1, h - 0.35, 0.16, 0.07, 0.3, "canvas_c"),
        _box(-0.05, -0.08, h - 0.4, 0.14, 0.06, 0.28, "canvas_a"),
    ]


def _laundry_basket(w: float, d: float, h: float) -> list[Part]:
    return [
        _box(0, 0, h / 2, w / 2, d / 2, h / 2),
        _box(0, 0, h + 0.03, w / 2 - 0.04, d / 2 - 0.04, 0.05, "accent"),
        _sph(0.05, 0.04, h + 0.06, 0.1, "canvas_a"),
    ]


def _ironing_board(w: float, d: float, h: float) -> list[Part]:
    return [
        _box(0, 0, h - 0.015, w / 2, d / 2, 0.015),
        _box(-w / 2 + 0.1, 0, h - 0.035, 0.09, d / 2 - 0.03, 0.01, "metal"),
        _box(-w / 4, 0, h / 2, 0.015, d / 2 - 0.05, h / 2 - 0.02, "darkmetal"),
        _box(w / 4, 0, h / 2, 0.015, d / 2 - 0.05, h / 2 - 0.02, "darkmetal"),
        _box(-w / 2 + 0.12, 0, h + 0.05, 0.1, 0.05, 0.04, "accent"),
    ]


def _exercise_bike(w: float, d: float, h: float) -> list[Part]:
    return [
        _box(0, 0, 0.03, w / 2, d / 2, 0.03, "darkmetal"),
        _cyl(0, d / 2 - 0.15, 0.3, 0.2, 0.04),
        _box(0, -0.1, 0.4, 0.03, 0.03, 0.38, "darkmetal"),
        _box(0, -0.1, 0.82, 0.1, 0.14, 0.04, "black"),
        _box(0, d / 2 - 0.08, 0.6, 0.03, 0.03, 0.55, "darkmetal"),
        _box(0, d / 2 - 0.08, h - 0.03, 0.22, 0.03, 0.03, "accent"),
    ]


def _guitar(w: float, d: float, h: float) -> list[Part]:
    # Standing on a stand against the wall.
    return [
        _box(0, 0, 0.22, w / 2, d / 2, 0.22),
        _box(0, 0, 0.52, w / 2 - 0.06, d / 2, 0.12),
        _box(0, d / 2 + 0.003, 0.32, 0.05, 0.003, 0.05, "black"),
        _box(0, 0, (0.64 + h) / 2, 0.025, 0.02, (h - 0.64) / 2, "darkwood"),
        _box(0, 0, h - 0.05, 0.045, 0.025, 0.06, "accent"),
    ]


def _filing_cabinet(w: float, d: float, h: float) -> list[Part]:
    parts = [_box(0, 0, h / 2, w / 2, d / 2, h / 2)]
    for i in range(3):
        z = h * (0.18 + 0.31 * i)
        parts.append(_box(0, d / 2 + 0.003, z, w / 2 - 0.025, 0.003, h * 0.14, "accent"))
        parts.append(_box(0, d / 2 + 0.012, z + h * 0.07, 0.06, 0.01, 0.01, "metal"))
    return parts


def _printer(w: float, d: float, h: float) -> list[Part]:
    return [
        _box(0, 0, h / 2, w / 2, d / 2, h / 2),
        _box(0, d / 2 + 0.05, h * 0.3, w / 2 - 0.06, 0.06, 0.006, "white"),
        _box(w / 4, d / 4, h + 0.003, w / 6, d / 6, 0.003, "screen"),
    ]


def _bench(w: float, d: float, h: float) -> list[Part]:
    return [
        _box(0, 0, h - 0.03, w / 2, d / 2, 0.03),
        _box(-w / 2 + 0.06, 0, (h - 0.06) / 2, 0.04, d / 2 - 0.02, (h - 0.06) / 2, "accent"),
        _box(w / 2 - 0.06, 0, (h - 0.06) / 2, 0.04, d / 2 - 0.02, (h - 0.06) / 2, "accent"),
    ]


def _fan(w: float, d: float, h: float) -> list[Part]:
    return [
        _cyl(0, 0, 0.02, w / 2 - 0.02, 0.02, "accent"),
        _cyl(0, 0, h / 2, 0.02, h / 2 - 0.1, "accent"),
        _cyl(0, -0.04, h - 0.18, 0.07, 0.07, "accent"),
        _box(0, 0.04, h - 0.18, w / 2, 0.02, 0.05),
        _box(0, 0.04, h - 0.18, 0.05, 0.02, w / 2),
    ]


def _vase(w: float, d: float, h: float) -> list[Part]:
    return [
        _cyl(0, 0, h * 0.35, w / 2, h * 0.35),
        _cyl(0, 0, h * 0.8, w / 4, h * 0.15),
        _sph(0, 0, h + 0.04, 0.06, "canvas_c"),
        _sph(0.05, 0.02, h + 0.08, 0.05, "canvas_b"),
    ]


def _toaster(w: float, d: float, h: float) -> list[Part]:
    return [
        _box(0, 0, h / 2, w / 2, d / 2, h / 2),
        _box(-w / 5, 0, h + 0.003, 0.02, d / 2 - 0.03, 0.003, "black"),
        _box(w / 5, 0, h + 0.003, 0.02, d / 2 - 0.03, 0.003, "black"),
        _box(w / 2 + 0.01, 0, h * 0.6, 0.01, 0.02, 0.02, "black"),
    ]


def _cabinet(w: float, d: float, h: float) -> list[Part]:
    return [
        _box(0, 0, h / 2, w / 2, d / 2, h / 2),
        _box(-w / 4, d / 2 + 0.003, h / 2, w / 4 - 0.02, 0.003, h / 2 - 0.03, "accent"),
        _box(w / 4, d / 2 + 0.003, h / 2, w / 4 - 0.02, 0.003, h / 2 - 0.03, "accent"),
    ]


def _kitchen_island(w: float, d: float, h: float) -> list[Part]:
    return [
        _box(0, 0, (h - 0.04) / 2, w / 2 - 0.05, d / 2 - 0.05, (h - 0.04) / 2),
        _box(0, 0, h - 0.02, w / 2, d / 2, 0.02, "accent"),
    ]


def _crib(w: float, d: float, h: float) -> list[Part]:
    parts = [_box(0, 0, 0.35, w / 2 - 0.03, d / 2 - 0.03, 0.05, "linen")]
    for sx in (-1, 1):
        for sy in (-1, 1):
            parts.append(
                _box(sx * (w / 2 - 0.025), sy * (d / 2 - 0.025), h / 2, 0.025, 0.025, h / 2)
            )
    for sy in (-1, 1):
        parts.append(_box(0, sy * (d / 2 - 0.02), h - 0.03, w / 2, 0.02, 0.03))
        for i in range(7):
            x = -w / 2 + (i + 1) * w / 8
            parts.append(_box(x, sy * (d / 2 - 0.02), 0.62, 0.012, 0.012, 0.24))
    for sx in (-1, 1):
        parts.append(_box(sx * (w / 2 - 0.02), 0, h - 0.03, 0.02, d / 2, 0.03))
    return parts


def _globe(w: float, d: float, h: float) -> list[Part]:
    r = w / 2
    return [
        _cyl(0, 0, 0.02, r * 0.7, 0.02, "darkwood"),
        _cyl(0, 0, (h - 2 * r) / 2 + 0.02, 0.015, (h - 2 * r) / 2, "gold"),
        _sph(0, 0, h - r, r, "water"),
        _sph(r * 0.45, r * 0.5, h - r * 0.8, r * 0.6, "leaf"),
    ]


def _oven(w: float, d: float, h: float) -> list[Part]:
    # A countertop oven: a wide glass door with a bar handle on top, knobs down the right.
    return [
        _box(0, 0, h / 2, w / 2, d / 2, h / 2),
        _box(-w / 10, d / 2 + 0.003, h * 0.45, w * 0.36, 0.003, h * 0.3, "screen"),
        _box(-w / 10, d / 2 + 0.02, h * 0.83, w * 0.3, 0.012, 0.012, "metal"),
        _cyl(w / 2 - 0.06, d / 2 + 0.01, h * 0.7, 0.025, 0.01, "black"),
        _cyl(w / 2 - 0.06, d / 2 + 0.01, h * 0.35, 0.025, 0.01, "black"),
    ]


_ALL = (
    "red",
    "blue",
    "green",
    "yellow",
    "orange",
    "purple",
    "pink",
    "white",
    "black",
    "gray",
    "brown",
    "beige",
)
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
