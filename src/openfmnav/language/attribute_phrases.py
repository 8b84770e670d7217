"""Attribute phrases of an instruction: colour, material and size words before or after a noun,
negated ones ("not the red one") and attributes with no noun ("the one that is big").

Used by :func:`openfmnav.language.instruction.parse_instruction`.
"""

from __future__ import annotations

import re

from openfmnav.language.vocabulary import _CANONICAL_ATTRIBUTE, ATTRIBUTE_WORDS

_ATTR_KIND = {w: kind for kind, words in ATTRIBUTE_WORDS.items() for w in words}
_ATTR_CANON = _CANONICAL_ATTRIBUTE
# Post-nominal material phrases: "made of wood" -> wooden.
_MATERIAL_NOUN = {
    "wood": "wooden",
    "metal": "metal",
    "steel": "metal",
    "iron": "metal",
    "leather": "leather",
    "glass": "glass",
    "plastic": "plastic",
    "marble": "marble",
    "fabric": "fabric",
    "cloth": "fabric",
}
_ATTR_RE = "|".join(sorted(_ATTR_KIND, key=len, reverse=True))
_FILLER_ATTR = r"(?:colou?r(?:ed)?|one|ones|painted|looking)"
_NEGATION = re.compile(
    r"\b(?:not|isn't|isnt|aren't|arent|(?<!oh )(?<!uh )no|never|except|but not|other than|"
    r"rather than|instead of)"
    r"\s+(?:the\s+|a\s+|an\s+|that\s+|one\s+|is\s+|are\s+)*(" + _ATTR_RE + r")\b(?:\s+one)?"
)
# Words that only place the thing ("the chair over there that's red") or hedge the colour ("the
# sofa that's kind of green"): read past them.
_PLACE_FILLER = r"(?:(?:over\s+|right\s+|just\s+)?(?:there|here)\s+)?"
_HEDGE = r"(?:(?:kind of|sort of|kinda|sorta|a bit|a little|slightly|quite|mostly|very|really)\s+)?"
_POST_ATTR = re.compile(
    r"^\s*"
    + _PLACE_FILLER
    + r"(?:that|which|who|,)?\s*(?:is|are|'s|s|was|looks|appears)?\s*"
    + _HEDGE
    + r"(?:in|painted|colou?red|of|with)?\s*(?:the\s+|a\s+)?(?:colou?r\s+)?("
    + _ATTR_RE
    + r")\b(?:\s+"
    + _FILLER_ATTR
    + r")?"
)
_POST_AND = re.compile(r"^\s*(?:and|,)?\s*(" + _ATTR_RE + r")\b")
_MADE_OF = re.compile(r"^\s*(?:that\s+is\s+|which\s+is\s+)?made\s+(?:of|from|out of)\s+(\w+)")
# "the red one", "the one that is big", "one in blue": attributes with no noun.
_ORPHAN = re.compile(
    r"\b(?:the|a)\s+(?:("
    + _ATTR_RE
    + r")\s+ones?|ones?\s+(?:that|which)\s+(?:is|are|'s)\s+(?:"
    + r"in\s+)?("
    + _ATTR_RE
    + r")|ones?\s+in\s+("
    + _ATTR_RE
    + r"))\b"
)


def _attr(word: str) -> tuple[str, str]:
    return _ATTR_KIND[word], _ATTR_CANON.get(word, word)


def _post_attributes(after: str) -> dict[str, str]:
    """Attributes written after a noun: "that is blue", "in red", "made of wood", "and big"."""
    out: dict[str, str] = {}
    rest = after
    m = _MADE_OF.match(rest)
    if m and m.group(1) in _MATERIAL_NOUN:
        out["material"] = _MATERIAL_NOUN[m.group(1)]
        rest = rest[m.end() :]
    m = _POST_ATTR.match(rest)
    # "in" followed by a room or object is a relation, not an attribute; only attribute words
    # are accepted here, so "the chair in the kitchen" matches nothing.
    while m:
        kind, value = _attr(m.group(1))
        out.setdefault(kind, value)
        rest = rest[m.end() :]
        m = _POST_AND.match(rest)
    return out
