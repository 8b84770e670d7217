"""Baseline agents on the same ``Agent`` protocol as OpenFMNav: FBE and random.

* :class:`FBEAgent`: frontier-based exploration (Yamauchi 1997). It maps with the VSSM, always
  drives to the nearest reachable frontier, perceives only the target categories it is given,
  and goes to and stops at the goal category once it is on the map (score >= threshold).
  With ``agent.verification: true`` it verifies the target before stopping, as OpenFMNav does
  (:mod:`openfmnav.verification.verifier`; off by default).
* :class:`RandomAgent`: uniformly random movement actions from a seeded generator; STOP at the
  step limit.
"""

from __future__ import annotations

import logging
import math
from collections import Counter
from collections.abc import Sequence
from typing import Any

import numpy as np

from openfmnav.config import Config
from openfmnav.exploration import Frontier, find_frontiers, frontier_is_open
from openfmnav.foundation.roles import Perceiver
from openfmnav.labels import normalize_label
from openfmnav.mapping import VSSM
from openfmnav.planning import ObjectGoal, Planner, PlanResult, PointGoal
from openfmnav.sensors import FaultWatch, require_observation
from openfmnav.tuning import tuned_int
from openfmnav.types import Action, Observation, StepExtra, StepInfo
from openfmnav.verification.verifier import TargetVerifier, make_verifier, verification_enabled

log = logging.getLogger(__name__)

_SCAN_STEPS = tuned_int("baselines.scan_steps")  # one full turn at 30 degrees per step


class FBEAgent:
    """Frontier-based exploration with a goal-category detector.

    Parameters
    ----------
    perceiver : Perceiver or None
        Detector asked only for the target categories each step (None: no detection, pure
        exploration).
    config : Config, optional
        ``map``, ``exploration`` and ``planner`` are used (the environment ends the episode at
        its step limit; the agent does not STOP there).
    threshold : float, optional
        Score for "on the map" (default ``config.agent.detection_threshold``, 0.55).
    initial_scan : bool
        Turn a full circle before the first frontier.
    vlm : Verifier or None
        Optional VerifyVLM asked at a STOP when verification is on.
    """

    name = "fbe"

    def __init__(
        self,
        perceiver: Perceiver | None = None,
        config: Config | None = None,
        *,
        threshold: float | None = None,
        initial_scan: bool = True,
        vlm: Any | None = None,
    ) -> None:
        self.config = config or Config()
        self.vlm = vlm
        self.perceiver = perceiver
        self.threshold = (
            self.config.agent.detection_threshold if threshold is None else float(threshold)
        )
        self.initial_scan = initial_scan
        # The robot's depth range: depth far beyond it is refused as the wrong unit.
        self.sensors = FaultWatch.from_config(
            self.config.agent, max_depth_m=self.config.robot.max_depth_m
        )
        self.planner = Planner(self.config.planner, hfov_deg=self.config.sim.hfov_deg)
        self.verifier: TargetVerifier | None = (
            make_verifier(self.config.agent)
            if verification_enabled(self.config.agent, "fbe")
            else None
        )
        self.reset("")
        self._started = False  # the reset above only sets the fields; act needs a real one

    def reset(
        self,
        instruction: str,
        *,
        target_categories: Sequence[str] | None = None,
        seed: int | None = None,
    ) -> None:
        """Start an episode; ``target_categories`` are the labels to detect (default: the
        instruction text itself as one open-set label). ``seed`` (the harness's episode seed)
        reseeds the perceiver's error generator, as the OpenFMNav agent does."""
        reseed = getattr(self.perceiver, "reset", None)
        if seed is not None and callable(reseed):
            reseed(seed)
        self.instruction = str(instruction)
        if target_categories:
            targets = [normalize_label(t) for t in target_categories if normalize_label(t)]
        else:
            targets = [normalize_label(instruction)] if normalize_label(instruction) else []
        self.targets: list[str] = list(dict.fromkeys(targets))
        self.vssm: VSSM | None = None
        self.planner.reset()
        self._t = 0
        self.sensors.reset()
        self._goal: ObjectGoal | PointGoal | None = None
        self._goal_kind = ""
        self._goal_frontier: Frontier | None = None
        self._goal_since = 0
        self._bad_points: list[tuple[float, float]] = []
        self._bad_objects: list[tuple[float, float]] = []
        self._no_frontier = 0
        self._fallbacks: Counter[str] = Counter()
        self._goals: list[dict[str, Any]] = []
        self._collisions = 0
        self._stop_reason = ""
        self._detections = 0
        if self.verifier is not None:
            self.verifier.reset(self.targets)
        self._started = True

    # ------------------------------------------------------------------ helpers
    def _fallback(self, fallbacks: list[str], name: str) -> None:
        fallbacks.append(name)
        self._fallbacks[name] += 1

    def _is_bad(self, xy: tuple[float, float], bad: list[tuple[float, float]], r: float) -> bool:
        return any(math.hypot(xy[0] - bx, xy[1] - by) < r for bx, by in bad)

    def _object_goal(self, obs: Observation) -> ObjectGoal | None:
        assert self.vssm is not None
        best = None
        best_key = None
        for label in self.targets:
            for inst in self.vssm.instances(label, self.threshold):
                if self._is_bad(inst.center_xy, self._bad_objects, 0.5):
                    continue
                if self.verifier is not None and self.verifier.is_rejected(label, inst.center_xy):
                    continue
                d = math.hypot(inst.center_xy[0] - obs.pose.x_m, inst.center_xy[1] - obs.pose.y_m)
                key = (-round(inst.score, 2), d)
                if best_key is None or key < best_key:
                    best, best_key = inst, key
        if best is None:
            return None
        return ObjectGoal.from_instance(best)

    def _choose_frontier(self, obs: Observation) -> Frontier | None:
        assert self.vssm is not None
        frontiers = find_frontiers(
            self.vssm,
            obs.pose,
            self.config.exploration,
            agent_radius_m=self.config.planner.agent_radius_m,
        )
        reach = self.config.planner.point_reach_m
        for f in frontiers:  # nearest first
            if not f.reachable or f.distance_m <= reach:
                continue  # a frontier at our feet would count as reached at once
            if not self._is_bad(f.goal_xy, self._bad_points, 0.75):
                return f
        return None

    def _set_goal(self, kind: str, goal: ObjectGoal | PointGoal, frontier: Frontier | None) -> None:
        self._goal, self._goal_kind, self._goal_frontier = goal, kind, frontier
        self._goal_since = self._t
        rec: dict[str, Any] = {"step": self._t, "kind": kind}
        if isinstance(goal, PointGoal):
            rec["xy"] = [round(goal.xy[0], 3), round(goal.xy[1], 3)]
            if frontier is not None:
                rec["distance_m"] = round(frontier.distance_m, 3)
        else:
            rec["label"] = goal.label
        self._goals.append(rec)

    # ------------------------------------------------------------------ act
    def act(self, observation: Observation) -> tuple[Action, StepInfo]:
        """One step: perceive targets, map, pick the goal, plan.

        Raises
        ------
        RuntimeError
            If called before :meth:`reset`.
        TypeError
            If ``observation`` is not an :class:`~openfmnav.types.Observation`.
        openfmnav.sensors.DepthUnitsError
            If the depth is far beyond ``robot.max_depth_m`` (millimetres?).
        """
        if not self._started:
            raise RuntimeError("FBEAgent.act called before reset(instruction)")
        obs = require_observation(observation, "FBEAgent.act")
        fallbacks: list[str] = []
        faults = self.sensors.check(obs, self._t)  # raises under the "raise" policy
        if self.vssm is None:
            self.vssm = VSSM(self.config.map, center_xy=obs.pose.xy)
        detections = []
        extra = StepExtra()
        extra_labels = self.verifier.extra_labels() if self.verifier is not None else []
        if self.perceiver is not None and self.targets:
            try:
                detections = list(self.perceiver.detect(obs, [*self.targets, *extra_labels]))
            except Exception as exc:  # a detector failure must not end the episode
                log.warning("perceiver failed: %s", exc)
                self._fallback(fallbacks, f"perceiver_error:{type(exc).__name__}")
        if self.verifier is not None:
            # The same detection threshold as the map's "on the map" score.
            events = self.verifier.update(
                obs, [d for d in detections if d.score >= self.threshold], self._t
            )
            if events:
                extra.verification = events
            wanted = set(self.targets)
            detections = [d for d in detections if normalize_label(d.label) in wanted]
        self._detections += len(detections)
        self.vssm.update(obs, detections, labels=self.targets)

        action, mode, result = self._decide(obs, fallbacks, extra)
        if self.sensors.stops(faults):
            action, mode = Action.STOP, "sensor_fault"  # blind or lost: stop, do not wander
            extra.stopped_for = faults
        if result is not None and result.collision:
            self._collisions += 1
        # No STOP at the step limit: the environment ends the episode there, and a STOP the
        # agent did not decide on could count as a success where it happens to stand.
        if action is Action.STOP and not self._stop_reason:
            self._stop_reason = mode
        goal_xy = None
        goal_label = None
        if isinstance(self._goal, PointGoal):
            goal_xy = self._goal.xy
        elif isinstance(self._goal, ObjectGoal):
            goal_label = self._goal.label
            x, y = self.vssm.grid.cell_to_world(self._goal.cells[:, 0], self._goal.cells[:, 1])
            goal_xy = (float(np.mean(x)), float(np.mean(y)))
        if result is not None:
            extra.planner = {
                "reason": result.reason,
                "distance_m": result.distance_m if math.isfinite(result.distance_m) else None,
                "replanned": result.replanned,
            }
        info = StepInfo(
            step=self._t,
            action=action,
            mode=mode,
            goal_xy=goal_xy,
            goal_label=goal_label,
            collision=bool(result.collision) if result is not None else False,
            fallbacks=fallbacks,
            extra=extra,
            faults=faults,
        )
        self._t += 1
        return action, info

    def _decide(
        self, obs: Observation, fallbacks: list[str], extra: StepExtra
    ) -> tuple[Action, str, PlanResult | None]:
        assert self.vssm is not None
        # Exploit: the goal category is on the map.
        obj = self._object_goal(obs)
        if obj is not None:
            if self._goal_kind != "object":
                self._set_goal("object", obj, None)
            else:
                self._goal = obj  # cells grow as more of it is seen
            res = self.planner.act(self.vssm, obs, obj)
            verdict = None
            if res.action is Action.STOP and self.verifier is not None:
                x, y = self.vssm.grid.cell_to_world(obj.cells[:, 0], obj.cells[:, 1])
                vlm = self.vlm
                ask = None
                if vlm is not None:

                    def ask(box: Any, vlm: Any = vlm, label: str = obj.label) -> Any:
                        return vlm.verify(obs, label, box)

                verdict = self.verifier.check_stop(
                    obj.label, (float(np.mean(x)), float(np.mean(y))), self._t, ask
                )
                extra.verify_stop = verdict.record()
                if verdict.kind == "look":
                    return Action.TURN_LEFT, "verify", res
            if res.action is Action.STOP and (verdict is None or verdict.kind == "stop"):
                return Action.STOP, "object", res
            if verdict is not None and verdict.kind == "reject":
                self._goal, self._goal_kind = None, ""
            elif not res.unreachable:
                return res.action, "object", res
            else:
                self._fallback(fallbacks, "object_unreachable")
                x, y = self.vssm.grid.cell_to_world(obj.cells[:, 0], obj.cells[:, 1])
                self._bad_objects.append((float(np.mean(x)), float(np.mean(y))))
                self._goal, self._goal_kind = None, ""
        elif self._goal_kind == "object":
            self._goal, self._goal_kind = None, ""  # it faded from the map

        if self.initial_scan and self._t < _SCAN_STEPS:
            return Action.TURN_LEFT, "scan", None

        # Explore: nearest frontier.
        for _attempt in range(3):
            if self._goal is None or self._goal_stale():
                f = self._choose_frontier(obs)
                if f is None:
                    self._goal = None
                    self._goal_kind = ""
                    break
                self._set_goal("frontier", PointGoal(f.goal_xy), f)
            assert self._goal is not None
            res = self.planner.act(self.vssm, obs, self._goal)
            if res.reached:
                # A frontier still open after we reached it shows nothing new from here.
                assert isinstance(self._goal, PointGoal)
                self._bad_points.append(self._goal.xy)
                self._goal = None
                continue
            if res.unreachable:
                self._fallback(fallbacks, "frontier_unreachable")
                assert isinstance(self._goal, PointGoal)
                self._bad_points.append(self._goal.xy)
                self._goal = None
                continue
            self._no_frontier = 0
            return res.action, "frontier", res
        # No frontier left: turn to look around; after two full turns give up.
        self._no_frontier += 1
        if self._no_frontier > 2 * _SCAN_STEPS:
            self._fallback(fallbacks, "no_frontier_stop")
            return Action.STOP, "no_frontier", None
        self._fallback(fallbacks, "no_frontier_turn")
        return Action.TURN_LEFT, "no_frontier", None

    def _goal_stale(self) -> bool:
        """Re-check the frontier goal every 10 steps: is it still next to unexplored space?"""
        if self._goal_kind != "frontier" or self._goal_frontier is None:
            return False
        if self._t - self._goal_since < 10:
            return False
        assert self.vssm is not None
        if frontier_is_open(self.vssm, self._goal_frontier):
            self._goal_since = self._t
            return False
        return True

    def episode_record(self) -> dict[str, Any]:
        """JSON-able summary: targets, goals chosen, fallback counts, collisions, map size."""
        labels = self.vssm.labels if self.vssm is not None else []
        return {
            "agent": self.name,
            "instruction": self.instruction,
            "targets": list(self.targets),
            "steps": self._t,
            "goals": list(self._goals),
            "fallbacks": dict(self._fallbacks),
            "collisions": self._collisions,
            "detections": self._detections,
            "planner_replans": self.planner.n_replans,
            "map_labels": labels,
            "stop_reason": self._stop_reason,
            "verification": self.verifier.record() if self.verifier is not None else None,
            "sensor_faults": self.sensors.record(),
        }


class RandomAgent:
    """Random actions (forward twice as likely as each turn), STOP at the step limit.

    Parameters
    ----------
    seed : int
        Seed of the ``np.random.Generator``; :meth:`reset` restarts the stream.
    max_steps : int
        The agent calls STOP at step ``max_steps - 1``.
    """

    name = "random"
    _ACTIONS = (Action.MOVE_FORWARD, Action.MOVE_FORWARD, Action.TURN_LEFT, Action.TURN_RIGHT)

    def __init__(self, seed: int = 0, max_steps: int = 500) -> None:
        if int(max_steps) < 1:
            raise ValueError(f"max_steps must be >= 1, got {max_steps!r}")
        self.seed = int(seed)
        self.max_steps = int(max_steps)
        self.reset("")
        self._started = False  # as FBEAgent: act needs a reset of its own

    def reset(self, instruction: str, *, target_categories: Sequence[str] | None = None) -> None:
        """Start an episode: restart the random stream (``target_categories`` are recorded)."""
        self.instruction = str(instruction)
        self.targets = list(target_categories or [])
        self._rng = np.random.default_rng(self.seed)
        self._t = 0
        self._counts: Counter[str] = Counter()
        self._started = True

    def act(self, observation: Observation) -> tuple[Action, StepInfo]:
        """A random movement action (STOP at step ``max_steps - 1``); ``observation`` is unread.

        Raises
        ------
        RuntimeError
            If called before :meth:`reset`.
        TypeError
            If ``observation`` is not an :class:`~openfmnav.types.Observation`.
        """
        if not self._started:
            raise RuntimeError("RandomAgent.act called before reset(instruction)")
        require_observation(observation, "RandomAgent.act")
        if self._t + 1 >= self.max_steps:
            action = Action.STOP
        else:
            action = self._ACTIONS[int(self._rng.integers(len(self._ACTIONS)))]
        self._counts[action.name] += 1
        info = StepInfo(step=self._t, action=action, mode="random")
        self._t += 1
        return action, info

    def episode_record(self) -> dict[str, Any]:
        return {
            "agent": self.name,
            "instruction": self.instruction,
            "targets": self.targets,
            "seed": self.seed,
            "steps": self._t,
            "actions": dict(self._counts),
            "fallbacks": {},
        }
