"""The goal constraints of an instruction (agent/constraints.py) on hand-made map instances."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pytest

from openfmnav.agent.constraints import (
    RELATION_NEAR_M,
    SAME_OBJECT_M,
    ConstraintLog,
    GoalConstraints,
    RelationRule,
    constraints_for,
    footprint_gap_m,
)
from openfmnav.mapping.grid import Grid


@dataclass
class Inst:
    label: str
    center_xy: tuple[float, float]
    cells: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), np.int64))
    score: float = 0.9


class Map:
    """Instances per label; a ``grid`` only when cells are given (then footprints count)."""

    def __init__(self, objects: dict[str, list[Inst]], grid: Grid | None = None) -> None:
        self.objects = objects
        if grid is not None:
            self.grid = grid

    @property
    def labels(self) -> list[str]:
        return list(self.objects)

    def instances(self, label: str, threshold: float) -> list[Inst]:
        return [i for i in self.objects.get(label, []) if i.score >= threshold]


def box(r0: int, r1: int, c0: int, c1: int) -> np.ndarray:
    rr, cc = np.mgrid[r0:r1, c0:c1]
    return np.stack([rr.ravel(), cc.ravel()], axis=1).astype(np.int64)


def view(c: GoalConstraints, m: Map, proposals: list[str]):
    v = ConstraintLog(c, (1, "x"), 50).view(m, 0.55, proposals)
    assert v is not None
    return v


# ---------------------------------------------------------------- reading the instruction
@pytest.mark.parametrize(
    ("instruction", "not_colors", "relations", "never", "anchors"),
    [
        # dev7 writer items (a095, b089, a093, b102, b101, a117, c116).
        (
            "find us a towel that isnt pink, the pink ones are our Ellie's and she'll go mad",
            {"towel": ("pink",)},
            (),
            {},
            {},
        ),
        (
            "Fetch me a towel, any color at all except white, because I'm going to be wiping "
            "off the cat's muddy paws and I'll never get it clean again.",
            {"towel": ("white",)},
            (),
            {},
            {},
        ),
        (
            "go sit on a chair, not the grey one its got a wonky leg",
            {"chair": ("gray",)},
            (),
            {},
            {},
        ),
        (
            "Would you turn on the lamp by my bed, dear, it's the one with the fringe",
            {},
            (RelationRule("lamp", "by", "bed"),),
            {},
            {"bed": ("lamp",)},
        ),
        (
            "find the chair next to the desk",
            {},
            (RelationRule("chair", "next to", "desk"),),
            {},
            {"desk": ("chair",)},
        ),
        # A relation whose distance the words do not bound: the anchor is still no goal.
        ("head to the armchair across from the tv", {}, (), {}, {"tv": ("armchair",)}),
        # Rooms are read by the room fit, not here.
        ("take me to the towel in the bathroom", {}, (), {}, {}),
        # Context only: a time ("after a bath"), something unnamed asked for, ruled out.
        (
            "stepped out the bath and theres nowt to dry meself with",
            {},
            (),
            {"bathtub": "named only to say when"},
            {},
        ),
        (
            "bring me something to wipe the table with",
            {},
            (),
            {"dining table": "named, but something unnamed is asked for"},
            {},
        ),
        (
            "I want to sleep, not on the couch",
            {},
            (),
            {"couch": "ruled out by the instruction"},
            {},
        ),
        # "after" that wants the thing is no time.
        ("I'm after the purple towel, I know there's one somewhere", {}, (), {}, {}),
        # A where-kept question: the anchor is where to look, no constraint.
        ("where's the torch got to, I need to look under the settee", {}, (), {}, {}),
        # None of these: the common case.
        ("Find a tv.", {}, (), {}, {}),
        ("find the red chair", {}, (), {}, {}),
        ("I need to wash off after the gym", {}, (), {}, {}),
    ],
)
def test_constraints_read_from_the_instruction(instruction, not_colors, relations, never, anchors):
    c = constraints_for(instruction)
    assert dict(c.not_colors) == not_colors
    assert c.relations == relations
    assert dict(c.never) == never
    assert dict(c.anchors) == anchors
    assert c.empty == (not (not_colors or relations or never or anchors))


def test_the_detector_is_asked_for_the_ruled_out_colour_and_the_anchor():
    c = constraints_for("just got back from a swim, the towel near the shower, not the white one")
    assert c.prompt_labels() == ["white towel", "shower"]
    assert GoalConstraints().prompt_labels() == [] and GoalConstraints().empty


def test_an_empty_log_gives_no_view_and_no_record():
    log = ConstraintLog(GoalConstraints(), (1, "find a tv"), 50)
    assert log.view(Map({}), 0.55, ["tv"]) is None
    assert log.record() is None


# ---------------------------------------------------------------- colours
def test_an_instance_seen_in_the_ruled_out_colour_is_excluded_and_another_is_not():
    c = GoalConstraints(not_colors={"towel": ("white",)})
    white, pink = Inst("towel", (1.0, 0.0)), Inst("towel", (4.0, 0.0))
    m = Map({"towel": [white, pink], "white towel": [Inst("white towel", (1.1, 0.1))]})
    v = view(c, m, ["towel"])
    got = v.judge("towel", white)
    assert got is not None and got.kind == "excluded" and got.constraint == "not_color"
    assert got.reason == "seen as white towel"
    assert v.judge("towel", pink) is None
    # A proposal label that carries the colour is never a goal; another colour is.
    assert v.never("white towel") is not None and v.never("white towel").kind == "excluded"
    assert v.never("blue towel") is None and v.never("towel") is None


def test_the_colour_detection_below_the_threshold_excludes_nothing():
    c = GoalConstraints(not_colors={"towel": ("white",)})
    towel = Inst("towel", (1.0, 0.0))
    m = Map({"towel": [towel], "white towel": [Inst("white towel", (1.0, 0.0), score=0.3)]})
    assert view(c, m, ["towel"]).judge("towel", towel) is None


def test_on_a_map_with_cells_one_object_is_a_shared_cell_not_a_near_centre():
    grid = Grid(cell_m=0.05, rows=200, cols=200)
    c = GoalConstraints(not_colors={"towel": ("white",)})
    pink = Inst("towel", (0.0, 0.0), box(10, 20, 10, 20))
    # A white towel hanging just beside the pink one (touching cells, none shared).
    white = Inst("white towel", (0.0, 0.0), box(10, 20, 20, 30))
    assert (
        view(c, Map({"towel": [pink], "white towel": [white]}, grid), []).judge("towel", pink)
        is None
    )
    seen_white = Inst("white towel", (0.0, 0.0), box(15, 25, 15, 25))
    got = view(c, Map({"towel": [pink], "white towel": [seen_white]}, grid), []).judge(
        "towel", pink
    )
    assert got is not None and got.kind == "excluded"


# ---------------------------------------------------------------- relations
def test_a_candidate_with_its_anchor_near_is_accepted_one_without_waits():
    c = constraints_for("the lamp by the bed")
    near, far = Inst("lamp", (1.0, 0.0)), Inst("lamp", (6.0, 0.0))
    m = Map({"lamp": [near, far], "blue bed": [Inst("blue bed", (2.0, 0.0))]})
    v = view(c, m, ["lamp"])
    ok = v.judge("lamp", near)
    assert ok is not None and ok.kind == "anchored" and ok.reason == "by bed: 1.00 m"
    wait = v.judge("lamp", far)
    assert wait is not None and wait.kind == "wait" and "nearest 4.00 m" in wait.reason
    # No bed mapped at all.
    none = view(c, Map({"lamp": [near]}), ["lamp"]).judge("lamp", near)
    assert none is not None and none.kind == "wait" and "none mapped" in none.reason
    # The anchor is never a goal while its target is proposed; the relation's number is 1.5 m.
    assert v.never("bed") is not None and v.never("blue bed") is not None
    assert view(c, m, ["bed"]).never("bed") is None
    assert RELATION_NEAR_M == 1.5


def test_the_relation_is_measured_between_footprints_on_a_map_with_cells():
    grid = Grid(cell_m=0.05, rows=400, cols=400)
    c = GoalConstraints(relations=(RelationRule("lamp", "by", "bed"),))
    # A 2 m bed (rows 0-39) and a lamp whose nearest cell lies 24 cells (1.2 m) past its last
    # row: the centres are 2.3 m apart, the footprints 1.2 m.
    bed = Inst("bed", (0.0, 0.0), box(0, 40, 0, 30))
    lamp = Inst("lamp", (0.0, 0.0), box(63, 67, 10, 14))
    got = view(c, Map({"lamp": [lamp], "bed": [bed]}, grid), ["lamp"]).judge("lamp", lamp)
    assert got is not None and got.kind == "anchored" and got.reason == "by bed: 1.20 m"
    lamp_far = Inst("lamp", (0.0, 0.0), box(80, 84, 10, 14))
    got = view(c, Map({"lamp": [lamp_far], "bed": [bed]}, grid), ["lamp"]).judge("lamp", lamp_far)
    assert got is not None and got.kind == "wait"


def test_footprint_gap_small_and_large_sets_agree():
    rng = np.random.default_rng(0)
    a, b = rng.uniform(0, 5, (40, 2)), rng.uniform(6, 9, (30, 2))
    big_a, big_b = np.repeat(a, 200, axis=0), np.repeat(b, 200, axis=0)  # over the tree limit
    assert footprint_gap_m(a, b) == pytest.approx(footprint_gap_m(big_a, big_b))
    assert footprint_gap_m(np.array([[0.0, 0.0]]), np.array([[3.0, 4.0]])) == pytest.approx(5.0)


def test_the_log_notes_each_object_once_and_says_when_it_was_set_aside():
    c = GoalConstraints(not_colors={"towel": ("white",)})
    log = ConstraintLog(c, (1, "x"), 2)
    v = view(c, Map({"white towel": [Inst("white towel", (1.0, 0.0))]}), ["towel"])
    verdict = v.judge("towel", Inst("towel", (1.0, 0.0)))
    assert verdict is not None
    log.note(3, "towel", (1.0, 0.0), verdict)
    log.note(4, "towel", (1.1, 0.0), verdict)  # the same towel, seen again
    assert len(log.entries) == 1 and log.entries[0]["step"] == 3
    assert log.entries[0]["last_step"] == 4
    assert log.set_aside_at("towel", (1.0, 0.0), 4) == "excluded"
    assert log.set_aside_at("towel", (1.0, 0.0), 5) is None
    assert log.set_aside_at("towel", (3.0, 0.0), 4) is None
    log.note(5, "towel", (3.0, 0.0), verdict)
    log.note(6, "towel", (6.0, 0.0), verdict)  # over the limit of 2: not kept
    rec = log.record()
    assert rec is not None and len(rec["set_aside"]) == 2
    assert rec["not_colors"] == {"towel": ["white"]}
    assert rec["set_aside"][0]["reason"] == "seen as white towel"


def test_one_object_is_what_the_goal_choice_calls_one_instance():
    # constraints.same_object_m is "derived": the goal choice's same-instance distance.
    from openfmnav.agent.goal_choice import SAME_INSTANCE_M

    assert SAME_OBJECT_M == SAME_INSTANCE_M == 0.5
