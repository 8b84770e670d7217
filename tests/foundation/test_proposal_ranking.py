"""The offline proposer's ranking and places as pure functions (no encoder): hand-made
vocabularies and similarity vectors with answers worked out by hand."""

import numpy as np
import pytest

from openfmnav.foundation.backends import proposal_places, proposal_ranking
from openfmnav.foundation.backends.proposal_ranking import DOER_LEAD, SCORE_SPREAD
from openfmnav.language.instruction import parse_instruction
from openfmnav.language.vocabulary import VocabEntry, Vocabulary, load_vocabulary
from openfmnav.types import TargetObject

ENTRIES = (
    VocabEntry("printer", kind="device", uses="print a document, scan a page"),
    VocabEntry("printer paper", kind="small", kept_in=("desk",)),
    VocabEntry("dishwasher", kind="appliance"),
    VocabEntry("dish soap", kind="small", kept_in=("kitchen drawer", "sink")),
    VocabEntry("desk", kind="furniture"),
    VocabEntry("kitchen drawer", kind="container", kept_in=("counter",)),
    VocabEntry("counter", kind="furniture"),
    VocabEntry("sink", kind="fixture"),
)
NAMES = [e.name for e in ENTRIES]


def test_rank_in_band_keeps_the_best_and_those_within_the_margin():
    scores = np.array([0.30, 0.50, 0.62, 0.60, 0.10, 0.0, 0.0, 0.56])
    got = proposal_ranking.rank_in_band(scores, ENTRIES, top_k=5, margin=0.05)
    assert [n for n, _s in got] == ["dishwasher", "dish soap"]  # 0.56 is 0.06 behind
    # Below MIN_PROPOSAL_SCORE only the best one is kept, however close the others are.
    low = np.full(len(ENTRIES), 0.2)
    low[3] = 0.21
    assert proposal_ranking.rank_in_band(low, ENTRIES, 5, 0.05) == [("dish soap", 0.21)]


def test_rank_scored_falls_linearly_over_the_spread():
    scores = np.array([0.0, 0.0, 0.8, 0.8 - SCORE_SPREAD / 2, 0.0, 0.0, 0.0, 0.1])
    assert proposal_ranking.rank_scored(scores, ENTRIES, 3) == [
        ("dishwasher", 1.0),
        ("dish soap", 0.5),
        ("sink", 0.0),
    ]


def test_doers_lead_and_accessories_rank_behind_their_tool():
    doers = proposal_ranking.doer_mask(ENTRIES)
    assert doers.tolist() == [0, 0, 1, 0, 1, 0, 1, 1]
    raw = np.zeros(len(ENTRIES))
    raw[[0, 1, 2, 3]] = [0.50, 0.52, 0.50, 0.53]
    plain = proposal_ranking.need_ranking(raw, ENTRIES, "print a document", 4)
    assert [n for n, _s, _r in plain] == ["dish soap", "printer paper", "printer", "dishwasher"]
    first = proposal_ranking.need_ranking(raw, ENTRIES, "print a document", 4, doers=doers)
    # The dishwasher (a doer) leads dish soap; printer paper falls DOER_LEAD behind the printer.
    order = [n for n, _s, _r in first]
    assert order.index("dishwasher") < order.index("dish soap")
    assert order.index("printer") < order.index("printer paper")
    by_name = {n: (s, r) for n, s, r in first}
    assert by_name["printer paper"][1] == pytest.approx(0.52)  # raw similarity unadjusted
    # The best key is the dishwasher's 0.50 + DOER_LEAD; the paper's is the printer's - DOER_LEAD.
    gap = (0.50 - DOER_LEAD) - (0.50 + DOER_LEAD)
    assert by_name["printer paper"][0] == pytest.approx(1.0 + gap / SCORE_SPREAD, abs=1e-3)
    # A need that names the tool keeps its accessory level.
    named = proposal_ranking.need_ranking(
        raw, ENTRIES, "refill the printer with paper", 4, doers=doers
    )
    assert {n: r for n, _s, r in named}["printer paper"] == pytest.approx(0.52)
    assert [n for n, _s, _r in named].index("printer paper") < [n for n, _s, _r in named].index(
        "printer"
    )
    # Excluded names are left out.
    ex = proposal_ranking.need_ranking(raw, ENTRIES, "x", 3, excluded=("dish soap",))
    assert "dish soap" not in [n for n, _s, _r in ex]


def test_use_reason_lists_uses_and_the_closest_phrase():
    e = ENTRIES[0]
    assert proposal_ranking.use_reason(e, None) == "used to print a document, scan a page"
    assert proposal_ranking.use_reason(e, "scan a page") == "used to print a document, scan a page"
    assert (
        proposal_ranking.use_reason(e, "make a copy")
        == "used to print a document, scan a page; closest: make a copy"
    )
    assert proposal_ranking.use_reason(VocabEntry("x"), "y") == "closest: y"


def test_places_steps_and_the_holder_of_a_container_place():
    vocab = Vocabulary(entries=ENTRIES)
    out: dict[str, TargetObject] = {}
    soap = TargetObject("dish soap", {}, "", 1.0)
    proposal_places.add_places(out, soap, ("kitchen drawer", "sink"), 0.8, "kept", vocab)
    assert {k: v.score for k, v in out.items()} == {
        "kitchen drawer": 0.8,
        "counter": round(proposal_places.HOLDER_STEP * 0.8, 3),
        "sink": round(0.8 * proposal_places.PLACE_STEPS[1], 3),
    }


def test_storage_guess_takes_storage_kinds_best_first():
    scores = np.array([0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3, 0.2])
    got = proposal_places.storage_guess(scores, ENTRIES, "binoculars")
    assert got == ("desk", "kitchen drawer", "counter")


def test_where_a_real_thing_is_kept_follows_it():
    vocab = load_vocabulary()
    parsed = parse_instruction("where are the plates?", vocab)
    ranked = [TargetObject("plate", {}, "named", 1.0)]
    entry = vocab.get("plate")
    assert entry is not None and len(entry.kept_in) >= 3
    out = proposal_places.with_places(ranked, True, parsed, vocab, lambda name: ())
    scores = {o.category: o.score for o in out}
    # Asked where it is (not where to put it): the thing first, its places at 0.9 x the steps.
    assert out[0].category == "plate" and scores["plate"] == 1.0
    for place, step in zip(entry.kept_in, proposal_places.PLACE_STEPS, strict=False):
        assert scores[place] >= round(0.9 * step, 3)
    assert scores[entry.kept_in[0]] == 0.9
    assert [o.score for o in out] == sorted(scores.values(), reverse=True)


def test_an_appearance_carries_the_attributes_and_replaces_a_bare_entry():
    vocab = Vocabulary(
        entries=(VocabEntry("comforter", kind="textile", appears_as=("bed",)), VocabEntry("bed"))
    )
    ranked = [
        TargetObject("comforter", {"color": "brown"}, "named", 1.0),
        TargetObject("bed", {}, "where comforter is kept", 0.9),
    ]
    out = proposal_places.with_appearance(ranked, vocab)
    assert [(o.category, o.attributes, o.score) for o in out] == [
        ("comforter", {"color": "brown"}, 1.0),
        ("bed", {"color": "brown"}, proposal_places.APPEARANCE_STEP),
    ]
