"""Pass 3 of reading an instruction: a thing the vocabulary lacks.

When no vocabulary name was found, a short English noun phrase after a find or where verb ("find
the ukulele", "where is my passport?") or a bare noun phrase ("the mug that is red") is taken as
the thing asked for, unless it is a person, a place, a pronoun or has a verb in it.
"""

from __future__ import annotations

import re

from openfmnav.language.attribute_phrases import _ATTR_RE, _post_attributes
from openfmnav.language.mentions import _DETERMINERS
from openfmnav.language.parsed import Mention
from openfmnav.language.vocabulary import Vocabulary, normalize, parse_label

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


def guess_thing(
    norm: str, vocabulary: Vocabulary, lex: frozenset[str], rooms: tuple[str, ...]
) -> Mention | None:
    """Pass 3: the thing an instruction with no vocabulary name asks for, or None."""
    found = _OPEN_SET.search(norm) or _NOUN_PHRASE.match(norm)
    phrase = found.group(1).strip() if found else ""
    phrase = _THING_TAIL.sub("", phrase)
    words = phrase.split()
    if not (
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
        return None
    try:
        label = parse_label(_singular(phrase), vocabulary)
    except ValueError:
        return None
    if label.category in _DETERMINERS:
        return None
    if found is not None:
        extra = _post_attributes(norm[found.end(1) :])
        label = type(label)(label.category, {**extra, **label.attributes})
    return Mention(
        label.category,
        dict(label.attributes),
        {},
        phrase.endswith("s"),
        vocabulary.get(label.category) is not None,
        found.span(1) if found else (0, 0),
    )
