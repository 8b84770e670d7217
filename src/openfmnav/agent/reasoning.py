"""Frontier choice: the reasoning schedule (every δ steps), candidates and Reasoner scores."""

from __future__ import annotations

import math
from typing import Any, cast

from openfmnav.agent.contracts import FrontierLike, MapT, _Goal
from openfmnav.agent.state import AgentState
from openfmnav.exploration.attributes import attributed_goals, mark_other_instances
from openfmnav.tuning import tuned
from openfmnav.types import AreaDescription, Observation, Pose, StepExtra

# The Reasoner's chosen frontier this near (m) the current frontier goal keeps that goal.
SAME_FRONTIER_M = tuned("reasoning.same_frontier_m")


class ReasoningMixin(AgentState[MapT]):
    """Choose a frontier goal: when to ask the Reasoner, which frontiers, and their scores."""

    def _goal_frontier_gone(self) -> bool:
        """Whether the current frontier goal has been explored (it borders nothing unknown)."""
        goal = self.goal
        if goal is None or goal.kind != "frontier" or self.nav.frontier_open is None:
            return False
        return not self.nav.frontier_open(self._map(), cast("FrontierLike", goal.source))

    def _maybe_reason(self, obs: Observation, fallbacks: list[str], extra: StepExtra) -> None:
        """Choose a frontier goal every δ steps, or at once when there is no valid goal."""
        due = self._last_reason_step is None or (
            self._t - self._last_reason_step >= self.config.reason_interval
        )
        reason = "interval"
        if self.goal is not None and not due:
            if self._goal_frontier_gone():
                reason = "frontier_explored"
            else:
                return
        elif self.goal is None and self._pending_reason:
            reason = self._pending_reason
        elif self.goal is None and self._last_reason_step is None:
            reason = "start"

        frontiers, dist = self._candidate_frontiers(obs.pose, fallbacks)
        self._last_reason_step = self._t
        self._pending_reason = None
        self.frontiers = frontiers
        if not frontiers:
            self._fallback(fallbacks, "no_frontier")
            if self.goal is not None:
                self._pending_reason = "no_frontier"
                self._set_goal(None, extra)
            return
        areas = [self._describe(f) for f in frontiers]
        scores, how = self._score(areas, fallbacks)
        # argmax of the scores (less a distance cost if configured); ties (e.g. every area
        # "contains nothing") go to the nearest.
        w = self.config.frontier_distance_weight
        utility = [scores[i] - w * dist[i] for i in range(len(frontiers))]
        order = sorted(range(len(frontiers)), key=lambda i: (-round(utility[i], 6), dist[i]))
        best = order[0]
        f = frontiers[best]
        gxy = (float(f.goal_xy[0]), float(f.goal_xy[1]))
        decision = {
            "step": self._t,
            "reason": reason,
            "how": how,
            "goal": self._goal_text(),
            "frontiers": [
                {
                    "id": int(fr.id),
                    "goal_xy": [round(float(fr.goal_xy[0]), 3), round(float(fr.goal_xy[1]), 3)],
                    "distance_m": round(dist[i], 3),
                    "description": areas[i].text,
                    "objects": list(areas[i].names),
                    "score": round(float(scores[i]), 4),
                }
                for i, fr in enumerate(frontiers)
            ],
            "chosen": best,
        }
        self.decisions.append(decision)
        extra.decision = decision
        keep = (
            self.goal is not None
            and self.goal.kind == "frontier"
            and math.hypot(self.goal.xy[0] - gxy[0], self.goal.xy[1] - gxy[1]) < SAME_FRONTIER_M
        )
        if keep:
            assert self.goal is not None
            self.goal.source = f
            self.goal.nav = self.nav.point_goal(f)
        else:
            self._set_goal(
                _Goal(
                    "frontier",
                    gxy,
                    areas[best].text,
                    self.nav.point_goal(f),
                    f,
                    self._t,
                    reason,
                    area=areas[best],
                ),
                extra,
            )

    def _describe(self, frontier: FrontierLike) -> AreaDescription:
        """The frontier's area record, seen instances of attributed goals marked as such.

        "This area contains toilet that is not beige." when the goal is a beige toilet and the
        toilet there was mapped without a "beige toilet" detection (``exploration.attributes``).
        """
        labels = tuple(frontier.labels or ())
        goals = attributed_goals(self.proposals)
        marked = mark_other_instances(labels, goals) if goals and labels else []
        if any(o.not_values for o in marked):
            return AreaDescription.of(marked)
        return frontier.area

    def _candidate_frontiers(
        self, pose: Pose, fallbacks: list[str]
    ) -> tuple[list[Any], list[float]]:
        """Frontiers to choose from, with their distances (m).

        Reachable frontiers not known to be unreachable or reached. If the map gives no
        reachable frontier at all (e.g. the agent stands in an inflated obstacle cell after a
        collision, so the distance field from it is empty), the unreachable ones are taken with
        straight-line distances and the planner's own path search decides (recorded). If every
        frontier was set aside earlier, the set-aside list is cleared once (recorded).
        """
        found = list(self.nav.find_frontiers(self._map(), pose))
        if not found:
            return [], []
        dist = [float(f.distance_m) for f in found]
        if not any(math.isfinite(d) for d in dist):
            self._fallback(fallbacks, "frontier_distance_euclidean")
            dist = [
                math.hypot(float(f.goal_xy[0]) - pose.x_m, float(f.goal_xy[1]) - pose.y_m)
                for f in found
            ]

        def blocked(f: Any) -> bool:
            gx, gy = float(f.goal_xy[0]), float(f.goal_xy[1])
            return any(math.hypot(gx - bx, gy - by) < r for bx, by, r in self._blocked_xy)

        keep = [i for i, f in enumerate(found) if math.isfinite(dist[i]) and not blocked(found[i])]
        if not keep and self._blocked_xy:
            self._fallback(fallbacks, "frontier_blocklist_cleared")
            self._blocked_xy.clear()
            keep = [i for i in range(len(found)) if math.isfinite(dist[i])]
        return [found[i] for i in keep], [dist[i] for i in keep]

    def _score(
        self, descriptions: list[AreaDescription], fallbacks: list[str]
    ) -> tuple[list[float], str]:
        """Reasoner scores for ``descriptions``; skipped when the set is unchanged."""
        if "scoring" in self.ablations:
            return [0.0] * len(descriptions), "nearest"
        key = tuple(sorted(set(descriptions), key=lambda a: a.text))
        # Same descriptions as at the last call (or some of them, after a frontier was set
        # aside): the scores of that call still hold for the same goal and thought.
        if self._last_descriptions is not None and set(key) <= set(self._last_descriptions):
            self.reason_skipped += 1
            return [self._last_scores[d] for d in descriptions], "reused"
        thought = "" if "cot" in self.ablations else self.thought
        unique = list(dict.fromkeys(descriptions))
        result = self.roles.reasoner.score(self._goal_text(), thought, unique)
        self.reason_calls += 1
        values = [float(v) for v in result.values]
        if result.fallback:
            self._fallback(fallbacks, "reason:fallback", result.fallback)
        if len(values) != len(unique):
            self._fallback(fallbacks, "reason:wrong_length")
            values = (values + [0.0] * len(unique))[: len(unique)]
        by_desc = {
            d: min(1.0, max(0.0, v)) if math.isfinite(v) else 0.0
            for d, v in zip(unique, values, strict=True)
        }
        self._last_descriptions = key
        self._last_scores = by_desc
        return [by_desc[d] for d in descriptions], "reasoner"
