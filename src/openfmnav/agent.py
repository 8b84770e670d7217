"""The OpenFMNav agent: the paper's Algorithm 1, composed from injected parts.

The agent never imports a simulator. A robot (or the evaluation harness) drives it with::

    agent.reset("I'm exhausted, I need to lie down")
    while True:
        action, info = agent.act(observation)   # observation: openfmnav.types.Observation
        ...

One step of :meth:`OpenFMNavAgent.act` (Algorithm 1 of Kuang et al. 2024):

1. with probability ``discover_frequency`` (σ, seeded generator) ask the Discoverer for new
   objects and new proposals;
2. prompt = prior ∪ proposed ∪ discovered objects; the Perceiver detects them and the VSSM is
   updated with the detections;
3. if a proposed object is on the map with score ≥ ``detection_threshold`` the goal is that
   object and the planner stops in front of it;
4. otherwise every ``reason_interval`` (δ) steps the frontiers are described and scored by the
   Reasoner and the best one becomes the goal; in between the goal is kept. The goal is replaced
   early when it is reached, explored, vanished or unreachable (recorded as the decision's
   ``reason``).

Everything the agent does that is not the plain method (a reply that did not parse, no frontier,
an unreachable goal, ...) is named in :attr:`StepInfo.fallbacks` and counted in
:meth:`OpenFMNavAgent.episode_record`.

Model-call economy: the Reasoner is not called when the set of frontier descriptions is the same
as at its last call, or a part of it (a frontier was set aside); the scores of that call are
reused (``reason_skipped`` in the record). Replies are also cached on disk by the roles.
"""

from __future__ import annotations

import inspect
import logging
import math
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np

from openfmnav.config import AgentConfig
from openfmnav.sensors import FaultWatch
from openfmnav.types import Action, Observation, Pose, StepInfo, TargetObject
from openfmnav.verification import TargetVerifier, make_verifier, verification_enabled

log = logging.getLogger(__name__)

# Around the goal of a frontier found unreachable (or reached), new frontiers are set aside.
UNREACHABLE_RADIUS_M = 1.0
REACHED_RADIUS_M = 0.5
# An object the planner found unreachable is tried again after this many steps (the map
# around it will have grown).
OBJECT_RETRY_STEPS = 60

ABLATIONS: tuple[str, ...] = ("discovery", "scoring", "cot", "verification")
"""Names accepted by ``OpenFMNavAgent(ablations=...)``:

* ``discovery``: no DiscoverVLM calls (prompt = prior ∪ proposed).
* ``scoring``: the Reasoner does not rate frontiers; the nearest frontier is taken (the
  Reasoner protocol has no "choose one" call, so "w/o scoring" here means "w/o the rating
  step": frontier choice falls back to geometry, everything else unchanged).
* ``cot``: no chain-of-thought: the proposer's thought is not passed to the Reasoner (the
  factory also turns ``chain_of_thought`` off in the roles' configs).
* ``verification``: no target verification (:mod:`openfmnav.verification`): the agent stops
  at the first proposed object on the map, as in Algorithm 1.
"""


@runtime_checkable
class Agent(Protocol):
    """What the evaluation harness (and a robot) drives. FBE and Random follow it too."""

    def reset(self, instruction: str, *, target_categories: Sequence[str] | None = None) -> None:
        """Start an episode. ``target_categories`` is only used by baselines that need it."""
        ...

    def act(self, observation: Observation) -> tuple[Action, StepInfo]:
        """The next action for ``observation`` and what was decided at this step."""
        ...

    def episode_record(self) -> dict[str, Any]:
        """JSON-able account of the episode so far (proposals, decisions, usage, fallbacks)."""
        ...


# ----------------------------------------------------------------------------------------------
# The navigation parts the agent is given (structural types; the real ones are in
# openfmnav.mapping, openfmnav.exploration and openfmnav.planning, wired in openfmnav.factory).


class MapLike(Protocol):
    """The part of :class:`openfmnav.mapping.VSSM` the agent uses."""

    @property
    def labels(self) -> Sequence[str]: ...

    def add_channel(self, label: str) -> Any: ...

    def update(self, observation: Observation, detections: Sequence[Any]) -> Any: ...

    def instances(self, label: str, threshold: float) -> Sequence[Any]: ...


class PlannerLike(Protocol):
    """The part of :class:`openfmnav.planning.Planner` the agent uses."""

    def reset(self) -> None: ...

    def act(self, vssm: Any, observation: Observation, goal: Any) -> Any: ...


@dataclass
class NavParts:
    """The map, frontier and planner pieces of the agent, injected so the loop stays testable.

    Attributes
    ----------
    new_map : callable
        ``new_map(center_xy) -> MapLike``: an empty VSSM centred on the first pose (world m).
    find_frontiers : callable
        ``find_frontiers(vssm, pose) -> list[Frontier]``; each frontier has ``goal_xy`` (world
        m), ``distance_m``, ``description`` and ``cells`` ((N, 2) int (row, col) of the map).
    planner : PlannerLike
        ``act(vssm, observation, goal)`` returns a result with ``action``, ``reached`` and
        ``unreachable``.
    point_goal : callable
        ``point_goal(frontier) -> goal`` as the planner expects it.
    object_goal : callable
        ``object_goal(instance) -> goal`` for a map instance (its cells).
    frontier_open : callable or None
        ``frontier_open(vssm, frontier) -> bool``: whether the frontier still borders unexplored
        space. ``None`` means "assume it is open until the planner reports it reached".
    scan_steps : int
        Turns of a full circle (360° / turn angle), for ``AgentConfig.initial_scan``.
    unstick : callable or None
        ``unstick(vssm, pose) -> int``: forget collision evidence around the agent when the
        planner finds no path to any goal from where it stands (the marks of earlier bumps can
        close a doorway on the map); returns the number of cells cleared.
    """

    new_map: Callable[[tuple[float, float]], Any]
    find_frontiers: Callable[[Any, Pose], Sequence[Any]]
    planner: Any
    point_goal: Callable[[Any], Any]
    object_goal: Callable[[Any], Any]
    frontier_open: Callable[[Any, Any], bool] | None = None
    scan_steps: int = 12
    unstick: Callable[[Any, Pose], int] | None = None


@dataclass
class _Goal:
    kind: str  # "object" or "frontier"
    xy: tuple[float, float]
    label: str | None
    nav: Any
    source: Any  # the frontier or the map instance
    since_step: int
    reason: str


def _label_text(obj: Any) -> str:
    text = getattr(obj, "text", None)
    if isinstance(text, str):
        return text
    return str(obj)


def _norm(label: str) -> str:
    return " ".join(str(label).lower().split()).strip(" .")


def _usage_dict(usage: Any) -> dict[str, Any]:
    """A JSON-able view of one role's usage object (a dataclass or a mapping)."""
    if usage is None:
        return {}
    if isinstance(usage, Mapping):
        return {str(k): v for k, v in usage.items()}
    fields = getattr(usage, "__dataclass_fields__", None)
    if fields:
        return {k: getattr(usage, k) for k in fields}
    return {"value": str(usage)}


class OpenFMNavAgent:
    """OpenFMNav (Algorithm 1) with injected foundation roles and navigation parts.

    Parameters
    ----------
    roles
        Object with ``proposer``, ``discoverer``, ``perceiver`` and ``reasoner`` (see
        :mod:`openfmnav.foundation.roles`), e.g. :class:`openfmnav.foundation.Roles`; usage is
        read from ``roles.snapshot()`` when present and reset with ``roles.reset(seed)``.
    config : AgentConfig
        The loop's hyperparameters (σ, δ, the detection threshold, prior objects, seed).
    nav : NavParts
        Map, frontiers and planner.
    ablations : sequence of str
        Subset of :data:`ABLATIONS`.

    Raises
    ------
    ValueError
        For an unknown ablation name.
    """

    def __init__(
        self,
        roles: Any,
        config: AgentConfig | None = None,
        *,
        nav: NavParts,
        ablations: Sequence[str] = (),
    ) -> None:
        self.roles = roles
        self.config = config if config is not None else AgentConfig()
        self.nav = nav
        bad = [a for a in ablations if a not in ABLATIONS]
        if bad:
            raise ValueError(f"unknown ablation {bad[0]!r} (allowed: {', '.join(ABLATIONS)})")
        self.ablations = frozenset(ablations)
        self.verifier: TargetVerifier | None = (
            make_verifier(self.config)
            if verification_enabled(self.config, "openfmnav", ablations)
            else None
        )
        self.sensors = FaultWatch.from_config(self.config)
        self._episode = 0
        self._instruction = ""
        self._started = False
        self._rng = np.random.default_rng(self.config.seed)
        self.vssm: Any = None
        self._clear()

    # ------------------------------------------------------------------ episode state
    def _clear(self) -> None:
        self._t = 0
        self.sensors.reset()
        self.vssm = None
        self.proposals: list[TargetObject] = []
        self.thought = ""
        self.discovered: list[str] = []
        self.goal: _Goal | None = None
        self._last_reason_step: int | None = None
        self._last_descriptions: tuple[str, ...] | None = None
        self._last_scores: dict[str, float] = {}
        self._blocked_xy: list[tuple[float, float, float]] = []  # (x, y, radius) set aside
        # (label, xy, until step): objects the planner found unreachable, retried later.
        self._blocked_instances: list[tuple[str, tuple[float, float], int]] = []
        self._proposed_labels: set[str] = set()
        self.chosen: dict[str, Any] = {}  # why the current object goal was chosen
        self._proposal_confidence = 1.0
        self._pending_reason: str | None = None
        self._no_frontier_steps = 0
        self.decisions: list[dict[str, Any]] = []
        self.discoveries: list[dict[str, Any]] = []
        self.goal_changes: list[dict[str, Any]] = []
        self.actions: list[int] = []
        self.fallback_counts: Counter[str] = Counter()
        self.reason_calls = 0
        self.reason_skipped = 0
        self.discover_calls = 0
        self.perceive_calls = 0
        self.last_step: StepInfo | None = None
        self.frontiers: list[Any] = []  # the frontiers of the last decision (for pictures)
        self.trajectory: list[tuple[float, float, float]] = []

    def reset(
        self,
        instruction: str,
        *,
        target_categories: Sequence[str] | None = None,
        seed: int | None = None,
    ) -> None:
        """Start an episode: propose objects for ``instruction`` (once per episode).

        Parameters
        ----------
        instruction : str
            Free-form instruction or an object category.
        target_categories : sequence of str, optional
            Ignored: OpenFMNav gets only the instruction (baselines use it).
        seed : int, optional
            Seeds the discovery draws; default ``config.seed`` plus the episode count.

        Raises
        ------
        ValueError
            If ``instruction`` is empty or whitespace.
        """
        del target_categories  # OpenFMNav only reads the instruction.
        if not isinstance(instruction, str) or not instruction.strip():
            raise ValueError(f"instruction must be a non-empty string, got {instruction!r}")
        self._clear()
        self._instruction = instruction.strip()
        self._rng = np.random.default_rng(
            self.config.seed + self._episode if seed is None else seed
        )
        self._episode += 1
        self._reset_roles(seed)
        planner_reset = getattr(self.nav.planner, "reset", None)
        if callable(planner_reset):
            planner_reset()
        proposal = self.roles.proposer.propose(self._instruction)
        self.proposals = list(proposal.objects)
        self.thought = str(proposal.thought or "")
        self._proposal_fallback = proposal.fallback
        self._proposal_confidence = float(getattr(proposal, "confidence", 1.0))
        if proposal.fallback:
            self.fallback_counts[f"propose:{proposal.fallback}"] += 1
        if not self.proposals:
            # Nothing to look for: keep the instruction itself as the one proposal.
            self.proposals = [TargetObject(category=self._instruction.lower())]
            self.fallback_counts["propose:empty"] += 1
        self._proposed_labels = set(self.proposal_labels())
        if self.verifier is not None:
            self.verifier.reset(self.proposal_labels())
        self._started = True

    # ------------------------------------------------------------------ helpers
    @property
    def instruction(self) -> str:
        return self._instruction

    @property
    def step_count(self) -> int:
        return self._t

    def proposal_labels(self) -> list[str]:
        out: dict[str, None] = {}
        for p in self.proposals:
            out.setdefault(_norm(_label_text(p)), None)
        return [k for k in out if k]

    def prompt(self) -> list[str]:
        """The object prompt p_t: proposed, then discovered, then prior objects (no repeats)."""
        out: dict[str, None] = {}
        for label in [*self.proposal_labels(), *self.discovered, *self.config.prior_objects]:
            key = _norm(label)
            if key:
                out.setdefault(key, None)
        return list(out)

    def _goal_text(self) -> str:
        # The Reasoner looks for the well-ranked proposals only (see _best_instance).
        rank = self._proposal_rank()
        top = max((sc for _r, sc, _w in rank.values()), default=1.0)
        cut = self.config.proposal_commit_fraction * top
        labels = [k for k in self.proposal_labels() if rank.get(k, (0, 1.0, ""))[1] >= cut]
        return ", ".join(labels) if labels else self._instruction

    def _fallback(self, fallbacks: list[str], name: str) -> None:
        fallbacks.append(name)
        self.fallback_counts[name] += 1

    def _reset_roles(self, seed: int | None) -> None:
        """Zero the roles' usage records (and reseed the oracle) for a new episode."""
        fn = getattr(self.roles, "reset", None)
        if callable(fn):
            fn(seed)
            return
        fn = getattr(self.roles, "reset_usage", None)
        if callable(fn):
            fn()

    def usage(self) -> dict[str, Any]:
        """Per-role usage (calls, tokens, cost, cache hits, fallbacks) of this episode."""
        for name in ("snapshot", "usage_snapshot"):
            fn = getattr(self.roles, name, None)
            if callable(fn):
                snap = fn()
                if isinstance(snap, Mapping):
                    return {str(k): _usage_dict(v) for k, v in snap.items()}
                return {"all": _usage_dict(snap)}
        return {}

    # ------------------------------------------------------------------ one step
    def act(self, observation: Observation) -> tuple[Action, StepInfo]:
        """Algorithm 1, one iteration. Returns the action and its :class:`StepInfo`.

        Raises
        ------
        RuntimeError
            If called before :meth:`reset`.
        """
        if not self._started:
            raise RuntimeError("OpenFMNavAgent.act called before reset(instruction)")
        t = self._t
        fallbacks: list[str] = []
        extra: dict[str, Any] = {}
        faults = self.sensors.check(observation, t)  # raises under the "raise" policy
        pose = observation.pose
        self.trajectory.append((pose.x_m, pose.y_m, pose.yaw_rad))
        if self.vssm is None:
            self.vssm = self.nav.new_map(pose.xy)

        # 1. Discovery, with probability σ per step.
        sigma = self.config.discover_frequency
        if "discovery" not in self.ablations and sigma > 0.0 and self._rng.random() < sigma:
            self._discover(observation, fallbacks, extra)

        # 2. Perception and mapping.
        prompt = self.prompt()
        known = {_norm(x) for x in self.vssm.labels}
        for label in prompt:
            if label not in known:
                self.vssm.add_channel(label)
        # Verification also asks for the goals' look-alikes; their detections are evidence
        # about candidates only and do not enter the map.
        extra_labels = []
        if self.verifier is not None:
            have = set(prompt)
            extra_labels = [x for x in self.verifier.extra_labels() if x not in have]
        detections = self.roles.perceiver.detect(observation, [*prompt, *extra_labels])
        self.perceive_calls += 1
        # The detector's confidence threshold (Grounding DINO's box threshold in the paper):
        # weaker detections are not mapped, so repeated weak evidence (a red lamp asked for as
        # "blue lamp") cannot add up to a confident map cell.
        thr = self.config.detection_threshold
        detections = [d for d in detections if d.score >= thr]
        if self.verifier is not None:
            events = self.verifier.update(observation, detections, self._t)
            if events:
                extra["verification"] = events
            extras = set(extra_labels)
            detections = [d for d in detections if _norm(d.label) not in extras]
        self.vssm.update(observation, detections)
        extra["detections"] = sorted({d.label for d in detections})

        # 3. Goal: a proposed object on the map, else a frontier.
        action = self._choose_and_plan(observation, fallbacks, extra)
        if self.sensors.stops(faults):
            action = Action.STOP  # a blind or lost robot stops rather than wander
            extra["stopped_for"] = faults

        self.actions.append(int(action))
        goal = self.goal
        info = StepInfo(
            step=t,
            action=action,
            mode=goal.kind if goal else "none",
            goal_xy=goal.xy if goal else None,
            goal_label=goal.label if goal else None,
            collision=bool(extra.get("collision", False)),
            fallbacks=fallbacks,
            extra=extra,
            faults=faults,
        )
        self.last_step = info
        self._t += 1
        return action, info

    def _discover(self, obs: Observation, fallbacks: list[str], extra: dict[str, Any]) -> None:
        d = self.roles.discoverer.discover(obs, self._instruction, self.prompt())
        self.discover_calls += 1
        if d.fallback:
            self._fallback(fallbacks, f"discover:{d.fallback}")
        new_obj = []
        have = set(self.prompt())
        for label in d.new_objects:
            key = _norm(label)
            if key and key not in have:
                self.discovered.append(key)
                have.add(key)
                new_obj.append(key)
        new_prop = []
        current = set(self.proposal_labels())
        for obj in d.new_proposals:
            key = _norm(_label_text(obj))
            if key and key not in current:
                self.proposals.append(obj)
                current.add(key)
                new_prop.append(key)
        if new_prop and self.verifier is not None:
            self.verifier.set_goal_labels(self.proposal_labels())
        entry = {
            "step": self._t,
            "new_objects": new_obj,
            "new_proposals": new_prop,
            "thought": d.thought,
            "fallback": d.fallback,
        }
        self.discoveries.append(entry)
        extra["discovery"] = entry

    def _best_instance(self, pose: Pose) -> tuple[str, Any] | None:
        """The map instance to go to: a proposal with score ≥ threshold, not set aside.

        The ProposeLLM's own proposals come before those the DiscoverVLM added during the
        episode (the instruction-level reasoning is trusted over a judgement on one frame).
        Within each group the largest ``proposal score - proposal_distance_weight * distance``
        wins (straight-line metres; equal scores: the nearest). A proposal scoring below
        ``proposal_commit_fraction`` of the best proposal is passed over while frontiers
        remain. The choice is kept in
        ``self.chosen`` (label, rank, score, reason) for the record.
        """
        thr = self.config.detection_threshold
        cfg = self.config
        rank = self._proposal_rank()
        top = max((s for _r, s, _why in rank.values()), default=1.0)
        patient = self._no_frontier_steps == 0
        best: tuple[int, float, float, str, Any] | None = None
        for label in self.proposal_labels():
            tier = 0 if label in self._proposed_labels else 1
            _r, score, _why = rank.get(label, (len(rank), 1.0, ""))
            if tier == 0 and patient and score < cfg.proposal_commit_fraction * top:
                continue
            for inst in self.vssm.instances(label, thr):
                cx, cy = (float(v) for v in inst.center_xy)
                if any(
                    lab == label and math.hypot(cx - bx, cy - by) < 0.5 and self._t < until
                    for lab, (bx, by), until in self._blocked_instances
                ):
                    continue
                if self.verifier is not None and self.verifier.is_rejected(label, (cx, cy)):
                    continue  # verification rejected it (a false or look-alike detection)
                if patient and self.verifier is not None and self.verifier.weak(label, (cx, cy)):
                    continue  # seen once: wait for a second view while frontiers remain
                d = math.hypot(cx - pose.x_m, cy - pose.y_m)
                value = -(score - cfg.proposal_distance_weight * d)
                if best is None or (tier, value, d) < (best[0], best[1], best[2]):
                    best = (tier, value, d, label, inst)
        if best is None:
            return None
        r, score, why = rank.get(
            best[3], (len(rank), 1.0, "seen, and it can serve the instruction")
        )
        self.chosen = {"label": best[3], "rank": r, "score": round(score, 3), "reason": why}
        return best[3], best[4]

    def _proposal_rank(self) -> dict[str, tuple[int, float, str]]:
        """Label -> (rank from 0, score, reason) of the proposals, best-ranked kept per label."""
        out: dict[str, tuple[int, float, str]] = {}
        for i, p in enumerate(self.proposals):
            key = _norm(_label_text(p))
            if key and key not in out:
                out[key] = (i, float(getattr(p, "score", 1.0)), str(getattr(p, "reason", "")))
        return out

    def _set_goal(self, goal: _Goal | None, extra: dict[str, Any]) -> None:
        old = self.goal
        self.goal = goal
        change = {
            "step": self._t,
            "kind": goal.kind if goal else None,
            "label": goal.label if goal else None,
            "xy": [round(v, 3) for v in goal.xy] if goal else None,
            "reason": goal.reason if goal else (self._pending_reason or "none"),
            "previous": old.kind if old else None,
        }
        if goal is not None and goal.kind == "object" and self.chosen:
            change["chosen"] = dict(self.chosen)  # type: ignore[assignment]
        self.goal_changes.append(change)
        extra["goal_change"] = change

    def _choose_and_plan(
        self, obs: Observation, fallbacks: list[str], extra: dict[str, Any]
    ) -> Action:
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
                    and math.hypot(self.goal.xy[0] - cxy[0], self.goal.xy[1] - cxy[1]) < 0.5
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
                self._pending_reason = "object_rejected" if rejected else "object_lost"
                self._set_goal(None, extra)

            if (
                self.goal is None
                and self.config.initial_scan
                and self._last_reason_step is None
                and self._t < self.nav.scan_steps
            ):
                # Look around once before the first frontier choice.
                extra["scan"] = True
                result = self.nav.planner.act(self.vssm, obs, None)
                action = Action.parse(getattr(result, "action", result))
                return action if action != Action.STOP else Action.TURN_LEFT
            if self.goal is None or self.goal.kind == "frontier":
                self._maybe_reason(obs, fallbacks, extra)

            if self.goal is None:
                return self._no_goal_action(obs, fallbacks)

            self._no_frontier_steps = 0
            result = self.nav.planner.act(self.vssm, obs, self.goal.nav)
            action = Action.parse(getattr(result, "action", result))
            if getattr(result, "collision", False):
                extra["collision"] = True
            extra["planner"] = {
                "reached": bool(getattr(result, "reached", False)),
                "unreachable": bool(getattr(result, "unreachable", False)),
            }
            if getattr(result, "unreachable", False):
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
                vlm = getattr(self.roles, "verifier", None)
                label = self.goal.label or ""
                ask = None
                if vlm is not None:

                    def ask(box: Any, vlm: Any = vlm, label: str = label) -> Any:
                        return vlm.verify(obs, label, box)

                verdict = self.verifier.check_stop(label, self.goal.xy, self._t, ask)
                extra["verify_stop"] = verdict.record()
                if verdict.kind == "reject":
                    self._pending_reason = "object_rejected"
                    self._set_goal(None, extra)
                    continue
                if verdict.kind == "look":
                    # Look again from here (the planner turns back to face it next step).
                    return Action.TURN_LEFT
            if self.goal.kind == "frontier" and (
                action == Action.STOP or getattr(result, "reached", False)
            ):
                # A frontier is not the target: never stop there; choose the next one.
                self._blocked_xy.append((*self.goal.xy, REACHED_RADIUS_M))
                self._pending_reason = "frontier_reached"
                self._set_goal(None, extra)
                continue
            return action
        self._fallback(fallbacks, "replan_limit")
        # No path to two goals in a row from here: the map may have closed in on the agent.
        if self.nav.unstick is not None and self.nav.unstick(self.vssm, pose):
            self._fallback(fallbacks, "unstick")
            self._blocked_xy.clear()
        return Action.TURN_LEFT

    def _no_goal_action(self, obs: Observation, fallbacks: list[str]) -> Action:
        """No object and no frontier: turn in place to see more; stop after two full turns.

        The planner is still asked (with no goal) so that its collision and pose bookkeeping
        sees every step.
        """
        self._no_frontier_steps += 1
        if self._no_frontier_steps > self.config.no_frontier_stop_steps:
            self._fallback(fallbacks, "no_frontier_stop")
            return Action.STOP
        self._fallback(fallbacks, "no_frontier_turn")
        result = self.nav.planner.act(self.vssm, obs, None)
        action = Action.parse(getattr(result, "action", result))
        return action if action != Action.STOP else Action.TURN_LEFT

    def _goal_frontier_gone(self) -> bool:
        """Whether the current frontier goal has been explored (it borders nothing unknown)."""
        goal = self.goal
        if goal is None or goal.kind != "frontier" or self.nav.frontier_open is None:
            return False
        return not self.nav.frontier_open(self.vssm, goal.source)

    def _maybe_reason(self, obs: Observation, fallbacks: list[str], extra: dict[str, Any]) -> None:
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
        descriptions = [str(f.description) for f in frontiers]
        scores, how = self._score(descriptions, fallbacks)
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
                    "id": int(getattr(fr, "id", i)),
                    "goal_xy": [round(float(fr.goal_xy[0]), 3), round(float(fr.goal_xy[1]), 3)],
                    "distance_m": round(dist[i], 3),
                    "description": descriptions[i],
                    "score": round(float(scores[i]), 4),
                }
                for i, fr in enumerate(frontiers)
            ],
            "chosen": best,
        }
        self.decisions.append(decision)
        extra["decision"] = decision
        keep = (
            self.goal is not None
            and self.goal.kind == "frontier"
            and math.hypot(self.goal.xy[0] - gxy[0], self.goal.xy[1] - gxy[1]) < 0.3
        )
        if keep:
            assert self.goal is not None
            self.goal.source = f
            self.goal.nav = self.nav.point_goal(f)
        else:
            self._set_goal(
                _Goal(
                    "frontier", gxy, descriptions[best], self.nav.point_goal(f), f, self._t, reason
                ),
                extra,
            )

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
        found = list(self.nav.find_frontiers(self.vssm, pose))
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

    def _score(self, descriptions: list[str], fallbacks: list[str]) -> tuple[list[float], str]:
        """Reasoner scores for ``descriptions``; skipped when the set is unchanged."""
        if "scoring" in self.ablations:
            return [0.0] * len(descriptions), "nearest"
        key = tuple(sorted(set(descriptions)))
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
            self._fallback(fallbacks, f"reason:{result.fallback}")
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

    # ------------------------------------------------------------------ record
    def episode_record(self) -> dict[str, Any]:
        """JSON-able record of the episode: proposals, decisions, actions, usage, fallbacks."""
        steps = self._t
        interval = self.config.reason_interval
        return {
            "agent": "openfmnav",
            "ablations": sorted(self.ablations),
            "instruction": self._instruction,
            "proposals": [
                {
                    "category": p.category,
                    "attributes": dict(getattr(p, "attributes", {}) or {}),
                    "text": _label_text(p),
                    "reason": getattr(p, "reason", ""),
                    "score": float(getattr(p, "score", 1.0)),
                }
                for p in self.proposals
            ],
            "proposal_confidence": self._proposal_confidence,
            "chosen": dict(self.chosen) or None,
            "thought": self.thought,
            "discovered": list(self.discovered),
            "discoveries": self.discoveries,
            "decisions": self.decisions,
            "goal_changes": self.goal_changes,
            "actions": [Action(a).name for a in self.actions],
            "steps": steps,
            "calls": {
                "reason": self.reason_calls,
                "reason_skipped": self.reason_skipped,
                "reason_schedule": math.ceil(steps / interval) if steps else 0,
                "discover": self.discover_calls,
                "discover_expected": round(steps * self.config.discover_frequency, 3),
                "perceive": self.perceive_calls,
                "propose": 1,
            },
            "usage": self.usage(),
            "fallbacks": dict(sorted(self.fallback_counts.items())),
            "verification": self.verifier.record() if self.verifier is not None else None,
            "sensor_faults": self.sensors.record(),
        }


def reset_accepts_seed(agent: Any) -> bool:
    """Whether ``agent.reset`` takes a ``seed`` keyword (the harness passes one if so)."""
    try:
        params = inspect.signature(agent.reset).parameters
    except (TypeError, ValueError):
        return False
    return "seed" in params or any(p.kind is p.VAR_KEYWORD for p in params.values())


__all__ = [
    "ABLATIONS",
    "Agent",
    "MapLike",
    "NavParts",
    "OpenFMNavAgent",
    "PlannerLike",
    "reset_accepts_seed",
]
