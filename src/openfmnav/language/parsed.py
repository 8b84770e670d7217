"""The typed results of reading an instruction: :class:`Mention`, :class:`Relation` and
:class:`ParsedInstruction` (what :func:`~openfmnav.language.instruction.parse_instruction`
returns)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field


@dataclass(frozen=True)
class Mention:
    """One object the instruction names.

    Attributes
    ----------
    category : str
        Canonical vocabulary name, or the phrase itself for an object the vocabulary lacks.
    attributes : Mapping[str, str]
        Attribute kind → value the object must have (``{"color": "red"}``).
    negated : Mapping[str, str]
        Attribute kind → value it must not have (``"not the red one"``).
    plural : bool
        Named in the plural (``"plates"``).
    known : bool
        The vocabulary knows the category.
    span : tuple of int
        Character span in :attr:`ParsedInstruction.normalized`.
    not_values : Mapping[str, tuple of str]
        Attribute kind → every value it must not have, in text order (``"not green or
        orange"``: ``{"color": ("green", "orange")}``); :attr:`negated` holds the first of each.
        Use :meth:`negations`, which also reads a mention made with ``negated`` only.
    """

    category: str
    attributes: Mapping[str, str] = field(default_factory=dict)
    negated: Mapping[str, str] = field(default_factory=dict)
    plural: bool = False
    known: bool = True
    span: tuple[int, int] = (0, 0)
    not_values: Mapping[str, tuple[str, ...]] = field(default_factory=dict)

    def negations(self, kind: str) -> tuple[str, ...]:
        """Every value of attribute ``kind`` ruled out (``"color"`` → ``("green", "orange")``)."""
        values = self.not_values.get(kind)
        if values:
            return tuple(values)
        one = self.negated.get(kind)
        return (one,) if one else ()


@dataclass(frozen=True)
class Relation:
    """Context: ``target`` is ``relation`` ``anchor`` (``lamp`` next to ``couch``)."""

    target: str
    relation: str
    anchor: str


@dataclass(frozen=True)
class ParsedInstruction:
    """What :func:`parse_instruction` read from one instruction (see the module docstring)."""

    text: str
    normalized: str
    targets: tuple[Mention, ...] = ()
    context: tuple[Relation, ...] = ()
    need: str = ""
    where_kept: bool = False
    place_asked: bool = False
    plural: bool = False
    question: bool = False
    imperative: bool = False
    first_person: bool = False
    sentences: int = 1
    typos: tuple[tuple[str, str], ...] = ()
    confidence: float = 1.0
    # A statement of a problem with a named thing ("the toilet is clogged"): the need's objects
    # (a plunger) rank before the named ones.
    problem: bool = False
    # Objects the person rules out ("not on the couch"): never proposed.
    excluded: tuple[str, ...] = ()
    # The clauses of a need that carry a request frame ("it's late, i want to sleep" -> "sleep"),
    # when the need has other clauses too; the proposer weighs it as much as the whole need.
    request: str = ""
    # A named thing is itself what is wanted ("i need a teaspoon for my tea", "have we got any
    # juice?"): it and where it is kept serve, not an instrument that acts on it (a juicer).
    wanted: bool = False
    # The instruction matches a situation frame (frames.py: "ketchup on my white trousers"):
    # the named things are the situation (what is acted on), not what serves it.
    situation: bool = False
    # The named things are only mentioned, not asked for: a statement about them ("the bedroom
    # door squeaks", "lounging in front of the telly sounds perfect") or an ask for something
    # unnamed ("something to read in bed"). The proposer ranks the need as an activity, the
    # named thing a patient where something serves it better (any kind of thing).
    mentioned_only: bool = False
    # Something left unnamed is asked for ("bring me something to wipe the table with"): no
    # named thing is the answer while anything else serves the need.
    asks_unnamed: bool = False
    # Named things said to be dirty ("my dirty socks", "the mugs are filthy", "these socks
    # stink"): they go where they are washed (VocabEntry.washed_in), not where they are kept.
    soiled: tuple[str, ...] = ()

    @property
    def names_object(self) -> bool:
        """Whether at least one target object is named."""
        return bool(self.targets)

    @property
    def activity(self) -> bool:
        """A first-person request naming an object for an activity ("I want to read a book")."""
        return bool(self.targets) and bool(self.need)
