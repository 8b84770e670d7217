"""Reading model replies defensively.

Models wrap the JSON they were asked for in prose or code fences, leave trailing commas, use
single quotes, give scores as strings or percentages, return lists of the wrong length or
nothing at all. These functions recover what can be recovered and raise :class:`ReplyError`
(with a reason the repair prompt can quote back to the model) for the rest.
"""

from __future__ import annotations

import ast
import json
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

from openfmnav.language.rooms import canonical_room
from openfmnav.language.vocabulary import Vocabulary, load_vocabulary, normalize, parse_label
from openfmnav.types import TargetObject


class ReplyError(ValueError):
    """A model reply that does not hold the answer asked for; ``str(err)`` says why."""


_FENCE = re.compile(r"```(?:json|JSON)?\s*(.*?)```", re.DOTALL)
_TRAILING_COMMA = re.compile(r",\s*([}\]])")
_THOUGHT = re.compile(r"thought\s*:\s*(.*)", re.IGNORECASE | re.DOTALL)


def _loads(text: str) -> Any:
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        pass
    fixed = _TRAILING_COMMA.sub(r"\1", text)
    try:
        return json.loads(fixed)
    except json.JSONDecodeError:
        pass
    # Python-style literals: single quotes, True/False/None. literal_eval runs no code.
    try:
        return ast.literal_eval(fixed)
    except (ValueError, SyntaxError, MemoryError, RecursionError):
        return None


def _balanced_spans(text: str) -> list[str]:
    """Substrings that start at a '{' or '[' and end at its matching bracket, in order."""
    out: list[str] = []
    pairs = {"{": "}", "[": "]"}
    i = 0
    n = len(text)
    while i < n and len(out) < 32:
        ch = text[i]
        if ch not in pairs:
            i += 1
            continue
        stack = [pairs[ch]]
        j = i + 1
        in_str: str | None = None
        while j < n and stack:
            c = text[j]
            if in_str:
                if c == "\\":
                    j += 2
                    continue
                if c == in_str:
                    in_str = None
            elif c in "\"'":
                in_str = c
            elif c in pairs:
                stack.append(pairs[c])
            elif c == stack[-1]:
                stack.pop()
            j += 1
        if not stack:
            out.append(text[i:j])
            i = j
        else:
            i += 1
    return out


def extract_json(reply: str | None) -> Any:
    """The first JSON object or list in ``reply``, tolerating prose, fences, trailing commas.

    Raises
    ------
    ReplyError
        If the reply is empty or holds no readable JSON.
    """
    if reply is None or not str(reply).strip():
        raise ReplyError("the reply was empty")
    text = str(reply)
    candidates = [m.group(1) for m in _FENCE.finditer(text)] + [text]
    for cand in candidates:
        cand = cand.strip()
        value = _loads(cand)
        if isinstance(value, (dict, list)):
            return value
        for span in _balanced_spans(cand):
            value = _loads(span)
            if isinstance(value, (dict, list)):
                return value
    raise ReplyError("the reply held no JSON object")


def extract_thought(reply: str | None) -> str:
    """The text after ``Thought:`` and before the JSON answer, or ``""``."""
    if not reply:
        return ""
    m = _THOUGHT.search(str(reply))
    if not m:
        return ""
    body = m.group(1)
    cut = min((k for k in (body.find("{"), body.find("```")) if k >= 0), default=len(body))
    return " ".join(body[:cut].split())


def _as_float(value: Any) -> float | None:
    if isinstance(value, bool):
        return None
    if isinstance(value, (int, float)):
        f = float(value)
    elif isinstance(value, str):
        s = value.strip()
        pct = s.endswith("%")
        try:
            f = float(s.rstrip("%").strip())
        except ValueError:
            return None
        if pct:
            f /= 100.0
    elif isinstance(value, Mapping):
        for key in ("score", "value", "probability", "likelihood"):
            if key in value:
                return _as_float(value[key])
        return None
    else:
        return None
    return f if math.isfinite(f) else None


def parse_scores(reply: str | None, n: int) -> tuple[float, ...]:
    """Exactly ``n`` scores in [0, 1] from a reply like ``{"scores": [0.9, 0.1]}``.

    Accepted shapes: a list; ``{"scores": [...]}`` (or ``score``/``ratings``); an object keyed
    by area number (``{"1": 0.9, "2": 0.1}``); items as numbers, numeric strings, percentages
    or ``{"score": x}``. Values outside [0, 1] are clipped.

    Raises
    ------
    ReplyError
        If no list of scores is found, an item is not a number, or the length is not ``n``.
    """
    data = extract_json(reply)
    items: Any = data
    if isinstance(data, Mapping):
        for key in ("scores", "score", "ratings", "values"):
            if key in data:
                items = data[key]
                break
        else:
            numbered = {k: v for k, v in data.items() if str(k).strip().isdigit()}
            if numbered:
                items = [numbered[k] for k in sorted(numbered, key=lambda k: int(str(k)))]
    if isinstance(items, Mapping):
        keys = sorted(items, key=lambda k: int(str(k)) if str(k).strip().isdigit() else 0)
        items = [items[k] for k in keys]
    if not isinstance(items, list):
        raise ReplyError("the reply held no list of scores")
    values: list[float] = []
    for k, item in enumerate(items):
        f = _as_float(item)
        if f is None:
            raise ReplyError(f"score {k + 1} is not a number: {item!r}")
        values.append(min(1.0, max(0.0, f)))
    if len(values) != n:
        raise ReplyError(f"the reply gave {len(values)} scores for {n} areas")
    return tuple(values)


# Reply words for "no particular room".
_ANY_ROOM = frozenset({"any", "anywhere", "any room", "all", "none", "unknown", "everywhere"})


def _target(item: Any, vocab: Vocabulary) -> TargetObject | None:
    if isinstance(item, str):
        try:
            label = parse_label(item, vocab)
        except ValueError:
            return None
        return TargetObject(label.category, dict(label.attributes), "")
    if isinstance(item, Mapping):
        name = item.get("category") or item.get("name") or item.get("object") or ""
        if not isinstance(name, str) or not normalize(name):
            return None
        try:
            label = parse_label(name, vocab)
        except ValueError:
            return None
        attrs = dict(label.attributes)
        raw = item.get("attributes") or {}
        if isinstance(raw, Mapping):
            for k, v in raw.items():
                if isinstance(v, (str, int, float)) and normalize(str(v)):
                    attrs[normalize(str(k))] = normalize(str(v))
        reason = item.get("reason", "")
        score = _as_float(item.get("score", item.get("confidence", 1.0)))
        score = 1.0 if score is None else min(1.0, max(0.0, score))
        return TargetObject(
            label.category,
            attrs,
            str(reason) if reason else "",
            score,
            _rooms(item.get("rooms", item.get("room"))),
        )
    return None


def _rooms(raw: Any) -> tuple[str, ...]:
    """Room names from a reply's ``"rooms"`` (a list or one string; "any" or junk: none)."""
    items = [raw] if isinstance(raw, str) else raw if isinstance(raw, list) else []
    out: dict[str, None] = {}
    for r in items:
        if isinstance(r, str) and (key := canonical_room(r)) and key not in _ANY_ROOM:
            out.setdefault(key, None)
    return tuple(out)


def parse_targets(items: Any, vocabulary: Vocabulary | None = None) -> tuple[TargetObject, ...]:
    """Target objects from a JSON list of names or ``{"category", "attributes", "reason"}``."""
    return tuple(t for t, _p, _item in _targets_with_probability(items, vocabulary))


def _targets_with_probability(
    items: Any, vocabulary: Vocabulary | None = None
) -> list[tuple[TargetObject, float | None, Any]]:
    """(object, its ``probability`` or None when missing or invalid, the reply's item), the
    first of duplicates kept."""
    vocab = vocabulary or load_vocabulary()
    if not isinstance(items, list):
        raise ReplyError("the objects are not a list")
    out: dict[tuple[str, tuple[tuple[str, str], ...]], tuple[TargetObject, float | None, Any]] = {}
    for item in items:
        t = _target(item, vocab)
        if t is not None:
            key = (t.category, tuple(sorted(t.attributes.items())))
            out.setdefault(key, (t, _probability(item), item))
    return list(out.values())


# Reply keys of the probability that the person accepts the object, most specific first.
_PROBABILITY_KEYS = ("probability", "p_accept", "acceptance_probability", "p")


def _probability(item: Any) -> float | None:
    """An object's probability in [0, 1] (a number or a percentage string); None when it is
    missing or invalid (not a number, or outside [0, 1]: unlike a score it is not clipped)."""
    if not isinstance(item, Mapping):
        return None
    for key in _PROBABILITY_KEYS:
        if key in item:
            f = _as_float(item[key])
            return f if f is not None and 0.0 <= f <= 1.0 else None
    return None


def parse_proposal(reply: str | None) -> tuple[tuple[TargetObject, ...], str]:
    """(objects, thought) from a ProposeLLM reply (each object's score is its ``score``, or 1).

    Raises
    ------
    ReplyError
        If no object can be read.
    """
    objects, thought, _missing = parse_proposal_probabilities(reply, keep_scores=True)
    return objects, thought


def parse_proposal_probabilities(
    reply: str | None, *, keep_scores: bool = False
) -> tuple[tuple[TargetObject, ...], str, tuple[str, ...]]:
    """(objects, thought, missing) from a ProposeLLM reply that gives each object a
    ``probability`` (that the person accepts it): each object's score is that probability.

    An object without a valid probability (missing, not a number, outside [0, 1]) is scored its
    ``score`` if the reply gives one (clipped), else the lowest valid probability of the reply
    (it stays behind the objects rated), else 1 (none rated: the reply's order decides). It is
    named in ``missing`` unless the reply gives no object a probability key at all: that is the
    format before probabilities were asked for, read as it was, not a faulty probability.

    Raises
    ------
    ReplyError
        If no object can be read.
    """
    data = extract_json(reply)
    items: Any = data
    if isinstance(data, Mapping):
        items = next(
            (data[k] for k in ("objects", "proposals", "targets", "proposed_objects") if k in data),
            None,
        )
        if items is None and ("category" in data or "name" in data):
            items = [data]
    found = _targets_with_probability(items) if items is not None else []
    pairs = [(t, p) for t, p, _item in found]
    kept = [item for _t, _p, item in found]
    if not pairs:
        raise ReplyError("the reply proposed no object")
    valid = [p for _t, p in pairs if p is not None]
    asked = any(isinstance(i, Mapping) and any(k in i for k in _PROBABILITY_KEYS) for i in kept)
    floor = min(valid, default=1.0)
    objects: list[TargetObject] = []
    missing: list[str] = []
    for (t, p), item in zip(pairs, kept, strict=True):
        if keep_scores:
            objects.append(t)
        elif p is not None:
            objects.append(replace(t, score=round(p, 4)))
        else:
            if asked:
                missing.append(t.text)
            scored = isinstance(item, Mapping) and any(
                _as_float(item.get(k)) is not None for k in ("score", "confidence")
            )
            objects.append(t if scored else replace(t, score=floor))
    thought = extract_thought(reply)
    if not thought and isinstance(data, Mapping) and isinstance(data.get("thought"), str):
        thought = data["thought"]
    return tuple(objects), thought, tuple(missing)


def parse_settle(reply: str | None, seen: Sequence[str]) -> tuple[tuple[TargetObject, ...], str]:
    """(objects, thought) from a settle reply: the listed objects of ``seen`` it names.

    An empty list is an answer (nothing on the map serves); names not in ``seen`` are dropped.

    Raises
    ------
    ReplyError
        If the reply has no JSON object list.
    """
    data = extract_json(reply)
    items: Any = data.get("objects") if isinstance(data, Mapping) else data
    if not isinstance(items, list):
        raise ReplyError('the reply has no "objects" list')
    vocab = load_vocabulary()
    allowed = {vocab.canonical(s) for s in seen if normalize(s)}
    objects = tuple(
        o for o in parse_targets(items, vocab) if vocab.canonical(o.category) in allowed
    )
    return objects, extract_thought(reply)


def parse_discovery(
    reply: str | None,
) -> tuple[tuple[str, ...], tuple[TargetObject, ...], str]:
    """(new_objects, new_proposals, thought) from a DiscoverVLM reply.

    Raises
    ------
    ReplyError
        If the reply holds no JSON object with ``new_objects``.
    """
    data = extract_json(reply)
    if not isinstance(data, Mapping):
        raise ReplyError('the reply is not a JSON object with "new_objects"')
    raw = data.get("new_objects", data.get("objects"))
    if raw is None:
        raise ReplyError('the reply has no "new_objects" list')
    if not isinstance(raw, list):
        raise ReplyError('"new_objects" is not a list')
    vocab = load_vocabulary()
    names: dict[str, None] = {}
    for item in raw:
        t = _target(item, vocab)
        if t is not None:
            # Keep the phrase ("marble statue"): discovered labels are open-set channel names.
            names.setdefault(t.text, None)
    props_raw = data.get("new_proposals", data.get("proposals", []))
    proposals = parse_targets(props_raw if isinstance(props_raw, list) else [], vocab)
    thought = extract_thought(reply)
    return tuple(names), proposals, thought


def parse_verdict(reply: str | None) -> tuple[bool, float]:
    """VerifyVLM's ``{"answer": "yes"|"no", "confidence": c}`` as ``(is_target, confidence)``.

    ``answer`` may also be a JSON boolean; a missing or unreadable confidence is 0.5, and it is
    clipped to [0, 1].

    Raises
    ------
    ReplyError
        If the reply holds no JSON object or no yes/no answer.
    """
    data = extract_json(reply)
    if not isinstance(data, Mapping):
        raise ReplyError("the reply was not a JSON object with an answer")
    answer = data.get("answer", data.get("is_target"))
    if isinstance(answer, bool):
        yes = answer
    elif isinstance(answer, str) and normalize(answer) in ("yes", "no", "true", "false"):
        yes = normalize(answer) in ("yes", "true")
    else:
        raise ReplyError(f'"answer" must be "yes" or "no", got {answer!r}')
    conf = _as_float(data.get("confidence"))
    conf = 0.5 if conf is None else min(1.0, max(0.0, conf))
    return yes, conf
