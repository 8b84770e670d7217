"""Rooms an instruction points to, the proposals they apply to, and the room fit of a place."""

import pytest

from openfmnav.foundation.parsing import parse_proposal
from openfmnav.language.rooms import (
    canonical_room,
    explicit_rooms,
    instruction_rooms,
    object_rooms,
    room_fit,
)
from openfmnav.language.vocabulary import load_vocabulary

V = load_vocabulary()


@pytest.mark.parametrize(
    ("text", "rooms"),
    [
        ("the sink in the kitchen", ("kitchen",)),
        ("go to the bathroom sink", ("bathroom",)),
        ("the lamp in my bedroom", ("bedroom",)),
        ("the couch in the lounge", ("living room",)),
        ("the chair in the entryway", ("hallway",)),
        # A room word inside an object's own name, or used as a verb, is not a room.
        ("take me to the kitchen island", ()),
        ("I want to study for an hour", ()),
        ("find a chair", ()),
    ],
)
def test_explicit_rooms(text, rooms):
    assert explicit_rooms(text, V) == rooms


def test_canonical_room_names():
    assert canonical_room("Entryway") == "hallway"
    assert canonical_room("study") == "office"
    assert canonical_room("Utility room") == "laundry room"
    assert canonical_room("kitchen") == "kitchen"


@pytest.mark.parametrize(
    ("text", "kw", "rooms"),
    [
        # A thing sought: the rooms of the carried things it mentions.
        (
            "where are the forks kept",
            dict(sought=True, need=False, named=["fork"]),
            {"kitchen", "dining room"},
        ),
        (
            "where's the toothpaste",
            dict(sought=True, need=False, named=["toothbrush"]),
            {"bathroom"},
        ),
        # A plural head of several kitchen things' names.
        ("where do the pans go", dict(sought=True, need=False, named=[]), {"kitchen"}),
        # A need naming a thing that stays put points nowhere; a plain named target neither.
        ("the toilet is clogged", dict(sought=False, need=True, named=["toilet"]), set()),
        ("find the green rug", dict(sought=False, need=False, named=["rug"]), set()),
        # A need with no carried thing: the rooms of a small first proposal only.
        (
            "time to floss",
            dict(sought=False, need=True, named=[], proposals=["dental floss"]),
            {"bathroom"},
        ),
        (
            "I want to do my taxes",
            dict(sought=False, need=True, named=[], proposals=["computer"]),
            set(),
        ),
        # A room the text names wins.
        (
            "where is the towel in the kitchen",
            dict(sought=True, need=False, named=["towel"]),
            {"kitchen"},
        ),
    ],
)
def test_instruction_rooms(text, kw, rooms):
    kw.setdefault("proposals", [])
    got, _said = instruction_rooms(text, V, **kw)
    assert set(got) == rooms


def test_object_rooms_apply_to_places_found_in_them():
    rooms = ("kitchen", "dining room")
    assert object_rooms(rooms, False, "counter", ["fork"], V) == rooms
    assert object_rooms(rooms, False, "fork", ["fork"], V) == ()  # the named thing: anywhere
    assert object_rooms(("bedroom",), False, "washing machine", [], V) == ()  # not found there
    assert object_rooms(("kitchen",), True, "sink", ["sink"], V) == ("kitchen",)  # named room
    assert object_rooms((), False, "sink", [], V) == ()


def test_room_fit_votes_of_the_surroundings():
    assert room_fit(["toilet", "shower"], ("kitchen",), V) == 0.0
    assert room_fit(["refrigerator", "stove"], ("kitchen",), V) == 1.0
    # A sink votes half kitchen, half bathroom; an attribute label finds its object.
    assert room_fit(["sink", "red stove"], ("kitchen",), V) == pytest.approx(0.75)
    assert room_fit([], ("kitchen",), V) is None
    assert room_fit(["no such thing"], ("kitchen",), V) is None


def test_the_offline_proposer_puts_rooms_on_the_places_not_the_thing():
    from openfmnav.foundation.backends.embedding_proposer import EmbeddingProposer

    p = EmbeddingProposer().propose("where are the forks kept?")
    by = {o.category: o.rooms for o in p.objects}
    assert by["fork"] == ()
    places = [r for c, r in by.items() if c != "fork"]
    assert places and all("kitchen" in r for r in places)
    assert all(not o.rooms for o in EmbeddingProposer().propose("find the green rug").objects)


def test_a_reply_may_give_rooms():
    reply = (
        '{"objects": [{"category": "sink", "rooms": ["Kitchen", "any"]},'
        ' {"category": "cabinet", "room": "entryway"}, {"category": "bed", "rooms": 5}]}'
    )
    objects, _thought = parse_proposal(reply)
    assert [o.rooms for o in objects] == [("kitchen",), ("hallway",), ()]


def test_goal_text_with_rooms_round_trips():
    from openfmnav.language.rooms import label_in_rooms, split_rooms

    text = ", ".join(
        [
            label_in_rooms("sink", ("kitchen",)),
            label_in_rooms("cabinet", ("kitchen", "dining room")),
            "towel",
        ]
    )
    assert text == "sink in the kitchen, cabinet in the kitchen or the dining room, towel"
    bare, rooms = split_rooms(text)
    assert bare == "sink, cabinet, towel"
    assert rooms == {"sink": ("kitchen",), "cabinet": ("kitchen", "dining room")}
    # "in the corner" is no room: the piece stays whole.
    assert split_rooms("lamp in the corner") == ("lamp in the corner", {})


def test_the_reasoner_reads_the_goal_rooms(encoder):
    from openfmnav.foundation.backends.embedding import EmbeddingReasoner
    from openfmnav.types import AreaDescription

    r = EmbeddingReasoner(encoder=encoder)
    bathroom = AreaDescription.of(("toilet", "sink", "towel"))
    kitchen = AreaDescription.of(("refrigerator", "stove"))
    plain = r.score("sink", "", [bathroom, kitchen]).values
    assert plain[0] == 1.0  # a sink is there
    roomed = r.score("sink in the kitchen", "", [bathroom, kitchen]).values
    assert roomed[1] > roomed[0]  # the bathroom's sink is not the one asked for
    assert roomed[0] < 0.5


def test_a_users_room_word_is_embedded_as_the_rooms_name():
    from openfmnav.language.rooms import with_room_names

    vocab = load_vocabulary()
    assert with_room_names("a comfy seat in the lounge", vocab) == "a comfy seat in the living room"
    assert with_room_names("a bench in the hall, please", vocab) == "a bench in the hallway, please"
    # Inside an object's name, or not after a determiner, the word stays.
    assert with_room_names("the chaise lounge", vocab) == "the chaise lounge"
    assert with_room_names("I need to study", vocab) == "I need to study"
    # "lounge" had made the proposer lead with a chaise lounge.
    from openfmnav.foundation.backends.embedding_proposer import EmbeddingProposer

    p = EmbeddingProposer().propose("somewhere to put my feet up in the lounge")
    top = max(o.score for o in p.objects)
    assert p.objects[0].category == "couch"
    assert all(o.score < 0.6 * top for o in p.objects if o.category == "chaise lounge")
