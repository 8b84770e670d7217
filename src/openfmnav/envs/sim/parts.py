"""The pieces of the simulator's object catalog: colour tables, :class:`Part` and
:class:`CategorySpec` (see :mod:`openfmnav.envs.sim.catalog`)."""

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
