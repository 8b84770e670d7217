"""Shape functions of the common furniture (the paper's prior objects and their neighbours).

Each ``_name(w, d, h) -> list[Part]`` builds one category in its local frame (see
:mod:`openfmnav.envs.sim.catalog`); ``_box``, ``_cyl``, ``_sph`` and ``_legs`` are the primitives.
"""

from __future__ import annotations

from openfmnav.envs.sim.parts import Part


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
