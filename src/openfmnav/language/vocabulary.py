"""Household vocabulary: object names, synonyms, rooms and uses, and phrase parsing.

The vocabulary is package data (``language/data/vocabulary.json``). It serves three jobs:

* canonical names: ``"sofa"`` → ``"couch"``, ``"television"`` → ``"tv"``, so that the oracle and
  the map agree on one channel per category;
* label parsing: ``"red chair"`` → ``ObjectLabel("chair", {"color": "red"})``;
* text for the offline embedding backends: each entry is embedded as a short sentence that names
  its rooms and uses, which carries the commonsense the embedding proposer and reasoner rank by,
  and each of its use and need phrases (:attr:`VocabEntry.phrases`) on its own, which the
  proposer's need ranking matches instructions against.

Nothing here imports the simulator.
"""

from __future__ import annotations

import functools
import json
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from importlib import resources

from openfmnav.labels import normalize_label
from openfmnav.types import ObjectLabel, TargetObject

# Attribute words a proposal may carry, by attribute kind. Kept small and explicit: the oracle
# compares these against the simulator's ObjectLabel.attributes.
ATTRIBUTE_WORDS: Mapping[str, tuple[str, ...]] = {
    "color": (
        "red",
        "green",
        "blue",
        "yellow",
        "orange",
        "purple",
        "pink",
        "brown",
        "black",
        "white",
        "grey",
        "gray",
        "beige",
        "gold",
        "golden",
        "silver",
    ),
    "material": ("wooden", "metal", "leather", "glass", "plastic", "marble", "fabric"),
    "size": ("small", "big", "large", "tall", "short", "tiny", "huge"),
}

_ATTRIBUTE_KIND = {word: kind for kind, words in ATTRIBUTE_WORDS.items() for word in words}
# One spelling per value, wherever an attribute word is read (before or after its noun).
_CANONICAL_ATTRIBUTE = {"grey": "gray", "golden": "gold"}


#: Kinds of things that are handled rather than mapped (small things and textiles): their
#: places are looked in, and they never lead an activity over a named object.
HANDLED_KINDS: frozenset[str] = frozenset({"small", "textile"})
#: Kinds of things that are carried about (handled things and devices) and may not be found at
#: all: the thing acted on in an activity, and what the agent's rank patience looks past.
CARRIED_KINDS: frozenset[str] = HANDLED_KINDS | {"device"}


@dataclass(frozen=True)
class VocabEntry:
    """One household object of the vocabulary."""

    name: str
    synonyms: tuple[str, ...] = ()
    rooms: tuple[str, ...] = ()
    uses: str = ""
    plurals: tuple[str, ...] = ()
    # What sort of thing it is: "small" (hand-held), "appliance", "container", "furniture",
    # "fixture" (built in: sink, toilet, shower), "structure" (stairs, door, window, closets),
    # "textile", "device" (electronics, powered gear), "decor" or "plant" (docs/vocabulary.md).
    kind: str = ""
    # Vocabulary names of the places this object is usually kept or found, most likely first
    # ("knife" -> drawer, kitchen counter): where to look for a thing too small to map.
    kept_in: tuple[str, ...] = ()
    # More comma-separated phrasings of the needs it serves (bodily states, complaints, goals:
    # "I'm shattered", "my shirt is all creased"), matched like ``uses`` but kept out of the
    # sentence: the reasoner compares objects by their sentences, and a sentence of 20 needs
    # would blur what the object is.
    needs: str = ""
    # Needs it is one of the two or three best answers for, not always the best ("the strap on
    # my bag just snapped": a safety pin, or a needle and thread), matched like ``needs`` but
    # ``need_ranker.ALSO_NEEDS_DISCOUNT`` weaker: where something else's own needs say it
    # serves as well, that thing ranks first.
    also_needs: str = ""
    # Vocabulary names of the entries that show this object's attributes on the map: a broader
    # entry it is a kind of ("desk chair" -> chair) or the furniture it covers and whose look it
    # makes ("comforter" -> bed: a bed's colour is its bedspread's). The proposer proposes them
    # with the object's attributes (docs/vocabulary.md).
    appears_as: tuple[str, ...] = ()
    # Qualities the object has that a need can ask for by a word ("soft": "somewhere soft to
    # sit", "the comfiest spot"); the cue words of each are ``Vocabulary.qualities``.
    qualities: tuple[str, ...] = ()
    # A device carried in the hand (a remote, a phone, a torch): like a small thing, it is
    # looked for where it is kept; a device that stays put (a tv, a printer) is seen by itself.
    handheld: bool = False
    # Where the thing goes to be washed when it is dirty ("my dirty socks": the laundry basket,
    # "the dirty mugs": the dishwasher), most likely first; the cue words of the state are
    # ``Vocabulary.dirty_cues``.
    washed_in: tuple[str, ...] = ()

    @property
    def looked_for_in_places(self) -> bool:
        """Whether this thing is sought where it is kept (handled kinds, handheld devices)."""
        return self.kind in HANDLED_KINDS or self.handheld

    @property
    def phrases(self) -> tuple[str, ...]:
        """Every distinct use and need phrase, ``uses`` first, then ``needs`` and
        ``also_needs`` (what the need ranker matches)."""
        out: dict[str, str] = {}
        for p in f"{self.uses},{self.needs},{self.also_needs}".split(","):
            if p.strip():
                out.setdefault(p.strip().lower(), p.strip())
        return tuple(out.values())

    @property
    def sentence(self) -> str:
        """The text embedded for this object: name, rooms and uses in one sentence."""
        where = " or ".join(self.rooms) if self.rooms else "a house"
        return f"A {self.name}, found in the {where}. People use it to {self.uses}."


@dataclass(frozen=True)
class Vocabulary:
    """The household vocabulary with a synonym index."""

    entries: tuple[VocabEntry, ...]
    # Quality name -> the words by which an instruction asks for it ("soft": soft, comfy, ...),
    # and the words after which such a word is not about the object ("soft light").
    qualities: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    quality_exceptions: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    # Words that say a thing is dirty ("my muddy boots", "these socks stink"): such a thing is
    # taken where it is washed (``VocabEntry.washed_in``), not where it is kept.
    dirty_cues: tuple[str, ...] = ()
    dirty_verbs: tuple[str, ...] = ()  # right after the thing only: "these socks stink"
    _index: Mapping[str, str] = field(default_factory=dict, repr=False)
    # Entry by name, and each entry's places (see :meth:`places`), built once.
    _by_name: Mapping[str, VocabEntry] = field(default_factory=dict, repr=False, compare=False)
    _places: Mapping[str, tuple[str, ...]] = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        index: dict[str, str] = {}
        for e in self.entries:
            index.setdefault(normalize(e.name), e.name)
        for e in self.entries:
            for s in (*e.synonyms, *e.plurals):
                index.setdefault(normalize(s), e.name)
        object.__setattr__(self, "_index", index)
        by_name: dict[str, VocabEntry] = {}
        for e in self.entries:
            by_name.setdefault(e.name, e)
        object.__setattr__(self, "_by_name", by_name)
        places: dict[str, tuple[str, ...]] = {}
        for e in by_name.values():
            out = dict.fromkeys(e.kept_in)
            for place in e.kept_in:
                holder = self.get(place)
                if holder is not None and holder.kind == "container" and holder.kept_in:
                    out.setdefault(holder.kept_in[0], None)
            places[e.name] = tuple(out)
        object.__setattr__(self, "_places", places)

    def places(self, name: str) -> tuple[str, ...]:
        """Where the entry ``name`` is kept: its ``kept_in``, most likely first, then the
        furniture each container place is kept in ("kitchen drawer" -> counter); () for an
        unknown name."""
        entry = self.get(name)
        return self._places.get(entry.name, ()) if entry is not None else ()

    def quality_cues(self, norm: str) -> list[tuple[str, int, int]]:
        """(quality, start, end) of each word of the normalized text ``norm`` that asks for a
        quality of the object ("somewhere soft", "the comfiest seat"), in text order; a cue
        right before one of its quality's exception words ("soft light") does not count."""
        out: list[tuple[str, int, int]] = []
        for quality, cues in self.qualities.items():
            if cues:
                pattern = _cue_pattern(tuple(cues), tuple(self.quality_exceptions.get(quality, ())))
                out.extend((quality, m.start(), m.end()) for m in pattern.finditer(norm))
        return sorted(out, key=lambda c: c[1])

    def dirty_spans(self, norm: str) -> list[tuple[int, int]]:
        """(start, end) of each word of the normalized text ``norm`` that says a thing is dirty
        (``dirty_cues``), in text order."""
        if not self.dirty_cues:
            return []
        return [(m.start(), m.end()) for m in _cue_pattern(self.dirty_cues, ()).finditer(norm)]

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(e.name for e in self.entries)

    def get(self, name: str) -> VocabEntry | None:
        """The entry whose name or synonym is ``name`` (any case), else None."""
        canon = self._index.get(normalize(name))
        if canon is None:
            return None
        return self._by_name[canon]

    def canonical(self, name: str) -> str:
        """Canonical category for ``name``: ``"Sofa"`` → ``"couch"``; unknown names normalized."""
        text = normalize(name)
        if text in self._index:
            return self._index[text]
        # Simple plural: "chairs" → "chair", "benches" → "bench".
        for cut in ("es", "s"):
            if text.endswith(cut) and text[: -len(cut)] in self._index:
                return self._index[text[: -len(cut)]]
        return text

    def sentence(self, name: str) -> str:
        """Embedding text for ``name``: the entry's sentence, or the bare name if unknown."""
        entry = self.get(name)
        return entry.sentence if entry is not None else f"A {normalize(name)}."

    def mentions(self, text: str) -> list[tuple[int, int, str]]:
        """Every vocabulary name or synonym named in ``text``, longest match first.

        Returns
        -------
        list of (start, end, canonical name)
            Character spans in ``normalize(text)``, non-overlapping, in reading order.
        """
        norm = normalize(text)
        # One alternation of every key, longest first, compiled once per vocabulary (a pattern
        # per key recompiled on each call took seconds with 600 entries). Scanning left to right,
        # the longest key starting at a position wins; matches never overlap. A key of several
        # words also matches with its first word possessive: "the dog's lead" names the dog
        # lead, "the baby's bottle" the baby bottle (not the bottle alone).
        pattern = self.__dict__.get("_mentions_re")
        if pattern is None:
            keys = sorted(self._index, key=len, reverse=True)
            alternation = "|".join(_key_pattern(k) for k in keys)
            pattern = re.compile(rf"(?<![a-z0-9])({alternation})(?:e?s)?(?![a-z0-9])")
            object.__setattr__(self, "_mentions_re", pattern)
        taken: list[tuple[int, int, str]] = []
        for m in pattern.finditer(norm):
            key = m.group(1)
            name = self._index.get(key) or self._index[key.replace("'s ", " ", 1)]
            taken.append((m.start(), m.end(), name))
        return sorted(taken)


def _key_pattern(key: str) -> str:
    """Regex of a vocabulary key: the key, its first word also possessive ("dog's lead")."""
    first, sep, rest = key.partition(" ")
    if not sep or "'" in key:
        return re.escape(key)
    return rf"{re.escape(first)}(?:'s)? {re.escape(rest)}"


def normalize(text: str) -> str:
    """Lower case, ``_``/``-`` to spaces, single spaces, no surrounding punctuation."""
    text = str(text).lower().replace("_", " ").replace("-", " ")
    return normalize_label(re.sub(r"[^a-z0-9' ]+", " ", text))


@functools.lru_cache(maxsize=16)
def _cue_pattern(cues: tuple[str, ...], skip: tuple[str, ...]) -> re.Pattern[str]:
    """Any of the words ``cues``, not followed by one of the words ``skip``."""
    pattern = r"\b(?:" + "|".join(map(re.escape, cues)) + r")\b"
    if skip:
        pattern += r"(?!\s+(?:" + "|".join(map(re.escape, skip)) + r")\b)"
    return re.compile(pattern)


def places_of(vocabulary: Vocabulary, name: str) -> set[str]:
    """:meth:`Vocabulary.places` of ``name``, as a set."""
    return set(vocabulary.places(name))


def likely_places(
    vocabulary: Vocabulary, name: str, candidates: Iterable[str]
) -> list[tuple[str, float]]:
    """Which of ``candidates`` (entry names, such as the objects on a map) a thing ``name``
    is most likely kept in when none of its own places is there, best first, with a score.

    The things kept where ``name`` is kept (its siblings: flour and rice for sugar, kept in
    the pantry) vote for the other places they are kept in; a place's votes are divided by
    the square root of how many entries are kept there at all, so that a place that holds
    everything (the counter) does not win every thing, and only a place found in one of the
    thing's rooms counts (a thing without rooms: any). Sugar, with no pantry or cabinet about,
    is most likely on the counter; candidates none of whose siblings are kept there are left
    out (an empty list: nothing on the map is a likely place).
    """
    own = places_of(vocabulary, name)
    entry = vocabulary.get(name)
    if entry is None or not own:
        return []
    names = {vocabulary.canonical(c) for c in candidates} - own
    rooms = set(entry.rooms)
    held: dict[str, int] = {}
    votes: dict[str, int] = {}
    for other, kept in vocabulary._places.items():
        places = set(kept)
        for place in places:
            held[place] = held.get(place, 0) + 1
        if other != entry.name and places & own:
            for place in places & names:
                votes[place] = votes.get(place, 0) + 1
    out = []
    for place, n in votes.items():
        holder = vocabulary.get(place)
        if rooms and (holder is None or not rooms & set(holder.rooms)):
            continue
        out.append((place, round(n / held[place] ** 0.5, 3)))
    return sorted(out, key=lambda p: (-p[1], p[0]))


@functools.lru_cache(maxsize=1)
def load_vocabulary() -> Vocabulary:
    """The packaged household vocabulary (read once, then cached)."""
    raw = (
        resources.files("openfmnav.language")
        .joinpath("data", "vocabulary.json")
        .read_text(encoding="utf-8")
    )
    data = json.loads(raw)
    entries = tuple(
        VocabEntry(
            name=o["name"],
            synonyms=tuple(o.get("synonyms", ())),
            rooms=tuple(o.get("rooms", ())),
            uses=o.get("uses", ""),
            plurals=tuple(o.get("plurals", ())),
            kind=o.get("kind", ""),
            kept_in=tuple(o.get("kept_in", ())),
            needs=o.get("needs", ""),
            also_needs=o.get("also_needs", ""),
            appears_as=tuple(o.get("appears_as", ())),
            qualities=tuple(o.get("qualities", ())),
            handheld=bool(o.get("handheld", False)),
            washed_in=tuple(o.get("washed_in", ())),
        )
        for o in data["objects"]
    )
    qualities = data.get("qualities", {})
    return Vocabulary(
        entries,
        qualities={q: tuple(d["cues"]) for q, d in qualities.items()},
        quality_exceptions={q: tuple(d.get("not_before", ())) for q, d in qualities.items()},
        dirty_cues=tuple(data.get("states", {}).get("dirty", {}).get("cues", ())),
        dirty_verbs=tuple(data.get("states", {}).get("dirty", {}).get("verbs_after", ())),
    )


def parse_label(text: str, vocabulary: Vocabulary | None = None) -> ObjectLabel:
    """Split a label phrase into category and attributes: ``"red chair"`` → chair, color red.

    Attribute words (colours, materials, sizes) are taken from the front of the phrase; the rest
    is the category, made canonical through the vocabulary (``"red sofa"`` → couch, red).

    Raises
    ------
    ValueError
        If ``text`` holds no category word.
    """
    vocab = vocabulary or load_vocabulary()
    words = normalize(text).split()
    attributes: dict[str, str] = {}
    while len(words) > 1 and words[0] in _ATTRIBUTE_KIND:
        w = words.pop(0)
        attributes.setdefault(_ATTRIBUTE_KIND[w], _CANONICAL_ATTRIBUTE.get(w, w))
    category = " ".join(words)
    if not category:
        raise ValueError(f"label {text!r} names no object")
    return ObjectLabel(vocab.canonical(category), attributes)


def target_from_label(label: ObjectLabel, reason: str = "") -> TargetObject:
    """A :class:`TargetObject` with the same category and attributes as ``label``."""
    return TargetObject(label.category, dict(label.attributes), reason)


def attributes_before(text: str, start: int) -> dict[str, str]:
    """Attribute words directly before character ``start`` of ``normalize``-d ``text``."""
    words = text[:start].split()
    out: dict[str, str] = {}
    while words and words[-1] in _ATTRIBUTE_KIND:
        w = words.pop()
        out.setdefault(_ATTRIBUTE_KIND[w], _CANONICAL_ATTRIBUTE.get(w, w))
    return out


def unique_labels(labels: Iterable[str]) -> list[str]:
    """Normalized labels in first-seen order without repeats or empties."""
    seen: dict[str, None] = {}
    for label in labels:
        t = normalize(label)
        if t:
            seen.setdefault(t, None)
    return list(seen)
