"""The agent's episode state (declared once for the mixins) and its shared helpers."""

from __future__ import annotations

from collections import Counter
from typing import Any, Generic

import numpy as np

from openfmnav.agent.constraints import ConstraintLog, constraints_for
from openfmnav.agent.contracts import FrontierLike, MapT, NavParts, RolesLike, _Goal, _label_text
from openfmnav.config import AgentConfig
from openfmnav.labels import normalize_label
from openfmnav.language.rooms import ROOM_MARKERS, label_in_rooms, room_fit
from openfmnav.language.vocabulary import CARRIED_KINDS, load_vocabulary
from openfmnav.mapping.relocalize import ScanMatcher
from openfmnav.sensors import FaultWatch
from openfmnav.tuning import tuned_int
from openfmnav.types import AreaDescription, StepExtra, StepInfo, TargetObject
from openfmnav.verification.verifier import TargetVerifier

# The first details kept per episode (the counts stay complete).
MAX_FALLBACK_DETAILS = 50
# A map instance's room fit is recomputed after this many steps (its surroundings fill in as
# the agent looks around; every step would redo the same sight lines).
ROOM_FIT_STEPS = tuned_int("state.room_fit_steps")


class AgentState(Generic[MapT]):
    """Fields of :class:`~openfmnav.agent.OpenFMNavAgent` (set in ``__init__`` and ``_clear``)."""

    roles: RolesLike
    config: AgentConfig
    nav: NavParts[MapT]
    ablations: frozenset[str]
    verifier: TargetVerifier | None
    sensors: FaultWatch
    vssm: MapT | None
    _matcher: ScanMatcher | None
    _matcher_map: object | None
    _episode: int
    _instruction: str
    _started: bool
    _rng: np.random.Generator
    _t: int
    proposals: list[TargetObject]
    thought: str
    discovered: list[str]
    goal: _Goal | None
    _last_reason_step: int | None
    _last_descriptions: tuple[AreaDescription, ...] | None
    _last_scores: dict[AreaDescription, float]
    _blocked_xy: list[tuple[float, float, float]]
    _blocked_instances: list[tuple[str, tuple[float, float], int]]
    _proposed_labels: set[str]
    _settled_labels: set[str]
    _last_settle_step: int | None
    chosen: dict[str, Any]
    _proposal_confidence: float
    rooms: dict[str, tuple[str, ...]]
    _room_fits: dict[tuple[str, int, int], tuple[int, float | None]]
    _proposal_fallback: str | None
    _pending_reason: str | None
    _no_frontier_steps: int
    step_budget: int | None
    _endgame_step: int | None
    decisions: list[dict[str, Any]]
    discoveries: list[dict[str, Any]]
    goal_changes: list[dict[str, Any]]
    actions: list[int]
    fallback_counts: Counter[str]
    fallback_details: list[dict[str, Any]]
    reason_calls: int
    reason_skipped: int
    discover_calls: int
    perceive_calls: int
    last_step: StepInfo | None
    frontiers: list[FrontierLike]
    trajectory: list[tuple[float, float, float]]
    _kept_labels: list[str]
    _kept_objects: dict[str, list[tuple[float, float]]]
    _goal_start_step: int | None
    searched_again_step: int | None
    # The instruction's goal constraints (agent/constraints.py), made on first use per goal:
    # keyed by the episode count and instruction, so reset and new_task start a fresh one.
    _constraint_log: ConstraintLog | None = None

    def _constraints(self) -> ConstraintLog:
        """The constraints of the current goal's instruction and the record of what they set
        aside (:class:`~openfmnav.agent.constraints.ConstraintLog`)."""
        key = (self._episode, self._instruction)
        log = self._constraint_log
        if log is None or log.key != key:
            log = ConstraintLog(constraints_for(self._instruction), key, MAX_FALLBACK_DETAILS)
            self._constraint_log = log
        return log

    def _map(self) -> MapT:
        """The episode's map (made at the first :meth:`act`)."""
        if self.vssm is None:
            raise RuntimeError("the agent has no map before its first act()")
        return self.vssm

    def proposal_labels(self) -> list[str]:
        out: dict[str, None] = {}
        for p in self.proposals:
            out.setdefault(normalize_label(_label_text(p)), None)
        return [k for k in out if k]

    def prompt(self) -> list[str]:
        """The object prompt p_t: proposed, then discovered, then prior objects (no repeats);
        when the proposal points to rooms, then the objects that tell rooms apart; then the
        map labels kept from earlier goals of the session (:meth:`new_task`); last the labels
        the instruction's constraints need seen (a ruled-out colour phrase such as ``"white
        towel"``, a relation's anchor; none for most instructions)."""
        out: dict[str, None] = {}
        mode = self.config.room_markers
        markers = ROOM_MARKERS if mode == "always" or (mode == "rooms" and self.rooms) else ()
        for label in [
            *self.proposal_labels(),
            *self.discovered,
            *self.config.prior_objects,
            *markers,
            *self._kept_labels,
            *self._constraints().constraints.prompt_labels(),
        ]:
            key = normalize_label(label)
            if key:
                out.setdefault(key, None)
        return list(out)

    def _settling(self) -> bool:
        """Every proposal counts now: a long search, no frontier left or the endgame of the
        step budget (see the config)."""
        after = self.config.settle_after_steps
        return (
            (after > 0 and self._t >= after)
            or self._no_frontier_steps > 0
            or self._endgame_step is not None
        )

    def _commit_cut(self, rank: dict[str, tuple[int, float, str]]) -> float:
        """The least score a proposal needs to be gone to or explored for, now.

        ``proposal_commit_fraction`` of the best proposal; during the first
        ``rank_patience_steps`` also ``rank_patience_fraction`` of the best proposal that stays
        put (a kind the vocabulary does not list as a small, textile or device thing; an
        unknown name counts as one). 0 while settling.
        """
        if self._settling():
            return 0.0
        cfg = self.config
        top = max((sc for _r, sc, _w in rank.values()), default=1.0)
        cut = cfg.proposal_commit_fraction * top
        if self._t < cfg.rank_patience_steps:
            vocab = load_vocabulary()
            fixed = [
                sc
                for label, (_r, sc, _w) in rank.items()
                if label in self._proposed_labels
                and getattr(vocab.get(label), "kind", "") not in CARRIED_KINDS
            ]
            if fixed:
                cut = max(cut, cfg.rank_patience_fraction * max(fixed))
        return cut

    def _room_fit(self, label: str, inst: Any) -> float | None:
        """How well the surroundings of a map instance fit its proposal's rooms, in [0, 1].

        The share of the room votes of the labels mapped within ``room_radius_m`` in sight of
        it (:meth:`openfmnav.mapping.VSSM.labels_in_sight`, its own label left out) that go to
        the proposal's rooms (:attr:`rooms`); None for a proposal without rooms, on a map that
        cannot tell, or with nothing around.
        Kept for ``ROOM_FIT_STEPS`` steps per instance (keyed by its label and 10 cm position).
        """
        rooms = self.rooms.get(label)
        if not rooms:
            return None
        vssm = self._map()
        near = getattr(vssm, "labels_in_sight", None)
        if near is None:
            return None
        cx, cy = (float(v) for v in inst.center_xy)
        key = (label, round(cx * 10), round(cy * 10))
        got = self._room_fits.get(key)
        if got is not None and self._t - got[0] < ROOM_FIT_STEPS:
            return got[1]
        cfg = self.config
        labels = [
            lab
            for lab in near(inst.cells, cfg.room_radius_m, cfg.detection_threshold)
            if lab != label
        ]
        fit = room_fit(labels, rooms, load_vocabulary())
        self._room_fits[key] = (self._t, fit)
        return fit

    def _goal_text(self) -> str:
        # The Reasoner looks for the proposals the agent would go to now (see _best_instance).
        rank = self._proposal_rank()
        cut = self._commit_cut(rank)
        labels = [
            label_in_rooms(k, self.rooms.get(k, ()))
            for k in self.proposal_labels()
            if rank.get(k, (0, 1.0, ""))[1] >= cut
        ]
        return ", ".join(labels) if labels else self._instruction

    def _fallback(self, fallbacks: list[str], code: str, detail: str | None = None) -> None:
        """Record a fallback: a short ``code`` (counted per episode) and an optional ``detail``.

        The role's own explanation (a reply that did not parse, and why) is the ``detail``, so
        the totals keyed by code do not splinter by error text.
        """
        fallbacks.append(code)
        self.fallback_counts[code] += 1
        if detail and len(self.fallback_details) < MAX_FALLBACK_DETAILS:
            self.fallback_details.append({"step": self._t, "code": code, "detail": detail})

    def _proposal_rank(self) -> dict[str, tuple[int, float, str]]:
        """Label -> (rank from 0, score, reason) of the proposals, best-ranked kept per label."""
        out: dict[str, tuple[int, float, str]] = {}
        for i, p in enumerate(self.proposals):
            key = normalize_label(_label_text(p))
            if key and key not in out:
                out[key] = (i, float(p.score), str(p.reason))
        return out

    def _set_goal(self, goal: _Goal | None, extra: StepExtra) -> None:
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
        extra.goal_change = change
