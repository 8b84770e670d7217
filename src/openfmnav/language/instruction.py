"""Reading a free-form instruction: which objects it names, which it only relates to, or the need.

:func:`parse_instruction` turns text such as ``"where are the plates?"``, ``"the bed that is
blue"``, ``"the lamp next to the sofa"`` or ``"I got mud all over my fingers"`` into a
:class:`ParsedInstruction`:

* ``targets``: the objects the person asks for, made canonical through the vocabulary, with
  attributes written before (``"the wooden table"``) or after (``"a chair in red"``, ``"the bed
  that is blue"``, ``"the one that is big"``) the noun, and negated ones (``"not the red one"``);
* ``context``: relations to other objects or rooms (``"next to the sofa"``), kept as context and
  never made targets;
* ``where_kept`` / ``plural``: the person asks where a thing is kept (``"where are the plates?"``,
  ``"the place for my shoes"``), so the places it is kept in serve too;
* ``wanted``: a named thing right after a want or have frame (``"i need a teaspoon for my
  tea"``, ``"have we got any juice?"``) is itself wanted, not acted on;
* ``need``: the request with its frame removed (``"I need something to cut food"`` → ``"cut
  food"``) when no object is named, or for a first-person activity (``"I want to read a book"``);
* ``confidence`` in [0, 1]: the share of the text's words that are English words the offline
  models can read (the embedding model's own whole-word vocabulary, less common French, Spanish,
  German, Italian and Portuguese function words). Non-English text, emoji and gibberish score low.

Idioms are read by their meaning (``"nature calls"`` -> ``"i need the toilet"``,
:func:`~openfmnav.language.lexicon.literal`) and words at a clause end that say only how
soon or how much (``"real quick pls"``, ``"tonight"``, ``"badly"``) leave the need.

Typos are corrected against the vocabulary's names and synonyms with :mod:`difflib` (a word
that is itself an English word is never corrected: ``"hair"`` stays ``"hair"``); only words
unknown to the lexicon are fuzzed, against the keys whose length allows a match.

The parser is rule based, English only, and deliberately conservative: what it cannot read it
reports with a low confidence instead of guessing.
"""

from __future__ import annotations

import functools
import logging
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from openfmnav.language.attribute_phrases import (
    _ATTR_KIND,
    _ATTR_RE,
    _NEGATION,
    _ORPHAN,
    _attr,
    _post_attributes,
)
from openfmnav.language.frames import situation_needs
from openfmnav.language.lexicon import (
    _correct_typos,
    _rooms,
    english_lexicon,
    literal,
    name_words,
    readability,
)
from openfmnav.language.vocabulary import (
    Vocabulary,
    attributes_before,
    normalize,
    parse_label,
)

log = logging.getLogger(__name__)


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
_RELATION_RE = re.compile(
    r"(?:^|\s)(" + "|".join(re.escape(r) for r in _RELATIONS) + r")\s+(?:the\s+|a\s+|an\s+|my\s+"
    r"|our\s+|your\s+|some\s+)*$"
)
_DETERMINERS = {"the", "a", "an", "my", "our", "your", "some", "any", "this", "that", "those"}

_FIND_VERB = re.compile(
    r"\b(?:find|locate|look for|looking for|search for|go to|navigate to|head to|walk to|"
    r"take me to|bring me to|lead me to|guide me to|where is|where's|where are|show me|get me|"
    r"fetch|bring me|get to)\b"
)
_IMPERATIVE = re.compile(
    r"^(?:please\s+|can you\s+|could you\s+|would you\s+|robot\s+)*(?:find|locate|look|search|"
    r"go|navigate|head|walk|take|bring|show|get|fetch|lead|guide|move|drive|help)\b"
)
_QUESTION_START = re.compile(
    r"^(?:where|what|which|who|how|is|are|can|could|would|do|does|will|should)\b"
)
_PERSONAL = re.compile(r"\b(?:i|i'm|im|i'd|i've|i'll|we|we're|me|my|our|us)\b")
# A statement of a problem or state about a named thing ("the toilet is clogged", "the plant is
# looking dry", "my back hurts in this chair"): what fixes it is wanted, not the thing itself.
_PROBLEM = re.compile(
    r"\b(?:is|are|was|were|'s|has|have|got|gone|looks?|looking|seems?|says|needs|keeps|"
    r"won't|wont|can't|cant|isn't|isnt|hurts?|broke|burned|burnt|spilled)\b"
)
_REL_CLAUSE = re.compile(r"\b(?:that|which|who)(?:\s+(?:is|are|was|were|looks?)\b|'s\b)")
_WHERE_KEPT = re.compile(
    r"\b(?:where\s+(?:is|are|do|does|did|can|could|should|would|'s|re|might)\b|"
    r"where's|wheres|where'd|place for|place to (?:put|keep|store)|kept|stored|put away|belong|"
    r"can't find|cant find|cannot find|can not find|lost|misplaced|missing|vanished|"
    r"disappeared|(?:has|have) (?:anyone|anybody|you) seen|who's got|who has|who took)"
)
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
# The named thing itself is wanted, directly after a want or have frame: "i need a teaspoon
# for my tea", "i want fresh socks", "have we got any orange juice", "is there any milk left".
# Not "i need to toast some bread" (an activity: its instrument serves). Up to one describing
# word ("a clean towel") may stand between the frame and the thing.
_WANTED = re.compile(
    r"(?:\b(?:need|needs|want|wanted|would like|'d like|d like|wanna|could use|could do with|"
    r"time for|ready for|"
    r"(?:i'm|im|i am|we're|we are) after)"
    r"|\b(?:got|have|there|had)\s+(?:any|some|more|enough))\s+"
    r"(?:(?:a|an|some|any|the|my|our|more|another|a few|a couple of)\s+)*"
    r"(?:(?!to\b|for\b|of\b)[a-z']+\s+)?$"
)
# A participle after the thing makes it the patient again: "i need my phone charged", "i want
# the dishes done" ask for the work (a charger, the sink), not for the thing.
_DONE_TO = re.compile(
    r"\s+(?:to be\s+)?(?:[a-z]+ed|done|made|cut|set|sewn|hung|fed|lit|brought|taken|ready)\b"
)
# Household work done to a named thing: "wash the dishes", "please rinse these glasses", "the
# plates need washing", "my shirt needs an iron". Where the work is done (a sink, an ironing
# board) serves, as for a first-person activity ("I want to wash the dishes").
_CHORE = re.compile(
    r"(?:^|[.,;!?]\s*|\b(?:and|then|please|pls)\s+|\b(?:can|could|would|will) you\s+|"
    r"\bgo\s+(?:and\s+)?)(?:wash|clean|rinse|scrub|dry|fold|iron|press|reheat|heat|warm|cook|"
    r"boil|fry|toast|chill|cool|freeze|defrost|thaw|charge|water|feed|hang|tidy|wipe|polish|"
    r"sweep|mop|dust|empty|fill|sharpen|mend|sew|repot|throw|toss|bin|chuck|dump|discard|"
    r"ditch|recycle|get rid of|dispose of|put away|store|stash|refrigerate)\b"
    r"|\b(?:needs?|wants?|has to be|have to be)\s+(?:a\s+(?:good\s+)?)?(?:wash|washing|clean|"
    r"cleaning|rinse|rinsing|scrub|drying|ironing|iron|press|heating|warming|charging|watering|"
    r"doing|emptying|sharpening|mending|dusting|chilling|cooling|freezing|folding|cooking|"
    r"baking|toasting|putting away|throwing|binning|chucking|kept cold|kept cool|in the fridge)\b"
)
# "where do I put / keep / store X", "the place for X": the place itself is asked for.
_PLACE_ASKED = re.compile(
    r"\b(?:place for|place to (?:put|keep|store)|where (?:do|does|can|should|would) (?:i|we|you|"
    r"one|they) (?:put|keep|store|hang|leave)|where .* (?:kept|stored|belong|go)\b|put away)"
)
# An ask for a thing left unnamed ("bring me something to dish it out into the bowls with",
# "want something to read in bed"): the things named are what it is for, not what is asked for.
_ASKS_UNNAMED = re.compile(
    r"\b(?:something|anything|summat|owt|somewhere|some place|a place|a spot|a thing)\s+"
    r"(?:to|for|i can|we can|you can|that can|that will|that would|which can|i could)\b"
    r"(?! (?:keep|store|stash|put away|tidy)\b)"
)
# A where-question about doing something ("where can a person wash it off", "where should I use
# it"): the place of an activity is asked, not where a named thing is kept.
_WHERE_TO_DO = re.compile(
    r"\bwhere (?:can|could|should|do|does|would|shall) (?:i|we|you|one|a person|someone|he|she|"
    r"they|the kids) (?!put\b|keep\b|store\b|find\b|get\b|leave\b|hang\b|stash\b|stick\b|"
    r"buy\b|look\b|go\b|pop\b|place\b|set\b|dump\b|chuck\b|throw\b|toss\b|return\b)[a-z]+"
)
# A placing verb before the thing ("put the PlayStation on the TV stand", "can you hang my coat
# on the coat rack"): the object it goes on or in is the destination asked for.
_PLACING = re.compile(
    r"(?:^|\b(?:please|pls|can you|could you|would you|will you|and|then|go and|to|help me)\s+)"
    r"(?:put|place|set|stand|stick|pop|leave|hang|lay|move|return|plug)\s+(?:\S+\s+){0,4}$"
)
_PLACING_RELATIONS = frozenset(
    {"on", "in", "inside", "on top of", "under", "underneath", "beneath", "below", "above"}
)
# A sentence that begins with a verb is a command about the thing ("turn on the fan", "lay the
# baby in the cot"), not a statement about it ("the bedroom door squeaks").
_COMMAND_START = re.compile(
    r"^(?:(?:oh|ok|okay|right|so|now|hey|please|pls|robot|just|quick|quickly)\s+)*(?:turn|"
    r"switch|open|close|shut|lay|put|place|set|start|stop|play|feed|water|wash|clean|tidy|grab|"
    r"pick|pass|hand|give|check|make|fill|empty|plug|unplug|charge|hang|fold|sit|lie|wipe|dry|"
    r"light|boil|heat|cook|warm|cool|chill|lock|unlock|move|carry|push|pull|sort|fix|change|run|"
    r"pour|bring|take|get|find|go|show|fetch|use|let|try|keep|leave|stick|pop|load|unload|lift|"
    r"help|mind|watch|wake|ring|call|answer|read|tell|remind|spray|mop|sweep|dust|iron|"
    r"press|sew|cut|chop|slice|bake|fry|toast|serve|pack|unpack|store|return|dim|brighten|raise|"
    r"lower|adjust|tune|record|print|scan|copy|send|write|draw|paint|stand|hold|cover|wrap|"
    r"throw|toss|bin|chuck|dump|recycle|rinse|scrub|soak|drain|flush|fluff|plump|straighten)\b"
)
_RELATION_PHRASE = re.compile(
    r"\b(?:" + "|".join(re.escape(r) for r in _RELATIONS) + r")\s+(?:\S+\s+){0,3}?\S+"
    r"(?=\s*$|\s+(?:" + "|".join(re.escape(r) for r in _RELATIONS) + r"|and|or|please)\b)"
)
# Words that say nothing of a need when a sentence names a thing ("the blue one, thanks",
# "my bed please"): a sentence with other words is a statement about the thing.
_NAMING_ONLY = frozenset(
    {w for r in _RELATIONS for w in r.split()}
    | _DETERMINERS
    | {"these", "his", "her", "their", "its", "it", "it's", "one", "ones", "and", "or", "is"}
    | {"are", "s", "that's", "please", "pls", "plz", "thanks", "thank", "you", "cheers", "now"}
    | {"here", "there", "over", "right", "just", "again", "robot", "hey", "hi", "ok", "okay"}
    | {"oh", "so", "um", "uh", "well", "quick", "quickly", "asap", "too", "also", "mate", "sir"}
    | {"colored", "coloured", "color", "colour", "made", "of", "with", "which", "room"}
    | {"not", "but", "other", "another", "else", "both", "two", "three", "four", "first", "second"}
    | {"last", "only", "same", "big", "small", "little", "large", "new", "old", "nice"}
)
# Request frames stripped from a need: "I need something to cut food" -> "cut food".
_FRAME = re.compile(
    r"^(?:(?:hey|hi|hello|ok|okay|so|um|uh|well|robot|please|pls|kindly|go and)\s+)*"
    r"(?:(?:can|could|would|will) you\s+(?:please\s+)?(?:help me\s+)?)?"
    r"(?:(?:please\s+)?(?:find|get|bring|show|fetch|give)\s+(?:me\s+)?|help me\s+|"
    r"(?:i\s+|we\s+)?(?:really\s+|just\s+|still\s+)?(?:need|want|would like|'d like|d like|"
    r"am looking for|m looking for|wanna|have to|must|gotta|should)\s+(?:to\s+)?|"
    r"(?:i'm|i am|we're|we are)\s+after\s+|"
    r"i\s*(?:would|'d|d)\s+(?:really\s+)?love\s+(?:to\s+)?|i\s+(?:fancy|feel like)\s+|"
    r"(?:can|could|may|shall)\s+(?:i|we)\s+(?:please\s+)?|let's\s+|let\s+(?:me|us)\s+|"
    r"i'm\s+looking for\s+|where can i\s+|"
    r"is there\s+|do you have\s+|take me somewhere\s+(?:to|i can)\s+)?"
    r"(?:(?:something|somewhere|a place|anything|a thing|some place|an object|a spot)\s+"
    r"(?:to|for|i can|where i can|that can|that|which can|in which i can|on which i can)?\s*)?"
)
# A bare noun phrase names its object even without a verb: "the mug that is red".
_NOUN_PHRASE = re.compile(
    r"^(?:the|a|an|my|our|that|this)\s+(?:(?:" + _ATTR_RE + r")\s+)*([a-z]+(?:\s+[a-z]+)?)"
    r"(?=\s+(?:that|which|in|on|made|with|next|near|by|over|under|from|not)\b|$)"
)
_OPEN_SET = re.compile(
    r"\b(?:find|locate|look for|search for|go to|navigate to|take me to|bring me to|"
    r"where (?:do|does|can|should|would) (?:i|we|you|one) (?:put|keep|store|find|leave)|"
    r"where'd you put|where did you put|where is|where's|where are|show me)"
    r"\s+(?:(?:the|a|an|my|some|any)\s+)?([a-z][a-z ]{0,40}?)"
    r"(?=\s+(?:in|on|at|near|next|by|from|with|that|which|please|for|to)\b|$)"
)
_NOT_A_THING = {
    "me",
    "something",
    "somewhere",
    "anything",
    "a place",
    "place",
    "way",
    "it",
    "them",
    "one",
    "us",
    "thing",
    "stuff",
    "out",
    "help",
    "home",
    "room",
    "sleep",
    "work",
    "bed now",
    "they",
    "these",
    "those",
    "this",
    "that",
    "more",
    "what",
    "which",
    "who",
    "how",
    "when",
    "him",
    "her",
    "his",
    "their",
}
# People are not things to find ("my son came in caked in mud"): a guessed phrase with one of
# these words names no object.
_PEOPLE = frozenset(
    {
        "son",
        "sons",
        "daughter",
        "daughters",
        "kid",
        "kids",
        "child",
        "children",
        "baby",
        "babies",
        "toddler",
        "toddlers",
        "boy",
        "boys",
        "girl",
        "girls",
        "man",
        "men",
        "woman",
        "women",
        "wife",
        "husband",
        "partner",
        "mum",
        "mom",
        "mummy",
        "mommy",
        "dad",
        "daddy",
        "mother",
        "father",
        "parents",
        "grandma",
        "granny",
        "nan",
        "nana",
        "grandpa",
        "grandad",
        "grandfather",
        "grandmother",
        "gran",
        "brother",
        "sister",
        "friend",
        "friends",
        "guest",
        "guests",
        "neighbour",
        "neighbor",
        "family",
        "auntie",
        "aunt",
        "uncle",
        "cousin",
        "nephew",
        "niece",
        "teenager",
        "teen",
        "people",
        "person",
        "everyone",
        "everybody",
        "somebody",
        "someone",
    }
)
# A guessed phrase with a verb in it names no thing ("the match is on": not a "match i").
_VERB_WORDS = frozenset(
    {"is", "are", "was", "were", "be", "been", "has", "have", "had", "does", "did", "will"}
    | {"can", "could", "should", "would", "must", "might", "gets", "got", "goes", "went"}
)
# A phrase with one of these words names a place to be found, not a thing ("the comfiest spot").
_PLACE_WORDS = frozenset({"spot", "place", "somewhere", "where", "area", "corner"})
# Words after a thing that say it is kept or gone, not part of its name ("where are my clothes
# kept", "where's the remote gone").
_THING_TAIL = re.compile(r"\s+(?:kept|stored|gone|hiding|at|now|again|then)$")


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
    """

    category: str
    attributes: Mapping[str, str] = field(default_factory=dict)
    negated: Mapping[str, str] = field(default_factory=dict)
    plural: bool = False
    known: bool = True
    span: tuple[int, int] = (0, 0)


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


def parse_instruction(
    text: str, vocabulary: Vocabulary, *, lexicon: frozenset[str] | None = None
) -> ParsedInstruction:
    """Read ``text`` into a :class:`ParsedInstruction` (see the module docstring).

    Parameters
    ----------
    text : str
        The instruction, any case and punctuation.
    vocabulary : Vocabulary
        Household vocabulary; object names are made canonical through it.
    lexicon : frozenset of str, optional
        English words for the confidence and typo checks; default :func:`english_lexicon`.

    Returns
    -------
    ParsedInstruction
    """
    lex = lexicon if lexicon is not None else english_lexicon()
    raw = str(text).strip().replace("’", "'")
    pieces = [s for s in re.split(r"[.!?;]+|\n", raw) if normalize(s)]
    sentences = max(1, len(pieces))
    lowered = raw.lower()
    question = "?" in raw or any(_QUESTION_START.match(normalize(p)) for p in pieces)
    imperative = any(_IMPERATIVE.match(normalize(p)) for p in pieces)
    # Sentences are read as one text (spans index it); the need keeps them apart.
    confidence = readability(raw, vocabulary, lex)
    norm = " ".join(normalize(p) for p in pieces)
    typos: tuple[tuple[str, str], ...] = ()
    if confidence >= 0.5:
        # Text mostly in other words ("je cherche une chaise") is not "corrected" into English.
        norm, typos = _correct_typos(norm, vocabulary, lex)
        # "nature calls" -> "i need the toilet": idioms are read by their meaning.
        norm = literal(norm)
    # "dark green" -> "green"; "red colored chair" -> "red chair"; "blue and big bed" -> "blue
    # big bed".
    norm = re.sub(rf"\b(?:dark|light|bright|pale|deep)\s+({_ATTR_RE})\b", r"\1", norm)
    norm = re.sub(rf"\b({_ATTR_RE}) colou?red\b", r"\1", norm)
    norm = re.sub(rf"\b({_ATTR_RE}),? and ({_ATTR_RE})\b", r"\1 \2", norm)

    rooms = _rooms(vocabulary)
    negated_spans: list[tuple[int, int, str]] = []
    for m in _NEGATION.finditer(norm):
        negated_spans.append((m.start(1), m.end(1), m.group(1)))

    def in_negation(s: int) -> bool:
        return any(a <= s < b for a, b, _ in negated_spans)

    raw_mentions = [m for m in vocabulary.mentions(norm) if not _OTHER_SENSE.match(norm[m[0] :])]
    mentions: list[Mention] = []
    relations: list[Relation] = []
    anchors: list[tuple[int, str, str]] = []  # (position, relation, anchor category)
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
        rel = _RELATION_RE.search(before)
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
        neg: dict[str, str] = {}
        for a, _b, w in negated_spans:
            if a >= prev_end:
                kind, value = _attr(w)
                neg.setdefault(kind, value)
        for kind in list(attrs):
            if neg.get(kind) == attrs[kind]:
                del attrs[kind]
        mention = Mention(
            name,
            attrs,
            neg,
            _is_plural(norm, start, end, vocabulary, name),
            True,
            (first, end),
        )
        if rel is not None and (mentions or len(raw_mentions) > 1):
            anchors.append((start, rel.group(1), name))
        else:
            mentions.append(mention)
        prev_end = end
    if not mentions and anchors:
        # Everything sat behind a relation word ("on the bed"): the first is the target.
        pos, _r, name = anchors.pop(0)
        span = next((s, e) for s, e, n in raw_mentions if s == pos and n == name)
        mentions.append(Mention(name, {}, {}, False, True, span))
    for _pos, relation, anchor in anchors:
        relations.append(Relation(mentions[0].category, relation, anchor))
    # Rooms named after a relation are context too ("the towel in the bathroom").
    for room in rooms:
        for hit in re.finditer(
            rf"\b({'|'.join(map(re.escape, _RELATIONS))})\s+(?:the\s+|my\s+|a\s+)?"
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
            if t.negated.get(k) != v:
                merged.setdefault(k, v)
        mentions[0] = Mention(t.category, merged, t.negated, t.plural, t.known, t.span)
    # A negation with no noun of its own ("find the chair, not the red one").
    if negated_spans and mentions and not mentions[0].negated:
        neg = dict(_attr(w) for _a, _b, w in negated_spans)
        t = mentions[0]
        attrs = {k: v for k, v in t.attributes.items() if neg.get(k) != v}
        mentions[0] = Mention(t.category, attrs, neg, t.plural, t.known, t.span)

    personal = bool(_PERSONAL.search(norm))
    finding = bool(_FIND_VERB.search(norm))
    if not mentions:
        found = _OPEN_SET.search(norm) or _NOUN_PHRASE.match(norm)
        phrase = found.group(1).strip() if found else ""
        phrase = _THING_TAIL.sub("", phrase)
        words = phrase.split()
        if (
            phrase
            and phrase not in _NOT_A_THING
            and words[0] not in _NOT_A_THING
            and not _PLACE_WORDS & set(words)
            and not _PEOPLE & set(words)
            and not _VERB_WORDS & set(words)
            and not any(normalize(r) == phrase for r in rooms)
            and all(w in lex for w in words)
            and len(words) <= 3
        ):
            try:
                label = parse_label(_singular(phrase), vocabulary)
            except ValueError:
                label = None
            if label is not None and label.category not in _DETERMINERS:
                if found is not None:
                    extra = _post_attributes(norm[found.end(1) :])
                    label = type(label)(label.category, {**extra, **label.attributes})
                mentions.append(
                    Mention(
                        label.category,
                        dict(label.attributes),
                        {},
                        phrase.endswith("s"),
                        vocabulary.get(label.category) is not None,
                        found.span(1) if found else (0, 0),
                    )
                )

    # Furniture asked for by a quality it lacks ("his comfy seat": not any chair) is no target:
    # the instruction is a need, ranked with the quality (the vocabulary's qualities), and the
    # plain thing named is ruled out ("a comfy seat" is one that a plain chair is not).
    kept = _without_unmet_qualities(norm, mentions, vocabulary)
    excluded.extend(m.category for m in mentions if m not in kept)
    mentions = kept
    where_kept = bool(mentions) and bool(_WHERE_KEPT.search(norm)) and not _only_where_to_do(norm)
    if mentions and relations:
        mentions, relations = _destination(norm, mentions, relations, raw_mentions)
    wanted = any(
        m.known
        and m.span != (0, 0)
        and _WANTED.search(norm[: m.span[0]])
        and not _DONE_TO.match(norm[m.span[1] :])
        for m in mentions
    )
    place_asked = bool(mentions) and bool(_PLACE_ASKED.search(norm))
    problem = (
        bool(mentions)
        and not finding
        and not where_kept
        and not question
        and not imperative
        and bool(_PROBLEM.search(norm))
        and not _REL_CLAUSE.search(norm)
    )
    situations = situation_needs(norm, [m.span for m in mentions]) if confidence >= 0.5 else ()
    asks_unnamed = bool(_ASKS_UNNAMED.search(norm))
    if asks_unnamed:
        finding = False
    statement = (
        bool(mentions)
        and not finding
        and not where_kept
        and not question
        and not imperative
        and not _REL_CLAUSE.search(norm)
        and not _COMMAND_START.match(norm)
        and _says_more(norm, mentions, relations, lex, vocabulary)
    )
    mentioned_only = (
        bool(mentions)
        and not wanted
        and not where_kept
        and not problem
        and (asks_unnamed or (statement and not personal))
    )
    chore = (
        bool(mentions)
        and not finding
        and not where_kept
        and (bool(_CHORE.search(norm)) or bool(situations))
    )
    need = request = ""
    if (
        not mentions
        or problem
        or chore
        or mentioned_only
        or (personal and not finding and not where_kept)
    ):
        fixed = dict(typos)
        need, request = _strip_frame(
            [
                ", ".join(
                    literal(" ".join(fixed.get(w, w) for w in normalize(c).split()))
                    if confidence >= 0.5
                    else normalize(c)
                    for c in p.split(",")
                    if normalize(c)
                )
                for p in pieces
            ]
        )
        if situations:
            # "the milk carton is empty, get rid of it": the situation's plain need is the
            # request, and counts as much as the whole instruction (frames.py).
            request = ". ".join(situations)
        else:
            # "somewhere to sit with my coffee": what comes along is not what serves; the
            # activity alone is the request.
            base = request or need
            core = _ACCOMPANIMENT.sub(r"\g<keep>", base).strip()
            if core and core != base:
                request = core
        for word in excluded_words:
            # The ruled-out object leaves the need too ("sleep but not on the couch" -> "sleep").
            need = re.sub(
                r"(?:,\s*)?(?:\bbut\s+)?\b(?:not|never|except|other than|rather than|instead of|"
                rf"anything but|without)\s+(?:\S+\s+){{0,3}}?{re.escape(word)}\b",
                "",
                need,
            ).strip(" ,")
    return ParsedInstruction(
        text=raw,
        normalized=norm,
        targets=tuple(mentions),
        context=tuple(relations),
        need=need,
        where_kept=where_kept,
        place_asked=place_asked,
        plural=any(t.plural for t in mentions),
        question=question or lowered.rstrip().endswith("?"),
        imperative=imperative,
        first_person=personal,
        sentences=sentences,
        typos=typos,
        confidence=round(confidence, 3),
        problem=problem,
        excluded=tuple(dict.fromkeys(excluded)),
        request=request if request != need else "",
        wanted=wanted,
        situation=bool(situations),
        mentioned_only=mentioned_only,
        asks_unnamed=mentioned_only and asks_unnamed,
        soiled=_soiled(norm, mentions, vocabulary),
    )


def _only_where_to_do(norm: str) -> bool:
    """Whether every where-kept cue of ``norm`` is a where-question about doing something."""
    rest = _WHERE_TO_DO.sub(" ", norm)
    return rest != norm and not _WHERE_KEPT.search(rest)


def _destination(
    norm: str,
    mentions: list[Mention],
    relations: list[Relation],
    raw_mentions: list[tuple[int, int, str]],
) -> tuple[list[Mention], list[Relation]]:
    """A thing after a placing verb ("put the PlayStation on the TV stand"): the object it is
    put on or in becomes the target, the thing and its relation stay as context."""
    first = mentions[0]
    rel = relations[0]
    if (
        len(mentions) != 1
        or rel.target != first.category
        or rel.relation not in _PLACING_RELATIONS
        or not _PLACING.search(norm[: first.span[0]])
    ):
        return mentions, relations
    span = next(
        ((a, b) for a, b, n in raw_mentions if n == rel.anchor and a >= first.span[1]), None
    )
    if span is None:
        return mentions, relations
    target = Mention(rel.anchor, {}, {}, False, True, span)
    return [target], [Relation(rel.anchor, "holds", first.category), *relations[1:]]


def _says_more(
    norm: str,
    mentions: list[Mention],
    relations: list[Relation],
    lex: frozenset[str],
    vocabulary: Vocabulary,
) -> bool:
    """Whether ``norm`` has an English word beyond the named things, their attributes, their
    relations and courtesy words: then it is a statement about them, not a bare naming."""
    named = {w for m in mentions for w in norm[m.span[0] : m.span[1]].split()}
    for m in mentions:
        # Words between a determiner and the noun describe it ("the king size bed").
        head = _MODIFIED.search(norm[: m.span[0]])
        if head is not None:
            named.update(head.group(1).split())
    named |= {w for r in relations for w in f"{r.target} {r.anchor}".split()}
    named |= {w for m in mentions for v in m.attributes.values() for w in str(v).split()}
    named |= {w for m in mentions for v in m.negated.values() for w in str(v).split()}
    # What follows a relation word up to the next noun only places the thing ("on the shelf",
    # "between the two armchairs").
    bare = _RELATION_PHRASE.sub(" ", norm)
    words = [w for w in bare.replace("'", " ' ").split() if w != "'"]
    attrs = set(_ATTR_KIND)
    names = name_words(vocabulary)
    return any(
        w not in _NAMING_ONLY
        and w not in named
        and w not in attrs
        and w not in names
        and w in lex
        and len(w) > 1
        for w in words
    )


_MODIFIED = re.compile(
    r"\b(?:the|a|an|my|our|your|this|that|these|those|his|her|their)\s+((?:[a-z']+\s+){1,3})$"
)


def _soiled(norm: str, mentions: list[Mention], vocabulary: Vocabulary) -> tuple[str, ...]:
    """Categories of the mentions a dirty word is said of: right before it (at most one word
    between, as for a quality word: "my dirty old socks"), after it as a predicate ("the mugs
    are all filthy"), or a stink verb right after it ("these socks stink")."""
    if not mentions or not vocabulary.dirty_cues:
        return ()
    spans = vocabulary.dirty_spans(norm)
    after = _said_after(vocabulary.dirty_cues, vocabulary.dirty_verbs)
    out = [
        m.category
        for m in mentions
        if m.span != (0, 0)
        and (
            any(end <= m.span[0] and _right_before(norm, end, m.span[0]) for _s, end in spans)
            or after.match(norm[m.span[1] :])
        )
    ]
    return tuple(dict.fromkeys(out))


@functools.lru_cache(maxsize=4)
def _said_after(cues: tuple[str, ...], verbs: tuple[str, ...]) -> re.Pattern[str]:
    """A dirty word as the predicate right after a thing ("are all filthy"), or a stink verb."""
    cue = "|".join(re.escape(c) for c in cues)
    verb = "|".join(re.escape(v) for v in verbs) or "(?!)"
    return re.compile(
        rf"^\s*(?:(?:is|are|was|were|got|get|getting|look|looks|all)\s+)*"
        rf"(?:(?:so|really|very|totally|completely|absolutely|a\s+bit)\s+)?(?:{cue})\b"
        rf"|^\s*(?:{verb})\b"
    )


def _right_before(norm: str, end: int, start: int) -> bool:
    """Whether the word ending at ``end`` comes right before the one at ``start``, at most one
    word between ("a comfy old seat", "my dirty old socks")."""
    return re.fullmatch(r"\s*(?:[a-z']+\s+)?", norm[end:start]) is not None


def _without_unmet_qualities(
    norm: str, mentions: list[Mention], vocabulary: Vocabulary
) -> list[Mention]:
    """The mentions less those of furniture that a quality word right before it (at most one
    word between: "a comfy old seat") asks for and its vocabulary entry does not have; a
    mention with attributes or negations stays ("the soft red chair" keeps its colour)."""
    cues = vocabulary.quality_cues(norm)
    if not cues:
        return mentions
    out = []
    for m in mentions:
        entry = vocabulary.get(m.category)
        unmet = (
            entry is not None
            and entry.kind in _QUALITY_ASKED_KINDS
            and m.span != (0, 0)
            and not m.attributes
            and not m.negated
            and any(
                quality not in entry.qualities
                and end <= m.span[0]
                and _right_before(norm, end, m.span[0])
                for quality, _start, end in cues
            )
        )
        if not unmet:
            out.append(m)
    return out


# Kinds of things a quality word can rule out as named ("a comfy seat" is not any chair); a
# small thing or a textile named with one is what is wanted ("comfortable shoes").
_QUALITY_ASKED_KINDS = frozenset({"furniture", "fixture"})


# An activity of resting or bathing followed by what comes along ("sit with my coffee", "a long
# soak with a glass of prosecco"): group "keep" is the activity. Not "curl up": alone, the
# encoder reads it as curling hair.
_ACCOMPANIMENT = re.compile(
    r"(?P<keep>\b(?:sit|sit down|soak|bath|bathe|relax|chill|unwind|lie|lie down|"
    r"snuggle|snuggle up|cosy up|cozy up|put my feet up|lounge|rest|nap|watch \w+(?: \w+)?)"
    r"\b[^,.]*?)\s+with\s+(?:a|an|the|my|some|his|her|our|your|their)\b[^,.]*"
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


_PLURAL_ONLY = {
    "scissors",
    "glasses",
    "tweezers",
    "pliers",
    "pants",
    "jeans",
    "headphones",
    "tongs",
    # Nouns with no singular in use: "where are my clothes kept" proposed a "clothe".
    "clothes",
    "trousers",
    "shorts",
    "leggings",
    "pajamas",
    "pyjamas",
    "binoculars",
    "goggles",
}


def _singular(phrase: str) -> str:
    """Crude English singular of a phrase's last word ("plates" -> "plate", "boxes" -> "box")."""
    *head, last = phrase.split()
    if last in _PLURAL_ONLY:
        pass
    elif re.search(r"(?:s|x|z|ch|sh)es$", last):
        last = last[:-2]
    elif last.endswith("ies") and len(last) > 4:
        last = last[:-3] + "y"
    elif last.endswith("s") and not last.endswith("ss"):
        last = last[:-1]
    return " ".join([*head, last])


def _strip_frame(sentences: list[str]) -> tuple[str, str]:
    """(need, request): the need with its request frames removed, per clause ("i need
    something to cut food" -> "cut food"), and the clauses that had a frame."""
    parts = []
    requests = []
    for sentence in sentences:
        # Every clause keeps its own frame: "i'm exhausted, i need to lie down" -> "i'm
        # exhausted. lie down" (the state and the need both count in the ranking).
        clauses = _CLAUSE.split(sentence)
        for clause in clauses:
            s = clause.strip(" ,")
            if not s:
                continue
            core = _TRAILING_FILLER.sub("", f" {s}").strip(" ,")
            if (not core or _ADDRESSEE.match(core)) and (len(clauses) > 1 or len(sentences) > 1):
                continue  # a clause that is only filler ("..., please") or names who is told
            s = core or s
            stripped = _FRAME.sub("", s, count=1).strip()
            parts.append(stripped or s)
            if stripped and stripped != s:
                requests.append(stripped)
            elif _WORK_CLAUSE.match(s):
                # A clause that asks for household work ("..., get rid of it please", "toss
                # it") is a request as it stands: its verb says what serves.
                requests.append(s)
    return ". ".join(parts), ". ".join(requests)


# An object's name in another sense: used as a verb ("sink into the sofa", "iron out the
# details", "dish it out") or a coat of paint, varnish, ... (lexicon.literal reads "a fresh
# coat" and "the top coat" as of paint).
_OTHER_SENSE = re.compile(
    r"(?:sink|sinking|iron|ironing) (?:back |down )?(?:into|in to|out)\b"
    r"|dish(?:ing)? (?:it |them |some |the \w+ )?(?:out|up)\b"
    r"|coats? of (?:paint|varnish|primer|stain|lacquer|polish|wax|emulsion|gloss|sealant)\b"
)


# A clause that only names who is spoken to ("kids, ...", "..., mate").
_ADDRESSEE = re.compile(
    r"^(?:(?:hey|hi|oi|ok|okay|right|so|now|come on)\s+)*(?:the\s+)?(?:kids|children|guys|"
    r"everyone|everybody|folks|mate|mum|mom|dad|love|honey|darling|sweetie|babe|buddy|robot|"
    r"you|you lot|you two|boys|girls|team)$"
)


# A clause that starts with a household-work verb addressed to the robot. A shorter list than
# _CHORE's on purpose: sharing _CHORE's verbs ("fill", "empty", "wipe" ... as requests) changed
# the proposals of 2 of the 765 dev instructions, so the two lists stay apart.
_WORK_CLAUSE = re.compile(
    r"^(?:(?:please|pls|just|now|then|quick|go|and)\s+)*(?:throw|toss|bin|chuck|dump|discard|"
    r"ditch|recycle|get rid of|dispose of|put away|store|stash|chill|freeze|refrigerate|wash|"
    r"clean|rinse|scrub|dry|iron|press|heat|warm|reheat|cook|bake|toast|charge|water|hang|fold)\b"
)


# Words at the end of a clause that say how soon or how much, not what is needed ("heat up my
# soup real quick pls", "need a nap, badly", "... tonight"): they only dilute the need.
_TRAILING_FILLER = re.compile(
    r"(?:\s+(?:(?:real|really|very|so)\s+)?(?:quick|quickly|fast|badly|asap|soon)|"
    r"\s+(?:right now|right away|now|tonight|today|this evening|please|pls|plz|thanks|"
    r"thank you|for me))+$"
)


# Clause breaks inside a sentence: a comma, or and/but/so/because before a new subject.
_CLAUSE = re.compile(
    r",\s*|\s+(?:and|but|so|because)\s+(?=(?:i|i'm|im|we|it's|my)\b)|"
    r"\s+(?=(?:i need|i want|i'd like|i would like|i have to|i must|i wanna|i gotta|"
    r"can you|could you|please)\b)"
)


__all__ = [
    "Mention",
    "ParsedInstruction",
    "Relation",
    "english_lexicon",
    "parse_instruction",
    "readability",
]
