"""Phrases that constrain which object is meant: negated attributes, relation words and what a
relation phrase's object is, and terms of address that are also a thing's name.

Used by :mod:`~.mentions` (pass 2) and :mod:`~.surface` (pass 1) of
:func:`openfmnav.language.instruction.parse_instruction`:

* :func:`negated_attributes`: every attribute word a negation rules out, also when several are
  coordinated ("not green or orange", "isn't orange or that loud yellow", "neither red nor
  blue"), after "any ... but" ("any bed but the pink one", "anything but the red one") and after
  "one of" ("it isn't one of the brown ones");
* :func:`read_relation`: the relation word right before a thing ("the lamp next to the sofa"),
  including "over" and "facing" (only right after another thing: "the painting over the
  fireplace", never "hand over the remote" or "mud all over the desk") and the part phrases
  "at the end / foot / head / bottom / top / back / side of"; and what the phrase's object is:
  an anchor, the place to go ("go and stand by the fridge", "look at the basin": a destination,
  the thing itself is the target) or the landmark of an unnamed place ("a spot beside the bed");
* :func:`drop_address`: a term of address that the vocabulary also names ("take me there,
  honey"), set off by a comma or a greeting, is no thing asked for.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from openfmnav.language.attribute_phrases import _ATTR_KIND, _ATTR_RE, _NEGATION
from openfmnav.language.vocabulary import Vocabulary

# Where a thing sits relative to a part of another ("the bench at the end of the bed").
PART_RELATIONS = tuple(
    f"at the {part} of"
    for part in ("bottom", "front", "back", "foot", "head", "side", "end", "top")
)
# Relation words that are also verb particles or participles ("hand over the remote", "mud all
# over the desk", "facing facts"): a relation only right after the thing they place.
ADJACENT_RELATIONS = ("facing", "over")
# Words that may stand between a thing and such a relation word ("the mirror hanging over the
# sink", "the chair that's facing the tv").
_ADJACENT_LINK = re.compile(
    r"^\s*(?:(?:that|which)\s+(?:is|are|'s)\s+|(?:that's|is|are|hanging|hung|mounted|sitting|"
    r"standing|right|just|directly|up)\s+){0,2}$"
)
# A position verb before the relation word: the thing after it is where to go ("go and stand by
# the fridge", "wait by the front door"), not the landmark of another thing.
_POSITION_VERB = re.compile(
    r"\b(?:stand|standing|wait|waiting|stay|staying|park|parked)\s+(?:over\s+|right\s+|just\s+)?$"
)
# "look at the basin": what one looks at is the thing to go to, not another thing's landmark.
_LOOK_AT = re.compile(r"\b(?:look|looks|looking|looked|glance|peek|peep|stare)\s+$")
# A place word before the relation word: the place is what is sought and the thing after it its
# landmark ("find a spot beside the bed", "somewhere near the window").
_PLACE_HEAD = re.compile(
    r"\b(?:spot|place|space|area|corner|somewhere|anywhere|someplace)\s+(?:right\s+|just\s+)?$"
)

_DET = r"(?:the|a|an|that|this|those|these|my|your|our|some|em|them)"
# More attribute words coordinated with a negated one: "not green or orange", "isn't orange or
# that loud yellow" (one describing word may come before the attribute), "nor blue".
_MORE = re.compile(
    rf"^\s*(?:or|nor)\s+(?:{_DET}\s+)?(?:(?!(?:{_ATTR_RE})\b)[a-z]+\s+)?({_ATTR_RE})\b(?:\s+ones?)?"
)
# Negations the attribute phrases do not read: "any bed but the pink one", "any of em but the
# red one", "anything but white", "neither red nor blue", "it isn't one of the brown ones".
_MORE_NEGATION = re.compile(
    r"(?:\b(?:any|anything|anyone|everything|all)\b(?:\s+[a-z']+){0,3}?\s+but"
    r"|\bneither"
    rf"|\b(?:not|isn't|isnt|aren't|arent|never)\s+(?:one|any|either|none)\s+of)"
    rf"\s+(?:{_DET}\s+)*({_ATTR_RE})\b(?:\s+ones?)?"
)


def negated_attributes(norm: str) -> list[tuple[int, int, str]]:
    """(start, end, word) of every attribute word that ``norm`` negates, in text order."""
    found: dict[int, tuple[int, int, str]] = {}
    heads = [(m.start(1), m.end(1), m.group(1), m.end()) for m in _NEGATION.finditer(norm)]
    heads += [(m.start(1), m.end(1), m.group(1), m.end()) for m in _MORE_NEGATION.finditer(norm)]
    for start, end, word, tail in heads:
        found.setdefault(start, (start, end, word))
        kind = _ATTR_KIND[word]
        more = _MORE.match(norm[tail:])
        while more is not None and _ATTR_KIND[more.group(1)] == kind:
            s = tail + more.start(1)
            found.setdefault(s, (s, tail + more.end(1), more.group(1)))
            tail += more.end()
            more = _MORE.match(norm[tail:])
    return [found[k] for k in sorted(found)]


@dataclass(frozen=True)
class RelationPhrase:
    """A relation word right before a thing, and what the thing is.

    Attributes
    ----------
    relation : str
        The relation words ("next to", "at the end of").
    role : str
        ``"anchor"`` (the landmark of another thing), ``"destination"`` (where to go: the thing
        is a target) or ``"place"`` (the landmark of an unnamed place: never a target).
    """

    relation: str
    role: str


def relation_pattern(relations: tuple[str, ...]) -> re.Pattern[str]:
    """A relation word (longest first) and determiners at the end of the text before a thing."""
    words = sorted(relations, key=len, reverse=True)
    return re.compile(
        r"(?:^|\s)(" + "|".join(re.escape(r) for r in words) + r")\s+(?:the\s+|a\s+|an\s+|my\s+"
        r"|our\s+|your\s+|some\s+)*$"
    )


def read_relation(
    before: str, pattern: re.Pattern[str], after_thing: bool
) -> RelationPhrase | None:
    """The relation phrase at the end of ``before`` (the text between the previous thing, or the
    start, and this one), or None.

    Parameters
    ----------
    before : str
        Normalised text right before the thing.
    pattern : re.Pattern
        :func:`relation_pattern` of the relation words.
    after_thing : bool
        ``before`` begins right after another named thing.
    """
    m = pattern.search(before)
    if m is None:
        return None
    relation = m.group(1)
    head = before[: m.start(1)]
    if relation in ADJACENT_RELATIONS and not (after_thing and _ADJACENT_LINK.match(head)):
        return None
    if _POSITION_VERB.search(head) or (relation == "at" and _LOOK_AT.search(head)):
        return RelationPhrase(relation, "destination")
    if _PLACE_HEAD.search(head):
        return RelationPhrase(relation, "place")
    return RelationPhrase(relation, "anchor")


# Terms of address; only those the vocabulary also names as a thing matter ("honey", "sugar").
_ADDRESS_TERMS = (
    "honey",
    "sugar",
    "doll",
    "pumpkin",
    "sweetie",
    "sweetheart",
    "darling",
    "love",
    "dear",
    "pet",
    "hun",
    "babe",
)
_GREETING = r"(?:thanks|thank you|cheers|ta|hi|hey|hello|oh|ok|okay|yes|no|please|sorry)"


# id(vocabulary) -> (vocabulary, pattern): the vocabulary is kept so that its id is not reused.
_ADDRESS: dict[int, tuple[Vocabulary, re.Pattern[str] | None]] = {}


def _address_pattern(vocabulary: Vocabulary) -> re.Pattern[str] | None:
    hit = _ADDRESS.get(id(vocabulary))
    if hit is not None and hit[0] is vocabulary:
        return hit[1]
    terms = [t for t in _ADDRESS_TERMS if vocabulary.mentions(t)]
    pattern = (
        re.compile(
            rf"(^|,|\b{_GREETING}\b)\s*(?:my\s+)?(?:{'|'.join(terms)})\s*(?=,|$)",
            re.IGNORECASE,
        )
        if terms
        else None
    )
    _ADDRESS[id(vocabulary)] = (vocabulary, pattern)
    return pattern


def drop_address(piece: str, vocabulary: Vocabulary) -> str:
    """``piece`` (one sentence, punctuation kept) without a term of address that the vocabulary
    names: "honey" set off by commas ("take me to the shelf, honey, the tall one"), at the
    sentence's start or end after a comma ("honey, where's the remote"), or after a greeting
    ("thanks honey, ..."). "pass the honey" and "I need honey, bread and milk" keep it."""
    pattern = _address_pattern(vocabulary)
    return piece if pattern is None else pattern.sub(lambda m: m.group(1) + " ", piece)
