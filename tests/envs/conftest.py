"""Hand-made houses with known geometry for simulator tests."""

from __future__ import annotations

import math

import pytest

from openfmnav.envs.sim.house import House, Room, SceneObject, Wall


def box_house(
    width: float = 4.0,
    depth: float = 4.0,
    *,
    objects: tuple[SceneObject, ...] = (),
    partition: tuple[float, float, float] | None = None,
    seed: int = 0,
) -> House:
    """One rectangular room with 0.1 m thick outer walls centred on its edges.

    ``partition = (x, y0, y1)`` adds a wall along x = const from y0 to y1.
    """
    t = 0.1
    walls = [
        Wall(-t / 2, -t / 2, width + t / 2, t / 2),
        Wall(-t / 2, depth - t / 2, width + t / 2, depth + t / 2),
        Wall(-t / 2, -t / 2, t / 2, depth + t / 2),
        Wall(width - t / 2, -t / 2, width + t / 2, depth + t / 2),
    ]
    if partition is not None:
        x, y0, y1 = partition
        walls.append(Wall(x - t / 2, y0, x + t / 2, y1))
    room = Room(0, "living room", "living room", 0.0, 0.0, width, depth, "beige")
    return House(
        seed=seed,
        width_m=width,
        depth_m=depth,
        rooms=(room,),
        walls=tuple(walls),
        doors=(),
        objects=objects,
        wall_color="white",
    )


def make_object(
    instance_id: int,
    category: str,
    x: float,
    y: float,
    *,
    yaw: float = math.pi / 2,
    size: tuple[float, float, float] = (1.0, 0.6, 1.0),
    color: str = "red",
) -> SceneObject:
    return SceneObject(
        instance_id=instance_id,
        category=category,
        attributes={"color": color},
        room_id=0,
        x_m=x,
        y_m=y,
        yaw_rad=yaw,
        size_m=size,
        accent="wood",
    )


@pytest.fixture
def small_house() -> House:
    return box_house()
