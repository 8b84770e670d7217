"""The instruction dev set (``eval/data/dev_instructions.jsonl``): loading and the halves rule.

Each line is one JSON object ``{"id", "half", "kind", "instruction", "acceptable",
"attributes"?}``; see ``eval/data/README.md`` for who wrote it and how. The halves are made by
a fixed rule, stratified by kind (:func:`assign_halves`): within each kind the items are sorted
by the SHA-1 hex digest of their id and alternate tune, frozen, tune, ... The frozen half is for
reporting only and must never be tuned on.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

DEV_SET_PATH: Path = Path(__file__).parent / "data" / "dev_instructions.jsonl"
KINDS: tuple[str, ...] = (
    "demand",
    "where",
    "attribute",
    "objectnav",
    "relation",
    "multi",
    "unreadable",
)
HALVES: tuple[str, ...] = ("tune", "frozen")
ATTRIBUTE_KEYS: tuple[str, ...] = ("color", "not_color", "material")


@dataclass(frozen=True)
class DevItem:
    """One dev-set instruction.

    Attributes
    ----------
    id : str
        ``"dev-NNNN"``.
    half : str
        ``"tune"`` or ``"frozen"``.
    kind : str
        One of :data:`KINDS`.
    instruction : str
        The text as a user would say it.
    acceptable : tuple of str
        Object type names (singular, US English) any of which satisfies the instruction; empty
        for ``unreadable`` items (success there is a low-confidence proposal).
    attributes : mapping
        Only where the instruction asks for one: ``color`` (the proposal must carry it),
        ``not_color`` (the proposal must not carry it), ``material``.
    """

    id: str
    half: str
    kind: str
    instruction: str
    acceptable: tuple[str, ...]
    attributes: Mapping[str, str] = field(default_factory=dict)


def _item(obj: Mapping[str, Any], where: str) -> DevItem:
    try:
        item = DevItem(
            id=str(obj["id"]),
            half=str(obj.get("half", "tune")),
            kind=str(obj["kind"]),
            instruction=str(obj["instruction"]),
            acceptable=tuple(str(a) for a in obj.get("acceptable", ())),
            attributes={str(k): str(v) for k, v in (obj.get("attributes") or {}).items()},
        )
    except KeyError as exc:
        raise ValueError(f"{where}: missing field {exc.args[0]!r}") from None
    if item.half not in HALVES:
        raise ValueError(f"{where}: half {item.half!r} is not one of {HALVES}")
    if item.kind not in KINDS:
        raise ValueError(f"{where}: kind {item.kind!r} is not one of {KINDS}")
    bad = sorted(set(item.attributes) - set(ATTRIBUTE_KEYS))
    if bad:
        raise ValueError(f"{where}: attribute keys {bad} are not among {ATTRIBUTE_KEYS}")
    if item.kind != "unreadable" and not item.acceptable:
        raise ValueError(f"{where}: a {item.kind!r} item needs acceptable answers")
    return item


def load_dev_set(path: str | Path | None = None, half: str = "both") -> list[DevItem]:
    """Read a dev-set JSONL file (the packaged one by default).

    Parameters
    ----------
    path : str or Path, optional
        A JSONL file of items; blank lines are skipped.
    half : {"tune", "frozen", "both"}
        Which half to return.

    Raises
    ------
    ValueError
        For an unknown half, an unparsable line, an unknown kind or attribute key.
    """
    if half not in (*HALVES, "both"):
        raise ValueError(f"half {half!r} is not one of {(*HALVES, 'both')}")
    p = Path(path) if path is not None else DEV_SET_PATH
    items: list[DevItem] = []
    for n, line in enumerate(p.read_text(encoding="utf-8").splitlines(), start=1):
        if not line.strip():
            continue
        try:
            obj = json.loads(line)
        except json.JSONDecodeError as exc:
            raise ValueError(f"{p}:{n}: not JSON ({exc.msg})") from None
        items.append(_item(obj, f"{p}:{n}"))
    return [it for it in items if half == "both" or it.half == half]


def assign_halves(ids_by_kind: Mapping[str, Iterable[str]]) -> dict[str, str]:
    """The halves rule: within each kind, sort by ``sha1(id)`` hex and alternate tune/frozen.

    Parameters
    ----------
    ids_by_kind : mapping of kind to ids

    Returns
    -------
    dict
        id -> ``"tune"`` or ``"frozen"``.
    """
    out: dict[str, str] = {}
    for ids in ids_by_kind.values():
        ordered: Sequence[str] = sorted(ids, key=lambda i: hashlib.sha1(i.encode()).hexdigest())
        for j, i in enumerate(ordered):
            out[i] = HALVES[j % 2]
    return out
