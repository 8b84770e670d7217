"""The body against the map: is a forward step free, and collision marks when it was not.

Pure functions over a :class:`~openfmnav.mapping.vssm.VSSM`; distances in metres, world frame.
"""

from __future__ import annotations

import math

import numpy as np

from openfmnav.mapping.vssm import VSSM
from openfmnav.tuning import tuned
from openfmnav.types import Action, Pose

# A step is checked at its middle and at its end (a 0.25 m step is shorter than the body's
# diameter, so two samples leave no gap an obstacle cell could slip through).
STEP_CHECK_FRACTIONS = (0.5, 1.0)
# Collision marks: a strip just ahead of the body. When the map already shows an obstacle
# touching the step, that explains the collision and a narrow, shallow strip (half the body's
# width each side, 2 cells deep) is enough to change the plan; an unseen obstacle (too low,
# thin or transparent) gets the body's whole width, 3 cells deep, so the next try goes well
# around it.
KNOWN_HALF_WIDTH_RADII = tuned("collision.known_half_width_radii")
UNSEEN_HALF_WIDTH_RADII = tuned("collision.unseen_half_width_radii")
KNOWN_DEPTH_CELLS = tuned("collision.known_depth_cells")
UNSEEN_DEPTH_CELLS = tuned("collision.unseen_depth_cells")
# Marks are sampled every half cell so that every cell under the strip is hit.
MARK_SAMPLE_CELLS = 0.5


def moves_blocked(
    vssm: VSSM,
    pose: Pose,
    yaws: np.ndarray,
    reach_m: float,
    clearance_m: float,
    margin_m: float = 0.0,
) -> np.ndarray:
    """(n,) bool: would a forward step at each heading put the body on a known obstacle?

    The body may not come closer than ``clearance_m + margin_m`` to an occupied or blocked
    cell's centre at the middle or the end of the step; cells already behind the agent's centre
    are ignored so that an obstacle touching the body from behind cannot freeze it.

    Parameters
    ----------
    vssm : VSSM
        The map (``occupied`` and ``blocked`` channels).
    pose : Pose
        Where the step starts.
    yaws : np.ndarray
        (n,) headings to test, radians.
    reach_m : float
        Length of a forward step, metres.
    clearance_m, margin_m : float
        Required distance from body centre to obstacle cell centres is their sum, metres.
    """
    grid = vssm.grid
    cell = grid.cell_m
    r_hit = clearance_m + margin_m
    # Window of cells that can touch the step, plus two guard cells for rounding.
    n = int(math.ceil((reach_m + r_hit) / cell)) + 2
    ar, ac = grid.point_to_cell(pose.x_m, pose.y_m)
    r0, r1 = max(0, ar - n), min(grid.rows, ar + n + 1)
    c0, c1 = max(0, ac - n), min(grid.cols, ac + n + 1)
    out = np.zeros(len(yaws), bool)
    if r0 >= r1 or c0 >= c1:
        return out
    obs = vssm.obstacles_in((r0, r1, c0, c1))
    rr, cc = np.nonzero(obs)
    if rr.size == 0:
        return out
    ox, oy = grid.cell_to_world(rr + r0, cc + c0)
    for i, yaw in enumerate(yaws):
        cy, sy = math.cos(yaw), math.sin(yaw)
        ahead = (ox - pose.x_m) * cy + (oy - pose.y_m) * sy > 0
        if not ahead.any():
            continue
        for t in STEP_CHECK_FRACTIONS:
            px, py = pose.x_m + t * reach_m * cy, pose.y_m + t * reach_m * sy
            d2 = (ox[ahead] - px) ** 2 + (oy[ahead] - py) ** 2
            if (d2 < r_hit**2).any():
                out[i] = True
                break
    return out


def collided(
    pose: Pose, last_pose: Pose | None, last_action: Action | None, collision_move_m: float
) -> bool:
    """Was the last action a MOVE_FORWARD that moved the agent less than ``collision_move_m``?"""
    if last_action is not Action.MOVE_FORWARD or last_pose is None:
        return False
    moved = math.hypot(pose.x_m - last_pose.x_m, pose.y_m - last_pose.y_m)
    return moved < collision_move_m


def mark_collision(vssm: VSSM, pose: Pose, agent_radius_m: float, known: bool) -> None:
    """Mark the strip of cells just ahead of the body at ``pose`` as blocked in ``vssm``.

    ``known``: the map already showed an obstacle touching the step (narrow strip); otherwise
    the obstacle is unseen (full body width).
    """
    r = agent_radius_m
    cell = vssm.grid.cell_m
    width = (KNOWN_HALF_WIDTH_RADII if known else UNSEEN_HALF_WIDTH_RADII) * r
    depth = (KNOWN_DEPTH_CELLS if known else UNSEEN_DEPTH_CELLS) * cell
    ahead = np.arange(r + cell * MARK_SAMPLE_CELLS, r + depth + 1e-9, cell * MARK_SAMPLE_CELLS)
    side = np.arange(-width, width + 1e-9, cell * MARK_SAMPLE_CELLS)
    a, s = np.meshgrid(ahead, side, indexing="ij")
    cy, sy = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
    xs = pose.x_m + a * cy - s * sy
    ys = pose.y_m + a * sy + s * cy
    vssm.mark_blocked(xs.ravel(), ys.ravel())
