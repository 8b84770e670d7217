"""Need ranking: how well household objects serve a need, from embeddings of their uses.

Also :func:`named_objects`, the objects a text names itself.
"""

from __future__ import annotations

import logging
import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from openfmnav.foundation.backends.embedding_store import encode_stored
from openfmnav.foundation.backends.encoder import TextEncoder
from openfmnav.foundation.vocabulary import (
    Vocabulary,
    attributes_before,
    normalize,
    parse_label,
    target_from_label,
)
from openfmnav.types import NAMED_REASON, TargetObject

log = logging.getLogger(__name__)

_OPEN_SET = re.compile(
    r"\b(?:find|locate|look for|search for|go to|navigate to|take me to|bring me to|"
    r"where is|where's|show me)\s+(?:the|a|an|my|some|any)?\s*([a-z][a-z ]{0,40}?)"
    r"(?=\s+(?:in|on|at|near|next|by|from|with|that|which|please)\b|[.,!?;]|$)"
)


# A need that asks for a quality by one of its words ("somewhere soft to sit", "the comfiest
# spot") ranks the objects that have it (``VocabEntry.qualities``) as if their similarity were
# this much higher: about the gap between a use that fits and one that nearly does.
QUALITY_LEAD = 0.08

# An ``also_needs`` phrase (a need the thing is one of the best answers for, not always the
# best) counts this much less than its cosine similarity. Each of the 508 entries without
# ``needs`` got ten such phrases on 2026-12-21 (docs/vocabulary.md); at full weight their many
# chances made a small thing or a cupboard rank first for a need the furniture serves as well
# ("warm up last night's curry": a saucepan before the stove, "get under the duvet": the linen
# closet before the bed). Measured on the tuning halves (0, 0.03, 0.06, 0.1): 0.06 kept every
# hit the phrases won and lost the fewest top-1 answers of the dev5 set.
ALSO_NEEDS_DISCOUNT = 0.06


def _use_phrases(vocab: Vocabulary) -> tuple[list[str], np.ndarray, np.ndarray]:
    """(phrases, owner, offset): every entry's use and need phrases, the entry index of each,
    and what is added to its similarity (``-ALSO_NEEDS_DISCOUNT`` for a phrase that is only in
    ``also_needs``, else 0).

    An entry's name is no use phrase ("use the NAME" only for an entry without phrases): a need
    that shares a word with a name ("do my online banking": power bank) would otherwise rank
    the thing by its name, not by what it does. Measured on
    the dev set's tune half (top-1 124 -> 125 of 139, hit unchanged) and dev4 (no loss).
    """
    phrases: list[str] = []
    owner: list[int] = []
    offset: list[float] = []
    for i, e in enumerate(vocab.entries):
        full = {u.strip().lower() for u in f"{e.uses},{e.needs}".split(",")}
        # No "use the NAME" phrase for an entry that has phrases: a word of the instruction
        # that is part of a name ("online banking" -> power bank) won by name alone.
        for use in e.phrases or (f"use the {e.name}",):
            phrases.append(use)
            owner.append(i)
            offset.append(0.0 if use.lower() in full else -ALSO_NEEDS_DISCOUNT)
    return phrases, np.asarray(owner, dtype=np.int64), np.asarray(offset, dtype=np.float32)


class NeedRanker:
    """Scores how well household objects serve a need, from embeddings of their uses.

    The score of an object is ``0.7 * best use-phrase similarity + 0.3 * similarity to its full
    sentence``: sharp on a use that is spelt out ("wash your hands") and still sensible on a need
    phrased differently. Every use and need phrase (``VocabEntry.phrases``) is embedded on its
    own; the sentence names the rooms and uses only. The phrase and sentence matrices are built
    once per ranker, batch-encoded, and kept on disk in ``cache_dir`` (see
    :mod:`~openfmnav.foundation.backends.embedding_store`) so that a new process does not embed
    the ~6,000 phrases again.

    Parameters
    ----------
    encoder : TextEncoder
        Sentence encoder.
    vocabulary : Vocabulary
        Household vocabulary.
    cache_dir : Path, optional
        Folder of the on-disk embedding store; None (default): no disk caching.
    """

    def __init__(
        self, encoder: TextEncoder, vocabulary: Vocabulary, cache_dir: Path | None = None
    ) -> None:
        self.encoder = encoder
        self.vocab = vocabulary
        self.cache_dir = cache_dir
        self._phrases, self._owner, self._offset = _use_phrases(vocabulary)
        # _use_phrases lists each entry's phrases together, in vocabulary order, at least one
        # per entry: the start of each entry's run, for np.maximum.reduceat.
        self._starts = np.flatnonzero(np.r_[True, self._owner[1:] != self._owner[:-1]])
        if len(self._starts) != len(vocabulary.entries):  # pragma: no cover - invariant
            raise ValueError("every vocabulary entry needs at least one use phrase")
        self._matrices: tuple[np.ndarray, np.ndarray] | None = None
        self._index = {e.name: i for i, e in enumerate(vocabulary.entries)}
        # A 0/1 mask over the entries per quality the vocabulary defines.
        self._qualities = {
            q: np.asarray([float(q in e.qualities) for e in vocabulary.entries])
            for q in vocabulary.qualities
        }

    def _vectors(self) -> tuple[np.ndarray, np.ndarray]:
        if self._matrices is None:
            sentences = [e.sentence for e in self.vocab.entries]
            vecs = encode_stored(
                self.encoder, [*self._phrases, *sentences], self.cache_dir, "vocabulary-uses"
            )
            n = len(self._phrases)
            self._matrices = (vecs[:n], vecs[n:])
        return self._matrices

    def vocabulary_scores(self, text: str) -> np.ndarray:
        """(len(vocabulary),) float, one score per vocabulary entry, in vocabulary order."""
        return self.vocabulary_scores_many([text])[0]

    def vocabulary_scores_many(self, texts: Sequence[str]) -> np.ndarray:
        """(len(texts), len(vocabulary)) float: :meth:`vocabulary_scores` for many texts."""
        phrases, sentences = self._vectors()
        q = self.encoder.encode(list(texts))  # (T, D)
        p = q @ phrases.T + self._offset  # (T, phrases)
        best = np.maximum.reduceat(p, self._starts, axis=1).astype(np.float64)  # (T, entries)
        scores = 0.7 * best + 0.3 * (q @ sentences.T)
        for t, text in enumerate(texts):
            scores[t] += QUALITY_LEAD * self.quality_mask(text)
        return scores

    def quality_mask(self, text: str) -> np.ndarray:
        """(len(vocabulary),) float: 1 for an entry with a quality ``text`` asks for, else 0."""
        out = np.zeros(len(self.vocab.entries))
        for quality, _start, _end in self.vocab.quality_cues(normalize(text)):
            out = np.maximum(out, self._qualities[quality])
        return out

    def closest_phrase(self, texts: Sequence[str], name: str) -> str | None:
        """The use or need phrase of the vocabulary entry ``name`` closest to any of ``texts``
        (a need and its request); None for a name the vocabulary does not list."""
        index = self._index.get(name)
        texts = [t for t in texts if t]
        if index is None or not texts:
            return None
        a = int(self._starts[index])
        b = int(self._starts[index + 1]) if index + 1 < len(self._starts) else len(self._phrases)
        phrases, _ = self._vectors()
        sims = (self.encoder.encode(list(texts)) @ phrases[a:b].T).max(axis=0) + self._offset[a:b]
        return self._phrases[a + int(np.argmax(sims))]

    def candidate_scores(self, text: str, names: Sequence[str]) -> np.ndarray:
        """Scores of arbitrary object ``names`` (known or not) for the need ``text``."""
        all_scores = self.vocabulary_scores(text)
        q = self.encoder.encode([text])[0]
        out = np.empty(len(names))
        for k, name in enumerate(names):
            canon = self.vocab.canonical(name)
            if canon in self._index:
                out[k] = all_scores[self._index[canon]]
            else:
                v = self.encoder.encode([f"use the {canon}", f"A {canon}."])
                out[k] = 0.7 * float(v[0] @ q) + 0.3 * float(v[1] @ q)
        return out


def named_objects(text: str, vocabulary: Vocabulary) -> list[TargetObject]:
    """Objects the instruction names itself, with their attribute words (``red chair``)."""
    norm = normalize(text)
    out: dict[tuple[str, tuple[tuple[str, str], ...]], TargetObject] = {}
    for start, _end, name in vocabulary.mentions(norm):
        attrs = attributes_before(norm, start)
        key = (name, tuple(sorted(attrs.items())))
        out.setdefault(key, TargetObject(name, attrs, NAMED_REASON))
    if not out:
        m = _OPEN_SET.search(norm)
        if m and m.group(1).strip():
            label = parse_label(m.group(1).strip(), vocabulary)
            out[(label.category, ())] = target_from_label(label, NAMED_REASON)
    return list(out.values())
