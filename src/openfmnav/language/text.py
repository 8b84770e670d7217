"""Checking instructions and reading frontier areas (records, or descriptions a caller wrote)."""

from __future__ import annotations

import logging
import re

from openfmnav.language.vocabulary import normalize
from openfmnav.types import AreaDescription

log = logging.getLogger(__name__)

_DESCRIPTION = re.compile(r"^\s*this area contains\s+(.*?)\s*\.?\s*$", re.IGNORECASE | re.DOTALL)
_NOTHING = {"", "nothing", "no objects", "nothing known", "unknown objects", "nothing yet"}
_NEGATION = re.compile(r"^(.*?)\s+(?:that|which) (?:is|are) not\s+(.+)$", re.IGNORECASE)
_ARTICLES = {"a", "an", "the", "some"}


def clean_instruction(instruction: object, max_chars: int = 2000) -> str:
    """Validate a user instruction and bound its length.

    Parameters
    ----------
    instruction : str
        Free-form text from the user.
    max_chars : int
        Longer instructions are cut to this many characters (a warning is logged).

    Returns
    -------
    str
        The instruction with surrounding whitespace removed and inner runs of whitespace kept.

    Raises
    ------
    ValueError
        If ``instruction`` is not a string or is empty or only whitespace.
    """
    if not isinstance(instruction, str):
        raise ValueError(f"instruction must be a string, got {type(instruction).__name__}")
    text = instruction.strip()
    if not text:
        raise ValueError(f"instruction is empty or only whitespace: {instruction[:40]!r}")
    if len(text) > max_chars:
        log.warning("instruction of %d characters truncated to the first %d", len(text), max_chars)
        text = text[:max_chars].rstrip()
    return text


def parse_description(description: str) -> list[str] | None:
    """Object names in a frontier description ``"This area contains A, B and C."``.

    Returns
    -------
    list of str or None
        The names, normalized, in order (``[]`` for ``"This area contains nothing."``);
        None if ``description`` does not follow the template.
    """
    m = _DESCRIPTION.match(str(description))
    if m is None:
        return None
    body = m.group(1)
    parts = re.split(r",\s*|\s+and\s+", body)
    names = [normalize(re.sub(r"^(?:a|an|the|some)\s+", "", p.strip(), flags=re.I)) for p in parts]
    names = [n for n in names if n]
    if len(names) == 1 and names[0] in _NOTHING:
        return []
    return names


def split_negation(name: str) -> tuple[str, tuple[str, ...]]:
    """Split ``"toilet that is not beige"`` into ``("toilet", ("beige",))``.

    Frontier descriptions name a seen instance of an attributed goal's category this way (see
    :mod:`openfmnav.exploration.attributes`); several values are joined with ``or``.

    >>> split_negation("toilet that is not beige or white")
    ('toilet', ('beige', 'white'))
    >>> split_negation("bathtub")
    ('bathtub', ())
    """
    m = _NEGATION.match(str(name).strip())
    if m is None:
        return str(name).strip(), ()
    values = tuple(v.strip() for v in re.split(r"\s+or\s+|,\s*", m.group(2)) if v.strip())
    return m.group(1).strip(), values


def _object_name(name: str) -> str:
    # Normalized as the names of a written description are: a leading article dropped.
    words = normalize(name).split()
    if len(words) > 1 and words[0] in _ARTICLES:
        words = words[1:]
    return " ".join(words)


def area_objects(area: AreaDescription | str) -> list[tuple[str, tuple[str, ...]]] | None:
    """``(name, not_values)`` of each object of a frontier area, normalized, in order.

    An :class:`~openfmnav.types.AreaDescription` is read from its objects (nothing is parsed);
    a string a caller wrote is read once with :func:`parse_description` and
    :func:`split_negation`.

    Returns
    -------
    list of (str, tuple of str) or None
        ``[("toilet", ("beige",)), ("bathtub", ())]``; ``[]`` for an area with no objects;
        None for a string that does not follow the template.

    >>> from openfmnav.types import AreaObject
    >>> area_objects(AreaDescription.of([AreaObject("Toilet", ("beige",)), "bathtub"]))
    [('toilet', ('beige',)), ('bathtub', ())]
    >>> area_objects("This area contains toilet that is not beige and bathtub.")
    [('toilet', ('beige',)), ('bathtub', ())]
    """
    if isinstance(area, AreaDescription):
        out = []
        for o in area.objects:
            name = _object_name(o.name)
            if name:
                values = tuple(v for v in (normalize(v) for v in o.not_values) if v)
                out.append((name, values))
        return out
    names = parse_description(area)
    return None if names is None else [split_negation(n) for n in names]
