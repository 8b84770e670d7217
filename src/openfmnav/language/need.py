"""Pass 5 of reading an instruction: the need, in words.

The request with its frames removed, clause by clause ("i'm exhausted, i need to lie down" ->
"i'm exhausted. lie down"), the clauses that carried a frame (the request), what comes along
with an activity dropped from the request ("sit with my coffee" -> "sit"), and things ruled out
removed from the need.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from openfmnav.language.lexicon import literal
from openfmnav.language.surface import Surface
from openfmnav.language.vocabulary import normalize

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


# An activity of resting or bathing followed by what comes along ("sit with my coffee", "a long
# soak with a glass of prosecco"): group "keep" is the activity. Not "curl up": alone, the
# encoder reads it as curling hair.
_ACCOMPANIMENT = re.compile(
    r"(?P<keep>\b(?:sit|sit down|soak|bath|bathe|relax|chill|unwind|lie|lie down|"
    r"snuggle|snuggle up|cosy up|cozy up|put my feet up|lounge|rest|nap|watch \w+(?: \w+)?)"
    r"\b[^,.]*?)\s+with\s+(?:a|an|the|my|some|his|her|our|your|their)\b[^,.]*"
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


@dataclass(frozen=True)
class Need:
    """What pass 5 read: the ``need`` and the ``request`` (its clauses with a frame)."""

    need: str
    request: str


def read_need(
    surface: Surface, situations: tuple[str, ...], excluded_words: tuple[str, ...]
) -> Need:
    """Pass 5: the need of ``surface`` (see the module docstring)."""
    fixed = dict(surface.typos)
    need, request = _strip_frame(
        [
            ", ".join(
                literal(" ".join(fixed.get(w, w) for w in normalize(c).split()))
                if surface.readable
                else normalize(c)
                for c in p.split(",")
                if normalize(c)
            )
            for p in surface.pieces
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
    return Need(need, request)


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
