"""Look-alike categories: what a detector asked for one object may mistake for it.

Proposer-side commonsense, written by hand from what household objects look like (shape and
size), independent of any simulator: groups of categories that share a silhouette (seats, flat
screens and frames on a wall, white box appliances, ...). The look-alikes of a category are the
other members of its groups, in group order, nearest first. Target verification
(:mod:`openfmnav.verification.verifier`) asks the detector for them too and treats a look-alike
detected at a candidate's place as evidence against the candidate.

Categories outside the vocabulary or in no group have no look-alikes (verification then relies
on repeated views alone).
"""

from __future__ import annotations

import functools

from openfmnav.language.vocabulary import Vocabulary, load_vocabulary, parse_label

#: Groups of visually similar categories (vocabulary names). Order within a group: most typical
#: member first; a category's look-alikes are listed in the order its groups are written here.
LOOKALIKE_GROUPS: tuple[tuple[str, ...], ...] = (
    ("couch", "armchair", "bench", "bed"),
    ("chair", "armchair", "stool", "bench", "ottoman"),
    ("bed", "couch", "crib"),
    ("tv", "computer", "painting", "mirror", "window"),
    ("painting", "mirror", "window", "tv", "clock"),
    ("desk", "dining table", "kitchen island", "coffee table", "counter"),
    ("dining table", "desk", "coffee table", "kitchen island"),
    ("coffee table", "ottoman", "tv stand", "nightstand"),
    ("nightstand", "dresser", "cabinet", "filing cabinet"),
    ("dresser", "cabinet", "wardrobe", "tv stand"),
    ("wardrobe", "refrigerator", "bookshelf", "cabinet"),
    ("bookshelf", "shoe rack", "cabinet"),
    ("refrigerator", "wardrobe", "dishwasher", "washing machine"),
    ("washing machine", "dryer", "dishwasher", "oven"),
    ("oven", "stove", "microwave", "dishwasher"),
    ("microwave", "toaster", "oven", "printer"),
    ("kettle", "coffee machine", "toaster", "vase"),
    ("toilet", "sink", "bathtub", "trashcan"),
    ("sink", "toilet", "bathtub"),
    ("bathtub", "shower", "sink"),
    ("towel", "blanket", "curtain", "rug"),
    ("pillow", "blanket", "toy"),
    ("trashcan", "laundry basket", "vase"),
    ("plant", "vase", "lamp"),
    ("lamp", "fan", "coat rack"),
    ("treadmill", "exercise bike", "bicycle"),
    ("piano", "desk", "fireplace"),
    ("speaker", "radiator", "air conditioner"),
    ("clock", "globe", "painting"),
    ("computer", "tv", "printer"),
)


@functools.lru_cache(maxsize=256)
def _lookalikes(category: str, limit: int) -> tuple[str, ...]:
    out: dict[str, None] = {}
    for group in LOOKALIKE_GROUPS:
        if category in group:
            for other in group:
                if other != category:
                    out.setdefault(other, None)
    return tuple(out)[:limit]


def lookalikes(label: str, vocabulary: Vocabulary | None = None, limit: int = 4) -> list[str]:
    """Categories that may be mistaken for ``label`` (canonical vocabulary names).

    Parameters
    ----------
    label : str
        A label phrase (``"sofa"``, ``"red chair"``); attributes are ignored.
    vocabulary : Vocabulary, optional
        For canonical names (default: the packaged one).
    limit : int
        At most this many, nearest first.

    Returns
    -------
    list of str
        Empty for a label with no category word or no group.
    """
    if limit < 0:
        raise ValueError(f"limit must be >= 0, got {limit!r}")
    try:
        category = parse_label(label, vocabulary or load_vocabulary()).category
    except ValueError:
        return []
    return list(_lookalikes(category, limit))


__all__ = ["LOOKALIKE_GROUPS", "lookalikes"]
