"""Instruction forms and lexical traps of the offline proposer (sentences written for these tests).

Each class: a wanted thing read as wanted (it and where it is kept lead, not an instrument that
acts on it), missing synonyms, an object's name word in the need, filler words at a clause end.
"""

from __future__ import annotations

import pytest

from openfmnav.foundation.backends.embedding import EmbeddingProposer
from openfmnav.foundation.backends.need_ranker import _use_phrases
from openfmnav.foundation.instruction import parse_instruction
from openfmnav.foundation.vocabulary import load_vocabulary

VOCAB = load_vocabulary()


@pytest.fixture(scope="module")
def proposer(encoder):
    return EmbeddingProposer(encoder=encoder)


def _committed(p, fraction=0.6):
    """Categories the agent commits to: score >= fraction x the best, in order."""
    top = max(o.score for o in p.objects)
    return [o.category for o in p.objects if o.score >= fraction * top]


@pytest.mark.parametrize(
    ("text", "wanted"),
    [
        ("I need a fork for my salad", True),
        ("do we have any apple juice left?", True),
        ("is there any milk?", True),
        ("have you got any milk for my coffee?", True),
        ("I want a clean towel", True),
        ("I need to iron my shirt", False),
        ("I want to read a book", False),
        ("I need something to cut the bread with", False),
        ("I need my phone charged", False),  # a participle: the work is asked for
        ("I want the plates washed", False),
    ],
)
def test_a_thing_right_after_a_want_or_have_frame_is_wanted(text, wanted):
    assert parse_instruction(text, VOCAB).wanted is wanted


def test_wanted_thing_leads_with_its_places_not_what_acts_on_it(proposer):
    p = proposer.propose("I want some bread for a sandwich")
    committed = _committed(p)
    assert committed[:2] == ["bread", "bread box"], committed
    assert "sandwich maker" not in committed


@pytest.mark.parametrize(
    ("text", "expected"),
    [("nature is calling, quick", "toilet"), ("time to hit the sack", "bed")],
)
def test_idioms_are_read_by_their_meaning(proposer, text, expected):
    assert proposer.propose(text).objects[0].category == expected


def test_wanted_utensil_brings_the_furniture_its_drawer_is_in(proposer):
    # A fork is kept in the kitchen drawer, and the drawer in the counter (a thing one can see).
    p = proposer.propose("I need a fork for my salad")
    committed = _committed(p)
    assert committed[0] == "fork", committed
    assert "kitchen drawer" in committed and "counter" in committed, committed


@pytest.mark.parametrize(
    ("text", "category"),
    [("where do you keep the veg?", "vegetable"), ("find the scrubbing brush", "scrub brush")],
)
def test_added_synonyms_name_their_object(text, category):
    assert [m.category for m in parse_instruction(text, VOCAB).targets] == [category]


def test_an_entry_with_uses_gets_no_name_phrase():
    # "use the power bank" would match any need with the word "bank" in it.
    phrases, owner = _use_phrases(VOCAB)
    for i, e in enumerate(VOCAB.entries):
        mine = [p for p, o in zip(phrases, owner, strict=True) if o == i]
        assert mine == list(e.phrases), e.name  # no added "use the NAME"


@pytest.mark.parametrize(
    ("text", "need"),
    [
        ("I need to take a bath right now please", "take a bath"),
        ("I need to lie down, badly", "lie down"),
        ("I want to watch a film tonight", "watch a film"),
        ("I need a quick snack", "a quick snack"),  # not at the end: kept
    ],
)
def test_filler_at_a_clause_end_leaves_the_need(text, need):
    assert parse_instruction(text, VOCAB).need == need


def test_a_named_textile_brings_the_furniture_it_lies_on(proposer):
    # A throw blanket is not a thing the map can hold; the couch it lies on is.
    committed = _committed(proposer.propose("go to the green throw blanket"))
    assert committed[0] == "throw blanket" and "couch" in committed, committed


def test_im_after_is_a_want_frame():
    p = parse_instruction("I'm after a clean towel", VOCAB)
    assert p.wanted and p.need == "a clean towel"


def test_thats_opens_a_relative_clause_not_a_problem(proposer):
    # "the lamp that's blue" describes the lamp, like "the lamp that is blue".
    assert not parse_instruction("the lamp that's blue", VOCAB).problem
    assert [o.text for o in proposer.propose("the oven that's silver, over there").objects] == [
        "silver oven"
    ]


@pytest.mark.parametrize(
    ("text", "chore"),
    [
        ("scrub the frying pans", True),
        ("please rinse these mugs", True),
        ("the mugs need a good wash", True),
        ("can you iron my shirt", True),
        ("find the mugs", False),
        ("where are the mugs kept?", False),
        ("the blue mug", False),
    ],
)
def test_work_done_to_a_named_thing_is_a_need(text, chore):
    assert bool(parse_instruction(text, VOCAB).need) is chore


def test_work_done_to_a_thing_leads_with_where_it_is_done(proposer):
    p = proposer.propose("scrub the frying pans")
    committed = _committed(p)
    assert committed[0] in {"sink", "dishwasher"}, committed
    assert "frying pan" not in committed[:1]
    # and the place serves in the kitchen, not in a bathroom
    first = next(o for o in p.objects if o.category == committed[0])
    assert "kitchen" in first.rooms
