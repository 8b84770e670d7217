"""Pass 2 of reading an instruction: the things it names.

Each vocabulary name in the text becomes a :class:`~.parsed.Mention` with the attributes written
before or after it and the negated ones, a landmark behind a relation word ("next to the sofa")
becomes a :class:`~.parsed.Relation` (context, never a target), and a thing behind a negation
("not on the couch") is excluded. Rooms after a relation word are context too. The phrases
that decide these (negated attributes, relation words, destinations, places) are in
:mod:`~.constraint_phrases`.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, replace

from openfmnav.language.attribute_phrases import (
    _ATTR_KIND,
    _ATTR_RE,
    _ORPHAN,
    _attr,
    _post_attributes,
)
from openfmnav.language.constraint_phrases import (
    ADJACENT_RELATIONS,
    PART_RELATIONS,
    negated_attributes,
    read_relation,
    relation_pattern,
)
from openfmnav.language.parsed import Mention, Relation
from openfmnav.language.vocabulary import Vocabulary, attributes_before, normalize

# Relations that make the following object a landmark, not a target ("the lamp next to the
# sofa"). Longest first so that "in front of" wins over "in".
_RELATIONS = (
    "to the left of",
    "to the right of",
    "in front of",
    "on top of",
    "across from",
    "close to",
    "next to",
    "left of",
    "right of",
    "opposite",
    "underneath",
    "beneath",
    "between",
    "beside",
    "behind",
    "inside",
    "above",
    "below",
    "under",
    "near",
    "by",
    "on",
    "in",
    "at",
)
# Every relation read before a thing: also the part phrases ("at the end of") and the words
# that are a relation only right after a thing ("over", "facing"; constraint_phrases.py).
# Rooms take the part phrases too ("the bench at the end of the hall"), never "over" ("mud all
# over the kitchen").
_ROOM_RELATIONS = (*PART_RELATIONS, *_RELATIONS)
_RELATION_RE = relation_pattern((*_ROOM_RELATIONS, *ADJACENT_RELATIONS))


_DETERMINERS = {"the", "a", "an", "my", "our", "your", "some", "any", "this", "that", "those"}


# An object behind a negation is excluded, neither target nor landmark: "I want to sleep, but
# not on the couch", "anything except the bed", "a seat other than the sofa".
_NEG_OBJECT = re.compile(
    r"\b(?:not|never|except|other than|rather than|instead of|anything but|without)\s+"
    r"(?:(?:on|in|at|to|into|onto|use|using|with|the|a|an|my|our|your|that|this|any)\s+)*$"
)


# "I can't read without my specs": what one cannot do without is needed, not excluded.
_NEEDED_WITHOUT = re.compile(
    r"\b(?:can't|cant|cannot|can not|couldn't|unable to|lost|useless|hopeless|blind)\b"
    r".*\bwithout\s+(?:(?:my|the|a|an|his|her|our|your|their)\s+)*$"
)


# An object's name in another sense: used as a verb ("sink into the sofa", "iron out the
# details", "dish it out") or a coat of paint, varnish, ... (lexicon.literal reads "a fresh
# coat" and "the top coat" as of paint).
_OTHER_SENSE = re.compile(
    r"(?:sink|sinking|iron|ironing) (?:back |down )?(?:into|in to|out)\b"
    r"|dish(?:ing)? (?:it |them |some |the \w+ )?(?:out|up)\b"
    r"|coats? of (?:paint|varnish|primer|stain|lacquer|polish|wax|emulsion|gloss|sealant)\b"
)


# Words that never modify a following noun: a colour before them belongs to something else
# ("the red one or the chair", "paint it red then sit").
_NOT_MODIFIER = frozenset(
    {w for r in _RELATIONS for w in r.split()}
    | _DETERMINERS
    | {"and", "or", "but", "not", "no", "nor", "is", "are", "was", "were", "be", "it", "its"}
    | {"one", "ones", "which", "who", "whichever", "of", "for", "with", "from", "than", "then"}
    | {"me", "you", "i", "we", "us", "please", "pls", "plz", "also", "just", "other", "else"}
    | {"very", "really", "there", "here", "where", "what", "s", "'s", "to", "into", "onto"}
)


_OVER_MODIFIERS = re.compile(rf"(?:^|\s)((?:(?:{_ATTR_RE})\s+)+)((?:[a-z]+\s+){{1,2}})$")


@dataclass(frozen=True)
class MentionsRead:
    """What pass 2 read.

    Attributes
    ----------
    mentions : tuple of Mention
        The things asked for, in order (the first is the one relations refer to).
    relations : tuple of Relation
        Landmarks and rooms the things are related to.
    excluded : tuple of str
        Categories behind a negation ("anything except the bed").
    excluded_words : tuple of str
        Those things' words as written, to remove from the need.
    raw : tuple of (int, int, str)
        Every vocabulary name found: (start, end, category), spans in the normalised text.
    """

    mentions: tuple[Mention, ...]
    relations: tuple[Relation, ...]
    excluded: tuple[str, ...]
    excluded_words: tuple[str, ...]
    raw: tuple[tuple[int, int, str], ...]


def read_mentions(norm: str, vocabulary: Vocabulary, rooms: tuple[str, ...]) -> MentionsRead:
    """Pass 2: the things ``norm`` names, their attributes, relations and negations."""
    negated_spans = negated_attributes(norm)

    def in_negation(s: int) -> bool:
        return any(a <= s < b for a, b, _ in negated_spans)

    raw_mentions = [m for m in vocabulary.mentions(norm) if not _OTHER_SENSE.match(norm[m[0] :])]
    mentions: list[Mention] = []
    relations: list[Relation] = []
    # (position, relation, anchor category, landmark of an unnamed place: "a spot beside the bed")
    anchors: list[tuple[int, str, str, bool]] = []
    prev_end = 0
    excluded: list[str] = []
    excluded_words: list[str] = []
    head_start: int | None = None  # where a compound's first noun began ("bread toaster")
    for index, (start, end, name) in enumerate(raw_mentions):
        before = norm[prev_end:start]
        if _NEG_OBJECT.search(before) and not _NEEDED_WITHOUT.search(norm[:start]):
            excluded.append(name)
            excluded_words.append(norm[start:end])
            prev_end = end
            continue
        following = raw_mentions[index + 1] if index + 1 < len(raw_mentions) else None
        if (
            following is not None
            and norm[end : following[0]] == " "
            and attributes_before(norm, start)
        ):
            # "the red bread toaster": a noun right before another names what kind of thing the
            # second is; the attributes before both are the second's.
            head_start = start if head_start is None else head_start
            continue
        rel = read_relation(before, _RELATION_RE, after_thing=index > 0)
        if rel is not None and rel.role == "destination":
            rel = None  # "go and stand by the fridge": the fridge is where to go
        first = start if head_start is None else head_start
        head_start = None
        attrs = {
            k: v for k, v in attributes_before(norm, first).items() if not in_negation(first - 2)
        }
        if not attrs:
            # "the brown king size bed": attribute words before up to two modifier words.
            over = _attributes_over_modifiers(norm, prev_end, first, in_negation)
            if over is not None:
                attrs, first = over
        # Drop pre-nominal attribute words that sit inside a negation ("not the red chair").
        for _a, b, w in negated_spans:
            if b <= first and _attr(w) in attrs.items() and not norm[b:first].strip(" ").split():
                attrs.pop(_ATTR_KIND[w], None)
        after = norm[end:]
        post = _post_attributes(after)
        for k, v in post.items():
            attrs.setdefault(k, v)
        neg = _negated_values(negated_spans, prev_end)
        for kind in list(attrs):
            if attrs[kind] in neg.get(kind, ()):
                del attrs[kind]
        mention = Mention(
            name,
            attrs,
            {k: v[0] for k, v in neg.items()},
            _is_plural(norm, start, end, vocabulary, name),
            True,
            (first, end),
            neg,
        )
        place = rel is not None and rel.role == "place"
        if rel is not None and (mentions or len(raw_mentions) > 1 or place):
            anchors.append((start, rel.relation, name, place))
        else:
            mentions.append(mention)
        prev_end = end
    if not mentions and any(not place for *_x, place in anchors):
        # Everything sat behind a relation word ("on the bed"): the first is the target (not
        # the landmark of an unnamed place, "a spot beside the bed").
        pos, _r, name, _p = anchors.pop(next(i for i, a in enumerate(anchors) if not a[3]))
        span = next((s, e) for s, e, n in raw_mentions if s == pos and n == name)
        mentions.append(Mention(name, {}, {}, False, True, span))
    for pos, relation, anchor, _place in anchors:
        relations.append(Relation(_related_target(mentions, pos), relation, anchor))
    # Rooms named after a relation are context too ("the towel in the bathroom").
    for room in rooms:
        for hit in re.finditer(
            rf"\b({'|'.join(map(re.escape, _ROOM_RELATIONS))})\s+(?:the\s+|my\s+|a\s+)?"
            rf"{re.escape(room)}\b",
            norm,
        ):
            target = mentions[0].category if mentions else ""
            in_room = Relation(target, hit.group(1), room)
            if in_room not in relations:
                relations.append(in_room)

    # Attributes with no noun ("the red one", "the one that is big") go to a single target.
    orphan: dict[str, str] = {}
    for om in _ORPHAN.finditer(norm):
        word = next(g for g in om.groups() if g)
        if not in_negation(om.start()) and not any(
            a <= om.start(om.lastindex or 1) < b for a, b, _ in negated_spans
        ):
            kind, value = _attr(word)
            orphan.setdefault(kind, value)
    if orphan and len(mentions) == 1:
        t = mentions[0]
        merged = dict(t.attributes)
        for k, v in orphan.items():
            if v not in t.negations(k):
                merged.setdefault(k, v)
        mentions[0] = replace(t, attributes=merged)
    # A negation with no noun of its own ("find the chair, not the red one").
    if negated_spans and mentions and not mentions[0].negated:
        neg = _negated_values(negated_spans, 0)
        t = mentions[0]
        attrs = {k: v for k, v in t.attributes.items() if v not in neg.get(k, ())}
        mentions[0] = replace(
            t, attributes=attrs, negated={k: v[0] for k, v in neg.items()}, not_values=neg
        )
    return MentionsRead(
        tuple(mentions),
        tuple(relations),
        tuple(excluded),
        tuple(excluded_words),
        tuple(raw_mentions),
    )


def _negated_values(
    negated_spans: list[tuple[int, int, str]], lo: int
) -> dict[str, tuple[str, ...]]:
    """Attribute kind -> the values negated at or after ``lo``, in text order."""
    out: dict[str, tuple[str, ...]] = {}
    for a, _b, w in negated_spans:
        if a >= lo:
            kind, value = _attr(w)
            if value not in out.get(kind, ()):
                out[kind] = (*out.get(kind, ()), value)
    return out


def _related_target(mentions: list[Mention], pos: int) -> str:
    """The thing a relation phrase at ``pos`` places: the last thing named before it ("my
    slippers are gone, check the shoe rack by the door": the shoe rack), else the first named
    after it ("next to the sofa there's a lamp"); "" when nothing is named ("a spot beside the
    bed")."""
    before = [m for m in mentions if m.span[0] < pos]
    if before:
        return before[-1].category
    return mentions[0].category if mentions else ""


def _is_plural(norm: str, start: int, end: int, vocabulary: Vocabulary, name: str) -> bool:
    word = norm[start:end]
    entry = vocabulary.get(name)
    if entry is not None and normalize(word) in {normalize(p) for p in entry.plurals}:
        return True
    if entry is not None and normalize(word) in {
        normalize(s) for s in (entry.name, *entry.synonyms)
    }:
        # A synonym is plural only as another key plus s ("chairs"), not by its own s ("glasses").
        w = normalize(word)
        return any(
            vocabulary.get(w[: -len(cut)]) is not None for cut in ("es", "s") if w.endswith(cut)
        )
    return word.endswith("s") and not word.endswith("ss")


def _attributes_over_modifiers(
    norm: str, lo: int, start: int, in_negation: Callable[[int], bool]
) -> tuple[dict[str, str], int] | None:
    """(attributes, where the modifiers begin) for attribute words before one or two modifier
    words right before the noun at ``start`` ("the brown king size bed", "the red area rug"),
    searched in ``norm[lo:start]``; None when there are none or they sit in a negation."""
    m = _OVER_MODIFIERS.search(norm[lo:start])
    if m is None or any(w in _NOT_MODIFIER or w in _ATTR_KIND for w in m.group(2).split()):
        return None
    if in_negation(lo + m.start(1)):
        return None
    attrs = attributes_before(norm, lo + m.end(1))
    return (attrs, lo + m.start(2)) if attrs else None
