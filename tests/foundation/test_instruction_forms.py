"""Instruction forms and lexical traps of the offline proposer (sentences written for these tests).

Each class: a wanted thing read as wanted (it and where it is kept lead, not an instrument that
acts on it), missing synonyms, an object's name word in the need, filler words at a clause end.
"""

from __future__ import annotations

import pytest

from openfmnav.foundation.backends.embedding import EmbeddingProposer
from openfmnav.foundation.backends.need_ranker import _use_phrases
from openfmnav.language.instruction import parse_instruction
from openfmnav.language.vocabulary import load_vocabulary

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


@pytest.mark.parametrize(
    ("text", "coat"),
    [
        ("the garden bench could do with a fresh coat", False),
        ("one more coat of varnish on the banister", False),
        ("put the top coat on once the base is dry", False),
        ("I need a new coat for winter", True),
        ("where did I leave my second coat", False),  # read as paint: a rare garment phrase
        ("hang up the kids' coats", True),
    ],
)
def test_a_coat_of_paint_is_no_garment(text, coat):
    cats = [m.category for m in parse_instruction(text, VOCAB).targets]
    assert ("coat" in cats) is coat, cats


def test_a_fresh_coat_is_read_as_paint(proposer):
    top = [o.category for o in proposer.propose("I want to give the shed a fresh coat").objects]
    assert top[0] in {"paint can", "paint roller", "paintbrush"}, top


def test_a_cast_iron_pan_is_no_ironing_board():
    assert [
        m.category for m in parse_instruction("season the cast iron skillet", VOCAB).targets
    ] == ["frying pan"]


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
    phrases, owner, _offset = _use_phrases(VOCAB)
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
    # What the work is done with (dish soap, a brush) may come first; the first place is where
    # it is done, and the pan itself does not lead.
    places = [c for c in committed if not VOCAB.get(c).looked_for_in_places]
    assert places[0] in {"sink", "dishwasher"}, committed
    assert "frying pan" not in committed[:1]
    # and the place serves in the kitchen, not in a bathroom
    first = next(o for o in p.objects if o.category == places[0])
    assert "kitchen" in first.rooms


# Qualities (vocabulary "qualities": "soft"): sentences written for these tests.


def test_quality_words_are_found_except_before_their_exception_words():
    cues = VOCAB.quality_cues("the comfiest spot. some soft music. a soft light. somewhere plush")
    assert [c[0] for c in cues] == ["soft", "soft"]
    text = "the comfiest spot. some soft music. a soft light. somewhere plush"
    found = [text[a:b] for _q, a, b in cues]
    assert found == ["comfiest", "plush"]
    assert "soft" in VOCAB.get("couch").qualities and "soft" in VOCAB.get("rug").qualities
    assert "soft" not in VOCAB.get("chair").qualities
    assert "soft" not in VOCAB.get("cabinet").qualities


def test_a_quality_word_ranks_the_objects_that_have_it_higher(proposer):
    from openfmnav.foundation.backends.need_ranker import QUALITY_LEAD

    ranker = proposer.ranker
    text = "somewhere soft for the children to sit on the floor"
    mask = ranker.quality_mask(text)
    assert mask[VOCAB.names.index("rug")] == 1.0 and mask[VOCAB.names.index("chair")] == 0.0
    plain = ranker.quality_mask("somewhere for the children to sit on the floor")
    assert not plain.any()
    # The bonus is exactly QUALITY_LEAD on the entries that have the quality.
    scores = ranker.vocabulary_scores(text)
    no_bonus = scores - QUALITY_LEAD * mask
    i, j = VOCAB.names.index("rug"), VOCAB.names.index("chair")
    assert scores[i] - scores[j] == pytest.approx(no_bonus[i] - no_bonus[j] + QUALITY_LEAD)


@pytest.mark.parametrize(
    "text",
    [
        "the most comfortable seat in the house please",
        "take grandpa to a comfy seat",
        "my feet hurt, find me a squishy seat",
    ],
)
def test_furniture_asked_for_by_a_quality_it_lacks_is_a_need(proposer, text):
    parsed = parse_instruction(text, VOCAB)
    assert "chair" not in [m.category for m in parsed.targets]
    assert parsed.need
    first = _committed(proposer.propose(text))[0]
    assert first in {"armchair", "couch", "ottoman"}, first


@pytest.mark.parametrize(
    ("text", "category"),
    [
        ("find the soft red chair", "chair"),  # an attribute keeps it named
        ("I need comfortable shoes for the walk", "shoe"),  # not furniture
        ("find a comfy bed", "bed"),  # it has the quality
        ("put on a soft light by the chair", "lamp"),  # an exception word
    ],
)
def test_a_quality_word_leaves_other_named_things_named(text, category):
    assert category in [m.category for m in parse_instruction(text, VOCAB).targets]


@pytest.mark.parametrize(
    ("text", "device", "place"),
    [
        ("find the zapper", "remote control", "coffee table"),
        ("bring me my headphones", "headphones", "nightstand"),
        ("I need to charge my phone", "charger", "nightstand"),
    ],
)
def test_a_handheld_device_brings_the_furniture_it_is_kept_on(proposer, text, device, place):
    # A remote or a charger is carried about and too small to map well; where it is kept is
    # looked in, right after it (sentences written for this test).
    committed = _committed(proposer.propose(text))
    assert committed[0] == device and place in committed, committed


def test_a_stationary_device_is_its_own_place_and_leads_a_handheld_ones_places(proposer):
    # A tv is seen by itself: "find the tv" proposes no tv stand.
    assert [o.category for o in proposer.propose("Find a tv.").objects] == ["tv"]
    # A phone and a computer both check the email: the computer, which stays put, is committed
    # to before any place the phone may lie on.
    committed = _committed(proposer.propose("I need to check my email."))
    assert "computer" in committed and not {"nightstand", "desk"} & set(committed), committed


@pytest.mark.parametrize(
    ("text", "soiled"),
    [
        ("where do I put my dirty socks", ("sock",)),
        ("these socks stink, where do they go", ("sock",)),
        ("the mugs are all filthy", ("mug",)),
        ("a smelly old towel", ("towel",)),
        ("where do I put my socks", ()),
        ("the towel reeks", ("towel",)),  # a stink verb right after counts
        ("the towel smells of lavender", ()),  # "smell" alone is no dirt
        ("I smell a towel burning", ()),  # not said of the thing
    ],
)
def test_a_thing_said_to_be_dirty_is_found(text, soiled):
    assert parse_instruction(text, VOCAB).soiled == soiled


@pytest.mark.parametrize(
    ("text", "first"),
    [
        ("where do I put my dirty shirt", "laundry basket"),
        ("these socks stink, where do they go", "laundry basket"),
        ("where do the dirty mugs go", "dishwasher"),
        ("where does the greasy frying pan go", "sink"),
    ],
)
def test_a_dirty_thing_goes_where_it_is_washed_not_where_it_is_kept(proposer, text, first):
    # Sentences written for this test: the state word changes the place.
    committed = _committed(proposer.propose(text))
    assert committed[0] == first, committed
    assert not {"wardrobe", "dresser", "cabinet"} & set(committed), committed


def test_a_clean_thing_still_goes_where_it_is_kept(proposer):
    committed = _committed(proposer.propose("where do I put my socks"))
    assert committed[0] == "dresser", committed


def test_plural_only_nouns_keep_their_form():
    # "clothes" has no singular in use ("clothe" was proposed).
    p = parse_instruction("where are my clothes kept", VOCAB)
    assert [m.category for m in p.targets] == ["clothes"]


def test_a_thing_the_vocabulary_lacks_asked_where_gets_guessed_furniture(proposer):
    # Not a vocabulary entry: the furniture that best serves putting it away is proposed after
    # it, a little below a known thing's places (sentences written for this test).
    assert VOCAB.get("clothes") is None and VOCAB.get("binoculars") is None
    objects = proposer.propose("where are my clothes kept").objects
    committed = _committed(proposer.propose("where are my clothes kept"))
    assert "wardrobe" in committed, objects
    kinds = {VOCAB.get(o.category).kind for o in objects if VOCAB.get(o.category)}
    assert kinds <= {"furniture", "container", "structure"}, objects
    binoculars = proposer.propose("where are the binoculars").objects
    assert binoculars[0].category == "binoculars" and len(binoculars) > 1, binoculars
    # A known thing keeps its own places, no guess: the board games' bookshelf.
    assert _committed(proposer.propose("where do we keep the board games"))[0] == "bookshelf"


@pytest.mark.parametrize(
    ("text", "target", "thing"),
    [
        ("please hang my coat on the coat rack", "coat rack", "coat"),
        ("pop the milk in the fridge", "refrigerator", "milk"),
        ("put the laptop on the desk", "desk", "computer"),
    ],
)
def test_a_placing_verb_makes_the_destination_the_target(text, target, thing):
    # Sentences written for this test: the thing put somewhere is context, not the target.
    p = parse_instruction(text, VOCAB)
    assert [m.category for m in p.targets] == [target]
    assert (target, "holds", thing) in {(r.target, r.relation, r.anchor) for r in p.context}


def test_a_relation_without_a_placing_verb_keeps_its_target():
    p = parse_instruction("the lamp next to the sofa", VOCAB)
    assert [m.category for m in p.targets] == ["lamp"]


def test_oh_no_is_not_a_negated_colour():
    p = parse_instruction("oh no, the blue vase fell over", VOCAB)
    assert p.targets[0].attributes == {"color": "blue"} and not p.targets[0].negated
    # A real negation still is one.
    assert parse_instruction("the vase, no blue one", VOCAB).targets[0].negated == {"color": "blue"}


def test_dish_as_a_verb_names_no_dish():
    assert not parse_instruction("dish out the stew please", VOCAB).targets


@pytest.mark.parametrize(
    ("text", "mentioned_only"),
    [
        ("the hallway door squeaks whenever it opens", True),
        ("dozing off in front of the telly sounds ideal", True),
        ("bring me something to wipe the table with", True),
        ("Turn on the fan.", False),
        ("the chair near the window please", False),
        ("the red chair, not the blue one", False),
        ("I'll be in the armchair", False),
        ("I need somewhere to stash the spare towels", False),
        ("time for a bath, kiddo", False),
    ],
)
def test_things_only_mentioned_are_told_from_things_asked_for(text, mentioned_only):
    # Sentences written for this test: a statement about a thing, or an ask for something left
    # unnamed, mentions the thing; a command, a bare naming or a first-person line asks for it.
    assert parse_instruction(text, VOCAB).mentioned_only is mentioned_only


def test_a_thing_only_mentioned_is_not_the_answer(proposer):
    p = proposer.propose("bring me something to wipe the table with")
    assert p.objects[0].category != "dining table", p.objects
    table = next(o for o in p.objects if o.category == "dining table")
    assert table.score < 0.6 and "acted on" in table.reason
    # A thing that stays put is passed over only for one that clearly serves better.
    dozing = proposer.propose("dozing off in front of the telly sounds ideal").objects
    assert dozing[0].category in {"couch", "armchair"}, dozing
    assert proposer.propose("Turn on the fan.").objects[0].category == "fan"


def test_a_where_question_about_doing_something_is_no_where_kept():
    assert not parse_instruction("I've got this sponge, where should I use it?", VOCAB).where_kept
    assert parse_instruction("where should I put this sponge", VOCAB).where_kept


@pytest.mark.parametrize(
    ("text", "need"),
    [
        ("the baby has porridge all over her face", "wipe my face clean"),
        (
            "my son came in from the garden caked in mud",
            "have a bath or a shower to get myself clean",
        ),
        ("there's glitter all over me", "have a bath or a shower to get myself clean"),
        ("set the table for six, please", "set the dining table for a meal"),
        ("my fingers are caked in oil from the bike chain", "wash my hands at the sink"),
        ("hands covered in compost after repotting", "wash my hands at the sink"),
        ("the kids are caked in soil", "have a bath or a shower to get myself clean"),
    ],
)
def test_mess_on_a_person_and_laying_the_table_are_situations(text, need):
    # Sentences written for this test: the mess, not the food named, states the need.
    from openfmnav.language.frames import situation_needs
    from openfmnav.language.vocabulary import normalize

    assert need in situation_needs(normalize(text))


def test_mess_on_a_person_is_washed_off_not_looked_for(proposer):
    committed = _committed(proposer.propose("my son came in from the garden caked in mud"))
    assert committed[0] in {"shower", "bathtub"}, committed
    # A person is no thing to find.
    assert not parse_instruction("my son came in from the garden caked in mud", VOCAB).targets


@pytest.mark.parametrize(
    ("text", "meaning"),
    [
        ("i'm absolutely parched", "i am thirsty and want a drink"),
        ("i'm really starving", "i am hungry"),
        ("it's chucking it down outside", "it is raining heavily"),
        ("it's nippy out", "cold"),
    ],
)
def test_household_slang_with_an_intensifier_is_read_literally(text, meaning):
    from openfmnav.language.lexicon import literal

    assert meaning in literal(text)


def test_a_guessed_thing_has_no_verb_in_it():
    # "the match is on" once proposed a "match i" (the verb singularised into the thing).
    for text in ("the match is on in ten minutes", "the game was great"):
        assert not parse_instruction(text, VOCAB).targets, text


@pytest.mark.parametrize(
    ("text", "thing"),
    [
        ("is there a box of matches anywhere", "matchbox"),
        ("I need a lighter for the barbecue", "lighter"),
        ("stick this note on the fridge with a fridge magnet", "magnet"),
        ("get me a chip clip", "bag clip"),
        ("my guitar is out of tune", "guitar tuner"),
    ],
)
def test_small_things_added_to_the_vocabulary_are_proposed(proposer, text, thing):
    # Sentences written for this test (entries added after dev6 tuning-half misses).
    assert thing in [o.category for o in proposer.propose(text).objects]


@pytest.mark.parametrize(
    ("text", "target", "excluded"),
    [
        # Sentences written for this test: what one cannot do without is needed.
        ("I can't see a thing without my glasses. Where did I leave them?", "reading glasses", ()),
        ("grandad is hopeless without his hearing aid", "hearing aid", ()),
        # Otherwise "without" still excludes the thing after it.
        ("I want a cup of tea without the sugar", "cup", ("sugar",)),
    ],
)
def test_what_one_cannot_do_without_is_needed(text, target, excluded):
    parsed = parse_instruction(text, VOCAB)
    assert [m.category for m in parsed.targets][:1] == ([target] if target else [])
    assert tuple(parsed.excluded) == excluded
