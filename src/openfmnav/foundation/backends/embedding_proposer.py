"""ProposeLLM offline (:class:`EmbeddingProposer`): named objects kept as asked, needs mapped to
household objects by the :class:`~openfmnav.foundation.backends.need_ranker.NeedRanker`.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from openfmnav.config import RoleConfig
from openfmnav.foundation.backends.encoder import TextEncoder, shared_encoder
from openfmnav.foundation.backends.need_ranker import NeedRanker
from openfmnav.language.instruction import ParsedInstruction, parse_instruction
from openfmnav.foundation.roles import Proposal, Usage
from openfmnav.language.rooms import instruction_rooms, object_rooms, with_room_names
from openfmnav.language.text import clean_instruction
from openfmnav.language.vocabulary import (
    ATTRIBUTE_WORDS,
    CARRIED_KINDS,
    HANDLED_KINDS,
    Vocabulary,
    load_vocabulary,
    normalize,
)
from openfmnav.types import NAMED_REASON, TargetObject

log = logging.getLogger(__name__)

# A need is served by an object whose use-phrase similarity is at least this (else top-1 only).
_MIN_PROPOSAL_SCORE = 0.35
# Similarity gap to the best need match over which a proposal's score falls from 1 to 0.
_SCORE_SPREAD = 0.2
# Activities that name an object (EmbeddingProposer._activity): kinds of things acted on, kinds
# of instruments/places that perform the activity, the similarity margin an instrument may be
# behind the named object and still lead, and the lead of a patient's (or an accessory's)
# storage places (below the agent's proposal_commit_fraction 0.6 of the best).
_PATIENT_KINDS = CARRIED_KINDS
_INSTRUMENT_KINDS = frozenset({"appliance", "fixture", "furniture"})
_INSTRUMENT_MARGIN = 0.06
# Things handled rather than mapped: they never lead an activity over a named object, and their
# places stay behind a proposal that can be mapped itself.
_HANDLED_KINDS = HANDLED_KINDS
_PATIENT_PLACE_LEAD = 0.55
# Kinds of things that stay where they are and are seen by themselves: asked where one is,
# its usual places are only a last resort (a container may be carried: a glasses case).
_STAYS_PUT_KINDS = _INSTRUMENT_KINDS | {"decor", "plant", "structure"}
# An appliance, fixture or furniture does the work itself (a dishwasher loads the dishes, a
# wardrobe holds hung clothes, a piano plays music), where a thing handled only helps (dish soap,
# a hanger). In a need's ranking such a doer is ranked as if its use similarity were _DOER_LEAD
# higher (the margin of _INSTRUMENT_MARGIN): a smaller thing leads only when it serves the need
# clearly better. A handled thing named after a tool ("printer paper", "dishwasher tablet") is
# that tool's consumable or accessory: it ranks _DOER_LEAD behind the tool (kind device too)
# when the instruction does not name the tool itself.
_DOER_LEAD = _INSTRUMENT_MARGIN
_DOER_KINDS = _INSTRUMENT_KINDS | {"decor"}
_TOOL_KINDS = _INSTRUMENT_KINDS | {"device"}
# A named thing read as the patient of the activity ("warm up my leftovers") scores this, below
# the agent's proposal_commit_fraction 0.6: it is what is acted on, not what serves the need,
# and is only gone to once nothing else is left to explore.
_PATIENT_SCORE = 0.5
# A need-ranked object's reason lists this many of its uses (then its phrase closest to the need).
_REASON_USES = 3
# In a situation frame a named thing that the plain need's own ranking scores at least this
# (the best at 1) serves the need and is not read as a patient ("this yoghurt has gone off, bin
# it": the bin).
_SERVES_TOO = 0.9
# A thing's places (kept_in, most likely first) score these fractions of the first place's: the
# usual place is committed to, the third ("where's the novel": coffee table, after bookshelf and
# nightstand) only once nothing else is left to explore (below the agent's commit fraction).
_PLACE_STEPS = (1.0, 0.75, 0.55)
# Where a thing the vocabulary does not know is kept is a guess (the furniture that best
# serves "put away the <thing>", among the _GUESS_POOL best-ranked entries of these kinds): its
# places lead at this fraction of a known thing's.
_GUESSED_PLACE_LEAD = 0.8
_GUESS_POOL = 12
_STORAGE_KINDS = frozenset({"furniture", "container", "structure"})
# A handheld device ranked for a need (not named) has its places proposed only while no thing
# that stays put serves the need at this fraction of its score (the agent's commit fraction):
# a phone and a computer both check the email, and the computer is seen by itself.
_HANDHELD_BEHIND = 0.6
# An entry an object appears as (``appears_as``: the bed of a bedspread, the chair of a desk
# chair) scores this fraction of the object's score: right behind it, above its places.
_APPEARANCE_STEP = 0.95
# The furniture a container place is kept in ("kitchen drawer" -> counter) scores this fraction
# of the container's score.
_HOLDER_STEP = 0.9


class EmbeddingProposer:
    """ProposeLLM offline: named objects kept as asked, needs mapped to household objects.

    Parameters
    ----------
    config : RoleConfig
        Uses ``top_k``, ``proposal_margin`` and ``chain_of_thought`` (without it the thought is
        empty, like the paper's no-CoT ablation).
    usage : Usage
        The role's usage record (``calls`` is incremented per proposal).
    encoder : TextEncoder, optional
        Default: the shared all-MiniLM-L6-v2 encoder (loaded on first use).
    max_instruction_chars : int
        Longer instructions are truncated.
    cache_dir : Path, optional
        Folder where the use-phrase embeddings are kept between processes (None: not kept).
    """

    def __init__(
        self,
        config: RoleConfig | None = None,
        usage: Usage | None = None,
        *,
        encoder: TextEncoder | None = None,
        vocabulary: Vocabulary | None = None,
        max_instruction_chars: int = 2000,
        cache_dir: Path | None = None,
    ) -> None:
        self.config = config or RoleConfig(backend="embedding")
        self.usage = usage if usage is not None else Usage()
        self.vocab = vocabulary or load_vocabulary()
        self._encoder = encoder
        self._ranker: NeedRanker | None = None
        self._names: dict[str, int] | None = None
        self._doer_mask: np.ndarray | None = None
        self.max_instruction_chars = max_instruction_chars
        self.cache_dir = cache_dir

    @property
    def ranker(self) -> NeedRanker:
        if self._ranker is None:
            self._ranker = NeedRanker(
                self._encoder or shared_encoder(), self.vocab, cache_dir=self.cache_dir
            )
        return self._ranker

    def rank_needs(self, instruction: str) -> list[tuple[str, float]]:
        """Vocabulary objects that serve the need, best first, within the proposal band."""
        scores = self.ranker.vocabulary_scores(instruction)
        order = np.argsort(-scores, kind="stable")
        best = float(scores[order[0]])
        keep: list[tuple[str, float]] = []
        for i in order[: self.config.top_k]:
            s = float(scores[i])
            if keep and (s < best - self.config.proposal_margin or s < _MIN_PROPOSAL_SCORE):
                break
            keep.append((self.vocab.entries[int(i)].name, s))
        return keep

    def propose(self, instruction: str) -> Proposal:
        """Ranked objects that satisfy ``instruction``; see the class docstring.

        Raises
        ------
        ValueError
            If the instruction is empty or only whitespace.
        """
        text = clean_instruction(instruction, self.max_instruction_chars)
        self.usage.calls += 1
        parsed = parse_instruction(text, self.vocab)
        k = self.config.top_k
        if parsed.confidence < self.config.min_confidence:
            thought = (
                f"The instruction could not be read (confidence {parsed.confidence:.2f}: "
                "mostly words that are not English), so nothing is proposed."
            )
            return Proposal(
                objects=(),
                thought=thought if self.config.chain_of_thought else "",
                confidence=parsed.confidence,
            )
        ranked: list[TargetObject] = []
        if parsed.targets:
            for m in parsed.targets:
                reason = NAMED_REASON
                if m.negated:
                    reason += "; not " + " ".join(m.negated.values())
                ranked.append(TargetObject(m.category, dict(m.attributes), reason, 1.0))
            patients: set[str] = set()
            if parsed.need and parsed.problem and _names_more_than_targets(parsed):
                # A problem with a named thing ("the toilet is clogged"): what fixes it first
                # (plunger), then the thing. In a situation frame ("ketchup on my white
                # trousers") the named things are what is acted on: the doers of the plain
                # need rank first (the washing machine), the named things as patients.
                have = {o.category for o in ranked}
                situation = parsed.situation and not parsed.wanted
                need_ranking = self._need_ranking(
                    parsed.need,
                    k + len(have) if situation else k,
                    parsed.excluded,
                    parsed.request,
                    doers_first=situation,
                )
                extra = [
                    TargetObject(name, {}, self._reason(name, parsed.need, parsed.request), s)
                    for name, s, _raw in need_ranking
                    if name not in have
                ][:k]
                if situation and extra:
                    # A named thing the plain need itself ranks first ("bin it") still serves.
                    serves = {name for name, s, _raw in need_ranking if s >= _SERVES_TOO}
                    patients = {o.category for o in ranked if o.category not in serves}
                    ranked = [
                        replace(o, score=_PATIENT_SCORE) if o.category in patients else o
                        for o in ranked
                    ]
                ranked = [*extra, *ranked]
            elif parsed.wanted and not parsed.where_kept:
                # "I need a teaspoon for my tea": the spoon and where it is kept serve; what the
                # rest of the need calls for (a kettle) stays below the commit fraction.
                ranked = self._wanted(ranked, parsed, k)
            elif parsed.need and _names_more_than_targets(parsed):
                ranked, patients = self._activity(ranked, parsed, k)
            ranked = self._with_places(ranked, parsed.where_kept or parsed.plural, parsed, patients)
            ranked = self._with_appearance(ranked)
            listed = ", ".join(o.text for o in ranked)
            if parsed.problem:
                thought = f"The instruction states a problem ({parsed.need!r}): {listed}."
            else:
                thought = f"The instruction names what to find: {listed}."
        else:
            need = parsed.need or normalize(text)
            for name, s, _raw in self._need_ranking(
                need, k, parsed.excluded, parsed.request, doers_first=True
            ):
                ranked.append(TargetObject(name, {}, self._reason(name, need, parsed.request), s))
            ranked = self._with_places(ranked, False, parsed)
            listed = "; ".join(f"{o.category}: {o.reason}" for o in ranked)
            thought = f"No object is named, so find what serves the need {need!r}. {listed}."
        cap = max(k, len(parsed.targets))
        ruled_out = set(parsed.excluded)
        objects = tuple(o for o in ranked if o.category not in ruled_out)[:cap]
        if ruled_out:
            thought += f" Ruled out: {', '.join(parsed.excluded)}."
        named = [m.category for m in parsed.targets]
        sought = parsed.where_kept or parsed.wanted
        rooms, said = instruction_rooms(
            text,
            self.vocab,
            sought=sought,
            need=bool(parsed.need),
            named=named,
            proposals=[o.category for o in objects],
        )
        if rooms:
            objects = tuple(
                replace(
                    o,
                    rooms=object_rooms(rooms, said, o.category, named, self.vocab, sought=sought),
                )
                for o in objects
            )
            thought += f" Most likely in the {' or '.join(rooms)}."
        if not self.config.chain_of_thought:
            thought = ""
        return Proposal(
            objects=objects,
            thought=thought,
            confidence=parsed.confidence,
            context=parsed.context,
        )

    def rank_scored(self, need: str, k: int) -> list[tuple[str, float]]:
        """The ``k`` vocabulary objects that best serve ``need``, each with a score in [0, 1].

        The best object scores 1; another scores ``1 - (best - s) / _SCORE_SPREAD`` (clipped),
        so an object within the proposal margin of the best keeps most of the score.
        """
        scores = self.ranker.vocabulary_scores(need)
        order = np.argsort(-scores, kind="stable")[:k]
        best = float(scores[order[0]])
        return [
            (
                self.vocab.entries[int(i)].name,
                round(float(np.clip(1.0 - (best - float(scores[i])) / _SCORE_SPREAD, 0, 1)), 3),
            )
            for i in order
        ]

    def _need_ranking(
        self,
        need: str,
        k: int,
        excluded: Sequence[str] = (),
        request: str = "",
        *,
        doers_first: bool = False,
    ) -> list[tuple[str, float, float]]:
        """(name, score in [0, 1], raw similarity) of the ``k`` best objects for ``need``,
        objects in ``excluded`` left out (the score is relative to the best one kept).

        With ``request`` (the clauses of a multi-clause need that ask for something), the raw
        similarity is the mean of the need's and the request's: every clause counts, the
        request most ("it's late, I want to sleep" is about sleeping, not the time).

        With ``doers_first`` an appliance, fixture or furniture is ranked and scored as if its
        similarity were ``_DOER_LEAD`` higher ("load the dirty dishes" -> dishwasher before
        dish soap), and a handled thing named after a tool in the ranking that ``need`` does not
        name ranks ``_DOER_LEAD`` behind it ("print a document" -> printer before printer
        paper). The raw similarity returned is the unadjusted one."""
        raw = self._raw(need, request)
        key = raw + _DOER_LEAD * self._doer() if doers_first else raw
        pool = [
            int(i)
            for i in np.argsort(-key, kind="stable")[: k + len(excluded) + 5]
            if self.vocab.entries[int(i)].name not in excluded
        ]
        if doers_first:
            key = self._accessories_behind(key, pool, need)
            pool.sort(key=lambda i: -float(key[i]))
        order = pool[:k]
        best = float(key[order[0]])
        return [
            (
                self.vocab.entries[i].name,
                round(float(np.clip(1.0 - (best - float(key[i])) / _SCORE_SPREAD, 0, 1)), 3),
                float(raw[i]),
            )
            for i in order
        ]

    def _doer(self) -> np.ndarray:
        """(len(vocabulary),) float: 1 for an appliance, fixture or furniture, else 0."""
        if self._doer_mask is None:
            self._doer_mask = np.asarray([float(e.kind in _DOER_KINDS) for e in self.vocab.entries])
        return self._doer_mask

    def _accessories_behind(self, key: np.ndarray, pool: Sequence[int], need: str) -> np.ndarray:
        """``key`` with each handled thing of ``pool`` named after a tool of ``pool`` (its
        first words are the tool's name: "printer paper", printer) set ``_DOER_LEAD`` behind
        that tool, unless ``need`` names the tool ("refill the printer with paper")."""
        words = f" {normalize(need)} "
        entries = self.vocab.entries
        tools = [
            i
            for i in pool
            if entries[i].kind in _TOOL_KINDS and f" {entries[i].name} " not in words
        ]
        out = key.copy()
        for i in pool:
            if entries[i].kind not in _HANDLED_KINDS:
                continue
            for t in tools:
                if entries[i].name.startswith(entries[t].name + " "):
                    out[i] = min(out[i], key[t] - _DOER_LEAD)
        return out

    def _activity(
        self, named: list[TargetObject], parsed: ParsedInstruction, k: int
    ) -> tuple[list[TargetObject], set[str]]:
        """Rank an activity that names objects ("I want to toast some bread").

        A named object is the *patient* of the activity (what is acted on) when it is a thing
        handled (kind small, textile or device) and another object serves the need better
        (higher use similarity), or is an appliance, fixture or furniture within
        ``_INSTRUMENT_MARGIN`` of it and of the best object not named: "charge my phone" ->
        charger, "toast some bread" ->
        toaster, "press my trousers" -> clothes iron. Those instruments rank first (scored as in
        the need's ranking, the best at 1), then the named objects (a patient at
        ``_PATIENT_SCORE``, below the agent's commit fraction), then the rest of the need's
        ranking at 0.8 of its score. Otherwise ("I want to read a book") the named object stays
        first.

        Returns
        -------
        ranked : list of TargetObject
        patients : set of str
            Categories read as patients (their storage places rank low).
        """
        have = {o.category for o in named}
        ranking = [
            r
            for r in self._need_ranking(
                parsed.need, k + len(have), parsed.excluded, parsed.request, doers_first=True
            )
            if r[0] not in have
        ][:k]
        raw_all = self._raw(parsed.need, parsed.request)
        top = max((raw for _n, _s, raw in ranking), default=0.0)
        index = self._index()
        ahead: dict[str, float] = {}
        patients: set[str] = set()
        for o in named:
            entry = self.vocab.get(o.category)
            if entry is None or o.category not in index:
                continue
            r = float(raw_all[index[o.category]])
            if parsed.asks_unnamed:
                # "something to wipe the table with": the named things are what it is for.
                better = [(name, s) for name, s, _raw in ranking]
            elif entry.kind in _PATIENT_KINDS:
                better = [
                    (name, s)
                    for name, s, raw in ranking
                    if (raw > r and getattr(self.vocab.get(name), "kind", "") not in _HANDLED_KINDS)
                    or (
                        raw >= max(r, top) - _INSTRUMENT_MARGIN
                        and getattr(self.vocab.get(name), "kind", "") in _INSTRUMENT_KINDS
                    )
                ]
            elif parsed.mentioned_only:
                # A thing that stays put and is only mentioned ("lounging in front of the
                # telly"): acted on only where something not handled serves the need clearly
                # better (by the instrument margin).
                better = [
                    (name, s)
                    for name, s, raw in ranking
                    if raw > r + _INSTRUMENT_MARGIN
                    and getattr(self.vocab.get(name), "kind", "") not in _HANDLED_KINDS
                ]
            else:
                continue
            if better:
                patients.add(o.category)
                for name, s in better:
                    ahead.setdefault(name, s)
        # The instruments keep their ranking's spread (the best at 1): a sink close behind the
        # dishwasher stays close, a weak one falls below the agent's commit fraction.
        lead = max(ahead.values(), default=1.0) or 1.0
        first = [
            TargetObject(
                n, {}, self._reason(n, parsed.need, parsed.request), round(min(1.0, s / lead), 3)
            )
            for n, s in ahead.items()
        ]
        kept = [
            TargetObject(o.category, dict(o.attributes), o.reason + "; acted on", _PATIENT_SCORE)
            if o.category in patients
            else o
            for o in named
        ]
        rest = [
            TargetObject(n, {}, self._reason(n, parsed.need, parsed.request), round(0.8 * s, 3))
            for n, s, _raw in ranking
            if n not in ahead
        ]
        return [*first, *kept, *rest], patients

    def _wanted(
        self, named: list[TargetObject], parsed: ParsedInstruction, k: int
    ) -> list[TargetObject]:
        """The named things first, as asked; then the need's ranking at ``_PATIENT_SCORE`` of
        its score (below the agent's commit fraction: only gone to once nothing else is left)."""
        if not (parsed.need and _names_more_than_targets(parsed)):
            return list(named)
        have = {o.category for o in named}
        rest = [
            TargetObject(
                n, {}, self._reason(n, parsed.need, parsed.request), round(_PATIENT_SCORE * s, 3)
            )
            for n, s, _raw in self._need_ranking(
                parsed.need, k + len(have), parsed.excluded, parsed.request, doers_first=True
            )
            if n not in have
        ][:k]
        return [*named, *rest]

    def _raw(self, need: str, request: str = "") -> np.ndarray:
        need = with_room_names(need, self.vocab)
        request = with_room_names(request, self.vocab) if request else ""
        if request and request != need:
            return np.asarray(self.ranker.vocabulary_scores_many([need, request]).mean(axis=0))
        return np.asarray(self.ranker.vocabulary_scores(need))

    def _index(self) -> dict[str, int]:
        if self._names is None:
            self._names = {e.name: i for i, e in enumerate(self.vocab.entries)}
        return self._names

    def _with_places(
        self,
        ranked: list[TargetObject],
        asked: bool,
        parsed: ParsedInstruction,
        patients: set[str] | frozenset[str] = frozenset(),
    ) -> list[TargetObject]:
        """Add where each small (or asked-about) object is kept, right after it, and re-rank.

        ``asked``: the instruction asks where a thing is or is kept ("where are the plates?");
        then its places serve as well as the thing itself (first when the place is what is
        asked for: "where do I keep my shoes?").
        """
        out: dict[str, TargetObject] = {}
        named_things = {m.category for m in parsed.targets}
        for o in ranked:
            key = o.text
            if asked and parsed.place_asked and o.category in named_things:
                # "where do I put my shoes?": the place answers, the shoe itself less so.
                shown = TargetObject(
                    o.category, dict(o.attributes), o.reason, round(0.95 * o.score, 3)
                )
            else:
                shown = o
            if key not in out or out[key].score < shown.score:
                out[key] = shown
            entry = self.vocab.get(o.category)
            if entry is None:
                if asked and o.category in named_things:
                    # A thing the vocabulary does not know, asked where it is kept ("where are
                    # the binoculars?"): the furniture that best serves putting it away.
                    guessed = self._storage_guess(o.category)
                    lead = (1.0 if parsed.place_asked else 0.9) * _GUESSED_PLACE_LEAD
                    self._add_places(out, o, guessed, lead, f"where things like {o.category} go")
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
                lead = _PATIENT_PLACE_LEAD
            elif thing_asked and not parsed.place_asked and entry.kind in _STAYS_PUT_KINDS:
                # "where is the floor lamp which is red?": a lamp stays put and is seen by
                # itself (and the nightstand it stands on is not red). Its places are only a
                # last resort (dev5-0057 stopped at a nightstand).
                lead = _PATIENT_PLACE_LEAD
            elif not thing_asked and any(
                (pe := self.vocab.get(p.category)) is not None
                and not pe.looked_for_in_places
                and p.score >= (_HANDHELD_BEHIND if entry.handheld else 0.9) * o.score
                for p in ranked
            ):
                # An accessory's place (the desk where printer paper is kept) stays behind an
                # instrument that serves the need itself (the printer); a handheld device's
                # place (the nightstand of a phone, to check the email) behind any device that
                # stays put and serves it at all (the computer at 0.65 of the phone).
                lead = _PATIENT_PLACE_LEAD
            why = f"where dirty {o.category} is washed" if dirty else f"where {o.category} is kept"
            self._add_places(out, o, places, lead, why)
        # Stable sort: equal scores keep the order above (the named thing before its places).
        return sorted(out.values(), key=lambda o: -o.score)

    def _add_places(
        self,
        out: dict[str, TargetObject],
        o: TargetObject,
        places: Sequence[str],
        lead: float,
        why: str,
    ) -> None:
        """Put ``places`` in ``out`` after ``o``: ``o.score x lead`` times the place steps."""
        for place, step in zip(places, _PLACE_STEPS, strict=False):
            s = round(o.score * lead * step, 3)
            if place not in out or out[place].score < s:
                out[place] = TargetObject(place, {}, why, s)
            holder = self.vocab.get(place)
            if holder is not None and holder.kind == "container" and holder.kept_in:
                # A container place (the kitchen drawer spoons are in) is itself kept in
                # furniture (the counter): that serves nearly as well, and can be seen.
                outer, s2 = holder.kept_in[0], round(_HOLDER_STEP * s, 3)
                if outer not in out or out[outer].score < s2:
                    out[outer] = TargetObject(outer, {}, f"where {place} is", s2)

    def _storage_guess(self, name: str) -> tuple[str, ...]:
        """Up to three pieces of furniture (or containers, structures) that best serve putting
        away ``name``, a thing the vocabulary does not know, best first."""
        scores = self.ranker.vocabulary_scores(f"put away the {name}")
        entries = self.vocab.entries
        order = np.argsort(-scores, kind="stable")
        out = [
            entries[int(i)].name
            for i in order[:_GUESS_POOL]
            if entries[int(i)].kind in _STORAGE_KINDS and entries[int(i)].name != name
        ]
        return tuple(out[: len(_PLACE_STEPS)])

    def _with_appearance(self, ranked: list[TargetObject]) -> list[TargetObject]:
        """Add the entries each object appears as (``appears_as``), with its attributes, at
        ``_APPEARANCE_STEP`` of its score, and re-rank.

        "the brown bedspread" -> brown comforter, then brown bed (a bed's colour is its
        bedspread's); "the yellow desk chair" -> yellow desk chair, then yellow chair. Such an
        entry already proposed without those attributes (the bed where a comforter is kept) is
        replaced: it would let any bed do. An object without attributes only adds entries not
        proposed yet.
        """
        out = list(ranked)
        for o in ranked:
            entry = self.vocab.get(o.category)
            for name in entry.appears_as if entry is not None else ():
                same = [p for p in out if p.category == name]
                if same and (not o.attributes or any(p.attributes for p in same)):
                    continue
                out = [p for p in out if p.category != name]
                score = round(_APPEARANCE_STEP * o.score, 3)
                out.append(
                    TargetObject(name, dict(o.attributes), f"{o.category} shows as it", score)
                )
        # Stable sort: equal scores keep the order above.
        return sorted(out, key=lambda p: -p.score)

    def _reason(self, name: str, need: str = "", request: str = "") -> str:
        """Why ``name`` serves: its first uses, and the phrase of its own closest to the need
        ("used to take a bath, soak in warm water; closest: have a relaxing soak")."""
        entry = self.vocab.get(name)
        if entry is None:
            return ""
        uses = [u.strip() for u in entry.uses.split(",") if u.strip()][:_REASON_USES]
        reason = f"used to {', '.join(uses)}" if uses else ""
        closest = self.ranker.closest_phrase([need, request], name) if need else None
        if closest and closest not in uses:
            reason = f"{reason}; closest: {closest}" if reason else f"closest: {closest}"
        return reason


# Words that add nothing to a named object: "I want the white toilet", "I need the bathtub
# that's pink" ask for the object, they are no activity.
_FILLER = frozenset(
    [
        "the",
        "a",
        "an",
        "my",
        "our",
        "your",
        "some",
        "any",
        "this",
        "that",
        "these",
        "those",
        "is",
        "are",
        "s",
        "that's",
        "which",
        "who",
        "one",
        "ones",
        "in",
        "of",
        "made",
        "colored",
        "coloured",
        "color",
        "colour",
        "painted",
        "please",
        "just",
    ]
)


def _names_more_than_targets(parsed: ParsedInstruction) -> bool:
    """Whether the need says more than the named objects and their attributes."""
    named = set()
    for m in parsed.targets:
        named.update(parsed.normalized[m.span[0] : m.span[1]].split())
        named.update(m.category.split())
        named.update(str(v) for v in m.attributes.values())
    words = normalize(parsed.need.replace("'", " ")).split()
    attrs = {w for ws in ATTRIBUTE_WORDS.values() for w in ws}
    return any(w not in _FILLER and w not in named and w not in attrs for w in words)
