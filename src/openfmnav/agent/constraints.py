"""What an instruction rules out of the goal choice: colours, relations and context objects.

The parser (:func:`openfmnav.language.instruction.parse_instruction`) reads negated attributes
("a towel that isn't pink", "any colour except white"), relations ("the chair next to the desk")
and the objects named only as context; the proposer ranks the named things. This module turns
that parse into checks on map instances, used by
:meth:`openfmnav.agent.goal_choice.GoalMixin._best_instance`:

* **colour ruled out**: a candidate of a category with a negated colour is excluded when a map
  instance of ``"<colour> <category>"`` (the detector is asked for that phrase too, see
  :meth:`GoalConstraints.prompt_labels`) shares a cell with it: the detector saw it in that
  colour. A proposal label that itself carries the colour is never a goal.
* **relation**: for "X next to / by / near / beside / left of / right of / on / above / under
  Y" a candidate X is accepted once an instance of Y is mapped within ``relation_near_m`` of its
  footprint; one with no such anchor waits while the agent is patient (frontiers remain, not
  settling) and is taken only after the anchored ones when settling (endgame of the step
  budget, no frontier left, ``settle_after_steps``). Relations whose distance the words do not
  bound (behind, across from, opposite, facing, in front of, between) and rooms ("in the
  bathroom", read by the room fit) are not checked.
* **never a goal**: the anchor of a relation whose target is among the agent's proposals
  (the parser's relations are noisy: in "I've a mind to warm a little milk right on the
  stovetop" the stove is read as the anchor of the milk, which is not proposed, and stays a
  goal), an object the instruction rules out
  (``ParsedInstruction.excluded``), a named thing when something unnamed is asked for
  (``asks_unnamed``: "something to wipe the table with") and a named thing that only says when
  ("what do I need after a bath", "stepped out of the bath": :data:`_TIME_CONTEXT`).

A where-kept question ("where's the torch, under the settee?") gives no relation constraint:
there the anchor is where to look.

An instruction with none of these gives :attr:`GoalConstraints.empty` constraints, and the goal
choice is exactly what it was without this module.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np

from openfmnav.labels import normalize_label
from openfmnav.language.constraint_phrases import PART_RELATIONS
from openfmnav.language.instruction import parse_instruction
from openfmnav.language.lexicon import _rooms
from openfmnav.language.parsed import ParsedInstruction
from openfmnav.language.vocabulary import Vocabulary, load_vocabulary, parse_label
from openfmnav.tuning import tuned

# A candidate is beside its anchor when their mapped footprints come this near (m).
RELATION_NEAR_M = tuned("constraints.relation_near_m")
# Two labels' instances this near (m) are one object, on a map without cells (see _same), and
# one object in the log.
SAME_OBJECT_M = tuned("constraints.same_object_m")

#: Relations whose words bound the distance between target and anchor (contact or adjacency).
NEAR_RELATIONS = frozenset(
    {
        "next to",
        "by",
        "near",
        "beside",
        "close to",
        "alongside",
        "left of",
        "right of",
        "to the left of",
        "to the right of",
        "on",
        "on top of",
        "above",
        "over",
        "under",
        "underneath",
        "below",
        "beneath",
        "at",
        # "the bench at the end of the bed": a part of the anchor, so near it
        *PART_RELATIONS,
    }
)

# A named thing right after these words only says when ("after a bath", "before bed", "once
# I'm out of the shower"): the need is about what comes with it, not the thing itself.
_TIME_CONTEXT = re.compile(
    r"(?:\b(?:after|before|during)|\b(?:step|steps|stepped|stepping|get|got|getting|climb|"
    r"climbed|climbing|come|came|coming|hop|hopped|jump|jumped)\s+out(?:\s+of)?)"
    r"\s+(?:(?:a|an|the|my|your|his|her|our|their|me)\s+)?(?:\w+\s+)?$"
)
# "I'm after the purple towel", "look after the baby": "after" that wants or tends a thing.
_AFTER_WANTS = re.compile(
    r"\b(?:'m|im|am|are|'re|is|'s|be|been|look|looking|go|going|went)\s+after\s"
)


@dataclass(frozen=True)
class RelationRule:
    """A checked relation: a ``target`` candidate needs an ``anchor`` instance near it."""

    target: str
    relation: str
    anchor: str


@dataclass(frozen=True)
class GoalConstraints:
    """The constraints one instruction puts on the goal (categories are canonical names).

    Attributes
    ----------
    not_colors : Mapping[str, tuple of str]
        Category -> colours its goal must not have (``{"towel": ("white",)}``).
    relations : tuple of RelationRule
        Relations checked on the map (:data:`NEAR_RELATIONS`, anchors that are objects).
    never : Mapping[str, str]
        Category -> why it is never a goal (ruled out, only context).
    anchors : Mapping[str, tuple of str]
        Anchor category -> the targets related to it; never a goal while one of those targets
        is proposed.
    """

    not_colors: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    relations: tuple[RelationRule, ...] = ()
    never: Mapping[str, str] = field(default_factory=dict)
    anchors: Mapping[str, tuple[str, ...]] = field(default_factory=dict)

    @property
    def empty(self) -> bool:
        return not (self.not_colors or self.relations or self.never or self.anchors)

    def prompt_labels(self) -> list[str]:
        """Labels the detector must be asked for so that the constraints can be seen: each
        ruled-out colour phrase (``"white towel"``, attributes first as in
        :attr:`openfmnav.types.ObjectLabel.text`), then each relation's anchor."""
        out: dict[str, None] = {}
        for category, colors in self.not_colors.items():
            for color in colors:
                out.setdefault(normalize_label(f"{color} {category}"), None)
        for rule in self.relations:
            out.setdefault(normalize_label(rule.anchor), None)
        return list(out)

    def record(self) -> dict[str, Any]:
        """A JSON-able view (for the episode record)."""
        return {
            "not_colors": {k: list(v) for k, v in self.not_colors.items()},
            "relations": [[r.target, r.relation, r.anchor] for r in self.relations],
            "never": dict(self.never),
            "anchors": {k: list(v) for k, v in self.anchors.items()},
        }


def _time_context(parsed: ParsedInstruction, span: tuple[int, int]) -> bool:
    before = parsed.normalized[: span[0]]
    hit = _TIME_CONTEXT.search(before)
    return hit is not None and not _AFTER_WANTS.search(before[max(0, hit.start() - 12) :])


def read_constraints(parsed: ParsedInstruction, vocabulary: Vocabulary) -> GoalConstraints:
    """The goal constraints of one parsed instruction (see the module docstring)."""
    rooms = set(_rooms(vocabulary))
    not_colors: dict[str, list[str]] = {}
    context_only: dict[str, str] = {}
    asked: set[str] = set()
    for m in parsed.targets:
        for color in m.negations("color"):  # every colour ruled out ("not green or orange")
            if color != m.attributes.get("color"):
                values = not_colors.setdefault(m.category, [])
                if color not in values:
                    values.append(color)
        if parsed.asks_unnamed:
            context_only[m.category] = "named, but something unnamed is asked for"
        elif _time_context(parsed, m.span):
            context_only[m.category] = "named only to say when"
        else:
            asked.add(m.category)
    relations: list[RelationRule] = []
    never: dict[str, str] = {}
    anchors: dict[str, list[str]] = {}
    context = () if parsed.where_kept else parsed.context
    targets_of = {r.target for r in context}
    for r in context:
        if r.anchor in rooms or r.anchor == r.target:
            continue
        if r.anchor not in asked and r.anchor not in targets_of:
            related = anchors.setdefault(r.anchor, [])
            if r.target not in related:
                related.append(r.target)
        if r.relation in NEAR_RELATIONS and r.target in asked:
            rule = RelationRule(r.target, r.relation, r.anchor)
            if rule not in relations:
                relations.append(rule)
    for category, why in context_only.items():
        if category not in asked and category not in targets_of:
            never.setdefault(category, why)
    for category in parsed.excluded:
        never.setdefault(category, "ruled out by the instruction")
    return GoalConstraints(
        {k: tuple(v) for k, v in not_colors.items()},
        tuple(relations),
        never,
        {k: tuple(v) for k, v in anchors.items() if k not in never},
    )


@lru_cache(maxsize=64)
def constraints_for(instruction: str) -> GoalConstraints:
    """:func:`read_constraints` of ``instruction`` parsed with the default vocabulary."""
    vocab = load_vocabulary()
    return read_constraints(parse_instruction(instruction, vocab), vocab)


@dataclass(frozen=True)
class Verdict:
    """What a constraint says of one candidate: ``kind`` is ``"excluded"`` (never a goal),
    ``"wait"`` (no anchor near it yet) or ``"anchored"`` (accepted, for the record)."""

    kind: str
    constraint: str
    reason: str


def _points(vssm: Any, inst: Any) -> np.ndarray:
    """(N, 2) world metres of an instance's cells; its centre on a map without a grid."""
    grid = getattr(vssm, "grid", None)
    cells = getattr(inst, "cells", None)
    if grid is not None and cells is not None and len(cells):
        cells = np.asarray(cells)
        xs, ys = grid.cell_to_world(cells[:, 0], cells[:, 1])
        return np.stack([np.ravel(xs), np.ravel(ys)], axis=1)
    return np.asarray([[float(inst.center_xy[0]), float(inst.center_xy[1])]], np.float64)


def footprint_gap_m(a: np.ndarray, b: np.ndarray) -> float:
    """Least distance (m) between two point sets of shape (N, 2) and (M, 2)."""
    if len(a) * len(b) <= 250_000:  # small sets: one broadcast is faster than a tree
        diff = a[:, None, :] - b[None, :, :]
        return float(np.sqrt((diff**2).sum(axis=-1).min()))
    from scipy.spatial import cKDTree

    dist, _ = cKDTree(b).query(a, k=1)
    return float(np.min(dist))


def _same(vssm: Any, a: Any, b: Any) -> bool:
    """Whether two instances (of two labels) are one object: they share a map cell (on a map
    with a grid), or their centres lie within ``SAME_OBJECT_M``."""
    if getattr(vssm, "grid", None) is not None:
        ca, cb = np.asarray(a.cells), np.asarray(b.cells)
        if len(ca) and len(cb):
            ka = ca[:, 0].astype(np.int64) * 1_000_003 + ca[:, 1]
            kb = cb[:, 0].astype(np.int64) * 1_000_003 + cb[:, 1]
            return bool(np.intersect1d(ka, kb).size)
    ax, ay = (float(v) for v in a.center_xy)
    bx, by = (float(v) for v in b.center_xy)
    return math.hypot(ax - bx, ay - by) < SAME_OBJECT_M


class ConstraintView:
    """The constraints against one map state (built once per goal choice)."""

    def __init__(
        self,
        constraints: GoalConstraints,
        vssm: Any,
        threshold: float,
        vocab: Vocabulary,
        proposals: Sequence[str],
    ) -> None:
        self.c = constraints
        self.vssm = vssm
        self._vocab = vocab
        self._cats: dict[str, tuple[str, str | None]] = {}
        self._proposed = {self.category(label)[0] for label in proposals}
        self._colored: dict[str, list[tuple[str, Any]]] = {}
        for category, colors in constraints.not_colors.items():
            self._colored[category] = [
                (color, inst)
                for color in colors
                for inst in vssm.instances(normalize_label(f"{color} {category}"), threshold)
            ]
        self._anchors: dict[str, list[tuple[Any, np.ndarray]]] = {}
        if constraints.relations:
            wanted = {r.anchor for r in constraints.relations}
            for label in vssm.labels:
                cat = self.category(label)[0]
                if cat in wanted:
                    self._anchors.setdefault(cat, []).extend(
                        (inst, _points(vssm, inst)) for inst in vssm.instances(label, threshold)
                    )

    def category(self, label: str) -> tuple[str, str | None]:
        """(canonical category, colour or None) of a map or proposal label."""
        got = self._cats.get(label)
        if got is None:
            try:
                parsed = parse_label(label, self._vocab)
                got = (parsed.category, parsed.attributes.get("color"))
            except ValueError:
                got = (normalize_label(label), None)
            self._cats[label] = got
        return got

    def never(self, label: str) -> Verdict | None:
        """Why ``label`` is never a goal, or None."""
        category, color = self.category(label)
        why = self.c.never.get(category)
        if why is not None:
            return Verdict("excluded", "never_target", why)
        related = [t for t in self.c.anchors.get(category, ()) if t in self._proposed]
        if related:
            return Verdict("excluded", "never_target", f"anchor of {', '.join(related)}")
        if color is not None and color in self.c.not_colors.get(category, ()):
            return Verdict("excluded", "not_color", f"the label is {color}, ruled out")
        return None

    def judge(self, label: str, inst: Any) -> Verdict | None:
        """The verdict of the colour and relation constraints on one instance of ``label``."""
        category = self.category(label)[0]
        for color, other in self._colored.get(category, ()):
            if _same(self.vssm, inst, other):
                return Verdict("excluded", "not_color", f"seen as {color} {category}")
        rules = [r for r in self.c.relations if r.target == category]
        if not rules:
            return None
        pts = _points(self.vssm, inst)
        best: tuple[float, RelationRule] | None = None
        for rule in rules:
            for _anchor, apts in self._anchors.get(rule.anchor, ()):
                gap = footprint_gap_m(pts, apts)
                if best is None or gap < best[0]:
                    best = (gap, rule)
        if best is not None and best[0] <= RELATION_NEAR_M:
            gap, rule = best
            return Verdict("anchored", "relation", f"{rule.relation} {rule.anchor}: {gap:.2f} m")
        rule = rules[0]
        near = "none mapped" if best is None else f"nearest {best[0]:.2f} m"
        return Verdict("wait", "relation", f"no {rule.anchor} within {RELATION_NEAR_M} m ({near})")


class ConstraintLog:
    """The constraints of one goal (an instruction) and which candidates they set aside.

    Parameters
    ----------
    constraints : GoalConstraints
    key : tuple
        What the log belongs to (the agent's episode count and instruction).
    limit : int
        The most entries kept (a record size).
    """

    def __init__(self, constraints: GoalConstraints, key: tuple[int, str], limit: int) -> None:
        self.constraints = constraints
        self.key = key
        self.limit = limit
        self.entries: list[dict[str, Any]] = []

    def view(self, vssm: Any, threshold: float, proposals: Sequence[str]) -> ConstraintView | None:
        """The constraints against the map now, given the proposal labels; None when there
        are none (the common case)."""
        if self.constraints.empty:
            return None
        return ConstraintView(self.constraints, vssm, threshold, load_vocabulary(), proposals)

    def note(self, step: int, label: str, xy: tuple[float, float] | None, verdict: Verdict) -> None:
        """Record that ``verdict`` set aside a candidate (once per object; ``last_step`` is
        updated when it is set aside again)."""
        for e in self.entries:
            if e["label"] != label or e["constraint"] != verdict.constraint:
                continue
            if e["kind"] != verdict.kind:
                continue
            same = (xy is None and e["xy"] is None) or (
                xy is not None
                and e["xy"] is not None
                and math.hypot(xy[0] - e["xy"][0], xy[1] - e["xy"][1]) < SAME_OBJECT_M
            )
            if same:
                e["last_step"] = step
                e["reason"] = verdict.reason
                return
        if len(self.entries) >= self.limit:
            return
        self.entries.append(
            {
                "step": step,
                "last_step": step,
                "label": label,
                "xy": None if xy is None else [round(xy[0], 3), round(xy[1], 3)],
                "kind": verdict.kind,
                "constraint": verdict.constraint,
                "reason": verdict.reason,
            }
        )

    def set_aside_at(self, label: str, xy: tuple[float, float], step: int) -> str | None:
        """The kind (``"excluded"`` or ``"wait"``) of a note on ``label`` near ``xy`` made at
        ``step``, or None: why the current object goal was just dropped."""
        for e in self.entries:
            if e["label"] != label or e["last_step"] != step:
                continue
            if (
                e["xy"] is None
                or math.hypot(xy[0] - e["xy"][0], xy[1] - e["xy"][1]) < SAME_OBJECT_M
            ):
                return str(e["kind"])
        return None

    def record(self) -> dict[str, Any] | None:
        """The constraints and the candidates they set aside; None without constraints."""
        if self.constraints.empty:
            return None
        return {**self.constraints.record(), "set_aside": [dict(e) for e in self.entries]}
