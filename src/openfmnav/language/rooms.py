"""Rooms: the rooms an instruction points to, and the room an object on the map stands in.

"Where do you keep the scrubbing brush for pans?" is answered by the kitchen sink, not the one
in the bathroom; "where is the toothpaste?" by the bathroom sink. Each proposal carries the
rooms where it serves the instruction (:attr:`openfmnav.types.TargetObject.rooms`, from
:func:`instruction_rooms` and :func:`object_rooms`), and the agent passes over an instance whose
surroundings on the map look like another room (:func:`room_fit`). Both use the vocabulary's
``rooms`` (where each household object is usually found), so no room is hand-coded per
instruction.

Room names are the vocabulary's (``"kitchen"``, ``"living room"``, ...), made canonical with
:func:`canonical_room` (an entryway is a hallway, a study an office).
"""

from __future__ import annotations

import functools
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from openfmnav.language.vocabulary import (
    CARRIED_KINDS,
    HANDLED_KINDS,
    Vocabulary,
    load_vocabulary,
    normalize,
)

#: Room names that mean the same room to a person looking for an object.
ROOM_ALIASES: Mapping[str, str] = {
    "entryway": "hallway",
    "entrance": "hallway",
    "study": "office",
}

#: Words and phrases a user names a room with, beyond the vocabulary's room names.
ROOM_WORDS: Mapping[str, str] = {
    "lounge": "living room",
    "sitting room": "living room",
    "front room": "living room",
    "family room": "living room",
    "den": "living room",
    "washroom": "bathroom",
    "restroom": "bathroom",
    "ensuite": "bathroom",
    "en suite": "bathroom",
    "utility room": "laundry room",
    "hall": "hallway",
    "corridor": "hallway",
    "foyer": "hallway",
    "home office": "office",
    "dining area": "dining room",
    "kitchenette": "kitchen",
    "master bedroom": "bedroom",
    "guest room": "bedroom",
    "spare room": "bedroom",
    "kids room": "bedroom",
}

# The share of room votes below which an object is in another room: agent.room_off_fit.

#: Objects that tell rooms apart (furniture, fixtures and appliances usually found in one room):
#: the agent adds them to the detector prompt when the proposal points to rooms, so that the
#: surroundings of a candidate say which room it is in. Common knowledge, not tuned per house.
ROOM_MARKERS: tuple[str, ...] = (
    "stove",
    "counter",
    "dishwasher",
    "refrigerator",
    "toilet",
    "shower",
    "bathtub",
    "bed",
    "wardrobe",
    "nightstand",
    "couch",
    "coffee table",
    "dining table",
    "washing machine",
    "dryer",
    "filing cabinet",
    "coat rack",
    "shoe rack",
    "treadmill",
)


@functools.lru_cache(maxsize=1)
def _known_rooms() -> frozenset[str]:
    vocab = load_vocabulary()
    names = {canonical_room(r) for e in vocab.entries for r in e.rooms}
    return frozenset(names | {canonical_room(w) for w in ROOM_WORDS})


def canonical_room(name: str) -> str:
    """``"Entryway"`` -> ``"hallway"``; a room name lower-cased with its alias applied."""
    key = normalize(name)
    key = ROOM_WORDS.get(key, key)
    return ROOM_ALIASES.get(key, key)


def entry_rooms(vocabulary: Vocabulary, name: str) -> tuple[str, ...]:
    """The canonical rooms where the vocabulary object ``name`` is usually found (may be empty).

    A map label with attributes (``"red chair"``) falls back to its last words (``"chair"``).
    """
    words = normalize(name).split()
    for i in range(len(words)):
        entry = vocabulary.get(" ".join(words[i:]))
        if entry is not None:
            return tuple(dict.fromkeys(canonical_room(r) for r in entry.rooms))
    return ()


def _room_pattern(vocabulary: Vocabulary) -> re.Pattern[str]:
    """The room-word pattern of a vocabulary, compiled once and kept on it (like its mentions
    pattern)."""
    pattern = vocabulary.__dict__.get("_rooms_re")
    if pattern is None:
        names = {normalize(r) for e in vocabulary.entries for r in e.rooms} | set(ROOM_WORDS)
        alternation = "|".join(re.escape(n) for n in sorted(names, key=len, reverse=True))
        pattern = re.compile(rf"(?<![a-z0-9])({alternation})s?(?![a-z0-9])")
        object.__setattr__(vocabulary, "_rooms_re", pattern)
    return pattern


def _head_index(vocabulary: Vocabulary) -> dict[str, frozenset[str]]:
    """Last word of a handled thing's multi-word name -> the rooms all such things share
    (computed once per vocabulary and kept on it)."""
    index = vocabulary.__dict__.get("_head_rooms")
    if index is None:
        shared: dict[str, set[str]] = {}
        for e in vocabulary.entries:
            if e.kind not in HANDLED_KINDS:
                continue
            rooms = {canonical_room(r) for r in e.rooms}
            for head in {n.split()[-1] for n in (e.name, *e.synonyms) if len(n.split()) > 1}:
                shared[head] = shared[head] & rooms if head in shared else set(rooms)
        index = {head: frozenset(r) for head, r in shared.items()}
        object.__setattr__(vocabulary, "_head_rooms", index)
    return index


# A room word names a room after one of these ("in the kitchen", "my bedroom") or right before
# an object ("the kitchen sink"); elsewhere it may be a verb ("to study").
_ROOM_DETERMINERS = frozenset({"the", "my", "our", "your", "this", "that", "a"})


@dataclass(frozen=True)
class _RoomWord:
    """A room word in a normalized text, and what surrounds it."""

    match: re.Match[str]
    # Part of an object's own name ("kitchen island"; not "kitchen sink", a synonym of sink).
    in_own_name: bool
    # Inside any object's name ("the chaise lounge").
    in_a_name: bool
    # Right after a determiner ("in the kitchen") or starting or just before an object's name.
    after_determiner: bool
    names_object: bool


def _room_words(text: str, vocabulary: Vocabulary) -> tuple[str, list[_RoomWord]]:
    """(normalized text, its room words), for :func:`explicit_rooms` and
    :func:`with_room_names`."""
    norm = normalize(text)
    spans = vocabulary.mentions(text)
    out = []
    for m in _room_pattern(vocabulary).finditer(norm):
        before = norm[: m.start()].split()[-1:]
        out.append(
            _RoomWord(
                match=m,
                in_own_name=any(
                    a <= m.start() and m.end() <= b and m.group(1) in name for a, b, name in spans
                ),
                in_a_name=any(a <= m.start() and m.end() <= b for a, b, _name in spans),
                after_determiner=bool(before) and before[0] in _ROOM_DETERMINERS,
                names_object=any(a <= m.start() < b or a == m.end() + 1 for a, b, _n in spans),
            )
        )
    return norm, out


def explicit_rooms(text: str, vocabulary: Vocabulary) -> tuple[str, ...]:
    """Rooms the text names outside any object name: "the sink in the kitchen", "kitchen sink".

    A room word that is part of an object's own name ("kitchen island", "bathroom scale") is not
    a room the user asks for; one in a synonym of another name is ("kitchen sink": a sink).
    """
    out: dict[str, None] = {}
    for w in _room_words(text, vocabulary)[1]:
        if w.in_own_name:
            continue
        if not w.names_object and not w.after_determiner:
            continue  # "to study for my exam", "do the laundry": not a room
        out.setdefault(canonical_room(w.match.group(1)), None)
    return tuple(out)


def with_room_names(text: str, vocabulary: Vocabulary) -> str:
    """``text`` with each room word that names a room after a determiner ("in the lounge")
    replaced by its room's name ("in the living room"); otherwise unchanged.

    The sentence encoder reads a user's room word as the object it is part of the name of
    ("lounge": a chaise lounge) or as nothing it knows ("den"); the room's name it reads as a
    room. A room word inside an object's name ("the chaise lounge") is kept, there and
    throughout the text.
    """
    words: dict[str, str] = {}
    named: set[str] = set()
    for w in _room_words(text, vocabulary)[1]:
        word = w.match.group(1)
        room = canonical_room(word)
        if room == word or w.match.group(0) != word:
            continue  # already the room's name, or a plural ("halls")
        if w.in_a_name:
            named.add(word)
        elif w.after_determiner:
            words[word] = room
    det = "|".join(sorted(_ROOM_DETERMINERS))
    for word, room in words.items():
        if word not in named:
            text = re.sub(rf"(?i)\b({det})\s+{re.escape(word)}\b", rf"\1 {room}", text)
    return text


def _head_rooms(word: str, vocabulary: Vocabulary) -> tuple[str, ...]:
    """Rooms shared by every handled thing whose name ends in the plural ``word`` ("pans":
    frying pan, cake pan, roasting pan ... are all kitchen things); empty when they share none
    or ``word`` is not a plural (a verb such as "wash" ends many names: body wash, face wash)."""
    if not word.endswith("s") or word.endswith("ss"):
        return ()
    stem = word[:-1]
    if len(stem) < 3:
        return ()
    index = _head_index(vocabulary)
    found = [index[h] for h in (stem, word) if h in index]
    shared = frozenset.intersection(*found) if found else frozenset()
    return tuple(sorted(shared))


def _carried_rooms(text: str, vocabulary: Vocabulary) -> set[str] | None:
    """Rooms shared by the things carried about (small, textile or device) that ``text``
    mentions, a plural head of several such names included ("pans"); None: it mentions none."""
    shared: set[str] | None = None
    spans = vocabulary.mentions(text)
    for _a, _b, name in spans:
        entry = vocabulary.get(name)
        if entry is None or entry.kind not in CARRIED_KINDS or not entry.rooms:
            continue
        rooms = {canonical_room(r) for r in entry.rooms}
        shared = rooms if shared is None else shared & rooms
    taken = [(a, b) for a, b, _n in spans]
    for m in re.finditer(r"[a-z]+", normalize(text)):
        if any(a <= m.start() < b for a, b in taken) or vocabulary.get(m.group(0)) is not None:
            continue
        rooms_h = set(_head_rooms(m.group(0), vocabulary))
        if rooms_h:
            shared = rooms_h if shared is None else shared & rooms_h
    return shared


def _ordered(rooms: set[str], like: Sequence[str]) -> tuple[str, ...]:
    """``rooms`` in the order of ``like`` (a proposal's rooms), the rest sorted after."""
    first = [r for r in like if r in rooms]
    return tuple(dict.fromkeys([*first, *sorted(rooms)]))


def instruction_rooms(
    text: str,
    vocabulary: Vocabulary,
    *,
    sought: bool,
    need: bool,
    named: Sequence[str],
    proposals: Sequence[str],
) -> tuple[tuple[str, ...], bool]:
    """The rooms an instruction points to, and whether it names them; ``((), False)``: none.

    1. Rooms the text names ("the sink in the kitchen", "the kitchen sink"): ``(rooms, True)``.
    2. Else, when it asks where a thing is or says a thing is wanted (``sought``: "where are
       the forks?", "I need a teaspoon"): the rooms shared by the things carried about (small,
       textile or device) it mentions, where such a thing is usually found and so kept
       (forks: kitchen, dining room); a plural that is the head of several such names counts
       too ("where do the pans go?": kitchen).
    3. Else, for a need or activity (``need``) that names no object that stays put
       (``named``: the parsed target categories): the rooms shared by the things carried about
       it mentions ("who will deal with these greasy pans?": kitchen); with none, the rooms of
       the first proposal when that is a small or textile thing ("I need to brush my teeth":
       toothbrush, bathroom). A first proposal that is a device is a target itself (a computer
       for "online banking"), found wherever it is.

    A named target ("the beige rug", "the black painting") is found wherever it is: its
    instruction points to no room unless the room is named. Things with no room in common
    point nowhere. ``proposals`` are the proposal categories, best first. Which proposals the
    rooms apply to is :func:`object_rooms`'s choice.
    """
    said = explicit_rooms(text, vocabulary)
    if said:
        return said, True
    if sought:
        carried = _carried_rooms(text, vocabulary)
        first = entry_rooms(vocabulary, proposals[0]) if proposals else ()
        return (_ordered(carried, first) if carried else ()), False
    if not need:
        return (), False
    for name in named:
        entry = vocabulary.get(name)
        if entry is None or entry.kind not in CARRIED_KINDS:
            return (), False
    carried = _carried_rooms(text, vocabulary)
    if carried is not None:
        first = entry_rooms(vocabulary, proposals[0]) if proposals else ()
        return _ordered(carried, first), False
    if named or not proposals:
        return (), False
    entry = vocabulary.get(proposals[0])
    if entry is None or entry.kind not in HANDLED_KINDS:
        return (), False
    return entry_rooms(vocabulary, proposals[0]), False


def object_rooms(
    rooms: Sequence[str],
    named_rooms: bool,
    category: str,
    named: Sequence[str],
    vocabulary: Vocabulary,
    *,
    sought: bool = False,
) -> tuple[str, ...]:
    """The rooms where one proposal serves the instruction, given :func:`instruction_rooms`.

    Rooms the instruction names apply to every proposal. Otherwise they apply to the places
    and means it implies, not to what it names ("where's the red towel?": the towel rack in
    the bathroom, but the red towel wherever it is). For a thing sought (``sought``) they
    apply to every place: shoes are kept where shoes are found, so a bedroom wardrobe is not
    where the shoes by the door went. For a need they apply only to a proposal found in one of
    them: a washing machine for "wash my dirty clothes" is in the laundry room whatever the
    clothes' rooms are. A proposal the vocabulary gives no rooms takes them.
    """
    if not rooms:
        return ()
    if named_rooms:
        return tuple(rooms)
    if category in named:
        return ()
    if sought:
        return tuple(rooms)
    own = entry_rooms(vocabulary, category)
    if own and not set(own) & set(rooms):
        return ()
    return tuple(rooms)


def room_votes(labels: Iterable[str], vocabulary: Vocabulary) -> dict[str, float]:
    """Room -> votes of the ``labels`` (each label one vote, split evenly among its rooms)."""
    votes: dict[str, float] = {}
    for label in labels:
        rooms = entry_rooms(vocabulary, label)
        for r in rooms:
            votes[r] = votes.get(r, 0.0) + 1.0 / len(rooms)
    return votes


def room_fit(labels: Iterable[str], rooms: Sequence[str], vocabulary: Vocabulary) -> float | None:
    """The share of the votes of the objects around a place (``labels``) for ``rooms``.

    1: everything around says it is one of those rooms; 0: everything says another room (a sink
    beside a toilet and a shower, for a kitchen); None: nothing around with known rooms.
    """
    votes = room_votes(labels, vocabulary)
    total = sum(votes.values())
    if total <= 0:
        return None
    want = {canonical_room(r) for r in rooms}
    return sum(v for r, v in votes.items() if r in want) / total


# "sink in the kitchen or the dining room": a goal label and the rooms where it serves.
_IN_ROOMS = re.compile(r"^(?P<label>.+?)\s+in\s+the\s+(?P<rooms>.+)$")


def label_in_rooms(label: str, rooms: Sequence[str]) -> str:
    """A goal text for the Reasoner: ``"sink in the kitchen or the dining room"``; the bare
    label without rooms. :func:`split_rooms` reads it back."""
    if not rooms:
        return label
    return f"{label} in the " + " or the ".join(rooms)


def split_rooms(goal: str) -> tuple[str, dict[str, tuple[str, ...]]]:
    """A comma-separated goal text without its room phrases, and label -> rooms.

    Room names are those of the packaged vocabulary and :data:`ROOM_WORDS`.

    ``"sink in the kitchen, towel"`` -> ``("sink, towel", {"sink": ("kitchen",)})``. A piece
    whose "in the ..." names no room ("lamp in the corner") is kept whole.
    """
    pieces: list[str] = []
    rooms: dict[str, tuple[str, ...]] = {}
    for piece in str(goal).split(","):
        text = piece.strip()
        m = _IN_ROOMS.match(text)
        if m is not None:
            names = [canonical_room(r) for r in re.split(r"\s+or\s+(?:the\s+)?", m["rooms"])]
            if names and all(n in _known_rooms() for n in names):
                text = m["label"].strip()
                rooms[normalize(text)] = tuple(dict.fromkeys(names))
        if text:
            pieces.append(text)
    return ", ".join(pieces), rooms
