"""A shortest-path follower with privileged access to the simulator (like Habitat's
``ShortestPathFollower``): the upper bound of navigation, and a check that every episode can be
finished with the discrete action space.

It plans over the lattice of poses the discrete actions reach (0.25 m forward, 30° turns) with
weighted A*: cost one per action, heuristic the geodesic distance to the goal's view points
divided by the step length (a lower bound of the forward steps still needed), goal any pose
closer than the stop distance. It then replays the plan and calls STOP.
"""

from __future__ import annotations

import heapq
import math
from typing import Any

from openfmnav.envs.sim.env import SimEnv
from openfmnav.types import Action


class ShortestPathFollower:
    """Plans and follows the shortest action sequence to the current episode's goal.

    Parameters
    ----------
    env : SimEnv
        After ``reset``; the follower reads its navigability and distance field (privileged).
    stop_distance_m : float or None
        DistanceToGoal at which it calls STOP (default half the success distance, 0.05 m).
    max_expansions : int
        Search budget; without a plan within it the follower turns and replans.
    weight : float
        Heuristic weight (weighted A*: 1 is optimal in steps, larger plans faster and stays
        near-optimal).
    """

    def __init__(
        self,
        env: SimEnv,
        stop_distance_m: float | None = None,
        max_expansions: int = 100_000,
        weight: float = 1.5,
    ) -> None:
        self.env = env
        self.stop_distance_m = (
            env.config.success_distance_m * 0.5 if stop_distance_m is None else stop_distance_m
        )
        self.max_expansions = int(max_expansions)
        self.weight = float(weight)
        self._plan: list[Action] = []
        self._planned_from: tuple[float, float, float] | None = None

    def _state(self) -> tuple[float, float, float]:
        p = self.env.pose
        return (p.x_m, p.y_m, p.yaw_rad)

    def plan(self) -> list[Action]:
        """Shortest action sequence (without the final STOP) from the agent's pose."""
        env = self.env
        nav, field = env.nav, env._field
        if nav is None or field is None:
            raise RuntimeError("call env.reset() first")
        step = env.config.forward_step_m
        turn = math.radians(env.config.turn_deg)
        n_head = max(1, int(round(2 * math.pi / turn)))
        x0, y0, yaw0 = self._state()

        def h(x: float, y: float) -> float:
            d = nav.lookup(field, x, y)
            return self.weight * d / step if math.isfinite(d) else math.inf

        def key(x: float, y: float, k: int) -> tuple[int, int, int]:
            return (round(x / 0.02), round(y / 0.02), k % n_head)

        start = (x0, y0, 0)
        frontier: list[tuple[float, int, tuple[float, float, int]]] = [(h(x0, y0), 0, start)]
        came: dict[tuple[int, int, int], tuple[tuple[int, int, int] | None, Action | None]] = {
            key(x0, y0, 0): (None, None)
        }
        cost = {key(x0, y0, 0): 0}
        counter = 0
        expansions = 0
        goal_key = None
        while frontier and expansions < self.max_expansions:
            _, _, (x, y, k) = heapq.heappop(frontier)
            kk = key(x, y, k)
            expansions += 1
            if nav.lookup(field, x, y) < self.stop_distance_m:
                goal_key = kk
                break
            g = cost[kk]
            yaw = yaw0 + k * turn
            moves: list[tuple[Action, float, float, int]] = [
                (Action.TURN_LEFT, x, y, k + 1),
                (Action.TURN_RIGHT, x, y, k - 1),
            ]
            nx, ny = x + step * math.cos(yaw), y + step * math.sin(yaw)
            if nav.move_allowed((x, y), (nx, ny)):
                moves.append((Action.MOVE_FORWARD, nx, ny, k))
            for a, mx, my, mk in moves:
                mkk = key(mx, my, mk)
                if cost.get(mkk, math.inf) <= g + 1:
                    continue
                hv = h(mx, my)
                if not math.isfinite(hv):
                    continue
                cost[mkk] = g + 1
                came[mkk] = (kk, a)
                counter += 1
                heapq.heappush(frontier, (g + 1 + hv, counter, (mx, my, mk)))
        if goal_key is None:
            return []
        actions: list[Action] = []
        cur: tuple[int, int, int] | None = goal_key
        while cur is not None:
            prev, step_action = came[cur]
            if step_action is not None:
                actions.append(step_action)
            cur = prev
        actions.reverse()
        return actions

    def act(self) -> Action:
        """The next action towards the goal (STOP once within the stop distance)."""
        if self.env.distance_to_goal() < self.stop_distance_m:
            return Action.STOP
        state = self._state()
        if not self._plan or self._planned_from != state:
            self._plan = self.plan()
            if not self._plan:
                return Action.TURN_LEFT  # no plan within budget: look around and retry
        a = self._plan.pop(0)
        # Where the agent will be after ``a`` if it succeeds; a mismatch triggers a replan.
        self._planned_from = self._predict(state, a)
        return a

    def _predict(self, state: tuple[float, float, float], a: Action) -> tuple[float, float, float]:
        x, y, yaw = state
        cfg = self.env.config
        if a == Action.MOVE_FORWARD:
            return (
                x + cfg.forward_step_m * math.cos(yaw),
                y + cfg.forward_step_m * math.sin(yaw),
                yaw,
            )
        turn = math.radians(cfg.turn_deg)
        nyaw = yaw + (turn if a == Action.TURN_LEFT else -turn if a == Action.TURN_RIGHT else 0.0)
        w = math.atan2(math.sin(nyaw), math.cos(nyaw))
        return (x, y, math.pi if w == -math.pi else w)

    def reset(self) -> None:
        self._plan = []
        self._planned_from = None


def run_oracle_episode(env: SimEnv, episode: Any, *, max_steps: int | None = None) -> dict:
    """Run :class:`ShortestPathFollower` on ``episode``; returns the final metrics dict."""
    env.reset(options={"episode": episode})
    follower = ShortestPathFollower(env)
    limit = max_steps if max_steps is not None else env.config.max_steps
    info: dict = {}
    for _ in range(limit):
        _, _, term, trunc, info = env.step(follower.act())
        if term or trunc:
            break
    return dict(info.get("metrics", {}))
