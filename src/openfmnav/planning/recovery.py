"""Getting unstuck: the collision history, a loop-erased trail of successful steps, and
backtracking along it when the agent keeps colliding in one spot.

Reversing a step that succeeded is always free (the same segment backwards), so retracing
escapes squeezes that the map cannot explain (an unseen low obstacle, a gap barely wider than
the body). The spot is then avoided while the goal lasts. World metres and radians.
"""

from __future__ import annotations

import logging
import math

import numpy as np

from openfmnav.config import PlannerConfig
from openfmnav.planning.goals import PlanResult, wrap_angle
from openfmnav.tuning import tuned
from openfmnav.types import Action, Pose

log = logging.getLogger(__name__)

# Coming back within this distance of an older breadcrumb cuts the trail there (loop erasing),
# so that retracing never goes back and forth: well below a forward step.
TRAIL_LOOP_M = tuned("recovery.trail_loop_m")
# A breadcrumb is reached within this distance (poses repeat exactly when a step is reversed;
# this only absorbs rounding).
BREADCRUMB_REACH_M = 0.05


class Recovery:
    """Collision counts, the trail and the backtracking state of one episode.

    Parameters
    ----------
    config : PlannerConfig
        ``stuck_window_steps``, ``stuck_min_steps``, ``stuck_collisions``, ``stuck_spread_m``,
        ``backtrack_steps``, ``avoid_radius_m``, ``trail_length`` and ``turn_deg``.

    Attributes
    ----------
    collisions : int
        Collisions this episode.
    consecutive_collisions : int
        Collisions since the last forward step that moved.
    n_backtracks : int
        Times backtracking started this episode.
    avoid : list of (x, y, radius)
        Discs (world metres) the plan keeps out of while the current goal lasts.
    """

    def __init__(self, config: PlannerConfig):
        self.config = config
        self.reset()

    def reset(self) -> None:
        """Forget the episode."""
        # Poses from which a forward step succeeded (for backtracking), newest last.
        self.trail: list[Pose] = []
        self.recent: list[tuple[float, float, bool]] = []  # (x, y, collided) per step
        self.remaining = 0  # forward steps still to retrace
        self.avoid: list[tuple[float, float, float]] = []
        self.n_backtracks = 0
        self.collisions = 0
        self.consecutive_collisions = 0

    def new_goal(self) -> None:
        """A new goal: the avoided spots belonged to the old one."""
        self.avoid = []

    def record(
        self, pose: Pose, collision: bool, last_pose: Pose | None, last_action: Action | None
    ) -> None:
        """Book one step: a collision stops any retracing; a successful forward step from
        ``last_pose`` extends the trail (unless retracing it)."""
        if collision:
            self.collisions += 1
            self.consecutive_collisions += 1
            self.remaining = 0  # retracing should never collide; if it does, stop retracing
        elif last_action is Action.MOVE_FORWARD:
            self.consecutive_collisions = 0
            if last_pose is not None and self.remaining == 0:
                self.extend_trail(last_pose)
        self.recent.append((pose.x_m, pose.y_m, collision))
        del self.recent[: -self.config.stuck_window_steps]

    def stop_retracing(self) -> None:
        """Give up a retrace in progress (the trail and the avoided spots stay)."""
        self.remaining = 0

    def extend_trail(self, pose: Pose) -> None:
        """Append a breadcrumb, erasing loops (coming back near an older one cuts the trail
        there), keeping the newest ``trail_length``."""
        for i, old in enumerate(self.trail):
            if math.hypot(old.x_m - pose.x_m, old.y_m - pose.y_m) < TRAIL_LOOP_M:
                del self.trail[i:]
                break
        self.trail.append(pose)
        del self.trail[: -self.config.trail_length]

    def stuck(self) -> bool:
        """At least ``stuck_collisions`` collisions in the last ``stuck_window_steps`` steps
        (of at least ``stuck_min_steps``) while not leaving a ``stuck_spread_m`` disc."""
        cfg = self.config
        recent = self.recent
        if len(recent) < cfg.stuck_min_steps or not self.trail:
            return False
        xs = np.array([r[0] for r in recent])
        ys = np.array([r[1] for r in recent])
        hits = sum(r[2] for r in recent)
        spread = float(np.hypot(xs - xs.mean(), ys - ys.mean()).max())
        return not (hits < cfg.stuck_collisions or spread > cfg.stuck_spread_m)

    def maybe_backtrack(self, pose: Pose) -> tuple[PlanResult | None, bool]:
        """Retrace the last forward steps when stuck in a tight spot.

        Returns
        -------
        (PlanResult or None, bool)
            The retracing action (None: not retracing), and whether retracing started now (the
            spot was added to :attr:`avoid`, so the distance field must be recomputed).
        """
        started = False
        if self.remaining == 0:
            if not self.stuck():
                return None, False
            self.remaining = min(self.config.backtrack_steps, len(self.trail))
            self.n_backtracks += 1
            self.avoid.append((pose.x_m, pose.y_m, self.config.avoid_radius_m))
            self.recent.clear()
            started = True
            log.debug("backtracking %d steps from %s", self.remaining, pose.xy)
        target = self.trail[-1]
        dx, dy = target.x_m - pose.x_m, target.y_m - pose.y_m
        if math.hypot(dx, dy) < BREADCRUMB_REACH_M:  # at this breadcrumb: on to the previous one
            self.trail.pop()
            self.remaining -= 1
            if self.remaining == 0 or not self.trail:
                self.remaining = 0
                return None, started
            target = self.trail[-1]
            dx, dy = target.x_m - pose.x_m, target.y_m - pose.y_m
        angle = wrap_angle(math.atan2(dy, dx) - pose.yaw_rad)
        if abs(angle) <= math.radians(self.config.turn_deg) / 2:
            return PlanResult(Action.MOVE_FORWARD, waypoint_xy=target.xy, reason="backtrack"), (
                started
            )
        action = Action.TURN_LEFT if angle > 0 else Action.TURN_RIGHT
        return PlanResult(action, waypoint_xy=target.xy, reason="backtrack"), started
