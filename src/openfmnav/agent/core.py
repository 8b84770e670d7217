"""The OpenFMNav agent class: reset, one step of Algorithm 1 and discovery.

The method as a whole is described in :mod:`openfmnav.agent`; goal selection is in
:mod:`openfmnav.agent.goal_choice`, frontier choice in :mod:`openfmnav.agent.reasoning` and the
episode record in :mod:`openfmnav.agent.record`.
"""

from __future__ import annotations

import logging
import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from openfmnav.agent.contracts import ABLATIONS, MapT, NavParts, RolesLike, _Goal, _label_text
from openfmnav.agent.goal_choice import GoalMixin
from openfmnav.agent.memory import MemoryMixin, kept_objects
from openfmnav.agent.record import RecordMixin
from openfmnav.config import AgentConfig, RobotConfig
from openfmnav.foundation.roles import Settler
from openfmnav.labels import normalize_label
from openfmnav.mapping.relocalize import ScanMatcher
from openfmnav.mapping.vssm import VSSM
from openfmnav.sensors import FaultWatch, require_observation
from openfmnav.types import (
    Action,
    AreaDescription,
    Observation,
    Pose,
    StepExtra,
    StepInfo,
    TargetObject,
)
from openfmnav.verification.persist import carry_over
from openfmnav.verification.remembered import forget_unseen
from openfmnav.verification.verifier import TargetVerifier, make_verifier, verification_enabled

log = logging.getLogger(__name__)


class OpenFMNavAgent(GoalMixin[MapT], RecordMixin[MapT], MemoryMixin[MapT]):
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
    step_budget : int, optional
        The episode's step limit (ObjectNav: 500; :func:`openfmnav.factory.make_agent` passes
        ``sim.max_steps``). Near its end the agent settles for the best object it has
        (``AgentConfig.endgame_margin_steps``); None: no limit (a robot with no time out).

    Raises
    ------
    ValueError
        For an unknown ablation name.
    """

    def __init__(
        self,
        roles: RolesLike,
        config: AgentConfig | None = None,
        *,
        nav: NavParts[MapT],
        ablations: Sequence[str] = (),
        step_budget: int | None = None,
    ) -> None:
        self.roles = roles
        if step_budget is not None and int(step_budget) < 1:
            raise ValueError(f"step_budget must be >= 1 or None, got {step_budget!r}")
        self.step_budget = None if step_budget is None else int(step_budget)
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
        # Depth far beyond the sensor's range is refused as the wrong unit; the range is the
        # map's (robot.max_depth_m), known once the first map is made (see act), and the
        # robot default until then.
        self.sensors = FaultWatch.from_config(self.config, max_depth_m=RobotConfig().max_depth_m)
        self._episode = 0
        self._instruction = ""
        self._started = False
        self._rng = np.random.default_rng(self.config.seed)
        self.vssm: MapT | None = None
        # The scan matcher of the current map (openfmnav.mapping.relocalize): kept with the
        # map across goals, so not cleared by _clear.
        self._matcher: ScanMatcher | None = None
        self._matcher_map: object | None = None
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
        self._last_descriptions: tuple[AreaDescription, ...] | None = None
        self._last_scores: dict[AreaDescription, float] = {}
        self._blocked_xy: list[tuple[float, float, float]] = []  # (x, y, radius) set aside
        # (label, xy, until step): objects the planner found unreachable, retried later.
        self._blocked_instances: list[tuple[str, tuple[float, float], int]] = []
        self._proposed_labels: set[str] = set()
        self._settled_labels: set[str] = set()  # proposals the settle step added
        self._last_settle_step: int | None = None
        self.chosen: dict[str, Any] = {}  # why the current object goal was chosen
        self._proposal_confidence = 1.0
        # Proposal label -> the rooms where it serves (TargetObject.rooms; room_patience_steps).
        self.rooms: dict[str, tuple[str, ...]] = {}
        self._room_fits: dict[tuple[str, int, int], tuple[int, float | None]] = {}
        self._pending_reason: str | None = None
        self._no_frontier_steps = 0
        self._endgame_step: int | None = None  # the step the endgame began (step_budget)
        self.decisions: list[dict[str, Any]] = []
        self.discoveries: list[dict[str, Any]] = []
        self.goal_changes: list[dict[str, Any]] = []
        self.actions: list[int] = []
        self.fallback_counts: Counter[str] = Counter()
        self.fallback_details: list[dict[str, Any]] = []
        self.reason_calls = 0
        self.reason_skipped = 0
        self.discover_calls = 0
        self.perceive_calls = 0
        self.last_step: StepInfo | None = None
        self.frontiers: list[Any] = []  # the frontiers of the last decision (for pictures)
        self.trajectory: list[tuple[float, float, float]] = []
        # Map labels of earlier goals of a session (new_task), asked for after the prompt.
        self._kept_labels: list[str] = []
        # label -> centres of the map's objects at the start of this goal of a session.
        self._kept_objects: dict[str, list[tuple[float, float]]] = {}
        # The map step this goal of a session began at (new_task); None in an episode.
        self._goal_start_step: int | None = None
        self.searched_again_step: int | None = None  # when the kept map was searched again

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
        self._begin(instruction, seed)
        if self.verifier is not None:
            self.verifier.reset(self.proposal_labels())
        self._started = True

    def new_task(self, instruction: str, *, seed: int | None = None) -> None:
        """Start the next goal in the same house, keeping what the agent knows of it.

        Kept: the map (every channel, its label channels and so its instances, the explored
        area, obstacles and the views of objects), the verification evidence (candidates,
        their status and counts) and the map frame of the first pose: the poses go on in
        the same world frame. Cleared as by :meth:`reset`: the goal, proposals, frontier
        decisions and set-aside lists, the step counter, the endgame, the episode record.
        See "Memory across goals" in ``docs/architecture.md`` for the reasons.

        The labels of the kept map stay in the detector's prompt (after the new proposals,
        discovered and prior objects), so that their channels keep being updated rather than
        decaying where they are seen but never asked for.

        What is remembered is believed less with time and forgotten when it is not where it
        was (:mod:`openfmnav.verification.remembered`): the verification evidence of an object
        fades with the steps since it was last detected (``agent.memory_half_life_steps``),
        and an object not detected in a few views of its place is dropped.

        Parameters
        ----------
        instruction : str
            The next goal's instruction.
        seed : int, optional
            As for :meth:`reset`.

        Raises
        ------
        ValueError
            If ``instruction`` is empty or whitespace.
        """
        if not isinstance(instruction, str) or not instruction.strip():
            raise ValueError(f"instruction must be a non-empty string, got {instruction!r}")
        vssm, steps = self.vssm, self._t
        self._clear()
        self.vssm = vssm
        self._kept_labels = [] if vssm is None else [normalize_label(x) for x in vssm.labels]
        self._kept_objects = kept_objects(vssm, self.config.detection_threshold)
        self._begin(instruction, seed)
        searched_since = getattr(vssm, "searched_since", None)  # a VSSM; not a test's stand-in
        if vssm is not None and searched_since is not None:
            # Frontiers count only what was seen while this goal's objects were asked for: a
            # room crossed for an earlier goal says nothing of a thing first asked for now.
            vssm.search_from = searched_since(self._goal_labels())  # type: ignore[attr-defined]
            self._goal_start_step = int(getattr(vssm, "steps", 0)) + 1
        if self.verifier is not None:
            carry_over(self.verifier, steps, self.proposal_labels())
        self._started = True

    def _goal_labels(self) -> list[str]:
        """The proposals this goal would go to: score at least ``proposal_commit_fraction``
        of the best one's (the objects a kept map must have been searched for)."""
        top = max((float(p.score) for p in self.proposals), default=0.0)
        cut = self.config.proposal_commit_fraction * top
        labels = (normalize_label(_label_text(p)) for p in self.proposals if p.score >= cut)
        return [lb for lb in labels if lb]

    def _begin(self, instruction: str, seed: int | None) -> None:
        """The start of a goal shared by :meth:`reset` and :meth:`new_task` (state cleared)."""
        self._instruction = instruction.strip()
        self._rng = np.random.default_rng(
            self.config.seed + self._episode if seed is None else seed
        )
        self._episode += 1
        self._reset_roles(seed)
        self.nav.planner.reset()
        proposal = self.roles.proposer.propose(self._instruction)
        self.proposals = list(proposal.objects)
        self.thought = str(proposal.thought or "")
        self._proposal_fallback = proposal.fallback
        self._proposal_confidence = float(proposal.confidence)
        if self.config.room_patience_steps > 0:
            self.rooms = {
                normalize_label(_label_text(p)): tuple(str(r) for r in p.rooms)
                for p in self.proposals
                if getattr(p, "rooms", ())
            }
        if proposal.fallback:
            self._fallback([], "propose:fallback", proposal.fallback)
        if not self.proposals:
            # Nothing to look for: keep the instruction itself as the one proposal.
            self.proposals = [TargetObject(category=self._instruction.lower())]
            self.fallback_counts["propose:empty"] += 1
        self._proposed_labels = set(self.proposal_labels())

    # ------------------------------------------------------------------ helpers
    @property
    def instruction(self) -> str:
        return self._instruction

    @property
    def step_count(self) -> int:
        return self._t

    @property
    def endgame_step(self) -> int | None:
        """The step the endgame of the step budget began (every proposal counts), or None."""
        return self._endgame_step

    def _relocalized(self, observation: Observation) -> Observation:
        """The observation with its position corrected by the scan matcher of the current map
        (``map.relocalize``); unchanged without one."""
        vssm = self.vssm
        if not isinstance(vssm, VSSM) or not vssm.config.relocalize:
            self._matcher = self._matcher_map = None  # off, or a test's stand-in map
            return observation
        if self._matcher is None or self._matcher_map is not vssm:
            self._matcher = ScanMatcher.for_map(vssm)
            self._matcher_map = vssm
        dx, dy = self._matcher.offset_xy
        if dx == 0.0 and dy == 0.0:
            return observation
        p = observation.pose
        return replace(observation, pose=Pose(p.x_m + dx, p.y_m + dy, p.yaw_rad))

    def _reset_roles(self, seed: int | None) -> None:
        """Zero the roles' usage records (and reseed the oracle) for a new episode."""
        self.roles.reset(seed)

    # ------------------------------------------------------------------ one step
    def act(self, observation: Observation) -> tuple[Action, StepInfo]:
        """Algorithm 1, one iteration. Returns the action and its :class:`StepInfo`.

        Raises
        ------
        RuntimeError
            If called before :meth:`reset`.
        TypeError
            If ``observation`` is not an :class:`~openfmnav.types.Observation`.
        openfmnav.sensors.DepthUnitsError
            If the depth is far beyond the sensor's range (millimetres?).
        """
        if not self._started:
            raise RuntimeError("OpenFMNavAgent.act called before reset(instruction)")
        observation = require_observation(observation, "OpenFMNavAgent.act")
        t = self._t
        fallbacks: list[str] = []
        extra = StepExtra()
        pose = observation.pose
        if self.vssm is None:
            self.vssm = self.nav.new_map(pose.xy)
            # The map's depth range is robot.max_depth_m (a fake map in tests may have none).
            max_depth_m = getattr(getattr(self.vssm, "config", None), "max_depth_m", None)
            if isinstance(max_depth_m, (int, float)):
                self.sensors.monitor.max_depth_m = float(max_depth_m)
        faults = self.sensors.check(observation, t)  # raises under the "raise" policy
        observation = self._relocalized(observation)
        pose = observation.pose
        self.trajectory.append((pose.x_m, pose.y_m, pose.yaw_rad))

        # 1. Discovery, with probability σ per step.
        sigma = self.config.discover_frequency
        if "discovery" not in self.ablations and sigma > 0.0 and self._rng.random() < sigma:
            self._discover(observation, fallbacks, extra)

        # 2. Perception and mapping.
        prompt = self.prompt()
        vssm = self._map()
        known = {normalize_label(x) for x in vssm.labels}
        for label in prompt:
            if label not in known:
                vssm.add_channel(label)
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
                extra.verification = events
            extras = set(extra_labels)
            detections = [d for d in detections if normalize_label(d.label) not in extras]
        vssm.update(observation, detections)
        if self._matcher is not None:
            self._matcher.observe(getattr(vssm, "last_frame", None))
        extra.detections = sorted({d.label for d in detections})
        if self.verifier is not None and hasattr(vssm, "last_detections"):
            # Objects remembered from an earlier goal, looked at and not seen: forgotten (a
            # VSSM; a stand-in map of a test without detection cells has nothing to forget).
            dropped = forget_unseen(self.verifier, vssm, observation, self._t)  # type: ignore[arg-type]
            if dropped:
                extra.verification = [*(extra.verification or []), *dropped]

        # 3. Goal: a proposed object on the map, else a frontier (settling for the best object
        # on the map after a long search that found nothing proposed, or near the budget's end).
        self._watch_budget(pose)
        if self._settle_due(pose):
            self._settle(fallbacks, extra)
        action = self._choose_and_plan(observation, fallbacks, extra)
        if self.sensors.stops(faults):
            action = Action.STOP  # a blind or lost robot stops rather than wander
            extra.stopped_for = faults

        self.actions.append(int(action))
        goal = self.goal
        info = StepInfo(
            step=t,
            action=action,
            mode=goal.kind if goal else "none",
            goal_xy=goal.xy if goal else None,
            goal_label=goal.label if goal else None,
            goal_area=goal.area if goal else None,
            collision=extra.collision,
            fallbacks=fallbacks,
            extra=extra,
            faults=faults,
        )
        self.last_step = info
        self._t += 1
        return action, info

    def _adopt(self, objects: Sequence[TargetObject], settled: bool = False) -> list[str]:
        """Add the objects not proposed yet as proposals (``settled``: by the settle step).

        Returns their labels; the verifier learns the new goal labels.
        """
        current = set(self.proposal_labels())
        new: list[str] = []
        for obj in objects:
            key = normalize_label(_label_text(obj))
            if key and key not in current:
                self.proposals.append(obj)
                current.add(key)
                new.append(key)
                if settled:
                    self._settled_labels.add(key)
        if new and self.verifier is not None:
            self.verifier.set_goal_labels(self.proposal_labels())
        return new

    def _steps_to(self, pose: Pose, xy: tuple[float, float]) -> float:
        """A generous estimate of the steps needed to reach ``xy`` and stop there: the straight
        line x 1.4 in forward steps (paths bend round furniture) plus a half turn
        (``nav.scan_steps / 2``)."""
        pcfg = getattr(self.nav.planner, "config", None)
        step_m = float(getattr(pcfg, "forward_step_m", 0.25) or 0.25)
        d = math.hypot(xy[0] - pose.x_m, xy[1] - pose.y_m)
        return 1.4 * d / step_m + self.nav.scan_steps / 2

    def _watch_budget(self, pose: Pose) -> None:
        """Begin the endgame when the steps left only just reach the nearest proposed object.

        Every proposal on the map counts from then on (:meth:`_settling`), whatever its rank:
        a search that runs out of steps fails anyway. With nothing proposed on the map the
        endgame begins ``3 x endgame_margin_steps`` before the end, so that the settle step
        can still name an object on the map that serves (``settle_every_steps``).
        """
        margin = self.config.endgame_margin_steps
        if self.step_budget is None or margin <= 0 or self._endgame_step is not None:
            return
        left = self.step_budget - self._t
        thr = self.config.detection_threshold
        need = None
        vssm = self._map()
        for label in self.proposal_labels():
            for inst in vssm.instances(label, thr):
                cxy = (float(inst.center_xy[0]), float(inst.center_xy[1]))
                if self.verifier is not None and self.verifier.is_rejected(label, cxy):
                    continue
                n = self._steps_to(pose, cxy)
                need = n if need is None else min(need, n)
        due = left <= (3 * margin if need is None else need + margin)
        if due:
            self._endgame_step = self._t
            log.debug("endgame at step %d: %d steps left", self._t, left)

    def _settle_due(self, pose: Pose) -> bool:
        """Whether to ask which object on the map serves best (see ``settle_after_steps``)."""
        if "discovery" in self.ablations or not self._settling():
            return False
        if not isinstance(self.roles.discoverer, Settler):
            return False
        last = self._last_settle_step
        if last is not None and self._t - last < self.config.settle_every_steps:
            return False
        return self._best_instance(pose) is None

    def _settle(self, fallbacks: list[str], extra: StepExtra) -> None:
        """Add the object on the map that the DiscoverVLM says serves best, as a last proposal."""
        self._last_settle_step = self._t
        vssm = self._map()
        thr = self.config.detection_threshold
        have = set(self.proposal_labels())
        seen = [
            key
            for label in vssm.labels
            if (key := normalize_label(label)) and key not in have and vssm.instances(label, thr)
        ]
        if not seen:
            return
        settler = self.roles.discoverer
        assert isinstance(settler, Settler)
        d = settler.settle(self._instruction, seen)
        self.discover_calls += 1
        if d.fallback:
            self._fallback(fallbacks, "settle:fallback", d.fallback)
        new_prop = self._adopt(d.new_proposals, settled=True)
        entry = {
            "step": self._t,
            "settle": True,
            "seen": seen,
            "new_objects": [],
            "new_proposals": new_prop,
            "thought": d.thought,
            "fallback": d.fallback,
        }
        self.discoveries.append(entry)
        extra.discovery = entry

    def _discover(self, obs: Observation, fallbacks: list[str], extra: StepExtra) -> None:
        d = self.roles.discoverer.discover(obs, self._instruction, self.prompt())
        self.discover_calls += 1
        if d.fallback:
            self._fallback(fallbacks, "discover:fallback", d.fallback)
        new_obj = []
        have = set(self.prompt())
        for label in d.new_objects:
            key = normalize_label(label)
            if key and key not in have:
                self.discovered.append(key)
                have.add(key)
                new_obj.append(key)
        new_prop = self._adopt(d.new_proposals)
        entry = {
            "step": self._t,
            "new_objects": new_obj,
            "new_proposals": new_prop,
            "thought": d.thought,
            "fallback": d.fallback,
        }
        self.discoveries.append(entry)
        extra.discovery = entry
