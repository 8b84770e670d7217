"""Top-down plan of a generated house: rooms, walls, doorways, labelled furniture, view points.

:func:`draw_topdown` returns an RGB image (and can save it as PNG); +y points up on the picture,
x to the right, one metre is ``px_per_m`` pixels. It is meant to be read by a person: room names
in capitals at room centres, every object outlined in its colour with its category written on
it, the reachable floor shaded, and the view points of the chosen targets (by default the HM3D
goal categories) as green dots.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from openfmnav.envs.sim import catalog
from openfmnav.envs.sim.house import House, Room, SceneObject
from openfmnav.envs.sim.navigation import NavGrid, build_nav_grid, object_rect, rect_distance
from openfmnav.extras import require

_ROOM_TINT: dict[str, tuple[float, float, float]] = {
    "living room": (0.99, 0.94, 0.85),
    "kitchen": (0.90, 0.96, 0.88),
    "dining room": (0.98, 0.90, 0.86),
    "bedroom": (0.88, 0.91, 0.99),
    "bathroom": (0.86, 0.96, 0.98),
    "office": (0.95, 0.92, 0.98),
    "hallway": (0.93, 0.93, 0.93),
    "laundry room": (0.92, 0.97, 0.95),
    "gym": (0.98, 0.95, 0.88),
}


def draw_topdown(
    house: House,
    nav: NavGrid | None = None,
    *,
    targets: Sequence[int] | None = None,
    start_xy_yaw: tuple[float, float, float] | None = None,
    path_xy: Sequence[tuple[float, float]] | None = None,
    px_per_m: float = 90.0,
    title: str | None = None,
    out: str | Path | None = None,
) -> np.ndarray:
    """Draw the plan of ``house``.

    Parameters
    ----------
    house : House
    nav : NavGrid or None
        Navigability (computed with defaults if None).
    targets : sequence of int or None
        Instance ids whose view points are drawn; default: objects of the HM3D categories.
    start_xy_yaw : tuple or None
        Agent start (x, y, yaw) to mark with an arrow.
    path_xy : sequence of (x, y) or None
        A trajectory to draw.
    px_per_m : float
        Scale of the picture.
    title : str or None
        Defaults to the scene id and room count.
    out : path or None
        If given, the PNG is written there.

    Returns
    -------
    np.ndarray
        (H, W, 3) uint8 picture.
    """
    matplotlib = require("matplotlib", "viz")
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.patches import FancyArrow, Polygon, Rectangle

    if nav is None:
        nav = build_nav_grid(house)
    margin = 0.6
    w_in = (house.width_m + 2 * margin) * px_per_m / 100.0
    h_in = (house.depth_m + 2 * margin + 0.5) * px_per_m / 100.0
    fig = plt.figure(figsize=(w_in, h_in), dpi=100)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(-margin, house.width_m + margin)
    ax.set_ylim(-margin, house.depth_m + margin + 0.5)
    ax.set_aspect("equal")
    ax.axis("off")

    for r in house.rooms:
        ax.add_patch(
            Rectangle(
                (r.x0_m, r.y0_m),
                r.x1_m - r.x0_m,
                r.y1_m - r.y0_m,
                facecolor=_ROOM_TINT.get(r.kind, (0.95, 0.95, 0.95)),
                edgecolor="none",
                zorder=0,
            )
        )
    # Reachable floor, lightly shaded.
    reach = np.zeros((*nav.reachable.shape, 4), dtype=np.float32)
    reach[nav.reachable] = (0.55, 0.65, 0.75, 0.18)
    x0, x1, y0, y1 = nav.grid.extent_m
    ax.imshow(reach, origin="lower", extent=(x0, x1, y0, y1), interpolation="nearest", zorder=1)

    for wall in house.walls:
        if wall.z0_m > 0.5:  # lintels above doorways: draw the opening, not the lintel
            continue
        ax.add_patch(
            Rectangle(
                (wall.x0_m, wall.y0_m),
                wall.x1_m - wall.x0_m,
                wall.y1_m - wall.y0_m,
                facecolor="#222222",
                edgecolor="none",
                zorder=5,
            )
        )

    if targets is None:
        targets = [o.instance_id for o in house.objects if o.category in catalog.HM3D_CATEGORIES]
    vp = nav.view_point_mask(targets)
    rr, cc = np.nonzero(vp)
    if len(rr):
        xs, ys = nav.grid.cell_to_world(rr, cc)
        step = max(1, len(xs) // 3000)
        ax.scatter(xs[::step], ys[::step], s=1.2, c="#1a9e3a", alpha=0.55, linewidths=0, zorder=2)

    fs = max(5.0, min(8.0, px_per_m / 12.0))
    floor_objs = [
        o
        for o in house.objects
        if o.support_id is None and catalog.SPECS[o.category].placement != "wall_mounted"
    ]
    # Objects on top of others and things hung on the wall above furniture are named inside
    # their host's label ("counter / microwave"), so labels never sit on top of each other.
    extra: dict[int, list[str]] = {o.instance_id: [] for o in floor_objs}
    own_label: list = []
    for o in house.objects:
        on_wall = catalog.SPECS[o.category].placement == "wall_mounted"
        if o.support_id is not None:
            extra.setdefault(o.support_id, []).append(o.category)
            continue
        if on_wall:
            host = _host_below(o, floor_objs)
            if host is not None:
                extra[host.instance_id].append(f"{o.category} (on wall)")
                continue
        own_label.append(o)
    for o in sorted(house.objects, key=lambda o: (o.support_id is not None, o.base_z_m)):
        corners = o.footprint_corners()
        rgb = catalog.color_rgb(o.color)
        on_wall = catalog.SPECS[o.category].placement == "wall_mounted"
        flat = catalog.SPECS[o.category].placement == "floor"  # rugs lie under furniture
        ax.add_patch(
            Polygon(
                corners,
                closed=True,
                facecolor=(*rgb, 0.55 if not on_wall else 0.9),
                edgecolor="#333333",
                linewidth=0.6 if not on_wall else 1.2,
                zorder=6 if on_wall else (4 if o.support_id is None else 4.5) - 0.8 * flat,
            )
        )
    for o in own_label:
        on_wall = catalog.SPECS[o.category].placement == "wall_mounted"
        label = "\n".join([o.category, *extra.get(o.instance_id, [])])
        lx, ly = o.x_m, o.y_m
        if on_wall:
            # Push the label of a wall-mounted object into the room.
            lx, ly = lx + 0.2 * math.cos(o.yaw_rad), ly + 0.2 * math.sin(o.yaw_rad)
        rot = 0.0
        wdt, dep = o.size_m[0], o.size_m[1]
        if abs(math.cos(o.yaw_rad)) > 0.7 and wdt > dep * 1.3 and wdt > 0.8 and not on_wall:
            rot = 90.0  # long side vertical on the picture
        ax.text(
            lx,
            ly,
            label,
            fontsize=fs if not on_wall else fs - 0.5,
            ha="center",
            va="center",
            rotation=rot,
            zorder=8,
            color="#111111",
            style="italic" if on_wall else "normal",
            linespacing=1.0,
            bbox={"boxstyle": "round,pad=0.12", "facecolor": (1, 1, 1, 0.7), "edgecolor": "none"},
        )

    rects = np.array([object_rect(o) for o in house.objects]).reshape(-1, 5)
    for r in house.rooms:
        lx, ly = _label_spot(r, rects)
        ax.text(
            lx,
            ly,
            r.name.upper(),
            fontsize=fs + 3,
            ha="center",
            va="center",
            color="#7a4a12",
            alpha=0.9,
            weight="bold",
            zorder=3,
        )

    if path_xy is not None and len(path_xy) > 1:
        p = np.asarray(path_xy, dtype=np.float64)
        ax.plot(p[:, 0], p[:, 1], "-", color="#d62728", linewidth=1.5, zorder=9)
    if start_xy_yaw is not None:
        sx, sy, syaw = start_xy_yaw
        ax.add_patch(
            FancyArrow(
                sx,
                sy,
                0.35 * math.cos(syaw),
                0.35 * math.sin(syaw),
                width=0.08,
                head_width=0.25,
                head_length=0.18,
                color="#d62728",
                zorder=10,
            )
        )
    # Scale bar and title.
    ax.plot([0.0, 1.0], [-0.35, -0.35], color="black", linewidth=2, zorder=9)
    ax.text(0.5, -0.5, "1 m", fontsize=fs, ha="center", va="center")
    if title is None:
        title = f"{house.scene_id}: {len(house.rooms)} rooms, {len(house.objects)} objects"
    ax.text(
        house.width_m / 2,
        house.depth_m + margin * 0.5 + 0.2,
        title,
        fontsize=fs + 4,
        ha="center",
        va="center",
        weight="bold",
    )

    fig.canvas.draw()
    img = np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()  # type: ignore[attr-defined]
    plt.close(fig)
    if out is not None:
        import imageio.v3 as iio

        Path(out).parent.mkdir(parents=True, exist_ok=True)
        iio.imwrite(str(out), img)
    return img


def _host_below(o: SceneObject, floor_objs: Sequence[SceneObject]) -> SceneObject | None:
    """The floor object whose footprint overlaps the wall-mounted object ``o`` in plan."""
    c = o.footprint_corners().mean(axis=0)
    best = None
    for f in floor_objs:
        if f.room_id != o.room_id:
            continue
        d = rect_distance(np.array(c[0]), np.array(c[1]), np.array([object_rect(f)]))[0]
        if d < 0.1 and (best is None or f.size_m[0] > best.size_m[0]):
            best = f
    return best


def _label_spot(room: Room, rects: np.ndarray) -> tuple[float, float]:
    """A point in the room as far as possible from furniture (for the room's name)."""
    x0, y0, x1, y1 = room.interior(0.45)
    xs, ys = np.meshgrid(np.linspace(x0, x1, 15), np.linspace(y0, y1, 15))
    d = rect_distance(xs, ys, rects).min(axis=-1) if len(rects) else np.zeros_like(xs)
    cx, cy = room.center_xy
    score = np.minimum(d, 0.8) - 0.05 * np.hypot(xs - cx, ys - cy)
    i = np.unravel_index(int(np.argmax(score)), score.shape)
    return float(xs[i]), float(ys[i])
