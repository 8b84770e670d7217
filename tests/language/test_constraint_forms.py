"""Constraint forms of the instruction parser: several negated colours, "any ... but", relations
with "over", "facing" and part phrases, what a relation phrase's object is, terms of address.

Sentences written for this test (none from a dev set).
"""

from __future__ import annotations

import pytest

from openfmnav.language.instruction import parse_instruction
from openfmnav.language.parsed import Mention
from openfmnav.language.vocabulary import load_vocabulary

V = load_vocabulary()

# (instruction, first target, its wanted colour or None, its negated colours)
NEGATED: list[tuple[str, str, str | None, tuple[str, ...]]] = [
    ("bring me a mug that isn't blue or black", "mug", None, ("blue", "black")),
    ("I'd like the rug that is not white, or that dull grey", "rug", None, ("white", "gray")),
    ("neither red nor green cushions please", "pillow", None, ("red", "green")),
    ("not the yellow or the purple vase, any other", "vase", None, ("yellow", "purple")),
    ("pick any chair but the black one", "chair", None, ("black",)),
    ("find a towel, any of them but the white one", "towel", None, ("white",)),
    ("a cup, as long as it isn't one of the red ones", "cup", None, ("red",)),
    ("the desk, the oak one, not the white or black one", "desk", None, ("white", "black")),
    ("find the chair that is not red", "chair", None, ("red",)),
]


@pytest.mark.parametrize(("text", "category", "color", "not_colors"), NEGATED)
def test_negated_colours(
    text: str, category: str, color: str | None, not_colors: tuple[str, ...]
) -> None:
    t = parse_instruction(text, V).targets[0]
    assert t.category == category
    assert t.attributes.get("color") == color
    assert t.negations("color") == not_colors
    # The old shape stays: the first ruled-out value of each kind.
    assert t.negated == {"color": not_colors[0]}


def test_negations_of_a_mention_made_with_negated_only() -> None:
    m = Mention("towel", {}, {"color": "white"})
    assert m.negations("color") == ("white",)
    assert m.negations("material") == ()


def test_or_with_a_noun_after_is_no_negation() -> None:
    # "or the sofa": the word after "or" is a thing, not a colour.
    p = parse_instruction("the chair that is not red or the sofa", V)
    assert p.targets[0].negations("color") == ("red",)
    # Another colour of another kind is not coordinated: "not red or big" rules out red only.
    p = parse_instruction("a lamp that is not red, or the big one", V)
    assert p.targets[0].negations("color") == ("red",)


# (instruction, target, relation, anchor): the anchor is context, never a target.
RELATIONS: list[tuple[str, str, str, str]] = [
    ("the clock over the door needs a battery", "clock", "over", "door"),
    ("the mirror hanging over the dresser", "mirror", "over", "dresser"),
    ("I want the couch facing the fireplace", "couch", "facing", "fireplace"),
    ("check the lamp at the end of the counter", "lamp", "at the end of", "counter"),
    (
        "the laundry basket at the bottom of the stairs",
        "laundry basket",
        "at the bottom of",
        "stairs",
    ),
    ("the rug at the foot of the bed, please", "rug", "at the foot of", "bed"),
    # The relation places the thing named right before it, not the first thing named.
    ("my slippers are missing, check the shoe rack by the door", "shoe rack", "by", "door"),
]


@pytest.mark.parametrize(("text", "target", "relation", "anchor"), RELATIONS)
def test_relations(text: str, target: str, relation: str, anchor: str) -> None:
    p = parse_instruction(text, V)
    assert (target, relation, anchor) in [(r.target, r.relation, r.anchor) for r in p.context]
    assert target in [t.category for t in p.targets]
    assert anchor not in [t.category for t in p.targets]


@pytest.mark.parametrize(
    "text",
    [
        "hand over the remote",  # a verb particle, no thing before it
        "there are crumbs all over the table",  # "all over" spreads, it does not place
        "sit facing the window",
    ],
)
def test_over_and_facing_only_after_a_thing(text: str) -> None:
    p = parse_instruction(text, V)
    assert p.targets and not [r for r in p.context if r.relation in ("over", "facing")]


@pytest.mark.parametrize(
    ("text", "target"),
    [
        ("can you stand by the oven, the timer is about to go", "oven"),
        ("please wait next to the washing machine", "washing machine"),
        ("the jug is empty, look at the kettle next to the toaster", "kettle"),
    ],
)
def test_where_to_go_is_a_target(text: str, target: str) -> None:
    p = parse_instruction(text, V)
    assert target in [t.category for t in p.targets]
    assert target not in [r.anchor for r in p.context]


def test_a_place_beside_a_thing_has_the_thing_as_landmark() -> None:
    p = parse_instruction("find me a space near the fireplace", V)
    assert not p.targets
    assert [(r.relation, r.anchor) for r in p.context] == [("near", "fireplace")]
    # With a thing named, the place phrase places it.
    p = parse_instruction("the lamp in a spot beside the bed", V)
    assert [t.category for t in p.targets] == ["lamp"]
    assert [(r.target, r.relation, r.anchor) for r in p.context] == [("lamp", "beside", "bed")]


@pytest.mark.parametrize(
    ("text", "targets"),
    [
        ("find the kettle for me, honey, it's in the kitchen", ["kettle"]),
        ("sugar, where did I leave my keys?", ["key"]),
        ("thanks honey, now find the sofa", ["couch"]),
        # The thing itself: after a determiner or a verb, or in a list.
        ("I need honey for my porridge", ["honey"]),
        ("pass me the honey, love", ["honey"]),
    ],
)
def test_terms_of_address(text: str, targets: list[str]) -> None:
    assert [t.category for t in parse_instruction(text, V).targets] == targets


def test_cut_off_word_is_no_typo() -> None:
    p = parse_instruction("the keys are on the table agen", V)
    assert p.typos == () and [t.category for t in p.targets] == ["key"]
    # A letter swapped or one letter missing is still repaired.
    assert parse_instruction("find the chiar", V).targets[0].category == "chair"
    assert parse_instruction("find the coffe table", V).targets[0].category == "coffee table"
