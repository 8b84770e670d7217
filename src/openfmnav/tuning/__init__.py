"""Every tuned number of the agent's decisions, read from one data file.

:file:`decisions.yaml` (next to this module) holds one entry per decision constant of the code,
keyed ``<module>.<name>`` (``need_ranker.also_needs_discount``), each with its ``value``, an
``origin`` (:data:`ORIGINS`), a one-line ``source`` (swept over which values on which data,
fitted on what, from which paper, or set by hand and from which trace) and what it ``decides``.
A module reads its number once, at import::

    ALSO_NEEDS_DISCOUNT = tuned("need_ranker.also_needs_discount")

so the constant keeps its name and the rest of the code is unchanged. Config keys
(``agent.verify_*`` and the like) are not here: they live in the config sections, which a run
may override; these numbers are not run options.

``python -m openfmnav.tuning`` prints the entries still set by hand as a markdown table.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from importlib import resources
from typing import Any

__all__ = ["DATA_FILE", "ORIGINS", "Entry", "entries", "hand_table", "tuned", "tuned_int"]

#: The data file, relative to this package.
DATA_FILE = "decisions.yaml"
#: Where a value came from: a sweep over recorded values, a fit to data, a paper, set by hand
#: (looking at traces or by judgement, no sweep recorded), or computed from other entries.
ORIGINS: tuple[str, ...] = ("swept", "fitted", "paper", "hand", "derived")
_FIELDS = frozenset({"value", "origin", "source", "decides"})


@dataclass(frozen=True)
class Entry:
    """One tuned number.

    Attributes
    ----------
    key : str
        ``<module>.<name>``, e.g. ``"need_ranker.also_needs_discount"``.
    value : float or int
        The number, exactly as the code used it before it moved here (units in the key's name).
    origin : str
        One of :data:`ORIGINS`.
    source : str
        One line: what it was swept over or fitted on, or who set it from what.
    decides : str
        One line: what the number decides.
    """

    key: str
    value: float | int
    origin: str
    source: str
    decides: str


def _path() -> str:
    return str(resources.files(__package__).joinpath(DATA_FILE))


def _entry(key: Any, raw: Any, where: str) -> Entry:
    if not isinstance(key, str) or key.count(".") != 1:
        raise ValueError(f"{where}: key {key!r} must be '<module>.<name>'")
    if not isinstance(raw, dict) or set(raw) != _FIELDS:
        have = sorted(raw) if isinstance(raw, dict) else type(raw).__name__
        raise ValueError(f"{where}: {key} must have exactly {sorted(_FIELDS)}, not {have}")
    value = raw["value"]
    # bool is an int in Python; a YAML 1e-9 (no dot) loads as a string: both are mistakes.
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{where}: {key}.value {value!r} is not a number")
    if raw["origin"] not in ORIGINS:
        raise ValueError(f"{where}: {key}.origin {raw['origin']!r} is not one of {ORIGINS}")
    for field in ("source", "decides"):
        if not isinstance(raw[field], str) or not raw[field].strip():
            raise ValueError(f"{where}: {key}.{field} must be a non-empty line")
    return Entry(key, value, raw["origin"], raw["source"].strip(), raw["decides"].strip())


@functools.cache
def entries() -> dict[str, Entry]:
    """All entries of :file:`decisions.yaml`, by key, in file order (read once).

    Raises
    ------
    ValueError
        If an entry lacks a field, has an unknown origin or a value that is not a number.
    openfmnav.yaml_io.DuplicateKeyError
        If a key is written twice.
    """
    from openfmnav.yaml_io import load_yaml  # refuses a key written twice

    where = _path()
    data = load_yaml(resources.files(__package__).joinpath(DATA_FILE).read_text("utf-8"))
    if not isinstance(data, dict):
        raise ValueError(f"{where}: expected a mapping of '<module>.<name>' entries")
    return {key: _entry(key, raw, where) for key, raw in data.items()}


def _get(key: str) -> float | int:
    try:
        return entries()[key].value
    except KeyError:
        raise KeyError(f"no tuned number {key!r} in {_path()}") from None


def tuned(key: str) -> float:
    """The float value of ``key`` (e.g. ``"need_ranker.also_needs_discount"``).

    Raises
    ------
    KeyError
        If ``key`` is not in :file:`decisions.yaml` (the message names the key and the file).
    TypeError
        If its value is written as an integer (use :func:`tuned_int`; ``2`` and ``2.0`` are
        different constants to the code that reads them).
    """
    value = _get(key)
    if not isinstance(value, float):
        raise TypeError(f"{key} = {value!r} in {_path()} is an int: read it with tuned_int")
    return value


def tuned_int(key: str) -> int:
    """The integer value of ``key`` (a count of steps, cells, ...); see :func:`tuned`.

    Raises
    ------
    KeyError
        If ``key`` is not in :file:`decisions.yaml`.
    TypeError
        If its value is written as a float.
    """
    value = _get(key)
    if not isinstance(value, int):
        raise TypeError(f"{key} = {value!r} in {_path()} is a float: read it with tuned")
    return value


def hand_table() -> str:
    """The entries set by hand as a markdown table (key, value, what it decides), with a
    count line: what the README lists as still to be swept or fitted."""
    all_entries = entries()
    hand = [e for e in all_entries.values() if e.origin == "hand"]
    lines = [
        f"{len(hand)} of {len(all_entries)} decision constants are still set by hand "
        f"(`src/openfmnav/tuning/{DATA_FILE}`; `python -m openfmnav.tuning` prints this table).",
        "",
        "| key | value | what it decides |",
        "|---|---|---|",
    ]
    lines += [f"| `{e.key}` | {e.value!r} | {e.decides} |" for e in hand]
    return "\n".join(lines) + "\n"
