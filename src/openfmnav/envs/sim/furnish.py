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

import numpy as np

from openfmnav.envs.sim.catalog import SPECS
from openfmnav.envs.sim.room_planner import (
    _fraction_along,
    _opposite_side,
    _opposite_yaw,
    _Placed,
    _RoomPlanner,
    _side_length,
    _wrap,
)
from openfmnav.envs.sim.scene import Door, Room, SceneObject, round_m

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
