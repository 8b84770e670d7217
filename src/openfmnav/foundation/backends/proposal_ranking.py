"""The offline ProposeLLM's ranking of vocabulary objects for a need (pure functions).

Inputs are the use-phrase similarities of every vocabulary entry to the need (one float per
entry, as :class:`~openfmnav.foundation.backends.need_ranker.NeedRanker` gives them); outputs
are ``(name, score)`` rankings with scores in [0, 1], the best at 1.
:class:`~openfmnav.foundation.backends.embedding_proposer.EmbeddingProposer` uses them.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from openfmnav.language.vocabulary import HANDLED_KINDS, VocabEntry, normalize
from openfmnav.tuning import tuned, tuned_int

# A need is served by an object whose use-phrase similarity is at least this (else top-1 only).
MIN_PROPOSAL_SCORE = tuned("proposal_ranking.min_proposal_score")
# Similarity gap to the best need match over which a proposal's score falls from 1 to 0.
SCORE_SPREAD = tuned("proposal_ranking.score_spread")
# Kinds of instruments/places that perform an activity, and the similarity margin an
# instrument may be behind a named object and still lead (EmbeddingProposer._activity).
INSTRUMENT_KINDS = frozenset({"appliance", "fixture", "furniture"})
INSTRUMENT_MARGIN = tuned("proposal_ranking.instrument_margin")
# An appliance, fixture or furniture does the work itself (a dishwasher loads the dishes, a
# wardrobe holds hung clothes, a piano plays music), where a thing handled only helps (dish soap,
# a hanger). In a need's ranking such a doer is ranked as if its use similarity were DOER_LEAD
# higher (the margin of INSTRUMENT_MARGIN): a smaller thing leads only when it serves the need
# clearly better. A handled thing named after a tool ("printer paper", "dishwasher tablet") is
# that tool's consumable or accessory: it ranks DOER_LEAD behind the tool (kind device too)
# when the instruction does not name the tool itself.
DOER_LEAD = INSTRUMENT_MARGIN
DOER_KINDS = INSTRUMENT_KINDS | {"decor"}
TOOL_KINDS = INSTRUMENT_KINDS | {"device"}
# A need-ranked object's reason lists this many of its uses (then its phrase closest to the need).
REASON_USES = tuned_int("proposal_ranking.reason_uses")


def _relative(best: float, s: float) -> float:
    """Score in [0, 1] of similarity ``s`` against the best one (see :data:`SCORE_SPREAD`)."""
    return round(float(np.clip(1.0 - (best - s) / SCORE_SPREAD, 0, 1)), 3)


def rank_in_band(
    scores: np.ndarray, entries: Sequence[VocabEntry], top_k: int, margin: float
) -> list[tuple[str, float]]:
    """Up to ``top_k`` entries, best first, with their similarity: the best one, then those
    within ``margin`` of it and at least :data:`MIN_PROPOSAL_SCORE`.

    Parameters
    ----------
    scores : np.ndarray
        (len(entries),) float similarities.
    entries : sequence of VocabEntry
    top_k : int
    margin : float
        The proposal margin (``RoleConfig.proposal_margin``).
    """
    order = np.argsort(-scores, kind="stable")
    best = float(scores[order[0]])
    keep: list[tuple[str, float]] = []
    for i in order[:top_k]:
        s = float(scores[i])
        if keep and (s < best - margin or s < MIN_PROPOSAL_SCORE):
            break
        keep.append((entries[int(i)].name, s))
    return keep


def rank_scored(
    scores: np.ndarray, entries: Sequence[VocabEntry], k: int
) -> list[tuple[str, float]]:
    """The ``k`` best entries, each scored ``1 - (best - s) / SCORE_SPREAD`` (clipped to
    [0, 1]), so an object within the proposal margin of the best keeps most of the score."""
    order = np.argsort(-scores, kind="stable")[:k]
    best = float(scores[order[0]])
    return [(entries[int(i)].name, _relative(best, float(scores[i]))) for i in order]


def doer_mask(entries: Sequence[VocabEntry]) -> np.ndarray:
    """(len(entries),) float: 1 for an appliance, fixture, furniture or decor, else 0."""
    return np.asarray([float(e.kind in DOER_KINDS) for e in entries])


def need_ranking(
    raw: np.ndarray,
    entries: Sequence[VocabEntry],
    need: str,
    k: int,
    excluded: Sequence[str] = (),
    doers: np.ndarray | None = None,
) -> list[tuple[str, float, float]]:
    """(name, score in [0, 1], raw similarity) of the ``k`` best entries for ``need``, entries
    named in ``excluded`` left out (the score is relative to the best one kept).

    Parameters
    ----------
    raw : np.ndarray
        (len(entries),) float use similarities to the need.
    entries : sequence of VocabEntry
    need : str
        The need's text (a tool it names keeps its accessories level with it).
    k : int
    excluded : sequence of str
    doers : np.ndarray, optional
        :func:`doer_mask` of ``entries``: rank doers first (each ranked and scored as if its
        similarity were :data:`DOER_LEAD` higher, a tool's accessories :data:`DOER_LEAD`
        behind the tool; see :func:`accessories_behind`). The raw similarity returned is the
        unadjusted one.
    """
    key = raw + DOER_LEAD * doers if doers is not None else raw
    pool = [
        int(i)
        for i in np.argsort(-key, kind="stable")[: k + len(excluded) + 5]
        if entries[int(i)].name not in excluded
    ]
    if doers is not None:
        key = accessories_behind(key, pool, need, entries)
        pool.sort(key=lambda i: -float(key[i]))
    order = pool[:k]
    best = float(key[order[0]])
    return [(entries[i].name, _relative(best, float(key[i])), float(raw[i])) for i in order]


def accessories_behind(
    key: np.ndarray, pool: Sequence[int], need: str, entries: Sequence[VocabEntry]
) -> np.ndarray:
    """``key`` with each handled thing of ``pool`` named after a tool of ``pool`` (its
    first words are the tool's name: "printer paper", printer) set :data:`DOER_LEAD` behind
    that tool, unless ``need`` names the tool ("refill the printer with paper")."""
    words = f" {normalize(need)} "
    tools = [
        i for i in pool if entries[i].kind in TOOL_KINDS and f" {entries[i].name} " not in words
    ]
    out = key.copy()
    for i in pool:
        if entries[i].kind not in HANDLED_KINDS:
            continue
        for t in tools:
            if entries[i].name.startswith(entries[t].name + " "):
                out[i] = min(out[i], key[t] - DOER_LEAD)
    return out


def use_reason(entry: VocabEntry, closest: str | None) -> str:
    """Why ``entry`` serves: its first :data:`REASON_USES` uses, and its phrase ``closest`` to
    the need when that is not one of them ("used to take a bath, soak in warm water; closest:
    have a relaxing soak")."""
    uses = [u.strip() for u in entry.uses.split(",") if u.strip()][:REASON_USES]
    reason = f"used to {', '.join(uses)}" if uses else ""
    if closest and closest not in uses:
        reason = f"{reason}; closest: {closest}" if reason else f"closest: {closest}"
    return reason
