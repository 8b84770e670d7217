"""Placing objects in one room: the :class:`_RoomPlanner` used by the furnishing recipes.

It places objects against a wall, in a corner, next to, in front of or on top of another object,
and rejects any placement that would block a doorway, cut the room's floor into pieces or leave
an object that cannot be approached (see :mod:`openfmnav.envs.sim.furnish` for the recipes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from openfmnav.envs.sim.catalog import SPECS
from openfmnav.envs.sim.scene import CELL_M, CLEAR_RADIUS_M, Door, Room, round_m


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
            max(1, int(math.ceil((self.iy1 - self.iy0) / CELL_M))),
            max(1, int(math.ceil((self.ix1 - self.ix0) / CELL_M))),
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
            c0 = max(0, int(math.floor((x0 - self.ix0) / CELL_M)))
            c1 = min(cols, int(math.ceil((x1 - self.ix0) / CELL_M)))
            r0 = max(0, int(math.floor((y0 - self.iy0) / CELL_M)))
            r1 = min(rows, int(math.ceil((y1 - self.iy0) / CELL_M)))
            occ[r0:r1, c0:c1] = True
            boxes.append((r0, r1, c0, c1))
        padded = np.pad(occ, 1, constant_values=True)
        dist = ndimage.distance_transform_edt(~padded)[1:-1, 1:-1] * CELL_M
        free = dist > CLEAR_RADIUS_M
        labels, n = ndimage.label(free)
        if n == 0:
            return False
        sizes = np.bincount(labels.ravel())[1:]
        main = int(np.argmax(sizes)) + 1
        if sizes.sum() - sizes[main - 1] > 0.08 * sizes.sum():
            return False
        k = int(0.8 / CELL_M)
        main_mask = labels == main
        for r0, r1, c0, c1 in boxes:
            if not main_mask[max(0, r0 - k) : r1 + k, max(0, c0 - k) : c1 + k].any():
                return False
        for px, py in self.door_points:
            c = int(np.clip((px - self.ix0) / CELL_M, 0, cols - 1))
            r = int(np.clip((py - self.iy0) / CELL_M, 0, rows - 1))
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
        return (round_m(w * s), round_m(d * s), round_m(h * float(self.rng.uniform(0.97, 1.03))))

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
