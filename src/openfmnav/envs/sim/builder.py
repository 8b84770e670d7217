"""Turn a :class:`~openfmnav.envs.sim.house.House` into a MuJoCo model (via ``mujoco.MjSpec``).

Rendering cost on a software rasteriser grows with the number of draw calls, so static geometry
is merged into few, large mesh geoms:

* all walls (and door lintels) into one mesh;
* the floors of all rooms sharing a floor colour into one mesh each, plus one ceiling box;
* each object into one mesh per colour (a chair: seat and back in its colour, legs in the
  accent colour: two geoms).

Every geom is static (world body, no collisions: the simulator moves the agent itself), and
:class:`BuiltHouse` records which instance id each geom belongs to (-1 for walls, floors and
ceiling), which is how segmentation frames map to instances.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from openfmnav.envs.sim import catalog
from openfmnav.envs.sim.catalog import SPECS, Part
from openfmnav.envs.sim.house import House, SceneObject
from openfmnav.envs.sim.mj import import_mujoco

_CYL_SIDES = 16
_SPHERE_RINGS = 8
_SPHERE_SEGMENTS = 12


def _box_mesh(c: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    sx, sy, sz = h
    v = (
        np.array(
            [
                [-sx, -sy, -sz],
                [sx, -sy, -sz],
                [sx, sy, -sz],
                [-sx, sy, -sz],
                [-sx, -sy, sz],
                [sx, -sy, sz],
                [sx, sy, sz],
                [-sx, sy, sz],
            ]
        )
        + c
    )
    f = np.array(
        [
            [0, 2, 1],
            [0, 3, 2],
            [4, 5, 6],
            [4, 6, 7],
            [0, 1, 5],
            [0, 5, 4],
            [1, 2, 6],
            [1, 6, 5],
            [2, 3, 7],
            [2, 7, 6],
            [3, 0, 4],
            [3, 4, 7],
        ]
    )
    return v, f


def _cyl_mesh(c: np.ndarray, r: float, hz: float) -> tuple[np.ndarray, np.ndarray]:
    n = _CYL_SIDES
    a = np.arange(n) * 2 * math.pi / n
    ring = np.stack([r * np.cos(a), r * np.sin(a)], axis=1)
    bottom = np.column_stack([ring, np.full(n, -hz)])
    top = np.column_stack([ring, np.full(n, hz)])
    v = np.vstack([bottom, top, [[0, 0, -hz], [0, 0, hz]]]) + c
    faces = []
    for i in range(n):
        j = (i + 1) % n
        faces += [[i, j, n + j], [i, n + j, n + i]]
        faces += [[2 * n, j, i], [2 * n + 1, n + i, n + j]]
    return v, np.array(faces)


def _sphere_mesh(c: np.ndarray, r: float) -> tuple[np.ndarray, np.ndarray]:
    rings, segs = _SPHERE_RINGS, _SPHERE_SEGMENTS
    verts = [[0, 0, r]]
    for i in range(1, rings):
        th = math.pi * i / rings
        for j in range(segs):
            ph = 2 * math.pi * j / segs
            verts.append(
                [r * math.sin(th) * math.cos(ph), r * math.sin(th) * math.sin(ph), r * math.cos(th)]
            )
    verts.append([0, 0, -r])
    faces = []
    for j in range(segs):
        faces.append([0, 1 + j, 1 + (j + 1) % segs])
    for i in range(rings - 2):
        for j in range(segs):
            a = 1 + i * segs + j
            b = 1 + i * segs + (j + 1) % segs
            faces += [[a, a + segs, b], [b, a + segs, b + segs]]
    last = len(verts) - 1
    base = 1 + (rings - 2) * segs
    for j in range(segs):
        faces.append([last, base + (j + 1) % segs, base + j])
    return np.array(verts) + c, np.array(faces)


def part_mesh(p: Part) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (V, 3), faces (F, 3)) of one primitive in the object's local frame."""
    c = np.asarray(p.center, dtype=np.float64)
    if p.kind == "box":
        return _box_mesh(c, np.asarray(p.half, dtype=np.float64))
    if p.kind == "cylinder":
        return _cyl_mesh(c, p.half[0], p.half[2])
    if p.kind == "sphere":
        return _sphere_mesh(c, p.half[0])
    raise ValueError(f"unknown primitive kind {p.kind!r}")


def _merge(meshes: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    verts, faces, off = [], [], 0
    for v, f in meshes:
        verts.append(v)
        faces.append(f + off)
        off += len(v)
    return np.vstack(verts), np.vstack(faces)


def object_parts_world(o: SceneObject) -> dict[tuple[float, float, float], list[np.ndarray]]:
    """Per colour (RGB), the world-frame meshes of an object's parts (for tests and pictures)."""
    out: dict[tuple[float, float, float], list[np.ndarray]] = {}
    for rgb, (v, _f) in object_meshes(o).items():
        out.setdefault(rgb, []).append(v)
    return out


def object_meshes(
    o: SceneObject,
) -> dict[tuple[float, float, float], tuple[np.ndarray, np.ndarray]]:
    """An object's geometry as one merged world-frame mesh per colour (RGB → (V, F))."""
    spec = SPECS[o.category]
    w, d, h = o.size_m
    parts = spec.shape(w, d, h)
    groups: dict[tuple[float, float, float], list[tuple[np.ndarray, np.ndarray]]] = {}
    for p in parts:
        if p.color == "main":
            name = o.color
        elif p.color == "accent":
            name = o.accent
        else:
            name = p.color
        rgb = catalog.color_rgb(name)
        groups.setdefault(rgb, []).append(part_mesh(p))
    th = o.yaw_rad - math.pi / 2
    c, s = math.cos(th), math.sin(th)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    t = np.array([o.x_m, o.y_m, o.base_z_m])
    out = {}
    for rgb, meshes in groups.items():
        v, f = _merge(meshes)
        out[rgb] = (v @ rot.T + t, f)
    return out


@dataclass
class BuiltHouse:
    """A compiled MuJoCo model of a house.

    Attributes
    ----------
    model : mujoco.MjModel
    geom_instance : np.ndarray
        (ngeom,) int32, instance id of each geom, -1 for walls, floors and ceiling.
    """

    model: Any
    geom_instance: np.ndarray


def build_model(
    house: House, *, offscreen_wh: tuple[int, int] = (640, 480), fovy_deg: float = 63.5
) -> BuiltHouse:
    """Compile the MuJoCo model of ``house``.

    Parameters
    ----------
    house : House
    offscreen_wh : tuple of int
        Offscreen framebuffer size (pixels); renders may not exceed it.
    fovy_deg : float
        Vertical field of view of the free camera (degrees).
    """
    mujoco = import_mujoco()
    spec = mujoco.MjSpec()
    spec.modelname = house.scene_id.replace("-", "_")
    spec.compiler.degree = False
    vis = spec.visual
    vis.global_.offwidth = int(offscreen_wh[0])
    vis.global_.offheight = int(offscreen_wh[1])
    vis.global_.fovy = float(fovy_deg)
    vis.map.znear = 0.02
    vis.map.zfar = 40.0
    vis.quality.shadowsize = 0
    # No multisampling: depth and segmentation are then sampled at pixel centres (a resolved
    # MSAA buffer gives depth of one sub-sample and blends instance colours at edges).
    vis.quality.offsamples = 0
    vis.headlight.ambient = [0.45, 0.45, 0.45]
    vis.headlight.diffuse = [0.45, 0.45, 0.45]
    vis.headlight.specular = [0.0, 0.0, 0.0]
    spec.stat.extent = 1.0
    spec.stat.center = [house.width_m / 2, house.depth_m / 2, 1.0]

    world = spec.worldbody
    light = world.add_light()
    light.type = mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
    light.pos = [house.width_m / 2, house.depth_m / 2, 10.0]
    light.dir = [0.3, 0.5, -1.0]
    light.diffuse = [0.35, 0.35, 0.35]
    light.specular = [0.0, 0.0, 0.0]
    light.castshadow = False

    instance_of_geom: list[int] = []

    def add_mesh_geom(
        name: str, v: np.ndarray, f: np.ndarray, rgb: tuple[float, ...], instance: int
    ) -> None:
        mesh = spec.add_mesh()
        mesh.name = name
        mesh.uservert = v.astype(np.float64).ravel().tolist()
        mesh.userface = f.astype(np.int32).ravel().tolist()
        mesh.inertia = mujoco.mjtMeshInertia.mjMESH_INERTIA_SHELL
        g = world.add_geom()
        g.name = name
        g.type = mujoco.mjtGeom.mjGEOM_MESH
        g.meshname = name
        g.rgba = [rgb[0], rgb[1], rgb[2], 1.0]
        g.contype = 0
        g.conaffinity = 0
        g.group = 0
        instance_of_geom.append(instance)

    # Walls: one mesh.
    wall_meshes = []
    for w in house.walls:
        c = np.array([(w.x0_m + w.x1_m) / 2, (w.y0_m + w.y1_m) / 2, (w.z0_m + w.z1_m) / 2])
        h = np.array([(w.x1_m - w.x0_m) / 2, (w.y1_m - w.y0_m) / 2, (w.z1_m - w.z0_m) / 2])
        wall_meshes.append(_box_mesh(c, h))
    if wall_meshes:
        v, f = _merge(wall_meshes)
        add_mesh_geom("walls", v, f, _shade(catalog.color_rgb(house.wall_color), 0.92), -1)

    # Floors by colour; a thin slab under each room (top at z = 0).
    floors: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
    for r in house.rooms:
        c = np.array([(r.x0_m + r.x1_m) / 2, (r.y0_m + r.y1_m) / 2, -0.01])
        h = np.array([(r.x1_m - r.x0_m) / 2, (r.y1_m - r.y0_m) / 2, 0.01])
        floors.setdefault(r.floor_color, []).append(_box_mesh(c, h))
    for i, (color, meshes) in enumerate(sorted(floors.items())):
        v, f = _merge(meshes)
        add_mesh_geom(f"floor_{i}", v, f, _shade(catalog.color_rgb(color), 0.75), -1)

    # Ceiling.
    v, f = _box_mesh(
        np.array([house.width_m / 2, house.depth_m / 2, house.wall_height_m + 0.01]),
        np.array([house.width_m / 2, house.depth_m / 2, 0.01]),
    )
    add_mesh_geom("ceiling", v, f, (0.96, 0.96, 0.95), -1)

    for o in house.objects:
        for k, (rgb, (v, f)) in enumerate(sorted(object_meshes(o).items())):
            add_mesh_geom(f"obj{o.instance_id}_{k}", v, f, rgb, o.instance_id)

    model = spec.compile()
    return BuiltHouse(model=model, geom_instance=np.asarray(instance_of_geom, dtype=np.int32))


def _shade(rgb: tuple[float, float, float], k: float) -> tuple[float, float, float]:
    return (rgb[0] * k, rgb[1] * k, rgb[2] * k)
