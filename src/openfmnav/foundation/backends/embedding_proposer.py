"""ProposeLLM offline (:class:`EmbeddingProposer`): named objects kept as asked, needs mapped to
household objects by the :class:`~openfmnav.foundation.backends.need_ranker.NeedRanker`.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from openfmnav.config import RoleConfig
from openfmnav.foundation.backends.encoder import TextEncoder, shared_encoder
from openfmnav.foundation.backends.need_ranker import NeedRanker
from openfmnav.foundation.instruction import ParsedInstruction, parse_instruction
from openfmnav.foundation.roles import Proposal, Usage
from openfmnav.foundation.text import clean_instruction
from openfmnav.foundation.vocabulary import (
    Vocabulary,
    load_vocabulary,
    normalize,
)
from openfmnav.types import TargetObject

log = logging.getLogger(__name__)

# A need is served by an object whose use-phrase similarity is at least this (else top-1 only).
_MIN_PROPOSAL_SCORE = 0.35
# Similarity gap to the best need match over which a proposal's score falls from 1 to 0.
_SCORE_SPREAD = 0.2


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
                reason = "named in the instruction"
                if m.negated:
                    reason += "; not " + " ".join(m.negated.values())
                ranked.append(TargetObject(m.category, dict(m.attributes), reason, 1.0))
            if parsed.need:
                # An activity that names an object ("I want to read a book"): the object first,
                # then what else serves the activity ("bookshelf"). A problem with a named thing
                # ("the toilet is clogged"): what fixes it first (plunger), then the thing.
                have = {o.category for o in ranked}
                lead = 1.0 if parsed.problem else 0.8
                extra = [
                    TargetObject(name, {}, self._reason(name), lead * s)
                    for name, s in self.rank_scored(parsed.need, k)
                    if name not in have
                ]
                ranked = [*extra, *ranked] if parsed.problem else [*ranked, *extra]
            ranked = self._with_places(ranked, parsed.where_kept or parsed.plural, parsed)
            listed = ", ".join(o.text for o in ranked)
            if parsed.problem:
                thought = f"The instruction states a problem ({parsed.need!r}): {listed}."
            else:
                thought = f"The instruction names what to find: {listed}."
        else:
            need = parsed.need or normalize(text)
            for name, s in self.rank_scored(need, k):
                ranked.append(TargetObject(name, {}, self._reason(name), s))
            ranked = self._with_places(ranked, False, parsed)
            listed = "; ".join(f"{o.category}: {o.reason}" for o in ranked)
            thought = f"No object is named, so find what serves the need {need!r}. {listed}."
        cap = max(k, len(parsed.targets))
        objects = tuple(ranked[:cap])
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

    def _with_places(
        self, ranked: list[TargetObject], asked: bool, parsed: ParsedInstruction
    ) -> list[TargetObject]:
        """Add where each small (or asked-about) object is kept, right after it, and re-rank.

        ``asked``: the instruction asks where a thing is or is kept ("where are the plates?");
        then its places serve as well as the thing itself (first when the place is what is
        asked for: "where do I keep my shoes?").
        """
        out: dict[str, TargetObject] = {}
        for o in ranked:
            key = o.text
            if key not in out or out[key].score < o.score:
                out[key] = o
            entry = self.vocab.get(o.category)
            if entry is None or not entry.kept_in:
                continue
            if not (asked or entry.kind == "small"):
                continue
            lead = 1.0 if parsed.place_asked else 0.9 if asked else 0.8
            for j, place in enumerate(entry.kept_in[:3]):
                s = round(o.score * lead * (1.0 - 0.1 * j), 3)
                if place not in out or out[place].score < s:
                    out[place] = TargetObject(place, {}, f"where {o.category} is kept", s)
        # Stable sort: equal scores keep the order above (the named thing before its places).
        return sorted(out.values(), key=lambda o: -o.score)

    def _reason(self, name: str) -> str:
        entry = self.vocab.get(name)
        return f"used to {entry.uses}" if entry and entry.uses else ""
