"""Pass 4 of reading an instruction: what the person wants of the things named.

Whether they ask where a thing is kept, want the thing itself, state a problem with it, ask for
household work on it, only mention it, or place it somewhere (then the destination is the
target); which named furniture a quality word rules out; which things are said to be dirty.
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass

from openfmnav.language.attribute_phrases import _ATTR_KIND
from openfmnav.language.frames import situation_needs
from openfmnav.language.lexicon import name_words
from openfmnav.language.mentions import _DETERMINERS, _RELATIONS
from openfmnav.language.parsed import Mention, Relation
from openfmnav.language.surface import Surface
from openfmnav.language.vocabulary import Vocabulary

_FIND_VERB = re.compile(
    r"\b(?:find|locate|look for|looking for|search for|go to|navigate to|head to|walk to|"
    r"take me to|bring me to|lead me to|guide me to|where is|where's|where are|show me|get me|"
    r"fetch|bring me|get to)\b"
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


_MODIFIED = re.compile(
    r"\b(?:the|a|an|my|our|your|this|that|these|those|his|her|their)\s+((?:[a-z']+\s+){1,3})$"
)


# Kinds of things a quality word can rule out as named ("a comfy seat" is not any chair); a
# small thing or a textile named with one is what is wanted ("comfortable shoes").
_QUALITY_ASKED_KINDS = frozenset({"furniture", "fixture"})


@dataclass(frozen=True)
class Intent:
    """What pass 4 read (the flags are those of :class:`~.parsed.ParsedInstruction`).

    Attributes
    ----------
    mentions, relations : tuple
        The targets and context after the quality check and the placing destination.
    unmet : tuple of str
        Furniture ruled out by a quality it lacks ("his comfy seat": not any chair).
    situations : tuple of str
        The plain needs of the situation frames the text matches (:mod:`.frames`).
    needs_reading : bool
        The request is read as a need (no thing named, a problem, a chore, a thing only
        mentioned, or a first-person activity).
    """

    mentions: tuple[Mention, ...]
    relations: tuple[Relation, ...]
    unmet: tuple[str, ...]
    where_kept: bool
    place_asked: bool
    wanted: bool
    problem: bool
    personal: bool
    mentioned_only: bool
    asks_unnamed: bool
    situations: tuple[str, ...]
    soiled: tuple[str, ...]
    needs_reading: bool


def read_intent(
    surface: Surface,
    mentions: list[Mention],
    relations: list[Relation],
    raw_mentions: tuple[tuple[int, int, str], ...],
    vocabulary: Vocabulary,
    lex: frozenset[str],
) -> Intent:
    """Pass 4: what is wanted of the things ``mentions`` names in ``surface.norm``."""
    norm = surface.norm
    question = surface.question
    imperative = surface.imperative
    personal = bool(_PERSONAL.search(norm))
    finding = bool(_FIND_VERB.search(norm))
    # Furniture asked for by a quality it lacks ("his comfy seat": not any chair) is no target:
    # the instruction is a need, ranked with the quality (the vocabulary's qualities), and the
    # plain thing named is ruled out ("a comfy seat" is one that a plain chair is not).
    kept = _without_unmet_qualities(norm, mentions, vocabulary)
    unmet = tuple(m.category for m in mentions if m not in kept)
    mentions = kept
    where_kept = bool(mentions) and bool(_WHERE_KEPT.search(norm)) and not _only_where_to_do(norm)
    if mentions and relations:
        mentions, relations = _destination(norm, mentions, relations, list(raw_mentions))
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
    situations = situation_needs(norm, [m.span for m in mentions]) if surface.readable else ()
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
    needs_reading = (
        not mentions
        or problem
        or chore
        or mentioned_only
        or (personal and not finding and not where_kept)
    )
    return Intent(
        mentions=tuple(mentions),
        relations=tuple(relations),
        unmet=unmet,
        where_kept=where_kept,
        place_asked=place_asked,
        wanted=wanted,
        problem=problem,
        personal=personal,
        mentioned_only=mentioned_only,
        asks_unnamed=asks_unnamed,
        situations=tuple(situations),
        soiled=_soiled(norm, mentions, vocabulary),
        needs_reading=needs_reading,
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
