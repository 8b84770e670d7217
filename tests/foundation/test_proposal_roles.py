"""Who serves a request: the instrument, not the thing acted on; ruled-out objects; clauses.

Sentences here were written for these tests (not taken from the dev set or the sim-val splits).
"""

from __future__ import annotations

import pytest

from openfmnav.foundation.backends.embedding import EmbeddingJudge, EmbeddingProposer
from openfmnav.language.instruction import parse_instruction
from openfmnav.language.vocabulary import load_vocabulary


@pytest.fixture(scope="module")
def proposer(encoder):
    return EmbeddingProposer(encoder=encoder)


def _cats(proposal):
    return [o.category for o in proposal.objects]


@pytest.mark.parametrize(
    ("instruction", "instrument", "patient"),
    [
        ("I need to charge my phone", {"charger", "charging dock", "power bank"}, "cell phone"),
        ("I want to toast some bread", {"toaster", "toaster oven"}, "bread"),
        ("I'd like to hang up my coat", {"coat rack", "coat closet", "clothes hanger"}, "coat"),
        ("I need to wash my muddy jeans", {"washing machine"}, "pants"),
    ],
)
def test_activity_ranks_the_instrument_above_the_thing_acted_on(
    proposer, instruction, instrument, patient
):
    cats = _cats(proposer.propose(instruction))
    assert cats[0] in instrument, cats
    if patient in cats:
        assert cats.index(patient) > cats.index(cats[0])


@pytest.mark.parametrize(
    ("instruction", "first"),
    [("I want to read a book", "book"), ("I want to watch the tv", "tv")],
)
def test_activity_keeps_the_named_object_first_when_it_serves_the_activity(
    proposer, instruction, first
):
    assert _cats(proposer.propose(instruction))[0] == first


def test_accessory_place_stays_behind_the_instrument(proposer):
    p = proposer.propose("I have to print out my boarding pass")
    assert p.objects[0].category == "printer"
    desk = [o for o in p.objects if o.category == "desk"]
    # Below the agent's commit fraction (0.6 of the best): the printer is gone to first.
    assert all(o.score < 0.6 for o in desk)


def test_place_asked_puts_the_place_first(proposer):
    p = proposer.propose("where should I put the clean plates")
    entry = load_vocabulary().get("plate")
    assert entry is not None
    assert p.objects[0].category in entry.kept_in


def test_cannot_find_reads_as_where_kept(proposer):
    parsed = parse_instruction("I can't find my keys anywhere", load_vocabulary())
    assert parsed.where_kept
    cats = _cats(proposer.propose("I lost the remote control again"))
    assert cats[0] == "remote control"
    assert len(cats) > 1  # the places it is kept come with it


@pytest.mark.parametrize(
    ("instruction", "ruled_out", "wanted"),
    [
        ("It's getting late and I want to sleep, not on the couch", "couch", "bed"),
        ("I'm worn out, I need to lie down but not on the bed", "bed", "couch"),
    ],
)
def test_ruled_out_objects_are_never_proposed(proposer, instruction, ruled_out, wanted):
    parsed = parse_instruction(instruction, load_vocabulary())
    assert ruled_out in parsed.excluded
    assert ruled_out not in parsed.need.split()
    cats = _cats(proposer.propose(instruction))
    assert ruled_out not in cats
    assert wanted in cats[:2], cats


def test_excluded_object_is_neither_target_nor_landmark():
    parsed = parse_instruction("find somewhere to sit other than the armchair", load_vocabulary())
    assert parsed.excluded == ("armchair",)
    assert all(t.category != "armchair" for t in parsed.targets)
    assert all(r.anchor != "armchair" for r in parsed.context)


def test_every_clause_counts_the_request_most(proposer):
    parsed = parse_instruction("It's pretty late, I want to go to sleep", load_vocabulary())
    assert parsed.request and parsed.request != parsed.need
    assert _cats(proposer.propose("It's pretty late, I want to go to sleep"))[0] == "bed"


@pytest.mark.parametrize("instruction", ["I want the green couch", "I need the lamp that's red"])
def test_want_plus_a_described_object_is_a_request_not_an_activity(proposer, instruction):
    p = proposer.propose(instruction)
    assert len(p.objects) == 1, _cats(p)
    assert p.objects[0].attributes


def test_judge_keeps_attributes_written_after_the_noun(encoder):
    judge = EmbeddingJudge(encoder=encoder)
    out = judge.judge("the dresser, the brown one", ["dresser", "bed"])
    assert [(o.category, dict(o.attributes)) for o in out] == [("dresser", {"color": "brown"})]


def test_a_tools_consumable_ranks_behind_the_tool(proposer):
    # "printer paper" is named after the printer: it helps, the printer does the printing.
    cats = _cats(proposer.propose("I have to print a letter"))
    assert cats[0] == "printer", cats
    if "printer paper" in cats:
        assert cats.index("printer paper") > 0


def test_a_doer_leads_a_handled_helper_and_weak_proposals_fall_below_commit(proposer):
    # The dishwasher cleans the cups; the cups are acted on, a dish rack only helps: neither
    # may reach the agent's commit fraction (0.6 of the best) and compete with it on the map.
    p = proposer.propose("I want to clean the dirty cups")
    assert p.objects[0].category == "dishwasher", _cats(p)
    top = p.objects[0].score
    assert all(o.score < 0.6 * top for o in p.objects[1:]), [(o.text, o.score) for o in p.objects]


@pytest.mark.parametrize(
    ("instruction", "patient"),
    [("I need to charge my phone", "telephone"), ("I need to wash a load of towels", "towel")],
)
def test_the_thing_acted_on_scores_below_the_commit_fraction(proposer, instruction, patient):
    p = proposer.propose(instruction)
    top = max(o.score for o in p.objects)
    acted_on = [o for o in p.objects if o.category == patient]
    assert p.objects[0].category != patient
    assert all(o.score < 0.6 * top for o in acted_on)


def test_dishes_are_plates_and_their_places_answer_where(proposer):
    parsed = parse_instruction("where should the dishes go", load_vocabulary())
    assert [t.category for t in parsed.targets] == ["plate"]
    assert _cats(proposer.propose("where should the dishes go"))[0] == "cabinet"


def test_the_places_of_a_thing_that_stays_put_are_a_last_resort(proposer):
    # "where is the X" for a lamp: the lamp is seen by itself; the nightstand it stands on
    # is not the answer (and not green).
    p = proposer.propose("where is the green lamp?")
    assert p.objects[0].category == "lamp" and p.objects[0].attributes == {"color": "green"}
    assert all(o.score < 0.6 for o in p.objects[1:])
    # A small thing's places still answer "where is it".
    keys = proposer.propose("where are my car keys?")
    assert any(o.score >= 0.6 and o.category != "key" for o in keys.objects)


@pytest.mark.parametrize(
    ("instruction", "first"),
    [
        ("this yoghurt has gone off, bin it", "trashcan"),
        # Old newspapers go to the recycling (since the also_needs phrases); either bin serves.
        ("the old newspapers are piling up, get rid of them please", {"recycling bin", "trashcan"}),
        ("I think I'm going to throw up", "toilet"),
        ("there are dirty mugs all over the desk", {"sink", "dishwasher"}),
        ("I spilled red wine on my shirt", {"washing machine", "sink"}),
        ("the fish needs to be kept cold until tonight", "refrigerator"),
        ("paint all over my hands from the fence", "sink"),
    ],
)
def test_situation_frames_read_the_plain_need(proposer, instruction, first):
    cats = _cats(proposer.propose(instruction))
    assert cats[0] in ({first} if isinstance(first, str) else first), cats


@pytest.mark.parametrize(
    ("instruction", "doers", "situation"),
    [
        ("there's gravy all over my new shirt", {"washing machine", "sink"}, {"shirt"}),
        ("the cheese needs chilling", {"refrigerator"}, {"cheese"}),
        ("this old lampshade is beyond repair", {"trashcan"}, {"lampshade"}),
    ],
)
def test_the_things_named_in_a_situation_are_not_what_serves_it(
    proposer, instruction, doers, situation
):
    # A statement of a situation: its plain need's doers first, the named things (what is
    # acted on) below the agent's commit fraction.
    parsed = parse_instruction(instruction, load_vocabulary())
    assert parsed.situation
    p = proposer.propose(instruction)
    top = max(o.score for o in p.objects)
    mappable = [o.category for o in p.objects if o.score >= 0.6 * top]
    assert doers & set(mappable), _cats(p)
    named = {t.category for t in parsed.targets} & situation
    assert named and not named & set(mappable), _cats(p)


def test_a_frame_word_inside_an_object_name_is_no_situation(proposer):
    # "stain remover" names a thing; it says nothing about a stain on clothes.
    parsed = parse_instruction("have we got any stain remover", load_vocabulary())
    assert not parsed.situation and parsed.request == ""
    assert _cats(proposer.propose("have we got any stain remover"))[0] == "stain remover"


def test_an_addressee_clause_is_not_part_of_the_need():
    parsed = parse_instruction("boys, go and wash your hands", load_vocabulary())
    assert "boys" not in parsed.need and "wash your hands" in parsed.need


@pytest.mark.parametrize(
    ("instruction", "first"),
    [
        ("somewhere to sit with my coffee", {"chair", "armchair", "couch"}),
        ("I fancy a long soak with a glass of prosecco", {"bathtub"}),
        ("let's watch the match with a beer", {"tv"}),
    ],
)
def test_what_comes_along_with_an_activity_is_not_what_serves_it(proposer, instruction, first):
    # The activity alone is the request: the coffee, the prosecco, the beer come along.
    parsed = parse_instruction(instruction, load_vocabulary())
    assert parsed.request and "with" not in parsed.request
    assert _cats(proposer.propose(instruction))[0] in first


def test_with_after_a_thing_is_no_accompaniment():
    parsed = parse_instruction("I need a chair with arms", load_vocabulary())
    assert parsed.request == ""


def test_a_need_ranked_objects_reason_names_its_phrase_closest_to_the_need(proposer):
    vocab = load_vocabulary()
    p = proposer.propose("I fancy a long soak with a glass of prosecco")
    bath = next(o for o in p.objects if o.category == "bathtub")
    entry = vocab.get("bathtub")
    assert bath.reason.startswith("used to ")
    assert "closest: " in bath.reason
    closest = bath.reason.split("closest: ", 1)[1]
    assert closest in entry.phrases and "soak" in closest
    # Only the first few uses are listed, not the entry's whole text.
    assert len(bath.reason.split(";")[0].split(",")) <= 3
