"""The stopping rule for object goals: stop distances, line of sight over tall obstacles, and
facing the object before STOP.

Cells are ``(row, col)`` of ``vssm.grid``; distances in metres, angles in radians.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from openfmnav.config import PlannerConfig
from openfmnav.mapping.grid import sight_blocked
from openfmnav.mapping.vssm import VSSM
from openfmnav.planning.goals import ObjectGoal, PlanResult, wrap_angle
from openfmnav.tuning import tuned
from openfmnav.types import Action, Observation, Pose

# The map crop for one sight line: the box spanned by its ends plus this margin.
SIGHT_CROP_PAD_CELLS = 2
# Stop distances are rounded to the millimetre (so that equal levels collapse into one).
STOP_LEVEL_DECIMALS = 3
# The object counts as in view within hfov / 2 - face_margin_deg of the heading, but never a
# narrower cone than this (a very narrow camera).
MIN_FACE_LIMIT_DEG = tuned("sight.min_face_limit_deg")
# The camera counts as level within half a tilt step (tilts come in whole steps).
LEVEL_TOLERANCE_TILT_STEPS = 0.5


def line_of_sight(vssm: VSSM, pose: Pose, goal: ObjectGoal) -> tuple[bool, float, int]:
    """(clear, euclidean distance in metres to the nearest object cell, index of that cell).

    Only tall obstacle cells (walls, wardrobes) block the sight: the camera looks over low
    furniture such as the stand a TV sits on.
    """
    grid = vssm.grid
    x, y = grid.cell_to_world(goal.cells[:, 0], goal.cells[:, 1])
    d = np.hypot(x - pose.x_m, y - pose.y_m)
    j = int(np.argmin(d))
    dist = float(d[j])
    ar, ac = grid.point_to_cell(pose.x_m, pose.y_m)
    gr, gc = int(goal.cells[j, 0]), int(goal.cells[j, 1])
    pad = SIGHT_CROP_PAD_CELLS
    r0, r1 = max(0, min(ar, gr) - pad), min(grid.rows, max(ar, gr) + pad + 1)
    c0, c1 = max(0, min(ac, gc) - pad), min(grid.cols, max(ac, gc) + pad + 1)
    if r0 >= r1 or c0 >= c1:
        return True, dist, j
    tall = vssm.tall[r0:r1, c0:c1]
    own = np.zeros(tall.shape, bool)
    inb = (
        (goal.cells[:, 0] >= r0)
        & (goal.cells[:, 0] < r1)
        & (goal.cells[:, 1] >= c0)
        & (goal.cells[:, 1] < c1)
    )
    own[goal.cells[inb, 0] - r0, goal.cells[inb, 1] - c0] = True
    blocked = sight_blocked(
        tall,
        own,
        np.array([ar - r0]),
        np.array([ac - c0]),
        np.array([gr - r0]),
        np.array([gc - c0]),
    )
    return (not bool(blocked[0])), dist, j


def stop_levels(goal: ObjectGoal, config: PlannerConfig) -> list[float]:
    """Stop distances to try (metres), nearest first: the goal's own, or ``stop_distance_m``,
    the midpoint and ``max_stop_distance_m``."""
    if goal.stop_distance_m:
        return [float(goal.stop_distance_m)]
    lo = config.stop_distance_m
    hi = max(lo, config.max_stop_distance_m)
    d = STOP_LEVEL_DECIMALS
    return sorted({round(lo, d), round((lo + hi) / 2, d), round(hi, d)})


def near_object(vssm: VSSM, pose: Pose, goal: ObjectGoal, radius_m: float) -> bool:
    """Is the agent centre within ``radius_m`` of a cell of the object?"""
    x, y = vssm.grid.cell_to_world(goal.cells[:, 0], goal.cells[:, 1])
    return bool(np.hypot(x - pose.x_m, y - pose.y_m).min() <= radius_m)


class _StopView(NamedTuple):
    """What the stop rule knows of the object from the current pose."""

    clear: bool  # the map's sight line is clear
    dist_m: float  # to the object's nearest cell
    bearing_rad: float  # of that cell from the heading
    in_view: bool  # the bearing lies within the cone the object counts as in view
    seen: bool  # the latest frame detected the object on its cells


def _stop_view(
    vssm: VSSM, observation: Observation, goal: ObjectGoal, hfov_deg: float, config: PlannerConfig
) -> _StopView:
    pose = observation.pose
    clear, dist, j = line_of_sight(vssm, pose, goal)
    gx, gy = vssm.grid.cell_to_world(goal.cells[j, 0], goal.cells[j, 1])
    bearing = wrap_angle(math.atan2(gy - pose.y_m, gx - pose.x_m) - pose.yaw_rad)
    limit = math.radians(max(MIN_FACE_LIMIT_DEG, hfov_deg / 2 - config.face_margin_deg))
    seen = not clear and vssm.seen_in_last_frame(goal.label, goal.cells)
    return _StopView(clear, dist, bearing, abs(bearing) <= limit, seen)


def camera_stop_m(stop_m: float, config: PlannerConfig) -> float:
    """How far (metres) a stop the camera confirms may be: ``stop_m``, or the middle of
    ``stop_distance_m`` and ``max_stop_distance_m`` if that is farther. Closer in, the object
    can drop out of the picture; farther out, a stop 0.9 m off can miss the target's success
    region (a TV on its stand) while a nearer one is reachable."""
    return max(stop_m, (config.stop_distance_m + config.max_stop_distance_m) / 2)


def stop_action(
    vssm: VSSM,
    observation: Observation,
    goal: ObjectGoal,
    stop_m: float,
    hfov_deg: float,
    config: PlannerConfig,
    turn_towards: Callable[[float], Action],
    *,
    trust_camera: bool = False,
    may_look: bool = True,
) -> PlanResult | None:
    """The stopping rule: None while the object is farther than ``stop_m`` or out of sight;
    else turn to face it (``turn_towards(bearing_rad)``), level the camera, then STOP.

    In sight: the map's line of sight (:func:`line_of_sight`) is clear. With
    ``trust_camera`` (the planner sets it when no cell of the goal region sees the object over
    the map's tall cells: a printer on a tall cabinet, a painting on a wall), a detection of
    the object on its cells in the latest frame (:meth:`VSSM.seen_in_last_frame`) counts as
    in sight too, up to :func:`camera_stop_m`; and within ``stop_m``, out of the map's sight
    and out of the picture, the agent first turns to the object so that the next frame can
    tell (``may_look``: the planner clears it where the camera has already answered no).
    """
    v = _stop_view(vssm, observation, goal, hfov_deg, config)
    if v.clear:
        if v.dist_m > stop_m:
            return None
    elif not (trust_camera and v.seen and v.dist_m <= camera_stop_m(stop_m, config)):
        # The map's sight line is a proxy; with ``trust_camera`` a detection of the object on
        # its cells in this very frame is the camera's own answer (the cabinet's cells around
        # a printer's are tall, yet the camera sees the printer over them). Not seen now:
        # within the stop distance but out of the picture, turn so that the next frame tells.
        if trust_camera and may_look and v.dist_m <= stop_m and not v.in_view:
            return PlanResult(turn_towards(v.bearing_rad), distance_m=0.0, reason="look at object")
        return None
    if config.face_object_on_stop and not v.in_view:
        return PlanResult(turn_towards(v.bearing_rad), distance_m=0.0, reason="face object")
    if observation.tilt_rad > math.radians(config.tilt_deg) * LEVEL_TOLERANCE_TILT_STEPS:
        return PlanResult(Action.LOOK_DOWN, distance_m=0.0, reason="level camera")
    return PlanResult(Action.STOP, reached=True, distance_m=0.0, reason="at object")


def camera_declined(
    vssm: VSSM,
    observation: Observation,
    goal: ObjectGoal,
    stop_m: float,
    hfov_deg: float,
    config: PlannerConfig,
) -> bool:
    """Has the camera answered no from here: the object within ``stop_m``, out of the map's
    sight, within the view cone, and the latest frame did not detect it on its cells? (After
    that a look at the object from this spot would tell nothing new.)"""
    v = _stop_view(vssm, observation, goal, hfov_deg, config)
    return not v.clear and v.dist_m <= stop_m and v.in_view and not v.seen
