"""What the planner is asked (goals) and what it answers (:class:`PlanResult`).

Also the two ways the planner tells goals apart: :func:`goal_identity` (the same goal for
progress bookkeeping, coarse) and :func:`field_key` (the same distance field, finer).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from openfmnav.mapping.grid import Grid
from openfmnav.mapping.vssm import MapInstance
from openfmnav.tuning import tuned, tuned_int
from openfmnav.types import Action

# Goal identity: a frontier's goal point drifts as the frontier grows; within a quarter metre
# it is the same goal (progress and relaxed stop levels carry over).
POINT_IDENTITY_M = tuned("goals.point_identity_m")
# An object is the same goal while its centre stays in the same 20-cell (1 m at 5 cm) bin.
OBJECT_IDENTITY_CELLS = tuned("goals.object_identity_cells")
# Field key: a point goal is keyed to the centimetre (it moves only when the agent picks anew).
POINT_KEY_DECIMALS = 2
# Object cells grow and jitter as the object is seen again: the key changes when the cell count
# changes by about a fifth (4 steps per doubling) or the centre moves by a quarter metre (5
# cells of 5 cm), not at each step.
OBJECT_KEY_STEPS_PER_DOUBLING = tuned_int("goals.object_key_steps_per_doubling")
OBJECT_KEY_CENTRE_CELLS = tuned_int("goals.object_key_centre_cells")


@dataclass(frozen=True)
class PointGoal:
    """Drive to a world point (a frontier's goal), reached within ``reach_m``.

    Attributes
    ----------
    xy : tuple of float
        World point, metres.
    reach_m : float or None
        Reach distance; None uses ``PlannerConfig.point_reach_m``.
    """

    xy: tuple[float, float]
    reach_m: float | None = None

    def __post_init__(self) -> None:
        x, y = (float(v) for v in self.xy)
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ValueError(f"PointGoal.xy must be finite, got {self.xy!r}")
        object.__setattr__(self, "xy", (x, y))


@dataclass(frozen=True, eq=False)
class ObjectGoal:
    """Drive to an object on the map and STOP next to it.

    Attributes
    ----------
    label : str
        The object's label (for records).
    cells : np.ndarray
        (N, 2) int ``(row, col)`` cells of the object in ``vssm.grid``.
    stop_distance_m : float or None
        Fixed stop distance; None uses ``PlannerConfig.stop_distance_m`` relaxed in steps up to
        ``max_stop_distance_m`` when closer is not reachable.
    """

    label: str
    cells: np.ndarray
    stop_distance_m: float | None = None

    def __post_init__(self) -> None:
        cells = np.asarray(self.cells, dtype=np.int64).reshape(-1, 2)
        if cells.shape[0] == 0:
            raise ValueError(f"ObjectGoal {self.label!r} needs at least one cell")
        object.__setattr__(self, "cells", cells)

    @classmethod
    def from_instance(cls, inst: MapInstance) -> ObjectGoal:
        return cls(inst.label, inst.cells)


Goal = PointGoal | ObjectGoal


@dataclass
class PlanResult:
    """What the planner decided at one step.

    Attributes
    ----------
    action : Action
        The discrete action to take (always valid; STOP only for a reached object goal).
    reached : bool
        The goal is reached (point goal: within reach, pick a new one; object goal: STOP).
    unreachable : bool
        No path to the goal, or no progress for ``stuck_steps``: pick another goal.
    waypoint_xy : tuple of float or None
        Short-term waypoint, world frame.
    distance_m : float
        Geodesic distance from the agent to the goal region (``inf`` if none).
    collision : bool
        The last MOVE_FORWARD was blocked.
    replanned : bool
        The distance field was recomputed this step.
    reason : str
        Short explanation (``"forward"``, ``"turn to waypoint"``, ``"no path"``, ...).
    """

    action: Action
    reached: bool = False
    unreachable: bool = False
    waypoint_xy: tuple[float, float] | None = None
    distance_m: float = math.inf
    collision: bool = False
    replanned: bool = False
    reason: str = ""
    timings_ms: dict[str, float] = field(default_factory=dict)


def wrap_angle(a: float) -> float:
    """``a`` (radians) wrapped to ``[-pi, pi)``."""
    return (a + math.pi) % (2 * math.pi) - math.pi


def goal_identity(goal: Goal) -> object:
    """Which goal this is, for progress bookkeeping (an object keeps its identity while its
    cells grow)."""
    if isinstance(goal, PointGoal):
        return (
            "point",
            round(goal.xy[0] / POINT_IDENTITY_M),
            round(goal.xy[1] / POINT_IDENTITY_M),
        )
    c = goal.cells.mean(axis=0)
    return (
        "object",
        goal.label,
        round(c[0] / OBJECT_IDENTITY_CELLS),
        round(c[1] / OBJECT_IDENTITY_CELLS),
    )


def field_key(goal: Goal) -> object:
    """When this changes, the distance field is recomputed."""
    if isinstance(goal, PointGoal):
        return (
            "point",
            round(goal.xy[0], POINT_KEY_DECIMALS),
            round(goal.xy[1], POINT_KEY_DECIMALS),
            goal.reach_m,
        )
    c = goal.cells
    m = c.mean(axis=0)
    size = int(round(OBJECT_KEY_STEPS_PER_DOUBLING * math.log2(max(1, c.shape[0]))))
    return (
        "object",
        goal.label,
        size,
        int(round(m[0] / OBJECT_KEY_CENTRE_CELLS)),
        int(round(m[1] / OBJECT_KEY_CENTRE_CELLS)),
    )


def goal_cells(grid: Grid, goal: Goal) -> np.ndarray:
    """(N, 2) int ``(row, col)`` cells of the goal in ``grid`` (one cell for a point)."""
    if isinstance(goal, ObjectGoal):
        return goal.cells
    r, c = grid.point_to_cell(*goal.xy)
    return np.array([[r, c]], np.int64)
