"""Shape functions of the appliances and rarer objects (piano, fireplace, aquarium, crib, ...)."""

from __future__ import annotations

from openfmnav.envs.sim.parts import Part
from openfmnav.envs.sim.shapes import _box, _cyl, _legs, _sph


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
