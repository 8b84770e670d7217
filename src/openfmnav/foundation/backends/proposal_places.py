"""The offline ProposeLLM's places and appearances: where a proposed thing is kept (or washed),
and the entries it shows as on the map, each scored a fraction of the thing's score.

Pure functions over a ranking of :class:`~openfmnav.types.TargetObject` and the
:class:`~openfmnav.language.vocabulary.Vocabulary`;
:class:`~openfmnav.foundation.backends.embedding_proposer.EmbeddingProposer` uses them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from openfmnav.config import AgentConfig, EmbeddingProposeConfig
from openfmnav.foundation.backends.proposal_ranking import INSTRUMENT_KINDS
from openfmnav.language.instruction import ParsedInstruction
from openfmnav.language.vocabulary import VocabEntry, Vocabulary
from openfmnav.tuning import tuned, tuned_int
from openfmnav.types import TargetObject

# The lead of a patient's (or an accessory's) storage places: below the agent's
# proposal_commit_fraction 0.6 of the best.
# Kept below agent.proposal_commit_fraction (checked at load): the config class holds these.
PATIENT_PLACE_LEAD = EmbeddingProposeConfig.DEFERRED_SCORES["patient_place_lead"]
# Kinds of things that stay where they are and are seen by themselves: asked where one is,
# its usual places are only a last resort (a container may be carried: a glasses case).
STAYS_PUT_KINDS = INSTRUMENT_KINDS | {"decor", "plant", "structure"}
# A thing's places (kept_in, most likely first) score these fractions of the first place's: the
# usual place is committed to, the third ("where's the novel": coffee table, after bookshelf and
# nightstand) only once nothing else is left to explore (below the agent's commit fraction).
# The first place is the unit the others are fractions of (1.0 by definition, not tuned).
PLACE_STEPS = (
    1.0,
    tuned("proposal_places.second_place_step"),
    EmbeddingProposeConfig.DEFERRED_SCORES["third_place_step"],
)
# Where a thing the vocabulary does not know is kept is a guess (the furniture that best
# serves "put away the <thing>", among the GUESS_POOL best-ranked entries of these kinds): its
# places lead at this fraction of a known thing's.
GUESSED_PLACE_LEAD = tuned("proposal_places.guessed_place_lead")
GUESS_POOL = tuned_int("proposal_places.guess_pool")
STORAGE_KINDS = frozenset({"furniture", "container", "structure"})
# A handheld device ranked for a need (not named) has its places proposed only while no thing
# that stays put serves the need at this fraction of its score (the agent's commit fraction):
# a phone and a computer both check the email, and the computer is seen by itself. It is the
# default agent.proposal_commit_fraction (c2b7d09), read from there so the number has one home;
# a run's override of the fraction does not reach this module-level number.
HANDHELD_BEHIND = AgentConfig().proposal_commit_fraction
# An entry an object appears as (``appears_as``: the bed of a bedspread, the chair of a desk
# chair) scores this fraction of the object's score: right behind it, above its places.
APPEARANCE_STEP = tuned("proposal_places.appearance_step")
# The furniture a container place is kept in ("kitchen drawer" -> counter) scores this fraction
# of the container's score.
HOLDER_STEP = tuned("proposal_places.holder_step")


def with_places(
    ranked: list[TargetObject],
    asked: bool,
    parsed: ParsedInstruction,
    vocab: Vocabulary,
    storage_guess: Callable[[str], tuple[str, ...]],
    patients: set[str] | frozenset[str] = frozenset(),
) -> list[TargetObject]:
    """Add where each small (or asked-about) object is kept, right after it, and re-rank.

    Parameters
    ----------
    ranked : list of TargetObject
    asked : bool
        The instruction asks where a thing is or is kept ("where are the plates?"); then its
        places serve as well as the thing itself (first when the place is what is asked for:
        "where do I keep my shoes?").
    parsed : ParsedInstruction
    vocab : Vocabulary
    storage_guess : callable
        Name of a thing the vocabulary does not know -> its likely places (see
        :func:`storage_guess`).
    patients : set of str
        Categories read as what is acted on: their places lead at :data:`PATIENT_PLACE_LEAD`.
    """
    out: dict[str, TargetObject] = {}
    named_things = {m.category for m in parsed.targets}
    for o in ranked:
        key = o.text
        if asked and parsed.place_asked and o.category in named_things:
            # "where do I put my shoes?": the place answers, the shoe itself less so.
            shown = TargetObject(o.category, dict(o.attributes), o.reason, round(0.95 * o.score, 3))
        else:
            shown = o
        if key not in out or out[key].score < shown.score:
            out[key] = shown
        entry = vocab.get(o.category)
        if entry is None:
            if asked and o.category in named_things:
                # A thing the vocabulary does not know, asked where it is kept ("where are
                # the binoculars?"): the furniture that best serves putting it away.
                guessed = storage_guess(o.category)
                lead = (1.0 if parsed.place_asked else 0.9) * GUESSED_PLACE_LEAD
                add_places(out, o, guessed, lead, f"where things like {o.category} go", vocab)
            continue
        # A thing said to be dirty goes where it is washed ("where do I put my dirty socks":
        # the laundry basket, not the dresser they are kept in).
        dirty = o.category in parsed.soiled and bool(entry.washed_in)
        places = entry.washed_in if dirty else entry.kept_in
        if not places:
            continue
        # A wanted thing handled ("have we got any juice?") is asked for like "where is it".
        thing_asked = asked or (
            parsed.wanted and o.category in named_things and entry.looked_for_in_places
        )
        # A handled thing's places (and a handheld device's) are proposed whenever it is
        # named (a blanket: the bed; the remote: the coffee table).
        if not (thing_asked or entry.looked_for_in_places):
            continue
        lead = 1.0 if parsed.place_asked else 0.9 if thing_asked else 0.8
        if o.category in patients:
            lead = PATIENT_PLACE_LEAD
        elif thing_asked and not parsed.place_asked and entry.kind in STAYS_PUT_KINDS:
            # "where is the floor lamp which is red?": a lamp stays put and is seen by
            # itself (and the nightstand it stands on is not red). Its places are only a
            # last resort (dev5-0057 stopped at a nightstand).
            lead = PATIENT_PLACE_LEAD
        elif not thing_asked and _served_by_one_that_stays_put(o, entry, ranked, vocab):
            # An accessory's place (the desk where printer paper is kept) stays behind an
            # instrument that serves the need itself (the printer); a handheld device's
            # place (the nightstand of a phone, to check the email) behind any device that
            # stays put and serves it at all (the computer at 0.65 of the phone).
            lead = PATIENT_PLACE_LEAD
        why = f"where dirty {o.category} is washed" if dirty else f"where {o.category} is kept"
        add_places(out, o, places, lead, why, vocab)
    # Stable sort: equal scores keep the order above (the named thing before its places).
    return sorted(out.values(), key=lambda o: -o.score)


def _served_by_one_that_stays_put(
    o: TargetObject, entry: VocabEntry, ranked: Sequence[TargetObject], vocab: Vocabulary
) -> bool:
    """Whether an object of ``ranked`` not looked for in places serves the need nearly as well
    as ``o`` (at :data:`HANDHELD_BEHIND` of its score for a handheld ``o``, else 0.9)."""
    return any(
        (pe := vocab.get(p.category)) is not None
        and not pe.looked_for_in_places
        and p.score >= (HANDHELD_BEHIND if entry.handheld else 0.9) * o.score
        for p in ranked
    )


def add_places(
    out: dict[str, TargetObject],
    o: TargetObject,
    places: Sequence[str],
    lead: float,
    why: str,
    vocab: Vocabulary,
) -> None:
    """Put ``places`` in ``out`` after ``o``: ``o.score x lead`` times the place steps (a
    place already there keeps the higher score)."""
    for place, step in zip(places, PLACE_STEPS, strict=False):
        s = round(o.score * lead * step, 3)
        if place not in out or out[place].score < s:
            out[place] = TargetObject(place, {}, why, s)
        holder = vocab.get(place)
        if holder is not None and holder.kind == "container" and holder.kept_in:
            # A container place (the kitchen drawer spoons are in) is itself kept in
            # furniture (the counter): that serves nearly as well, and can be seen.
            outer, s2 = holder.kept_in[0], round(HOLDER_STEP * s, 3)
            if outer not in out or out[outer].score < s2:
                out[outer] = TargetObject(outer, {}, f"where {place} is", s2)


def storage_guess(scores: np.ndarray, entries: Sequence[VocabEntry], name: str) -> tuple[str, ...]:
    """Up to three pieces of furniture (or containers, structures) that best serve putting
    away ``name``, a thing the vocabulary does not know, best first.

    Parameters
    ----------
    scores : np.ndarray
        (len(entries),) float similarities of each entry's uses to "put away the <name>".
    entries : sequence of VocabEntry
    name : str
    """
    order = np.argsort(-scores, kind="stable")
    out = [
        entries[int(i)].name
        for i in order[:GUESS_POOL]
        if entries[int(i)].kind in STORAGE_KINDS and entries[int(i)].name != name
    ]
    return tuple(out[: len(PLACE_STEPS)])


def with_appearance(ranked: list[TargetObject], vocab: Vocabulary) -> list[TargetObject]:
    """Add the entries each object appears as (``appears_as``), with its attributes, at
    :data:`APPEARANCE_STEP` of its score, and re-rank.

    "the brown bedspread" -> brown comforter, then brown bed (a bed's colour is its
    bedspread's); "the yellow desk chair" -> yellow desk chair, then yellow chair. Such an
    entry already proposed without those attributes (the bed where a comforter is kept) is
    replaced: it would let any bed do. An object without attributes only adds entries not
    proposed yet.
    """
    out = list(ranked)
    for o in ranked:
        entry = vocab.get(o.category)
        for name in entry.appears_as if entry is not None else ():
            same = [p for p in out if p.category == name]
            if same and (not o.attributes or any(p.attributes for p in same)):
                continue
            out = [p for p in out if p.category != name]
            score = round(APPEARANCE_STEP * o.score, 3)
            out.append(TargetObject(name, dict(o.attributes), f"{o.category} shows as it", score))
    # Stable sort: equal scores keep the order above.
    return sorted(out, key=lambda p: -p.score)
