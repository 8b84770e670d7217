"""The discrete controller: which heading to step along, which way to turn, and the camera tilt.

A forward step is evaluated at each of the ``360 / turn_deg`` headings (field value at the end
of the step plus a small price per turn needed); the agent turns towards the best heading or
steps along it. A step whose body would overlap a known obstacle or blocked cell is never
commanded. LOOK_DOWN (once per ``look_cooldown_steps``) just before stepping onto floor the
map has never seen, back to level on the next step. World metres, radians.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from openfmnav.config import PlannerConfig
from openfmnav.mapping.vssm import VSSM
from openfmnav.planning.goals import PlanResult
from openfmnav.planning.sight import LEVEL_TOLERANCE_TILT_STEPS
from openfmnav.tuning import tuned_int
from openfmnav.types import Action, Observation, Pose

# Before stepping, the floor one and two steps ahead must have been seen.
LOOK_AHEAD_STEPS = tuple(range(1, tuned_int("controller.look_ahead_steps") + 1))

# ``blocked(yaws, margin_m) -> (n,) bool``: would a forward step at each heading hit a known
# obstacle with ``margin_m`` added to the required clearance?
BlockedFn = Callable[[np.ndarray, float], np.ndarray]
# ``value(x, y) -> distance to goal (m)`` at world points.
ValueFn = Callable[[np.ndarray, np.ndarray], np.ndarray]


class Controller:
    """Turn/step choice with its memory of the last actions; one per episode.

    Parameters
    ----------
    config : PlannerConfig
        ``turn_deg``, ``forward_step_m``, ``turn_cost_steps``, ``squeeze_margin_m``,
        ``boxed_in_collisions``, ``turn_hysteresis_deg``, ``tilt_deg``, ``look_cooldown_steps``.
    """

    def __init__(self, config: PlannerConfig):
        self.config = config
        self.reset()

    def reset(self) -> None:
        """Forget the episode."""
        self.last_action: Action | None = None
        self.last_turn: Action | None = None
        self.step = 0
        self.last_look_step = -(10**9)

    def taken(self, action: Action) -> None:
        """Book the action returned this step."""
        self.step += 1
        self.last_action = action
        if action in (Action.TURN_LEFT, Action.TURN_RIGHT):
            self.last_turn = action
        elif action is Action.MOVE_FORWARD:
            self.last_turn = None

    def turn_towards(self, angle: float) -> Action:
        """Turn left for ``angle`` (radians, counter-clockwise) > 0, else right; but do not
        flip direction right after a turn the other way unless the angle exceeds
        ``turn_hysteresis_deg`` (no oscillation)."""
        want = Action.TURN_LEFT if angle > 0 else Action.TURN_RIGHT
        if (
            self.last_turn is not None
            and self.last_action in (Action.TURN_LEFT, Action.TURN_RIGHT)
            and want != self.last_turn
            and abs(angle) < math.radians(self.config.turn_hysteresis_deg)
        ):
            want = self.last_turn
        return want

    def tilt_action(self, observation: Observation) -> Action | None:
        """Bring the camera back to level (a look down lasts one frame: it is mapped)."""
        half = math.radians(self.config.tilt_deg) * LEVEL_TOLERANCE_TILT_STEPS
        if observation.tilt_rad > half:
            return Action.LOOK_DOWN
        if observation.tilt_rad < -half:
            return Action.LOOK_UP
        return None

    def should_look_down(self, vssm: VSSM, pose: Pose) -> bool:
        """About to step onto floor nobody has seen (not even carved)? Look down once."""
        cfg = self.config
        if self.step - self.last_look_step < cfg.look_cooldown_steps:
            return False
        grid = vssm.grid
        cy, sy = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
        for n in LOOK_AHEAD_STEPS:
            dist = n * cfg.forward_step_m
            r, c = grid.point_to_cell(pose.x_m + dist * cy, pose.y_m + dist * sy)
            if grid.contains(r, c) and not vssm.explored[r, c]:
                self.last_look_step = self.step
                return True
        return False

    def choose_motion(
        self,
        vssm: VSSM,
        pose: Pose,
        value: ValueFn,
        blocked: BlockedFn,
        d_agent: float,
        replanned: bool,
        consecutive_collisions: int,
    ) -> PlanResult:
        """Evaluate a forward step at every heading; turn to or step along the best.

        Each heading ``yaw + i * turn`` costs ``value`` at the end of its step plus
        ``turn_cost_steps`` of a step per turn needed, so the choice is stable while turning
        (no oscillation) and never a step into a known obstacle.
        """
        cfg = self.config
        turn = math.radians(cfg.turn_deg)
        n_head = max(1, int(round(2 * math.pi / turn)))
        offsets = np.array([((i + n_head // 2) % n_head) - n_head // 2 for i in range(n_head)])
        yaws = pose.yaw_rad + offsets * turn
        px = pose.x_m + cfg.forward_step_m * np.cos(yaws)
        py = pose.y_m + cfg.forward_step_m * np.sin(yaws)
        v = value(px, py)
        is_blocked = blocked(yaws, 0.0)
        cost = v + cfg.turn_cost_steps * cfg.forward_step_m * np.abs(offsets)
        cost = np.where(is_blocked, np.inf, cost)
        i = int(np.argmin(cost))
        if not math.isfinite(cost[i]):
            # Hemmed in at full clearance (often between an unseen obstacle's collision marks
            # and furniture): accept squeeze_margin_m less clearance rather than freeze; a
            # collision, if any, marks the real obstacle.
            tight = blocked(yaws, -cfg.squeeze_margin_m)
            cost = np.where(
                tight, np.inf, v + cfg.turn_cost_steps * cfg.forward_step_m * np.abs(offsets)
            )
            i = int(np.argmin(cost))
        if not math.isfinite(cost[i]):
            return PlanResult(
                self.turn_towards(1.0),  # any positive angle: turn left unless just turning right
                unreachable=consecutive_collisions >= cfg.boxed_in_collisions,
                distance_m=d_agent,
                replanned=replanned,
                reason="boxed in",
            )
        wp = (float(px[i]), float(py[i]))
        if offsets[i] == 0:
            if self.should_look_down(vssm, pose):
                return PlanResult(
                    Action.LOOK_DOWN,
                    waypoint_xy=wp,
                    distance_m=d_agent,
                    replanned=replanned,
                    reason="floor ahead unexplored",
                )
            return PlanResult(
                Action.MOVE_FORWARD,
                waypoint_xy=wp,
                distance_m=d_agent,
                replanned=replanned,
                reason="forward",
            )
        action = Action.TURN_LEFT if offsets[i] > 0 else Action.TURN_RIGHT
        if abs(offsets[i]) == n_head // 2 and self.last_turn is not None:
            action = self.last_turn  # exactly behind: keep turning the same way
        return PlanResult(
            action,
            waypoint_xy=wp,
            distance_m=d_agent,
            replanned=replanned,
            reason="turn to heading",
        )
