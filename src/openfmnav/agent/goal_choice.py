"""Goal selection: the proposed object to go to, else a frontier; one planner step."""

from __future__ import annotations

import math
from typing import Any

from openfmnav.agent.constraints import Verdict
from openfmnav.agent.contracts import (
    OBJECT_RETRY_STEPS,
    REACHED_RADIUS_M,
    UNREACHABLE_RADIUS_M,
    MapT,
    _Goal,
)
from openfmnav.agent.reasoning import ReasoningMixin
from openfmnav.tuning import tuned
from openfmnav.types import Action, Observation, Pose, StepExtra

# A map instance this near (m) a blocked one, or the current object goal, is that one.
SAME_INSTANCE_M = tuned("goal_choice.same_instance_m")


class GoalMixin(ReasoningMixin[MapT]):
    """Which goal to pursue at this step (object or frontier) and the planner's action for it."""

    def _best_instance(self, pose: Pose) -> tuple[str, Any] | None:
        """The map instance to go to: a proposal with score ≥ threshold, not set aside.

        The ProposeLLM's own proposals come before those the DiscoverVLM added during the
        episode (the instruction-level reasoning is trusted over a judgement on one frame).
        Within each group an object verification confirmed comes before one it has not
        (yet), then the largest ``proposal score - proposal_distance_weight * distance``
        wins (straight-line metres; equal scores: the nearest). A proposal scoring below
        ``proposal_commit_fraction`` of the best proposal (early in the episode also
        ``rank_patience_fraction`` of the best one that stays put) is passed over while
        frontiers remain and the agent is not settling; objects the settle step added come
        after all others. When the proposal points to rooms, an instance whose surroundings
        fit them less than ``room_off_fit`` (:meth:`_room_fit`) is passed over for the first
        ``room_patience_steps`` while frontiers remain, then comes after the others of its
        group. The instruction's constraints (:mod:`openfmnav.agent.constraints`) pass over
        an instance seen in a ruled-out colour and a label that is never a goal (an anchor, a
        context object); an instance of a relation's target with no anchor mapped near it
        waits while the agent is patient and, when settling, comes after the anchored ones.
        What they set aside is kept in the constraint log for the record. The choice is kept
        in ``self.chosen`` (label, rank, score, reason) for the record.
        """
        thr = self.config.detection_threshold
        cfg = self.config
        rank = self._proposal_rank()
        cut = self._commit_cut(rank)
        patient = self._no_frontier_steps == 0 and not self._settling()
        log = self._constraints()
        # None for an instruction without constraints: the choice below is then unchanged.
        view = log.view(self._map(), thr, self.proposal_labels())
        best: tuple[int, int, int, int, float, float, str, Any, float | None] | None = None
        best_verdict: Verdict | None = None
        for label in self.proposal_labels():
            tier = (
                0 if label in self._proposed_labels else 2 if label in self._settled_labels else 1
            )
            _r, score, _why = rank.get(label, (len(rank), 1.0, ""))
            if tier == 0 and score < cut:
                continue
            if view is not None and (never := view.never(label)) is not None:
                log.note(self._t, label, None, never)
                continue
            for inst in self._map().instances(label, thr):
                cx, cy = (float(v) for v in inst.center_xy)
                if any(
                    lab == label
                    and math.hypot(cx - bx, cy - by) < SAME_INSTANCE_M
                    and self._t < until
                    for lab, (bx, by), until in self._blocked_instances
                ):
                    continue
                if self.verifier is not None and self.verifier.is_rejected(label, (cx, cy)):
                    continue  # verification rejected it (a false or look-alike detection)
                verdict = None if view is None else view.judge(label, inst)
                if verdict is not None and (
                    verdict.kind == "excluded" or (verdict.kind == "wait" and patient)
                ):
                    log.note(self._t, label, (cx, cy), verdict)
                    continue
                # No anchor near it: only when settling, and after the anchored ones.
                late = int(verdict is not None and verdict.kind == "wait")
                if (
                    patient
                    and self.verifier is not None
                    and self.verifier.weak(label, (cx, cy))
                    and not self._kept_near(label, cx, cy)
                    and not self._is_goal(label, cx, cy)
                ):
                    continue  # seen once: wait for a second view while frontiers remain
                # A confirmed object before an unconfirmed one (a candidate nearer by is not
                # worth leaving the confirmed one for: sim-val-v2-0006 at realistic).
                doubt = 0
                if self.verifier is not None and not self.verifier.is_confirmed(label, (cx, cy)):
                    doubt = 1
                # In another room than the instruction points to: later, and only after it.
                fit = self._room_fit(label, inst) if tier < 2 else None
                off = int(fit is not None and fit < cfg.room_off_fit)
                if off and patient and self._t < cfg.room_patience_steps:
                    continue
                d = math.hypot(cx - pose.x_m, cy - pose.y_m)
                value = -(score - cfg.proposal_distance_weight * d)
                key = (tier, late, off, doubt, value, d)
                if best is None or key < best[:6]:
                    best = (tier, late, off, doubt, value, d, label, inst, fit)
                    best_verdict = verdict
        if best is None:
            return None
        label, inst, fit = best[6], best[7], best[8]
        r, score, why = rank.get(label, (len(rank), 1.0, "seen, and it can serve the instruction"))
        self.chosen = {"label": label, "rank": r, "score": round(score, 3), "reason": why}
        if best_verdict is not None:
            self.chosen["constraint"] = best_verdict.reason
            if best_verdict.kind == "wait":
                self.chosen["constraint"] += "; taken while settling"
        if self.rooms.get(label):
            self.chosen["rooms"] = list(self.rooms[label])
            self.chosen["room_fit"] = None if fit is None else round(fit, 3)
        return label, inst

    def _kept_near(self, label: str, cx: float, cy: float) -> bool:
        """Whether an object of ``label`` was on the map near ``(cx, cy)`` when this goal of a
        session began (:meth:`new_task`). Such an object is no single glimpse: it outlived
        the views of the earlier goals, which fade what is not detected again. It may never
        have been verified (its label was then only in the prompt), so it is driven to and
        verified there rather than waited for while frontiers remain."""
        return any(
            math.hypot(cx - kx, cy - ky) < SAME_INSTANCE_M
            for kx, ky in self._kept_objects.get(label, ())
        )

    def _search_again(self) -> bool:
        """Count only what this goal of a session saw as searched (``VSSM.search_from`` set to
        the goal's first step), once per goal. False in an episode, or when the search already
        counts only this goal's views."""
        start, vssm = self._goal_start_step, self.vssm
        if start is None or vssm is None or not hasattr(vssm, "search_from"):
            return False
        current = vssm.search_from
        if current is not None and current >= start:
            return False
        vssm.search_from = start
        self.searched_again_step = self._t
        return True

    def _is_goal(self, label: str, cx: float, cy: float) -> bool:
        """Whether the object of ``label`` at ``(cx, cy)`` is the current goal. A goal taken
        when no frontier was left is not dropped again for being seen once: the frontier
        search that the goal stops would find none again, and the agent would take and drop
        it every other step without moving (seen in realistic sequences)."""
        g = self.goal
        return (
            g is not None
            and g.kind == "object"
            and g.label == label
            and math.hypot(g.xy[0] - cx, g.xy[1] - cy) < SAME_INSTANCE_M
        )

    def _choose_and_plan(self, obs: Observation, fallbacks: list[str], extra: StepExtra) -> Action:
        pose = obs.pose
        for _attempt in range(2):
            found = self._best_instance(pose)
            if found is not None:
                label, inst = found
                cxy = (float(inst.center_xy[0]), float(inst.center_xy[1]))
                same = (
                    self.goal is not None
                    and self.goal.kind == "object"
                    and self.goal.label == label
                    and math.hypot(self.goal.xy[0] - cxy[0], self.goal.xy[1] - cxy[1])
                    < SAME_INSTANCE_M
                )
                if same:
                    assert self.goal is not None
                    self.goal.xy = cxy  # the instance may grow as more of it is seen
                    self.goal.source = inst
                    self.goal.nav = self.nav.object_goal(inst)
                else:
                    self._set_goal(
                        _Goal(
                            "object",
                            cxy,
                            label,
                            self.nav.object_goal(inst),
                            inst,
                            self._t,
                            "object_found",
                        ),
                        extra,
                    )
            elif self.goal is not None and self.goal.kind == "object":
                rejected = self.verifier is not None and self.verifier.is_rejected(
                    self.goal.label or "", self.goal.xy
                )
                aside = self._constraints().set_aside_at(
                    self.goal.label or "", self.goal.xy, self._t
                )
                # A constraint that now sets the goal aside: "object_excluded" (seen in a
                # ruled-out colour) or "object_wait" (no anchor near it).
                self._pending_reason = (
                    "object_rejected"
                    if rejected
                    else f"object_{aside}"
                    if aside is not None
                    else "object_lost"
                )
                self._set_goal(None, extra)

            if (
                self.goal is None
                and self.config.initial_scan
                and self._last_reason_step is None
                and self._t < self.nav.scan_steps
            ):
                # Look around once before the first frontier choice.
                extra.scan = True
                result = self.nav.planner.act(self._map(), obs, None)
                action = Action.parse(result.action)
                return action if action != Action.STOP else Action.TURN_LEFT
            if self.goal is None or self.goal.kind == "frontier":
                self._maybe_reason(obs, fallbacks, extra)

            if self.goal is None:
                return self._no_goal_action(obs, fallbacks)

            self._no_frontier_steps = 0
            result = self.nav.planner.act(self._map(), obs, self.goal.nav)
            action = Action.parse(result.action)
            if result.collision:
                extra.collision = True
            extra.planner = {
                "reached": bool(result.reached),
                "unreachable": bool(result.unreachable),
            }
            if result.unreachable:
                self._fallback(fallbacks, f"{self.goal.kind}_unreachable")
                if self.goal.kind == "object":
                    self._blocked_instances.append(
                        (self.goal.label or "", self.goal.xy, self._t + OBJECT_RETRY_STEPS)
                    )
                else:
                    # Frontiers come back a little moved each time: set aside the whole area.
                    self._blocked_xy.append((*self.goal.xy, UNREACHABLE_RADIUS_M))
                self._pending_reason = f"{self.goal.kind}_unreachable"
                self._set_goal(None, extra)
                continue
            if self.goal.kind == "object" and action == Action.STOP and self.verifier is not None:
                # Close-range re-check before committing to the object.
                vlm = self.roles.verifier
                label = self.goal.label or ""
                ask = None
                if vlm is not None:

                    def ask(box: Any, vlm: Any = vlm, label: str = label) -> Any:
                        return vlm.verify(obs, label, box)

                verdict = self.verifier.check_stop(label, self.goal.xy, self._t, ask)
                extra.verify_stop = verdict.record()
                if verdict.kind == "reject":
                    self._pending_reason = "object_rejected"
                    self._set_goal(None, extra)
                    continue
                if verdict.kind == "look":
                    # Look again from here (the planner turns back to face it next step).
                    return Action.TURN_LEFT
            if self.goal.kind == "frontier" and (action == Action.STOP or result.reached):
                # A frontier is not the target: never stop there; choose the next one.
                self._blocked_xy.append((*self.goal.xy, REACHED_RADIUS_M))
                self._pending_reason = "frontier_reached"
                self._set_goal(None, extra)
                continue
            return action
        self._fallback(fallbacks, "replan_limit")
        # No path to two goals in a row from here: the map may have closed in on the agent.
        if self.nav.unstick is not None and self.nav.unstick(self._map(), pose):
            self._fallback(fallbacks, "unstick")
            self._blocked_xy.clear()
        return Action.TURN_LEFT

    def _no_goal_action(self, obs: Observation, fallbacks: list[str]) -> Action:
        """No object and no frontier: turn in place to see more; stop after two full turns.

        The planner is still asked (with no goal) so that its collision and pose bookkeeping
        sees every step.
        """
        self._no_frontier_steps += 1
        if self._no_frontier_steps > self.config.no_frontier_stop_steps and self._search_again():
            # A kept map with nothing of the goal on it and no frontier left: what the earlier
            # goals saw may have been missed (a detector that errs), so search again what this
            # goal has not seen itself before giving up.
            self._fallback(fallbacks, "search_again")
            self._no_frontier_steps = 0
            self._pending_reason = "search_again"
        elif self._no_frontier_steps > self.config.no_frontier_stop_steps:
            self._fallback(fallbacks, "no_frontier_stop")
            return Action.STOP
        self._fallback(fallbacks, "no_frontier_turn")
        result = self.nav.planner.act(self._map(), obs, None)
        action = Action.parse(result.action)
        return action if action != Action.STOP else Action.TURN_LEFT
