"""Pass 1 of reading an instruction: the surface text.

Sentences, whether it is a question or a command, how much of it is English the offline models
can read (the confidence), typo repair and idioms, and colour words made plain ("dark green" ->
"green"). Everything later indexes :attr:`Surface.norm`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from openfmnav.language.attribute_phrases import _ATTR_RE
from openfmnav.language.constraint_phrases import drop_address
from openfmnav.language.lexicon import _correct_typos, literal, readability
from openfmnav.language.vocabulary import Vocabulary, normalize
from openfmnav.tuning import tuned

# Readability (share of English words) from which the text is read as English.
READABLE_CONFIDENCE = tuned("surface.readable_confidence")

_IMPERATIVE = re.compile(
    r"^(?:please\s+|can you\s+|could you\s+|would you\s+|robot\s+)*(?:find|locate|look|search|"
    r"go|navigate|head|walk|take|bring|show|get|fetch|lead|guide|move|drive|help)\b"
)


_QUESTION_START = re.compile(
    r"^(?:where|what|which|who|how|is|are|can|could|would|do|does|will|should)\b"
)


@dataclass(frozen=True)
class Surface:
    """What pass 1 read.

    Attributes
    ----------
    raw : str
        The text, stripped, typographic apostrophes made plain.
    pieces : tuple of str
        Its sentences (split at ``.!?;`` and line breaks), empty ones dropped.
    norm : str
        The sentences normalised and joined by spaces, typos repaired and idioms read (when
        the text is readable), colour words made plain; every span of later passes indexes it.
    question, imperative : bool
        A question mark or a question word starts a sentence; a command verb does.
    confidence : float
        Share of readable English words, in [0, 1] (:func:`~.lexicon.readability`).
    typos : tuple of (str, str)
        (word, correction) pairs applied.
    """

    raw: str
    pieces: tuple[str, ...]
    norm: str
    question: bool
    imperative: bool
    confidence: float
    typos: tuple[tuple[str, str], ...]

    @property
    def sentences(self) -> int:
        """Number of sentences, at least 1."""
        return max(1, len(self.pieces))

    @property
    def readable(self) -> bool:
        """Mostly English: typo repair, idioms and situation frames apply."""
        return self.confidence >= READABLE_CONFIDENCE


def read_surface(text: str, vocabulary: Vocabulary, lex: frozenset[str]) -> Surface:
    """Pass 1: ``text`` as a :class:`Surface`."""
    raw = str(text).strip().replace("’", "'")
    pieces = [s for s in re.split(r"[.!?;]+|\n", raw) if normalize(s)]
    question = "?" in raw or any(_QUESTION_START.match(normalize(p)) for p in pieces)
    imperative = any(_IMPERATIVE.match(normalize(p)) for p in pieces)
    # Sentences are read as one text (spans index it); the need keeps them apart.
    confidence = readability(raw, vocabulary, lex)
    # "take me to the shelf, honey": a term of address is no thing (commas are gone after
    # normalize, so it is dropped from each sentence first).
    norm = " ".join(normalize(drop_address(p, vocabulary)) for p in pieces)
    typos: tuple[tuple[str, str], ...] = ()
    if confidence >= READABLE_CONFIDENCE:
        # Text mostly in other words ("je cherche une chaise") is not "corrected" into English.
        fixed, typos = _correct_typos(norm, vocabulary, lex)
        # A word is no typo of a household word with two or more letters cut off its end
        # ("agen" is "again", not "agenda"; "scoot" is no "scooter"): keep it as written.
        cut = frozenset(w for w, fix in typos if fix.startswith(w) and len(fix) - len(w) >= 2)
        if cut:
            fixed, typos = _correct_typos(norm, vocabulary, lex | cut)
        norm = fixed
        # "nature calls" -> "i need the toilet": idioms are read by their meaning.
        norm = literal(norm)
    # "dark green" -> "green"; "red colored chair" -> "red chair"; "blue and big bed" -> "blue
    # big bed".
    norm = re.sub(rf"\b(?:dark|light|bright|pale|deep)\s+({_ATTR_RE})\b", r"\1", norm)
    norm = re.sub(rf"\b({_ATTR_RE}) colou?red\b", r"\1", norm)
    norm = re.sub(rf"\b({_ATTR_RE}),? and ({_ATTR_RE})\b", r"\1 \2", norm)
    return Surface(raw, tuple(pieces), norm, question, imperative, confidence, typos)
