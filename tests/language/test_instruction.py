"""The instruction parser's table of forms (kept in step with docs/instructions.md)."""

from __future__ import annotations

import pytest

from openfmnav.language.instruction import parse_instruction, readability
from openfmnav.language.vocabulary import load_vocabulary

V = load_vocabulary()

# (instruction, targets as "attr attr category" texts or "category !negated-colour",
#  context anchors, flags: W where-kept, P place asked, Q question, I imperative, 1 first person,
#  N need phrase present, L low confidence)
FORMS: list[tuple[str, list[str], list[str], str]] = [
    # bare and imperative object requests
    ("chair", ["chair"], [], ""),
    ("Find the chair.", ["chair"], [], "I"),
    ("find a bed", ["bed"], [], "I"),
    ("Go to the toilet", ["toilet"], [], "I"),
    ("please locate the tv", ["tv"], [], "I"),
    ("Take me to the couch", ["couch"], [], "I1"),
    ("navigate to the fridge", ["refrigerator"], [], "I"),
    ("Could you find the sofa please?", ["couch"], [], "QI"),
    ("is there a tv somewhere?", ["tv"], [], "Q"),
    ("Show me the plant", ["plant"], [], "I1"),
    ("bring me to the sink", ["sink"], [], "I1"),
    ("look for the bathtub", ["bathtub"], [], "I"),
    ("search for a lamp", ["lamp"], [], "I"),
    ("television", ["tv"], [], ""),
    # "Find me ..." is not a category
    ("Find me something to sit on", [], [], "I1N"),
    ("find me a place to sleep", [], [], "I1N"),
    ("get me something to drink", [], [], "I1N"),
    # pre-nominal attributes
    ("the red chair", ["red chair"], [], ""),
    ("Find the wooden table", ["wooden dining table"], [], "I"),
    ("find a big bed", ["big bed"], [], "I"),
    ("the blue and big bed", ["big blue bed"], [], ""),
    ("find a red-colored couch", ["red couch"], [], "I"),
    ("go to the grey sofa", ["gray couch"], [], "I"),
    ("the small black lamp", ["black small lamp"], [], ""),
    # post-nominal attributes
    ("the bed that is blue", ["blue bed"], [], ""),
    ("a chair in red", ["red chair"], [], ""),
    ("the chair which is green", ["green chair"], [], ""),
    ("the couch in dark green", ["green couch"], [], ""),
    # a colour before modifier words, or before a noun used as a modifier, is the head noun's
    ("take me to the brown king size bed", ["brown bed"], [], "I1"),
    ("the red bread toaster", ["red toaster"], [], ""),
    ("the table made of wood", ["wooden dining table"], [], ""),
    ("find the lamp that is tall and white", ["tall white lamp"], [], "I"),
    ("the bed, the one that is big", ["big bed"], [], ""),
    ("Go to the bed. The one that is big.", ["big bed"], [], "I"),
    ("find the chair, the red one", ["red chair"], [], "I"),
    # negated attributes
    ("find the chair, not the red one", ["chair !red"], [], "I"),
    ("the couch that is not blue", ["couch !blue"], [], ""),
    ("a lamp but not the black one", ["lamp !black"], [], ""),
    # relations are context, never targets
    ("the lamp next to the sofa", ["lamp"], ["couch"], ""),
    ("find the chair near the desk", ["chair"], ["desk"], "I"),
    ("the plant beside the tv", ["plant"], ["tv"], ""),
    ("go to the rug in front of the fireplace", ["rug"], ["fireplace"], "I"),
    ("the pillow on the bed", ["pillow"], ["bed"], ""),
    ("take me to the towel in the bathroom", ["towel"], ["bathroom"], "I1"),
    ("find the clock above the fireplace", ["clock"], ["fireplace"], "I"),
    ("the red chair by the dining table", ["red chair"], ["dining table"], ""),
    # where is it / where is it kept / plurals
    ("where are the plates?", ["plate"], [], "WQ"),
    ("where is the fridge", ["refrigerator"], [], "WQ"),
    ("where do I keep my shoes?", ["shoe"], [], "WPQ1"),
    ("where'd you put the scissors", ["scissors"], [], "WQ"),
    ("the place for the towels", ["towel"], [], "WP"),
    ("find some towels", ["towel"], [], "I"),
    ("where are the books kept?", ["book"], [], "WPQ"),
    # needs (no object named)
    ("I need something to cut food into smaller pieces", [], [], "1N"),
    ("I got mud all over my fingers", [], [], "1N"),
    ("I'm exhausted, I need to lie down", [], [], "1N"),
    ("I'm cold", [], [], "1N"),
    ("my hands are dirty", [], [], "1N"),
    ("it's too dark in here", [], [], "N"),
    # activities and several sentences
    ("I want to read a book", ["book"], [], "1N"),
    ("I'm hungry. Where is the fridge?", ["refrigerator"], [], "WQ1"),
    ("The baby fell asleep. Find somewhere to put her down.", [], [], "IN"),
    ("I spilled coffee. I need to clean it up", [], [], "1N"),
    # typos
    ("find the chiar", ["chair"], [], "I"),
    ("find the refridgerator", ["refrigerator"], [], "I"),
    ("where is the toilte", ["toilet"], [], "WQ"),
    ("go to the bookshlef", ["bookshelf"], [], "I"),
    # open-set objects the vocabulary lacks
    ("find the zebra", ["zebra"], [], "I"),
    ("the mug that is red", ["red mug"], [], ""),
    # unreadable: other languages, emoji, gibberish
    ("Je cherche une chaise", [], [], "LN"),
    ("¿Dónde está la silla?", [], [], "LQN"),
    ("wo ist der stuhl", [], [], "LN"),
    ("椅子在哪里", [], [], "L"),
    ("🛋️🛋️", [], [], "L"),
    ("asdkj qwelk zzxp", [], [], "LN"),
]


def _text(m) -> str:  # type: ignore[no-untyped-def]
    words = [str(v) for _k, v in sorted(m.attributes.items())]
    text = " ".join([*words, m.category])
    if m.negated:
        text += " !" + " ".join(sorted(str(v) for v in m.negated.values()))
    return text


@pytest.mark.parametrize(("text", "targets", "anchors", "flags"), FORMS, ids=[f[0] for f in FORMS])
def test_table_of_forms(text: str, targets: list[str], anchors: list[str], flags: str) -> None:
    p = parse_instruction(text, V)
    got = [_text(m) for m in p.targets]
    assert sorted(w for t in got for w in t.split()) == sorted(
        w for t in targets for w in t.split()
    ), got
    assert len(got) == len(targets), got
    assert [r.anchor for r in p.context] == anchors
    assert p.where_kept == ("W" in flags)
    assert p.place_asked == ("P" in flags)
    assert p.question == ("Q" in flags)
    assert p.imperative == ("I" in flags)
    assert p.first_person == ("1" in flags)
    assert bool(p.need) == ("N" in flags), p.need
    if "L" in flags:
        assert p.confidence < 0.3
    else:
        assert p.confidence >= 0.8


def test_table_is_wide() -> None:
    assert len(FORMS) >= 60


def test_need_loses_its_request_frame() -> None:
    assert parse_instruction("I need something to cut food", V).need == "cut food"
    assert parse_instruction("Find me something to sit on", V).need == "sit on"


def test_relation_names_its_target() -> None:
    (rel,) = parse_instruction("the lamp next to the sofa", V).context
    assert (rel.target, rel.relation, rel.anchor) == ("lamp", "next to", "couch")


def test_typos_are_reported_and_english_words_are_not_corrected() -> None:
    p = parse_instruction("find the chiar", V)
    assert p.typos == (("chiar", "chair"),)
    # "hair" is an English word: never turned into "chair".
    assert parse_instruction("I need to brush my hair", V).typos == ()


def test_plural_flag() -> None:
    assert parse_instruction("where are the chairs", V).plural
    assert not parse_instruction("where is the chair", V).plural


def test_readability_bounds() -> None:
    assert readability("", V) == 0.0
    assert readability("find the chair", V) == 1.0
    assert 0.0 < readability("find la silla", V) < 1.0


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("the toilet is clogged again", True),
        ("the plant is looking really dry", True),
        ("my back hurts in this chair", True),
        ("the bed that is blue", False),  # a relative clause describes the thing
        ("the table made of wood", False),
        ("find the toilet", False),
        ("where is the plant?", False),
        ("is the toilet clogged?", False),
    ],
)
def test_problem_with_a_named_thing_keeps_the_thing_and_reads_the_need(text, problem) -> None:
    p = parse_instruction(text, V)
    assert p.problem is problem, text
    assert p.targets  # the thing is still named
    if problem:
        assert p.need


@pytest.mark.parametrize("word", ["dries", "stubbing", "wilting", "queasy", "rinsed"])
def test_inflected_and_everyday_words_are_not_typos(word) -> None:
    assert parse_instruction(f"the towel {word} in the sun", V).typos == ()


def test_a_typo_repair_keeps_the_first_letter() -> None:
    # "vhair" could be "chair" with the first letter slipped, but repairs that change it
    # mostly turn a word the lexicon lacks into a household name.
    assert parse_instruction("find the chiar", V).typos == (("chiar", "chair"),)
    assert all(fix[0] == w[0] for w, fix in parse_instruction("the tarts are ready", V).typos)


@pytest.mark.parametrize(
    "text",
    [
        "take me to where i sleep",
        "where are they?",
        "show me the best spot to read",
        "find him somewhere to lie down",
    ],
)
def test_pronouns_and_place_words_are_not_open_set_objects(text) -> None:
    parsed = parse_instruction(text, V)
    assert not parsed.targets, parsed.targets


@pytest.mark.parametrize(
    "text",
    ["the remote has vanished", "has anyone seen my glasses", "who's got the scissors"],
)
def test_lost_thing_phrasings_ask_where_it_is(text) -> None:
    assert parse_instruction(text, V).where_kept


@pytest.mark.parametrize(
    ("text", "meaning"),
    [
        ("long day, I'm going to call it a night", "go to sleep"),
        ("need to get my head down for a bit", "go to sleep"),
        ("anything good on the telly?", "watch tv"),
        ("where's the smallest room?", "the toilet"),
    ],
)
def test_more_household_idioms_are_read_literally(text, meaning) -> None:
    from openfmnav.language.lexicon import literal

    assert meaning in literal(parse_instruction(text, V).normalized)


def test_the_smallest_room_is_the_toilet_only_as_a_destination() -> None:
    from openfmnav.language.lexicon import literal

    assert "toilet" not in literal("this is the smallest room we have")
    assert [m.category for m in parse_instruction("where's the smallest room", V).targets] == [
        "toilet"
    ]


def test_an_object_name_used_as_a_verb_names_no_object() -> None:
    cats = [m.category for m in parse_instruction("I want to sink into something soft", V).targets]
    assert "sink" not in cats
    assert [m.category for m in parse_instruction("clean the sink", V).targets] == ["sink"]
