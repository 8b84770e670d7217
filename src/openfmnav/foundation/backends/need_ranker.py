"""Need ranking: how well household objects serve a need, from embeddings of their uses.

Also :func:`named_objects`, the objects a text names itself.
"""

from __future__ import annotations

import functools
import logging
import math
import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from openfmnav.foundation.backends.embedding_store import encode_stored
from openfmnav.foundation.backends.encoder import TextEncoder
from openfmnav.language.vocabulary import (
    Vocabulary,
    attributes_before,
    normalize,
    parse_label,
    target_from_label,
)
from openfmnav.tuning import tuned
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
QUALITY_LEAD = tuned("need_ranker.quality_lead")

# An ``also_needs`` phrase (a need the thing is one of the best answers for, not always the
# best) counts this much less than its cosine similarity. Each of the 508 entries without
# ``needs`` got ten such phrases on 2026-12-21 (docs/vocabulary.md); at full weight their many
# chances made a small thing or a cupboard rank first for a need the furniture serves as well
# ("warm up last night's curry": a saucepan before the stove, "get under the duvet": the linen
# closet before the bed). Measured on the tuning halves (0, 0.03, 0.06, 0.1): 0.06 kept every
# hit the phrases won and lost the fewest top-1 answers of the dev5 set.
ALSO_NEEDS_DISCOUNT = tuned("need_ranker.also_needs_discount")

# Weight of the words an instruction shares with an object's phrases (LexicalIndex.coverage, in
# [0, 1]) in its need score. The sentence encoder reads a whole sentence at once and can miss
# the one word that decides ("Emma wants to draw a unicorn": a statue, for the unicorn); a
# shared rare word ("draw", "drain", "soak") pulls the things whose phrases say it up, as in
# hybrid sparse and dense retrieval. Measured on the tuning halves (0.05, 0.1, 0.15, 0.2,
# 0.3): from 0.1 on top-1 rose on every set (dev5 140 -> 152 of 245 at 0.15, dev6 92 -> 100 of
# 150) and no hit was lost; 0.15 is the middle of that plateau.
LEXICAL_WEIGHT = tuned("need_ranker.lexical_weight")

# An object's use similarity: its best use phrase and its sentence ("A <name>."), weighed.
PHRASE_WEIGHT = tuned("need_ranker.phrase_weight")
SENTENCE_WEIGHT = tuned("need_ranker.sentence_weight")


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
    phrased differently; an ``also_needs`` phrase's similarity counts ``ALSO_NEEDS_DISCOUNT``
    less, a quality asked for adds ``QUALITY_LEAD`` and the words shared with the object's
    phrases add ``LEXICAL_WEIGHT * LexicalIndex.coverage``. Every use and need phrase
    (``VocabEntry.phrases``) is embedded on its own; the sentence names the rooms and uses only.
    The phrase and sentence matrices are built once per ranker, batch-encoded, and kept on disk
    in ``cache_dir`` (see :mod:`~openfmnav.foundation.backends.embedding_store`) so that a new
    process does not embed the ~11,000 phrases again.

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
        scores = PHRASE_WEIGHT * best + SENTENCE_WEIGHT * (q @ sentences.T)
        for t, text in enumerate(texts):
            scores[t] += QUALITY_LEAD * self.quality_mask(text)
            scores[t] += LEXICAL_WEIGHT * self.lexical.coverage(text)
        return scores

    @functools.cached_property
    def lexical(self) -> LexicalIndex:
        """Word index of the vocabulary's use and need phrases (built on first use)."""
        return LexicalIndex([e.phrases for e in self.vocab.entries])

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
                out[k] = PHRASE_WEIGHT * float(v[0] @ q) + SENTENCE_WEIGHT * float(v[1] @ q)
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


# Words that say nothing about which object serves: function words, pronouns and the verbs
# and nouns of asking ("need", "want", "something", "please"). Hand-written.
_FUNCTION_WORDS_TEXT = """
    the and for you your with this that these those are was were have has had not but all any
    some something somewhere anything need needs want wants get got make put use find where what
    which who how can could would should will just really very into onto from over about out off
    then than there here they them their our ours she her his him its it's i'm i've don't can't
    won't isn't one more much many little bit lot lots thing things stuff please now today
    tonight gonna wanna going like also still again when while after before because
"""
_FUNCTION_WORDS = frozenset(_FUNCTION_WORDS_TEXT.split())


def _stem(word: str) -> str:
    """A crude stem that maps a word's inflections together: no possessive, no -ing, -ed or
    plural ending, no doubled last consonant and no final e ("baking", "baked", "bake": "bak";
    "chopping", "chop": "chop"; "dishes", "dish": "dish"; "pictures": "pictur")."""
    word = word.replace("'s", "").strip("'")
    for ending in ("ing", "ed"):
        if word.endswith(ending) and len(word) - len(ending) >= 3:
            word = word[: -len(ending)]
            if word[-1] == word[-2] and word[-1] in "bdgmnprt":
                word = word[:-1]  # a doubled consonant: "chopping", "stirred"
            break
    else:
        if word.endswith(("ches", "shes", "sses", "xes", "zes")):
            word = word[:-2]
        elif word.endswith("s") and not word.endswith("ss") and len(word) >= 4:
            word = word[:-1]
    if word.endswith("e") and len(word) >= 4:
        word = word[:-1]
    return word


def _content_stems(text: str) -> set[str]:
    return {_stem(w) for w in normalize(text).split() if len(w) >= 3 and w not in _FUNCTION_WORDS}


class LexicalIndex:
    """Which objects' phrases share the content words of a text, weighted by rarity.

    Parameters
    ----------
    phrases : sequence of sequences of str
        Each object's use and need phrases, in vocabulary order.
    """

    def __init__(self, phrases: Sequence[Sequence[str]]) -> None:
        self.size = len(phrases)
        postings: dict[str, list[int]] = {}
        for i, own in enumerate(phrases):
            for stem in set().union(*(_content_stems(p) for p in own)) if own else ():
                postings.setdefault(stem, []).append(i)
        self._postings = {w: np.asarray(ix, dtype=np.int64) for w, ix in postings.items()}
        # Inverse document frequency: a word of one object's phrases weighs log(N), a word of
        # every object's nothing.
        self._idf = {w: math.log(self.size / len(ix)) for w, ix in postings.items()}

    def coverage(self, text: str) -> np.ndarray:
        """(objects,) float in [0, 1]: the idf-weighted share of the known content words of
        ``text`` that each object's phrases contain (0 everywhere for none)."""
        out = np.zeros(self.size)
        words = [w for w in _content_stems(text) if w in self._idf]
        total = sum(self._idf[w] for w in words)
        if total <= 0.0:
            return out
        for w in words:
            out[self._postings[w]] += self._idf[w]
        return out / total
