"""The report's episode pictures: the trajectory over the plan of the house it ran in.

An eval record names its house (``scene_id`` ``house-00007`` / ``house-large-00007``, or
``episode.house_seed`` and ``house_size`` in a ``run`` record) and its target instances; the
house is regenerated from its seed (deterministic, 0.15-0.3 s a house, so :class:`HouseCache`
makes each house once per report). :func:`plan_picture` draws, north up (+y up, +x right):

* the floor (light), walls (near black; doorways are the gaps), furniture (grey outlines);
* the target objects filled green, and the floor where a STOP succeeds (the targets' view
  points, with the simulator's default radii) in pale green;
* the path (blue), its start (yellow square), its end (blue dot; hollow when the agent never
  called STOP), collisions (red crosses);
* the object the agent stopped at, ringed in magenta (see :func:`stopped_object`).

Pixel contract (used by the tests): a world point ``(x, y)`` lies at column
``(x - view.x0_m) * view.px_per_m`` and row ``(view.y1_m - y) * view.px_per_m``, pixel centres
at integer coordinates (cv2's convention).
"""

from __future__ import annotations

import logging
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import cv2
import numpy as np

from openfmnav.viz.map import START, TARGET, TRAJECTORY, LabelPlacer, boxes_overlap

if TYPE_CHECKING:
    from openfmnav.envs.sim.house import House, SceneObject
    from openfmnav.envs.sim.navigation import NavGrid

log = logging.getLogger(__name__)

OUTSIDE = (255, 255, 255)
FLOOR = (243, 240, 233)
WALL = (30, 30, 30)
FURNITURE = (212, 212, 212)
FURNITURE_EDGE = (140, 140, 140)
STOP_ZONE = (190, 232, 190)
STOPPED_AT = (220, 0, 200)
COLLISION = (225, 0, 0)
ROOM_TEXT = (122, 74, 18)

#: Legend of the plan pictures: (what, RGB, how it is drawn), in drawing order.
LEGEND: tuple[tuple[str, tuple[int, int, int], str], ...] = (
    ("wall (gaps: doorways)", WALL, "fill"),
    ("furniture", FURNITURE, "fill"),
    ("target object", TARGET, "fill"),
    ("floor where a STOP succeeds", STOP_ZONE, "fill"),
    ("path", TRAJECTORY, "line"),
    ("start", START, "fill"),
    ("end (hollow: no STOP)", TRAJECTORY, "dot"),
    ("object stopped at", STOPPED_AT, "ring"),
    ("collision", COLLISION, "cross"),
)

_SCENE_ID = re.compile(r"^house-(?:([a-z]+)-)?(\d+)$")
_MARGIN_M = 0.4
_SHIFT = 2  # cv2 fixed-point bits: sub-pixel corners (1/4 px)


def house_key(record: Mapping[str, Any]) -> tuple[int, str] | None:
    """``(seed, size)`` of the generated house a record ran in, or None (not the simulator).

    ``run`` records carry ``episode.house_seed`` / ``house_size``; eval records only the
    ``scene_id``, which :func:`openfmnav.envs.sim.scene.scene_id_for_seed` wrote from both.
    """
    ep = record.get("episode")
    if isinstance(ep, Mapping) and isinstance(ep.get("house_seed"), int):
        return int(ep["house_seed"]), str(ep.get("house_size") or "standard")
    m = _SCENE_ID.match(str(record.get("scene_id") or ""))
    if m is None:
        return None
    return int(m.group(2)), m.group(1) or "standard"


class HouseCache:
    """Houses (and their navigability grids) by ``(seed, size)``, each generated once.

    A record whose house cannot be made (a bad seed or size) gets None, logged once, and keeps
    the drawing without a plan.
    """

    def __init__(self) -> None:
        self._houses: dict[tuple[int, str], tuple[House, NavGrid] | None] = {}

    def get(self, record: Mapping[str, Any]) -> tuple[House, NavGrid] | None:
        key = house_key(record)
        if key is None:
            return None
        if key not in self._houses:
            from openfmnav.envs.sim.house import generate_house
            from openfmnav.envs.sim.navigation import build_nav_grid

            try:
                house = generate_house(*key)
            except ValueError as exc:
                log.warning("no plan for %s: %s", record.get("scene_id"), exc)
                self._houses[key] = None
            else:
                # Default radii of SimConfig: eval records do not keep the run's config.
                self._houses[key] = (house, build_nav_grid(house))
        return self._houses[key]


@dataclass(frozen=True)
class PlanView:
    """World → pixel mapping of a plan picture (see the module's pixel contract)."""

    x0_m: float
    y1_m: float
    px_per_m: float
    width_px: int
    height_px: int

    def to_px(self, x_m: float, y_m: float) -> tuple[float, float]:
        """(column, row) of a world point, as floats."""
        return (x_m - self.x0_m) * self.px_per_m, (self.y1_m - y_m) * self.px_per_m

    def fixed(self, pts_xy: np.ndarray) -> np.ndarray:
        """(N, 2) world points → int32 pixel points in cv2's fixed point (``_SHIFT`` bits)."""
        p = np.asarray(pts_xy, np.float64).reshape(-1, 2)
        col = (p[:, 0] - self.x0_m) * self.px_per_m
        row = (self.y1_m - p[:, 1]) * self.px_per_m
        return np.round(np.stack([col, row], 1) * (1 << _SHIFT)).astype(np.int32)


def plan_view(house: House, longest_px: int, points_xy: np.ndarray | None = None) -> PlanView:
    """The view of ``house`` (and any points outside it) whose longer side is ``longest_px``."""
    x0, y0, x1, y1 = -_MARGIN_M, -_MARGIN_M, house.width_m + _MARGIN_M, house.depth_m + _MARGIN_M
    if points_xy is not None and len(points_xy):
        x0, y0 = min(x0, float(points_xy[:, 0].min()) - 0.3), min(y0, points_xy[:, 1].min() - 0.3)
        x1, y1 = max(x1, float(points_xy[:, 0].max()) + 0.3), max(y1, points_xy[:, 1].max() + 0.3)
    s = longest_px / max(x1 - x0, y1 - y0)
    return PlanView(x0, float(y1), s, int(math.ceil((x1 - x0) * s)), int(math.ceil((y1 - y0) * s)))


def _last_object_goal(agent: Mapping[str, Any]) -> tuple[str, tuple[float, float] | None] | None:
    """Label and point (None when not recorded) of the agent's goal at the end, if an object."""
    changes = agent.get("goal_changes") or agent.get("goals") or []
    if not changes:
        return None
    last = changes[-1]
    if last.get("kind") != "object":
        return None
    xy = last.get("xy")
    return str(last.get("label") or ""), (float(xy[0]), float(xy[1])) if xy else None


def stopped_object(record: Mapping[str, Any], house: House) -> tuple[SceneObject, str] | None:
    """The object the agent stopped at and how it was found, or None without a STOP.

    The record names no instance, so: when the agent's last goal was an object with a map
    point (OpenFMNav's ``goal_changes``), the object whose footprint is nearest that point
    ("the agent's goal"); otherwise the object nearest the stop point (the environment's
    ``final_nearby``, else the house's geometry). Rugs count only when nothing else is near,
    and objects whose category the goal's label names ("gray toilet") come first.
    """
    from openfmnav.envs.sim import catalog
    from openfmnav.envs.sim.navigation import object_rect, rect_distance

    traj = record.get("trajectory") or []
    if not record.get("called_stop") or not traj:
        return None
    goal = _last_object_goal(record.get("agent") or {})
    label = goal[0] if goal else ""
    if goal is not None and goal[1] is not None:
        px, py, how = goal[1][0], goal[1][1], "the agent's object goal"
        objs = list(house.objects)
    else:
        px, py, how = float(traj[-1][0]), float(traj[-1][1]), "nearest object to the stop point"
        near = [int(n["instance_id"]) for n in record.get("final_nearby") or []]
        by_id = {o.instance_id: o for o in house.objects}
        objs = [by_id[i] for i in near if i in by_id] or list(house.objects)
    if not objs:
        return None
    d = rect_distance(np.array(px), np.array(py), np.array([object_rect(o) for o in objs]))
    words = set(re.findall(r"[a-z]+", label.lower()))

    def rank(i: int) -> tuple[bool, bool, float]:
        o = objs[i]
        named = bool(words) and set(o.category.split()) <= words
        return (not named, catalog.SPECS[o.category].placement == "floor", float(d[i]))

    best = objs[min(range(len(objs)), key=rank)]
    if how.startswith("nearest") and words and set(best.category.split()) <= words:
        how = f"nearest {best.category} to the stop point; the agent's goal: {label!r}"
    return best, how


def _name(o: SceneObject) -> str:
    """ "gray toilet": the colour tells an attribute episode's target from its distractors."""
    color = o.attributes.get("color")
    return f"{color} {o.category}" if color else o.category


def _poly(img: np.ndarray, view: PlanView, corners: np.ndarray, color: Any, edge: Any) -> None:
    pts = view.fixed(corners)
    cv2.fillPoly(img, [pts], color, cv2.LINE_AA, _SHIFT)
    if edge is not None:
        cv2.polylines(img, [pts], True, edge, 1, cv2.LINE_AA, _SHIFT)


def _wall_corners(wall: Any, min_m: float) -> np.ndarray:
    """Corners of a wall, its thin side grown to ``min_m`` so it is visible when small."""
    x0, x1, y0, y1 = wall.x0_m, wall.x1_m, wall.y0_m, wall.y1_m
    if x1 - x0 < min_m:
        c = (x0 + x1) / 2
        x0, x1 = c - min_m / 2, c + min_m / 2
    if y1 - y0 < min_m:
        c = (y0 + y1) / 2
        y0, y1 = c - min_m / 2, c + min_m / 2
    return _box(x0, y0, x1, y1)


def _box(x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
    """(4, 2) corners of an axis-aligned box, metres."""
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])


def plan_picture(
    record: Mapping[str, Any],
    house: House,
    nav: NavGrid | None = None,
    *,
    longest_px: int = 240,
    labels: bool = False,
) -> tuple[np.ndarray, PlanView, str]:
    """The record's trajectory over the plan of ``house``.

    Parameters
    ----------
    record : mapping
        Episode record (``trajectory`` [x_m, y_m, yaw_rad] per step, ``targets``,
        ``collision_steps``, ``called_stop``, ...; ``docs/episode.md``).
    house : House
        The house it ran in.
    nav : NavGrid or None
        Its navigability (for the floor where a STOP succeeds); None draws no such floor.
    longest_px : int
        Pixels of the picture's longer side.
    labels : bool
        Write room names, the targets' and the stopped-at object's categories, a 1 m scale bar
        (for the larger map; thumbnails stay clean).

    Returns
    -------
    (image, view, stop_text)
        (H, W, 3) uint8 RGB picture, its :class:`PlanView`, and a phrase naming the object
        stopped at and how it was chosen ("" without a STOP).
    """
    from openfmnav.envs.sim import catalog

    traj = np.asarray([p[:2] for p in record.get("trajectory") or []], float).reshape(-1, 2)
    view = plan_view(house, longest_px, traj)
    s = view.px_per_m
    img = np.full((view.height_px, view.width_px, 3), OUTSIDE, np.uint8)
    for r in house.rooms:
        _poly(img, view, _box(r.x0_m, r.y0_m, r.x1_m, r.y1_m), FLOOR, None)
    targets = {int(t) for t in record.get("targets") or []}
    ids = {o.instance_id for o in house.objects}
    objs = sorted(house.objects, key=lambda o: (o.support_id is not None, o.base_z_m))
    flat = {o.instance_id for o in objs if catalog.SPECS[o.category].placement == "floor"}
    # Rugs first: the agent stands on them, so the floor where a STOP succeeds covers them.
    for o in objs:
        if o.instance_id in flat and o.instance_id not in targets:
            _poly(img, view, o.footprint_corners(), FURNITURE, FURNITURE_EDGE)
    if nav is not None and targets & ids:
        mask = nav.view_point_mask(sorted(targets & ids))
        rows, cols = np.mgrid[0 : view.height_px, 0 : view.width_px]
        xs = view.x0_m + cols / s
        ys = view.y1_m - rows / s
        rr, cc = nav.grid.world_to_cell(xs, ys)
        inside = nav.grid.contains(rr, cc)
        hit = np.zeros(inside.shape, bool)
        hit[inside] = mask[rr[inside], cc[inside]]
        img[hit] = STOP_ZONE
    for o in objs:
        if o.instance_id not in targets and o.instance_id not in flat:
            _poly(img, view, o.footprint_corners(), FURNITURE, FURNITURE_EDGE)
    min_wall_m = 2.0 / s  # at least 2 px, or a thumbnail loses thin walls
    for wall in house.walls:
        if wall.z0_m <= 0.5:  # lintels above doorways are not drawn: the gap is the door
            _poly(img, view, _wall_corners(wall, min_wall_m), WALL, None)
    # Targets after walls: a wall-mounted target (a painting) would otherwise be hidden.
    ring_px = max(5, int(0.35 * s))
    for t in sorted(targets & ids):
        o = house.object(t)
        _poly(img, view, o.footprint_corners(), TARGET, (0, 70, 30))
        c = tuple(int(round(v)) for v in view.to_px(o.x_m, o.y_m))
        cv2.circle(img, c, ring_px, TARGET, 2, cv2.LINE_AA)  # small targets stay visible
    stop = stopped_object(record, house)
    stop_text = ""
    if stop is not None:
        o, how = stop
        verdict = "a target" if o.instance_id in targets else "not a target"
        stop_text = f"stopped at {_name(o)} #{o.instance_id} ({verdict}; {how})"
        c = tuple(int(round(v)) for v in view.to_px(o.x_m, o.y_m))
        cv2.circle(img, c, ring_px + 3, STOPPED_AT, 2, cv2.LINE_AA)
    if len(traj):
        _draw_path(img, view, traj, record)
    if labels:
        _write_labels(img, view, house, targets, stop[0] if stop else None, traj)
    return img, view, stop_text


def _draw_path(
    img: np.ndarray, view: PlanView, traj: np.ndarray, record: Mapping[str, Any]
) -> None:
    pts = view.fixed(traj)
    thick = 2 if view.px_per_m < 30 else 3
    cv2.polylines(img, [pts], False, TRAJECTORY, thick, cv2.LINE_AA, _SHIFT)
    one = 1 << _SHIFT
    for t in record.get("collision_steps") or []:
        if 0 <= t < len(pts):
            x, y = (int(v) // one for v in pts[t])
            cv2.drawMarker(img, (x, y), COLLISION, cv2.MARKER_TILTED_CROSS, 8, 2)
    h = 4 if view.px_per_m < 30 else 6
    x0, y0 = (int(v) // one for v in pts[0])
    cv2.rectangle(img, (x0 - h, y0 - h), (x0 + h, y0 + h), START, -1)
    cv2.rectangle(img, (x0 - h, y0 - h), (x0 + h, y0 + h), (0, 0, 0), 1)
    end = tuple(int(v) // one for v in pts[-1])
    cv2.circle(img, end, h + 1, (255, 255, 255), -1, cv2.LINE_AA)
    cv2.circle(img, end, h, TRAJECTORY, -1 if record.get("called_stop") else 2, cv2.LINE_AA)


def _write_labels(
    img: np.ndarray,
    view: PlanView,
    house: House,
    targets: set[int],
    stopped: SceneObject | None,
    traj: np.ndarray,
) -> None:
    """Names on the larger map: targets and the stopped-at object first, then rooms."""
    placer = LabelPlacer(view.width_px, view.height_px, 0.45)

    def px(x: float, y: float) -> tuple[int, int]:
        c, r = view.to_px(x, y)
        return int(round(c)), int(round(r))

    named: list[tuple[str, tuple[int, int], tuple[int, int, int]]] = []
    if stopped is not None:
        named.append((f"stopped at: {_name(stopped)}", px(stopped.x_m, stopped.y_m), STOPPED_AT))
    for o in house.objects:
        if o.instance_id in targets and o is not stopped:
            named.append((f"target: {_name(o)}", px(o.x_m, o.y_m), (0, 110, 45)))
    if len(traj):
        named.append(("start", px(*traj[0]), (0, 0, 0)))
    ring = max(5, int(0.35 * view.px_per_m)) + 5
    for _, (x, y), _ in named:  # labels never cover the rings and the start square
        placer.boxes.append((x - ring, y - ring, x + ring + 1, y + ring + 1))
    for text, anchor, color in named:
        lab = placer.place(text, anchor, clear_px=ring + 2)
        if lab is not None:
            x0, y0, x1, y1 = lab.box
            cv2.rectangle(img, (x0, y0), (x1 - 1, y1 - 1), (255, 255, 255), -1)
            cv2.rectangle(img, (x0, y0), (x1 - 1, y1 - 1), color, 1)
            placer.draw(img, lab, color)
    for r in house.rooms:
        cx, cy = px(*r.center_xy)
        w, h, base = placer.size(r.name)
        box = (cx - w // 2, cy - h // 2, cx - w // 2 + w, cy - h // 2 + h)
        if not any(boxes_overlap(box, b) for b in placer.boxes):
            placer.boxes.append(box)
            cv2.putText(img, r.name, (box[0] + 2, box[3] - 2 - base), cv2.FONT_HERSHEY_SIMPLEX,
                        0.45, ROOM_TEXT, 1, cv2.LINE_AA)  # fmt: skip
    # Scale bar, bottom left, in the margin.
    x0, y0 = 8, view.height_px - 8
    cv2.line(img, (x0, y0), (x0 + int(round(view.px_per_m)), y0), (0, 0, 0), 2)
    cv2.putText(img, "1 m", (x0 + int(view.px_per_m) + 5, y0 + 4), cv2.FONT_HERSHEY_SIMPLEX,
                0.4, (0, 0, 0), 1, cv2.LINE_AA)  # fmt: skip


def legend_html() -> str:
    """The legend of the plan pictures as HTML (inline-styled swatches, no images)."""
    items = []
    for text, rgb, how in LEGEND:
        col = "#{:02x}{:02x}{:02x}".format(*rgb)
        style = {
            "fill": f"background:{col}",
            "line": f"background:{col};height:3px;margin-bottom:4px",
            "dot": f"background:{col};border-radius:50%",
            "ring": f"border:2px solid {col};border-radius:50%;width:8px;height:8px",
            "cross": f"color:{col};font-weight:bold;width:auto;height:auto;line-height:1",
        }[how]
        mark = "&#x2715;" if how == "cross" else ""
        items.append(
            f'<span class="key"><span class="sw" style="{style}">{mark}</span>{text}</span>'
        )
    return '<p class="legend">' + " ".join(items) + "</p>"
