"""Frontier labels that name another instance of an attributed goal ("a toilet that is not beige").

With a goal such as "beige toilet" the agent asks the detector for ``"beige toilet"`` and, as a
prior object, for ``"toilet"``. A toilet mapped under ``"toilet"`` with no ``"beige toilet"``
detection at the same place was looked at and judged another colour (had it been beige, it
would be a goal on the map and no frontier would be scored). A frontier description that said
only "This area contains toilet." read as an exact match of the goal's category, and the agent
spent its step budget around the toilets it had already rejected (``sim-val-v2-0019``, ``-0064``,
``-0089``). :func:`mark_other_instances` marks such labels as objects that lack the goal's
values (:class:`openfmnav.types.AreaObject`, ``not_values=("beige",)``): a language model reads
them as ``"toilet that is not beige"``, the offline reasoner reads the values themselves.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from openfmnav.labels import normalize_label as _norm
from openfmnav.types import NOT_PHRASE, AreaObject

__all__ = ["NOT_PHRASE", "AttributedGoal", "attributed_goals", "mark_other_instances"]


@dataclass(frozen=True)
class AttributedGoal:
    """One goal object with attributes.

    Attributes
    ----------
    text : str
        The label the detector is asked for, e.g. ``"beige toilet"`` (normalized, lower case).
    category : str
        Its category, e.g. ``"toilet"``.
    values : tuple of str
        Attribute values, e.g. ``("beige",)``.
    """

    text: str
    category: str
    values: tuple[str, ...]


def attributed_goals(proposals: Iterable[object]) -> list[AttributedGoal]:
    """The proposals with attributes (``TargetObject``-like: ``category``, ``attributes``)."""
    out: list[AttributedGoal] = []
    for p in proposals:
        attrs = getattr(p, "attributes", None)
        category = _norm(str(getattr(p, "category", "") or ""))
        if not category or not isinstance(attrs, Mapping) or not attrs:
            continue
        values = tuple(_norm(str(v)) for v in attrs.values() if _norm(str(v)))
        if not values:
            continue
        text = getattr(p, "text", None)
        label = _norm(text) if isinstance(text, str) else _norm(" ".join([*values, category]))
        out.append(AttributedGoal(label, category, values))
    return out


def _same_category(label: str, category: str) -> bool:
    # Map channel keys are the prompt texts: the bare category ("toilet", a prior object) or an
    # attributed label ending in it ("white toilet", another proposal).
    return label == category or label.endswith(" " + category)


def mark_other_instances(
    labels: Sequence[str], goals: Sequence[AttributedGoal]
) -> list[AreaObject]:
    """``labels`` as area objects, each same-category label of an attributed goal marked as
    another instance.

    Parameters
    ----------
    labels : sequence of str
        Map labels near a frontier (the channel keys, e.g. ``("toilet", "bathtub")``).
    goals : sequence of AttributedGoal
        The attributed goal objects (from :func:`attributed_goals`).

    Returns
    -------
    list of AreaObject
        One per label, in order; a label of a goal's category gets the goal values it lacks as
        ``not_values`` (several goals of one category: all their values; rendered
        ``"<label> that is not <a> or <b>"``), unless that goal's own label is among ``labels``
        too (the goal itself is mapped there; nothing is marked for it).

    >>> g = [AttributedGoal("beige toilet", "toilet", ("beige",))]
    >>> [str(o) for o in mark_other_instances(["toilet", "bathtub"], g)]
    ['toilet that is not beige', 'bathtub']
    >>> mark_other_instances(["toilet", "beige toilet"], g)[0]
    AreaObject(name='toilet', not_values=())
    """
    keys = [_norm(lb) for lb in labels]
    present = set(keys)
    out: list[AreaObject] = []
    for raw, key in zip(labels, keys, strict=True):
        missing: list[str] = []
        for g in goals:
            if g.text in present or key == g.text or not _same_category(key, g.category):
                continue
            for v in g.values:
                if v not in missing and v not in key.split():
                    missing.append(v)
        out.append(AreaObject(raw, tuple(missing)))
    return out
