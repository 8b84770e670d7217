"""Situation frames: everyday situations whose words mislead the sentence encoder, read as the
plain need they state.

"the milk carton is empty, get rid of it" is about throwing something away, but the encoder
sees milk and proposes the refrigerator; "I might hurl" is about being sick, "the dinner
plates are piling up" about washing dishes, "coffee splashed all over my blouse" about a
stain. Each frame is a pattern over the normalized instruction and the plain need it states;
:func:`situation_needs` returns the needs of the frames an instruction matches, and the
parser adds them to the need's request (the proposer then weighs them as much as the whole
instruction). A frame names no object: the vocabulary's use phrases still decide which
objects serve the plain need.

Hand-written from everyday English (British and American) by the openfmnav project. The
situations, and some of their wordings ("hot cycle", "top rack", "handled raw chicken"), come
from failures on the tuning half of the dev5 instruction set; its frozen half, whose needs are
other needs, measures whether they carry over (see the README). The last three (mess on a face,
mess on a person, laying the table) come from failures on the tuning halves of the `dev6` sets,
and so do the hands "covered / caked in" something and soil or compost as a mess (session 14).
"""

from __future__ import annotations

import re
from collections.abc import Sequence

_DISHES = r"(?:dishes|plates|bowls|pans|pots|mugs|cups|cutlery|crockery|glasses|trays|tray|pan|pot)"
_CLOTHES = (
    r"(?:shirt|t shirt|top|blouse|trousers|jeans|pants|dress|skirt|jumper|sweater|hoodie|"
    r"uniform|kit|shorts|coat|jacket|tie|socks|clothes|sleeve|collar|knees|leggings)"
)
_FOOD = (
    r"(?:milk|meat|chicken|fish|butter|cheese|yoghurt|yogurt|leftovers|peas|ice cream|food|"
    r"groceries|shopping|salad|juice|insulin|medicine|wine|beer|champagne)"
)

# (pattern, plain need), in normalized text (lower case, no punctuation but apostrophes).
_FRAMES: tuple[tuple[str, str], ...] = (
    (
        r"\b(?:throw(?:ing|n)? (?:\w+ )?(?:away|out)|toss(?:ing)? (?:it|this|that|them|these|"
        r"those)|bin (?:it|this|that|them)|chuck(?:ing)? (?:\w+ )?(?:away|out)|"
        r"get(?:ting)? rid of|dispose of|discard|ditch (?:it|this|that|them)|"
        r"gone (?:mouldy|moldy|off|bad|rotten|stale)|past its (?:date|best)|beyond (?:saving|"
        r"repair)|need(?:s)? (?:throwing|binning|chucking)|put the (?:shards|pieces|rubbish))",
        "throw this rubbish away in the bin",
    ),
    (
        r"\b(?:throw(?:ing)? up|hurl|chunder|puke|puking|vomit|vomiting|barf|be sick|being sick|"
        r"queasy|nauseous|nausea)\b",
        "i am going to be sick",
    ),
    (
        r"\b(?:(?:dirty|crusty|greasy|grimy|mucky|filthy|used|stacked|stack of)\s+(?:\w+\s+)?"
        + _DISHES
        + r"|"
        + _DISHES
        + r" (?:are |is )?(?:piling up|stacking up|in the sink)|washing up|"
        r"wash(?:ing)? up the|wash(?:ing)? the " + _DISHES + r"|hot cycle|full load of the "
        r"(?:pots|dishes|plates)|top rack|bottom rack)\b",
        "wash the dirty dishes",
    ),
    (
        r"\b(?:stain|stains|stained|splashed \w+ (?:\w+ )?(?:on|over) (?:my|his|her|your)|"
        r"spilled \w+ (?:\w+ )?on (?:my|his|her|your)|spilt \w+ (?:\w+ )?on (?:my|his|her|your)|"
        r"(?:ketchup|coffee|wine|grease|mud|paint|ink|gravy|sauce|grass) (?:all )?(?:on|over) "
        r"(?:my|his|her|your|the) (?:\w+ )?" + _CLOTHES + r")\b",
        "wash the stain out of my clothes",
    ),
    (
        r"\b(?:(?:need|needs|has to be|have to be|got to be|must be) (?:kept )?(?:chilling|"
        r"chilled|cold|cool|refrigerated|frozen)|kept (?:cold|cool|chilled)|keep (?:it |this |"
        r"them )?(?:cold|cool|chilled)|(?:is|are) (?:already )?melting|will go off|"
        + _FOOD
        + r" (?:is |are )?going off)\b",
        "keep food cold in the fridge",
    ),
    (
        r"\b(?:scrub up|wash up before|(?:paint|mud|grease|oil|dirt|glue|jam|flour|ink) "
        r"(?:all )?(?:on|over|off) (?:my|your|his|her|their) (?:hands|fingers)|"
        r"(?:hands|fingers) (?:are |were |got )?(?:all )?(?:covered|caked|plastered|smeared|"
        r"black|filthy|grubby|grimy|mucky) (?:in|with)|"
        r"handled raw (?:chicken|meat|fish))\b",
        "wash my hands at the sink",
    ),
)
# Mess on a person, not on a thing: what washes it off serves, not the mess ("spaghetti sauce
# in her hair": not the pasta).
_MESS = (
    r"(?:mud|muck|dirt|sand|paint|ink|glue|jam|sauce|ketchup|gravy|chocolate|food|yoghurt|"
    r"yogurt|porridge|cereal|sick|vomit|poo|grease|oil|flour|glitter|slime|soot|grass|soil|"
    r"compost)"
)
_PERSON = r"(?:me|him|her|them|us|himself|herself|myself|yourself|the baby|the kids|the toddler)"
_BODY = r"(?:hair|body|legs|arms|feet|knees|head|neck|back)"
_FACE = r"(?:face|mouth|chin|cheeks|lips|nose)"
_OWNER = r"(?:my|his|her|their|your|the baby's|the kids'|the toddler's)"
_FRAMES = (
    *_FRAMES,
    (
        r"\b"
        + _MESS
        + r" (?:all )?(?:over|round|around|on|in|off) "
        + _OWNER
        + r" "
        + _FACE
        + r"\b",
        "wipe my face clean",
    ),
    (
        r"\b(?:"
        + _MESS
        + r" (?:all )?(?:over|round|around|on|in|off) (?:"
        + _OWNER
        + r" "
        + _BODY
        + r"|"
        + _PERSON
        + r")|(?:covered|caked|plastered|smeared) (?:\w+ )?(?:in|with) "
        + _MESS
        + r")\b",
        "have a bath or a shower to get myself clean",
    ),
    (
        r"\b(?:(?:lay|set|laying|setting) (?:the |out the )?(?:table|places|plates|cutlery|"
        r"knives and forks)|(?:lay|put|set) (?:the )?(?:plates|cutlery|places) out)\b",
        "set the dining table for a meal",
    ),
)
_COMPILED = tuple((re.compile(p), need) for p, need in _FRAMES)


def situation_needs(normalized: str, names: Sequence[tuple[int, int]] = ()) -> tuple[str, ...]:
    """The plain needs of the situation frames ``normalized`` matches, in table order.

    Parameters
    ----------
    normalized : str
        An instruction in :func:`~openfmnav.language.vocabulary.normalize` form.
    names : sequence of (start, end)
        Spans of object names in ``normalized``; a frame whose every match lies inside one of
        them does not count ("have we got any stain remover" is no stain on clothes).

    Returns
    -------
    tuple of str
        One plain need per matching frame ("throw this rubbish away in the bin"); empty when
        none matches.
    """
    out = []
    for pattern, need in _COMPILED:
        for m in pattern.finditer(normalized):
            if not any(a <= m.start() and m.end() <= b for a, b in names):
                out.append(need)
                break
    return tuple(out)


__all__ = ["situation_needs"]
