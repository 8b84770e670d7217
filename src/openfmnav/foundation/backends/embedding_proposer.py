"""ProposeLLM offline (:class:`EmbeddingProposer`): named objects kept as asked, needs mapped to
household objects by the :class:`~openfmnav.foundation.backends.need_ranker.NeedRanker`.

The proposer reads the instruction and decides what is named, what is acted on and what serves
the need (this module); the ranking of vocabulary objects for a need is in
:mod:`~openfmnav.foundation.backends.proposal_ranking`, the places things are kept and the
entries they show as in :mod:`~openfmnav.foundation.backends.proposal_places`.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from openfmnav.config import EmbeddingProposeConfig
from openfmnav.foundation.acceptance import AcceptanceModel, load_model
from openfmnav.foundation.acceptance import candidate_features as _features
from openfmnav.foundation.backends import proposal_places, proposal_ranking
from openfmnav.foundation.backends.encoder import TextEncoder, shared_encoder
from openfmnav.foundation.backends.need_ranker import NeedRanker
from openfmnav.foundation.backends.proposal_ranking import (
    INSTRUMENT_KINDS,
    INSTRUMENT_MARGIN,
    MIN_PROPOSAL_SCORE,
)
from openfmnav.foundation.roles import Proposal, Usage
from openfmnav.language.instruction import ParsedInstruction, parse_instruction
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
from openfmnav.tuning import tuned
from openfmnav.types import NAMED_REASON, TargetObject

log = logging.getLogger(__name__)

# The least similarity of a need-ranked proposal (kept under this name for embedding.py).
_MIN_PROPOSAL_SCORE = MIN_PROPOSAL_SCORE
# Activities that name an object (EmbeddingProposer._activity): kinds of things acted on, and
# of instruments/places that perform the activity (INSTRUMENT_KINDS, INSTRUMENT_MARGIN in
# proposal_ranking).
_PATIENT_KINDS = CARRIED_KINDS
# Things handled rather than mapped: they never lead an activity over a named object, and their
# places stay behind a proposal that can be mapped itself.
_HANDLED_KINDS = HANDLED_KINDS
# A named thing read as the patient of the activity ("warm up my leftovers") scores this, below
# the agent's proposal_commit_fraction 0.6: it is what is acted on, not what serves the need,
# and is only gone to once nothing else is left to explore.
# Kept below agent.proposal_commit_fraction (checked at load): the config class holds it.
_PATIENT_SCORE = EmbeddingProposeConfig.DEFERRED_SCORES["patient_score"]
# In a situation frame a named thing that the plain need's own ranking scores at least this
# (the best at 1) serves the need and is not read as a patient ("this yoghurt has gone off, bin
# it": the bin).
_SERVES_TOO = tuned("embedding_proposer.serves_too")


class EmbeddingProposer:
    """ProposeLLM offline: named objects kept as asked, needs mapped to household objects.

    Parameters
    ----------
    config : EmbeddingProposeConfig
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
    acceptance : AcceptanceModel, str or None
        The model that turns the candidates' features into P(accept): ``"packaged"``
        (``tuning/acceptance.json``), a model file's path or a model. None (default for now)
        keeps the internal scores: with the model on, the places of a small thing fall below
        the agent's commit fraction (docs/calibration.md, "Not on by default").
    """

    def __init__(
        self,
        config: EmbeddingProposeConfig | None = None,
        usage: Usage | None = None,
        *,
        encoder: TextEncoder | None = None,
        vocabulary: Vocabulary | None = None,
        max_instruction_chars: int = 2000,
        cache_dir: Path | None = None,
        acceptance: AcceptanceModel | None | str = None,
    ) -> None:
        self.config = config or EmbeddingProposeConfig()
        self.usage = usage if usage is not None else Usage()
        self.vocab = vocabulary or load_vocabulary()
        self._encoder = encoder
        self._ranker: NeedRanker | None = None
        self._names: dict[str, int] | None = None
        self._doer_mask: np.ndarray | None = None
        self._raw_memo: dict[tuple[str, str], np.ndarray] = {}
        self.max_instruction_chars = max_instruction_chars
        self.cache_dir = cache_dir
        # Read once here (a few numbers): a missing or bad file fails when the proposer is built.
        self.acceptance: AcceptanceModel | None = (
            load_model(None if acceptance == "packaged" else acceptance)
            if isinstance(acceptance, str)
            else acceptance
        )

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
        return proposal_ranking.rank_in_band(
            scores, self.vocab.entries, self.config.top_k, self.config.proposal_margin
        )

    def propose(self, instruction: str) -> Proposal:
        """Ranked objects that satisfy ``instruction``; see the class docstring.

        Each object's ``score`` is the acceptance model's P(a person accepts it)
        (:mod:`openfmnav.foundation.acceptance`), the objects sorted by it (ties keep the
        internal order) when the proposer has a model; without one the internal scores.

        Raises
        ------
        ValueError
            If the instruction is empty or only whitespace.
        """
        text = clean_instruction(instruction, self.max_instruction_chars)
        self.usage.calls += 1
        parsed = parse_instruction(text, self.vocab)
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
        pool, patients = self._candidates(text, parsed)
        if self.acceptance is not None and pool:
            x = self.candidate_features(text, parsed, pool, patients)
            p = self.acceptance.probabilities(x)
            order = sorted(range(len(pool)), key=lambda i: -p[i])  # stable: ties keep order
            pool = [replace(pool[i], score=round(float(p[i]), 3)) for i in order]
        cap = max(self.config.top_k, len(parsed.targets))
        objects = tuple(pool[:cap])
        thought = self._thought(text, parsed, objects)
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

    def candidates(
        self, instruction: str
    ) -> tuple[ParsedInstruction, list[TargetObject], set[str]]:
        """(parsed, candidates, patients): the objects the proposer considers for
        ``instruction`` with their internal scores, in its internal order, before the
        acceptance model and the ``top_k`` cut (what ``fit_acceptance`` is fitted on)."""
        text = clean_instruction(instruction, self.max_instruction_chars)
        parsed = parse_instruction(text, self.vocab)
        pool, patients = self._candidates(text, parsed)
        return parsed, pool, patients

    def candidate_features(
        self,
        text: str,
        parsed: ParsedInstruction,
        pool: Sequence[TargetObject],
        patients: set[str] | frozenset[str] = frozenset(),
    ) -> np.ndarray:
        """(len(pool), len(acceptance.FEATURES)) features of the candidates of ``text``.

        The need similarity and lexical coverage are those of the need (and request) the parser
        read, or of the whole text when it read none ("find the red chair")."""
        need = parsed.need or normalize(text)
        raw = self._raw(need, parsed.request)
        cover = self.ranker.lexical.coverage(with_room_names(need, self.vocab))
        index = self._index()
        known = [index.get(self.vocab.canonical(o.category)) for o in pool]
        unknown = [o.category for o, i in zip(pool, known, strict=True) if i is None]
        guessed = iter(self.ranker.candidate_scores(need, unknown) if unknown else ())
        sims = [float(raw[i]) if i is not None else float(next(guessed)) for i in known]
        lexical = [float(cover[i]) if i is not None else 0.0 for i in known]
        return _features(pool, parsed, self.vocab, sims, lexical, patients)

    def _candidates(
        self, text: str, parsed: ParsedInstruction
    ) -> tuple[list[TargetObject], set[str]]:
        """The internal ranking of ``text`` (excluded objects left out) and its patients."""
        k = self.config.top_k
        ranked: list[TargetObject] = []
        patients: set[str] = set()
        if parsed.targets:
            for m in parsed.targets:
                reason = NAMED_REASON
                if m.negated:
                    reason += "; not " + " ".join(m.negated.values())
                ranked.append(TargetObject(m.category, dict(m.attributes), reason, 1.0))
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
        else:
            need = parsed.need or normalize(text)
            for name, s, _raw in self._need_ranking(
                need, k, parsed.excluded, parsed.request, doers_first=True
            ):
                ranked.append(TargetObject(name, {}, self._reason(name, need, parsed.request), s))
            ranked = self._with_places(ranked, False, parsed)
        ruled_out = set(parsed.excluded)
        return [o for o in ranked if o.category not in ruled_out], patients

    def _thought(
        self, text: str, parsed: ParsedInstruction, objects: Sequence[TargetObject]
    ) -> str:
        """The chain of thought of a proposal of ``objects`` (before the rooms)."""
        if parsed.targets:
            listed = ", ".join(o.text for o in objects)
            if parsed.problem:
                thought = f"The instruction states a problem ({parsed.need!r}): {listed}."
            else:
                thought = f"The instruction names what to find: {listed}."
        else:
            need = parsed.need or normalize(text)
            listed = "; ".join(f"{o.category}: {o.reason}" for o in objects)
            thought = f"No object is named, so find what serves the need {need!r}. {listed}."
        if parsed.excluded:
            thought += f" Ruled out: {', '.join(parsed.excluded)}."
        return thought

    def rank_scored(self, need: str, k: int) -> list[tuple[str, float]]:
        """The ``k`` vocabulary objects that best serve ``need``, each with a score in [0, 1].

        The best object scores 1; another scores ``1 - (best - s) / SCORE_SPREAD`` (clipped),
        so an object within the proposal margin of the best keeps most of the score.
        """
        scores = self.ranker.vocabulary_scores(need)
        return proposal_ranking.rank_scored(scores, self.vocab.entries, k)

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
        objects in ``excluded`` left out; see :func:`proposal_ranking.need_ranking`.

        With ``request`` (the clauses of a multi-clause need that ask for something), the raw
        similarity is the mean of the need's and the request's: every clause counts, the
        request most ("it's late, I want to sleep" is about sleeping, not the time)."""
        doers = self._doer() if doers_first else None
        raw = self._raw(need, request)
        return proposal_ranking.need_ranking(raw, self.vocab.entries, need, k, excluded, doers)

    def _doer(self) -> np.ndarray:
        """(len(vocabulary),) float: 1 for an appliance, fixture or furniture, else 0."""
        if self._doer_mask is None:
            self._doer_mask = proposal_ranking.doer_mask(self.vocab.entries)
        return self._doer_mask

    def _activity(
        self, named: list[TargetObject], parsed: ParsedInstruction, k: int
    ) -> tuple[list[TargetObject], set[str]]:
        """Rank an activity that names objects ("I want to toast some bread").

        A named object is the *patient* of the activity (what is acted on) when it is a thing
        handled (kind small, textile or device) and another object serves the need better
        (higher use similarity), or is an appliance, fixture or furniture within
        ``INSTRUMENT_MARGIN`` of it and of the best object not named: "charge my phone" ->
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
                        raw >= max(r, top) - INSTRUMENT_MARGIN
                        and getattr(self.vocab.get(name), "kind", "") in INSTRUMENT_KINDS
                    )
                ]
            elif parsed.mentioned_only:
                # A thing that stays put and is only mentioned ("lounging in front of the
                # telly"): acted on only where something not handled serves the need clearly
                # better (by the instrument margin).
                better = [
                    (name, s)
                    for name, s, raw in ranking
                    if raw > r + INSTRUMENT_MARGIN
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
        """(len(vocabulary),) use similarities to ``need`` (and ``request``), the last few
        kept: one proposal asks for the same need's scores several times (the ranking, the
        activity, the acceptance features), and each costs a pass over ~11,000 phrases."""
        key = (need, request)
        if key in self._raw_memo:
            return self._raw_memo[key]
        need = with_room_names(need, self.vocab)
        request = with_room_names(request, self.vocab) if request else ""
        if request and request != need:
            out = np.asarray(self.ranker.vocabulary_scores_many([need, request]).mean(axis=0))
        else:
            out = np.asarray(self.ranker.vocabulary_scores(need))
        if len(self._raw_memo) >= 8:
            self._raw_memo.pop(next(iter(self._raw_memo)))
        self._raw_memo[key] = out
        return out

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
        """Add where each small (or asked-about) object is kept, right after it, and re-rank
        (see :func:`proposal_places.with_places`)."""
        return proposal_places.with_places(
            ranked, asked, parsed, self.vocab, self._storage_guess, patients
        )

    def _storage_guess(self, name: str) -> tuple[str, ...]:
        """Up to three pieces of furniture (or containers, structures) that best serve putting
        away ``name``, a thing the vocabulary does not know, best first."""
        scores = self.ranker.vocabulary_scores(f"put away the {name}")
        return proposal_places.storage_guess(scores, self.vocab.entries, name)

    def _with_appearance(self, ranked: list[TargetObject]) -> list[TargetObject]:
        """Add the entries each object appears as (see :func:`proposal_places.with_appearance`)."""
        return proposal_places.with_appearance(ranked, self.vocab)

    def _reason(self, name: str, need: str = "", request: str = "") -> str:
        """Why ``name`` serves: its first uses, and the phrase of its own closest to the need
        ("used to take a bath, soak in warm water; closest: have a relaxing soak")."""
        entry = self.vocab.get(name)
        if entry is None:
            return ""
        closest = self.ranker.closest_phrase([need, request], name) if need else None
        return proposal_ranking.use_reason(entry, closest)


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
