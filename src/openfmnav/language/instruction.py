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
reports with a low confidence instead of guessing. It runs five passes, each a module of its own
with the regular expressions it uses, each returning a typed result:

1. :func:`~.surface.read_surface` (:class:`~.surface.Surface`): sentences, question or command,
   confidence, typo repair, idioms;
2. :func:`~.mentions.read_mentions` (:class:`~.mentions.MentionsRead`): the vocabulary things
   named, their attributes and negations, relations to landmarks and rooms, things ruled out
   (the constraint phrases, several negated colours and what a relation phrase's object is, in
   :mod:`~.constraint_phrases`);
3. :func:`~.open_set.guess_thing` (a :class:`~.parsed.Mention` or None): a thing the
   vocabulary lacks, when nothing else is named;
4. :func:`~.intent.read_intent` (:class:`~.intent.Intent`): where-kept, wanted, problem,
   chore, only mentioned, placing destination, dirty things;
5. :func:`~.need.read_need` (:class:`~.need.Need`): the need and the request, in words.
"""

from __future__ import annotations

from openfmnav.language.intent import read_intent
from openfmnav.language.lexicon import _rooms, english_lexicon, readability
from openfmnav.language.mentions import read_mentions
from openfmnav.language.need import read_need
from openfmnav.language.open_set import guess_thing
from openfmnav.language.parsed import Mention, ParsedInstruction, Relation
from openfmnav.language.surface import read_surface
from openfmnav.language.vocabulary import Vocabulary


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
    surface = read_surface(text, vocabulary, lex)
    rooms = _rooms(vocabulary)
    named = read_mentions(surface.norm, vocabulary, rooms)
    mentions = list(named.mentions)
    if not mentions:
        guessed = guess_thing(surface.norm, vocabulary, lex, rooms)
        if guessed is not None:
            mentions.append(guessed)
    intent = read_intent(surface, mentions, list(named.relations), named.raw, vocabulary, lex)
    need = request = ""
    if intent.needs_reading:
        read = read_need(surface, intent.situations, named.excluded_words)
        need, request = read.need, read.request
    targets = intent.mentions
    return ParsedInstruction(
        text=surface.raw,
        normalized=surface.norm,
        targets=targets,
        context=intent.relations,
        need=need,
        where_kept=intent.where_kept,
        place_asked=intent.place_asked,
        plural=any(t.plural for t in targets),
        question=surface.question or surface.raw.lower().rstrip().endswith("?"),
        imperative=surface.imperative,
        first_person=intent.personal,
        sentences=surface.sentences,
        typos=surface.typos,
        confidence=round(surface.confidence, 3),
        problem=intent.problem,
        excluded=tuple(dict.fromkeys((*named.excluded, *intent.unmet))),
        request=request if request != need else "",
        wanted=intent.wanted,
        situation=bool(intent.situations),
        mentioned_only=intent.mentioned_only,
        asks_unnamed=intent.mentioned_only and intent.asks_unnamed,
        soiled=intent.soiled,
    )


__all__ = [
    "Mention",
    "ParsedInstruction",
    "Relation",
    "english_lexicon",
    "parse_instruction",
    "readability",
]
