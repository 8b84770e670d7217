"""Furniture of a generated house: room-type recipes with commonsense co-occurrence.

A :class:`RoomPlanner` places objects in one room (against a wall, in a corner, next to, in front
of or on top of another object) and rejects any placement that would block a doorway, cut the
room's floor into pieces or leave an object that cannot be approached. The recipes say what goes
where: toilet, sink, bathtub or shower and towels in a bathroom; bed, nightstands with lamps,
wardrobe in a bedroom; a couch facing a TV on a stand with a coffee table between in a living
room; a counter run with refrigerator, sink, stove and dishwasher in a kitchen; and so on.

Used by :func:`openfmnav.envs.sim.house.generate_house`; all randomness comes from its generator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from openfmnav.envs.sim.catalog import SPECS
from openfmnav.envs.sim.scene import CELL_M, CLEAR_RADIUS_M, Door, Room, SceneObject, round_m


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


# ---- room recipes ------------------------------------------------------------------------------


def _recipe_living(rp: _RoomPlanner) -> None:
    couch = rp.wall("couch")
    if couch is not None:
        c = rp.placed[couch]
        # TV stand on the opposite wall, facing the couch.
        side = _opposite_side(c.yaw)
        stand = rp.wall("tv stand", sides=side, t=_fraction_along(rp, c, side))
        if stand is None:
            stand = rp.wall("tv stand", sides=side)
        if stand is None:
            stand = rp.wall("tv stand", tries=40)
        if stand is not None:
            rp.on("tv", stand, along=0.0)
            if rp.maybe(0.3):
                rp.on("vase", stand, along=0.9)
        table = rp.near("coffee table", couch, "front", dist=0.45, yaw=c.yaw)
        if rp.maybe(0.6):
            rp.near("rug", couch, "front", dist=0.15, yaw=c.yaw)
        if table is not None and rp.maybe(0.25):
            rp.on("vase", table)
        if rp.maybe(0.5):
            rp.near("lamp", couch, str(rp.rng.choice(["left", "right"])))
        if rp.maybe(0.6):
            rp.wall("painting")
    else:
        stand = rp.wall("tv stand", tries=40)
        if stand is not None:
            rp.on("tv", stand, along=0.0)
    if rp.maybe(0.6):
        rp.corner("armchair")
    if rp.maybe(0.3):
        rp.corner("chair")
    if rp.maybe(0.85):
        rp.corner("plant")
    if rp.maybe(0.4):
        rp.corner("plant")
    if rp.maybe(0.45):
        rp.wall("bookshelf")
    if rp.maybe(0.3):
        rp.wall("fireplace")
    if rp.maybe(0.25):
        rp.wall("piano")
    if rp.maybe(0.2):
        rp.wall("aquarium")
    if rp.maybe(0.15):
        rp.corner("guitar")
    if rp.maybe(0.15):
        rp.wall("stairs")
    if rp.maybe(0.4):
        rp.wall("clock")
    if rp.maybe(0.3):
        rp.corner("lamp")


def _recipe_kitchen(rp: _RoomPlanner, has_dining: bool) -> None:
    # A counter run along one wall: refrigerator, counters, sink, stove, dishwasher.
    sides = list("SNWE")
    rp.rng.shuffle(sides)
    run_side = max(sides, key=lambda s: _side_length(rp, s))
    fridge = rp.wall("refrigerator", sides=run_side, t=0.0)
    if fridge is None:
        fridge = rp.wall("refrigerator", sides=run_side, t=1.0)
    anchor = fridge
    chain = ["counter", "sink", "counter", "stove", "counter"]
    if rp.maybe(0.6):
        chain.insert(2, "dishwasher")
    last_counter = None
    counters: list[int] = []
    # One kitchen, one counter colour (and one sink colour for the run).
    counter_color = rp.pick_color("counter")
    for cat in chain:
        col = counter_color if cat == "counter" else None
        if anchor is None:
            anchor = rp.wall(cat, sides=run_side, t=0.0, color=col)
            got = anchor
        else:
            got = rp.near(cat, anchor, "right", color=col)
            if got is None:
                others = "".join(s for s in "SNWE" if s != run_side)
                got = rp.wall(cat, sides=others, color=col)
        if got is not None:
            anchor = got
            if cat == "counter":
                counters.append(got)
                last_counter = got
    if counters and rp.maybe(0.85):
        rp.on("microwave", counters[0])
    if counters and rp.maybe(0.4):
        rp.on("toaster", counters[-1])
    if last_counter is not None and rp.maybe(0.2):
        rp.on("oven", last_counter)
    if fridge is None:
        rp.wall("refrigerator")
    if rp.maybe(0.8):
        rp.corner("trashcan")
    if rp.room.area_m2 > 14 and rp.maybe(0.4):
        rp.center("kitchen island")
    elif not has_dining and rp.maybe(0.7):
        table = rp.center("dining table", jitter=0.4)
        if table is not None:
            _chairs_around(rp, table, 2)
    if rp.maybe(0.3):
        rp.corner("plant")
    if rp.maybe(0.3):
        rp.wall("clock")


def _chairs_around(rp: _RoomPlanner, table: int, n: int) -> None:
    t = rp.placed[table]
    color = rp.pick_color("chair")
    fx, fy = math.cos(t.yaw), math.sin(t.yaw)
    rx, ry = fy, -fx
    spots = []
    for sgn in (1.0, -1.0):
        for u in (-0.4, 0.4) if t.size[0] > 1.4 else (0.0,):
            # Chairs along the long sides, facing the table.
            off = t.size[1] / 2 + 0.28
            spots.append(
                (
                    t.x + u * rx + sgn * off * fx,
                    t.y + u * ry + sgn * off * fy,
                    t.yaw + (math.pi if sgn > 0 else 0.0),
                )
            )
    for sgn in (1.0, -1.0):
        off = t.size[0] / 2 + 0.28
        spots.append(
            (
                t.x + sgn * off * rx,
                t.y + sgn * off * ry,
                t.yaw + (math.pi / 2 if sgn > 0 else -math.pi / 2) + math.pi,
            )
        )
    placed = 0
    for x, y, yaw in spots:
        if placed >= n:
            break
        size = rp._scaled("chair")
        p = _Placed("chair", color, rp.pick_accent("chair"), x, y, _wrap(yaw), size)
        if rp._accept(p) is not None:
            placed += 1


def _recipe_dining(rp: _RoomPlanner) -> None:
    table = rp.center("dining table", jitter=0.2)
    if table is not None:
        _chairs_around(rp, table, 6 if rp.room.area_m2 > 12 else 4)
        if rp.maybe(0.5):
            rp.on("vase", table, along=0.0)
    if rp.maybe(0.6):
        rp.wall("cabinet")
    if rp.maybe(0.6):
        rp.corner("plant")
    if rp.maybe(0.7):
        rp.wall("painting")
    if rp.maybe(0.3):
        rp.wall("clock")
    if rp.maybe(0.2):
        rp.wall("piano")
    if rp.maybe(0.15):
        rp.wall("aquarium")


def _recipe_bedroom(rp: _RoomPlanner, first: bool) -> None:
    bed = rp.wall("bed", t=0.5)
    if bed is None:
        bed = rp.wall("bed")
    if bed is not None:
        for where in ("left", "right"):
            if rp.maybe(0.8):
                ns = rp.near("nightstand", bed, where)
                if ns is not None and rp.maybe(0.6):
                    _lamp_on(rp, ns)
        if rp.maybe(0.45):
            b = rp.placed[bed]
            rp.wall("painting", sides=_opposite_side(_opposite_yaw(b.yaw)), t=0.5)
        if rp.maybe(0.3):
            rp.near("rug", bed, "front", dist=-0.9, yaw=rp.placed[bed].yaw)
    if rp.maybe(0.8):
        rp.wall("wardrobe")
    if rp.maybe(0.5):
        dresser = rp.wall("dresser")
        if dresser is not None:
            if rp.maybe(0.5):
                d = rp.placed[dresser]
                _mirror_above(rp, d)
            elif rp.maybe(0.4):
                rp.on("tv", dresser, along=0.0)
    if rp.maybe(0.3):
        rp.corner("plant")
    if rp.maybe(0.25):
        desk = rp.wall("desk")
        if desk is not None:
            rp.near("chair", desk, "front", dist=-0.25)
    elif rp.maybe(0.3):
        rp.corner("chair")
    if not first and rp.maybe(0.15):
        rp.wall("crib")
    if rp.maybe(0.2):
        rp.corner("laundry basket")
    if rp.maybe(0.15):
        rp.corner("guitar")
    if rp.maybe(0.2):
        rp.wall("clock")


def _lamp_on(rp: _RoomPlanner, support: int) -> None:
    # A small table lamp (the "lamp" category scaled down) on a nightstand.
    s = rp.placed[support]
    size = (0.3, 0.3, 0.55)
    col = rp.pick_color("lamp")
    p = _Placed("lamp", col, "darkmetal", s.x, s.y, s.yaw, size, s.base_z + s.size[2], support)
    rp.placed.append(p)
    rp._commit_color("lamp", col)


def _mirror_above(rp: _RoomPlanner, d: _Placed) -> None:
    size = rp._scaled("mirror")
    fx, fy = math.cos(d.yaw), math.sin(d.yaw)
    back = d.size[1] / 2 - 0.02
    x, y = d.x - back * fx, d.y - back * fy
    p = _Placed(
        "mirror",
        rp.pick_color("mirror"),
        "black",
        x,
        y,
        d.yaw,
        size,
        max(SPECS["mirror"].mount_z, d.base_z + d.size[2] + 0.15),
    )
    rp._accept(p)


def _recipe_bathroom(rp: _RoomPlanner) -> None:
    tub = None
    if rp.maybe(0.65):
        tub = rp.wall("bathtub", t=float(rp.rng.choice([0.0, 1.0])))
    if tub is None or (rp.room.area_m2 > 7.5 and rp.maybe(0.3)):
        rp.corner("shower")
    sink = rp.wall("sink")
    if sink is not None and rp.maybe(0.8):
        _mirror_above(rp, rp.placed[sink])
    if rp.wall("toilet") is None:
        rp.wall("toilet", tries=60)
    towel_color = None
    for _ in range(1 if rp.maybe(0.6) else 2):
        got = rp.wall("towel", color=towel_color)
        if got is not None:
            towel_color = rp.placed[got].color
    if rp.maybe(0.7):
        rp.corner("trashcan")
    if rp.maybe(0.2):
        rp.corner("plant")
    if rp.maybe(0.2):
        rp.corner("laundry basket")
    if rp.maybe(0.15):
        rp.wall("cabinet")


def _recipe_office(rp: _RoomPlanner) -> None:
    desk = rp.wall("desk")
    if desk is not None:
        if rp.maybe(0.9):
            rp.on("computer", desk, along=0.0)
        rp.near("chair", desk, "front", dist=-0.25)
        if rp.maybe(0.25):
            rp.on("globe", desk, along=0.9)
    if rp.maybe(0.75):
        rp.wall("bookshelf")
    if rp.maybe(0.5):
        fc = rp.wall("filing cabinet")
        if fc is not None and rp.maybe(0.5):
            rp.on("printer", fc)
    if rp.maybe(0.5):
        rp.corner("plant")
    if rp.maybe(0.4):
        rp.corner("lamp")
    if rp.maybe(0.4):
        rp.wall("painting")
    if rp.maybe(0.6):
        rp.corner("trashcan")
    if rp.maybe(0.3):
        rp.wall("clock")
    if rp.maybe(0.2):
        rp.wall("couch")
    if rp.maybe(0.15):
        rp.corner("guitar")


def _recipe_hallway(rp: _RoomPlanner) -> None:
    if rp.maybe(0.6):
        rp.wall("shoe rack")
    if rp.maybe(0.6):
        rp.corner("coat rack")
    if rp.maybe(0.4):
        rp.wall("bench")
    if rp.maybe(0.6):
        rp.wall("painting")
    if rp.maybe(0.4):
        rp.corner("plant")
    if rp.maybe(0.4):
        rp.wall("stairs")
    if rp.maybe(0.3):
        rp.wall("mirror")
    if rp.maybe(0.3):
        rp.wall("clock")
    if rp.maybe(0.3):
        rp.center("rug", jitter=0.1)


def _recipe_laundry(rp: _RoomPlanner) -> None:
    wm = rp.wall("washing machine")
    if wm is not None and rp.maybe(0.8):
        if rp.near("dryer", wm, str(rp.rng.choice(["left", "right"]))) is None:
            rp.wall("dryer")
    elif rp.maybe(0.5):
        rp.wall("dryer")
    if rp.maybe(0.8):
        rp.corner("laundry basket")
    if rp.maybe(0.5):
        rp.wall("ironing board")
    if rp.maybe(0.35):
        rp.wall("sink")
    if rp.maybe(0.4):
        rp.wall("cabinet")
    if rp.maybe(0.3):
        rp.corner("trashcan")
    if rp.maybe(0.3):
        rp.wall("towel")


def _recipe_gym(rp: _RoomPlanner) -> None:
    if rp.wall("treadmill") is None:
        rp.wall("treadmill", tries=60)
    if rp.maybe(0.7):
        rp.wall("exercise bike")
    if rp.maybe(0.4):
        rp.wall("bench")
    if rp.maybe(0.5):
        rp.wall("mirror")
    if rp.maybe(0.6):
        rp.corner("fan")
    if rp.maybe(0.3):
        rp.corner("plant")
    if rp.maybe(0.3):
        stand = rp.wall("tv stand")
        if stand is not None:
            rp.on("tv", stand, along=0.0)
    if rp.maybe(0.3):
        rp.wall("towel")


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


def furnish(rng: np.random.Generator, rooms: list[Room], doors: list[Door]) -> list[SceneObject]:
    """Objects of every room, instance ids in placement order."""
    used_colors: dict[str, list[str]] = {}
    objects: list[SceneObject] = []
    has_dining = any(r.kind == "dining room" for r in rooms)
    first_bedroom = True
    for room in rooms:
        rp = _RoomPlanner(rng, room, doors, used_colors)
        if room.kind == "living room":
            _recipe_living(rp)
        elif room.kind == "kitchen":
            _recipe_kitchen(rp, has_dining)
        elif room.kind == "dining room":
            _recipe_dining(rp)
        elif room.kind == "bedroom":
            _recipe_bedroom(rp, first_bedroom)
            first_bedroom = False
        elif room.kind == "bathroom":
            _recipe_bathroom(rp)
        elif room.kind == "office":
            _recipe_office(rp)
        elif room.kind == "hallway":
            _recipe_hallway(rp)
        elif room.kind == "laundry room":
            _recipe_laundry(rp)
        elif room.kind == "gym":
            _recipe_gym(rp)
        base = len(objects)
        for p in rp.placed:
            objects.append(
                SceneObject(
                    instance_id=len(objects),
                    category=p.category,
                    attributes={"color": p.color},
                    room_id=room.room_id,
                    x_m=round_m(p.x),
                    y_m=round_m(p.y),
                    yaw_rad=round(_wrap(p.yaw), 6),
                    size_m=p.size,
                    base_z_m=round_m(p.base_z),
                    accent=p.accent,
                    support_id=None if p.support is None else base + p.support,
                )
            )
    return objects
