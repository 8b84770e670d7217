"""Remembered objects across goals: old evidence fades, and an object gone from its place is
dropped.

Between goals of one house (:meth:`openfmnav.agent.OpenFMNavAgent.new_task`) the agent keeps
its verification candidates. Two rules make that memory honest about time and change; neither
acts within one episode (every candidate of an episode was detected in it), so the single-goal
benchmarks are unchanged.

* **Decay** (:func:`decay_evidence`, at each goal boundary): the log-likelihood ratio of a
  candidate counts ``0.5 ** (u / agent.memory_half_life_steps)``, where ``u`` is the number of
  steps, counted across goals, since its last detection. Applied goal by goal (an exponential
  forgets the same whether applied once or in pieces), so it needs no state beyond the
  candidate's own ``last_hit_step``, which the map file keeps. A confirmed candidate whose
  evidence falls below its accept bound becomes an open candidate again: it is still driven to
  (it keeps its views, so it is not "weak"), but a freshly confirmed object of the same label
  comes first (the goal choice ranks confirmed objects before unconfirmed ones), and the next
  detection of it re-confirms it. Evidence against (a rejected look-alike) fades the same way
  towards "no evidence"; the rejection itself stands until views revive the candidate.
* **Drop** (:func:`forget_unseen`, every step): a candidate not detected since an earlier goal
  that is in view again (in the picture, within ``agent.verify_view_m``, large enough, not
  hidden behind a nearer surface: the verifier's own test for negative evidence) and not
  detected there, in :data:`DROP_AFTER_VIEWS` views, is removed: its candidate is deleted and
  its label's map scores around it are cleared, so the agent does not drive there again. A
  detection of its label at its place resets the count. The map alone already fades a label's
  scores where it is seen and not detected (``map.score_decay``); the drop also forgets the
  evidence, which the dominance rule would otherwise keep confirming at an empty place.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from openfmnav.tuning import tuned_int
from openfmnav.types import Observation
from openfmnav.verification.geometry import in_view
from openfmnav.verification.state import Candidate
from openfmnav.verification.verifier import ASSOCIATE_M, TargetVerifier

if TYPE_CHECKING:
    from openfmnav.mapping.vssm import VSSM

#: Views of a remembered object's place without a detection after which it is dropped.
DROP_AFTER_VIEWS = tuned_int("remembered.drop_after_views")
#: The least positive float32 score: a dropped object's blobs are its cells scoring above 0.
ANY_SCORE = float(np.finfo(np.float32).tiny)


def decay_factor(steps: float, half_life_steps: float) -> float:
    """``0.5 ** (steps / half_life_steps)``; 1 for no steps or a half-life of 0 (off)."""
    if half_life_steps <= 0 or steps <= 0:
        return 1.0
    return float(0.5 ** (steps / half_life_steps))


def decay_evidence(verifier: TargetVerifier, cands: Sequence[Candidate], steps_done: int) -> None:
    """Fade the evidence of candidates not detected during the goal that ended (in place).

    Parameters
    ----------
    verifier : TargetVerifier
        Its ``config.memory_half_life_steps`` (steps) and its accept bound are read.
    cands : sequence of Candidate
        Already rebased to the next goal's step counter (a hit at the ended goal's last step
        is step -1): the steps the candidate went undetected during the ended goal are
        ``min(-last_hit_step, steps_done)``.
    steps_done : int
        Length of the goal that ended, steps.
    """
    half_life = verifier.config.memory_half_life_steps
    for cand in cands:
        if cand.hits <= 0:
            continue  # a stand-in the STOP re-check made for "nothing there": no evidence
        f = decay_factor(min(-cand.last_hit_step, int(steps_done)), half_life)
        if f == 1.0:
            continue
        cand.llr *= f
        cand.shared_llr *= f
        if cand.status == "confirmed" and verifier.effective_llr(cand) < verifier.accept_llr(cand):
            cand.status = "candidate"  # old evidence: wait for a fresh view before stopping


def _detected_here(vssm: VSSM, cand: Candidate) -> bool:
    """Whether this frame's detections of ``cand.label`` landed on the map at its place."""
    cells = vssm.last_detections.get(cand.label)
    if cells is None or len(cells) == 0:
        return False
    x, y = vssm.grid.cell_to_world(cells[:, 0], cells[:, 1])
    d = np.hypot(np.asarray(x) - cand.xy[0], np.asarray(y) - cand.xy[1])
    return bool((d <= cand.radius_m + ASSOCIATE_M).any())


def clear_place(vssm: VSSM, cand: Candidate) -> int:
    """Zero ``cand.label``'s map scores within ``radius_m + ASSOCIATE_M`` of its place and
    every blob of its non-zero cells that reaches there (the far side of a large object lies
    beyond its detections' median point); returns the cells cleared."""
    if not vssm.has_channel(cand.label):
        return 0
    ch = vssm.channel(cand.label)
    reach = cand.radius_m + ASSOCIATE_M
    g = vssm.grid
    r0, c0 = g.point_to_cell(cand.xy[0] - reach, cand.xy[1] - reach)
    r1, c1 = g.point_to_cell(cand.xy[0] + reach, cand.xy[1] + reach)
    r0, c0 = max(0, r0), max(0, c0)  # rows grow with +y, columns with +x
    r1, c1 = min(g.rows, r1 + 1), min(g.cols, c1 + 1)
    mask = np.zeros(ch.shape, bool)
    if r1 > r0 and c1 > c0:
        rr, cc = np.mgrid[r0:r1, c0:c1]
        x, y = g.cell_to_world(rr, cc)
        mask[r0:r1, c0:c1] = np.hypot(x - cand.xy[0], y - cand.xy[1]) <= reach
    for blob in vssm.instances(cand.label, ANY_SCORE):
        if mask[blob.cells[:, 0], blob.cells[:, 1]].any():
            mask[blob.cells[:, 0], blob.cells[:, 1]] = True
    mask &= ch > 0
    ch[mask] = 0.0
    return int(mask.sum())


def forget_unseen(
    verifier: TargetVerifier, vssm: VSSM, obs: Observation, step: int
) -> list[dict[str, Any]]:
    """Count the views of remembered candidates' places without a detection; drop those
    missed in :data:`DROP_AFTER_VIEWS` views (module docstring). Call after the frame's
    verifier and map updates.

    Parameters
    ----------
    verifier : TargetVerifier
        Its candidates are changed in place (a dropped one is removed and the others are
        numbered again from 0, as the verifier numbers new ones by their count).
    vssm : VSSM
        The map this frame was fused into (its ``last_detections`` are read; a dropped
        object's scores are cleared).
    obs : Observation
        This frame.
    step : int
        The goal's step counter.

    Returns
    -------
    list of dict
        One event per dropped candidate (``"to": "dropped"``), also appended to
        ``verifier.events``.
    """
    events: list[dict[str, Any]] = []
    keep: list[Candidate] = []
    for cand in verifier.candidates:
        if cand.last_hit_step >= 0 or cand.hits <= 0:
            cand.memory_misses = 0  # detected in this goal (or a stand-in): not a memory
            keep.append(cand)
            continue
        if _detected_here(vssm, cand):
            cand.memory_misses = 0
            if cand.label not in verifier.goal_labels:
                # The verifier tracks goal labels only; the map saw this one: it is fresh.
                cand.last_hit_step = step
        elif in_view(cand, obs, verifier.config.verify_view_m):
            cand.memory_misses += 1
        if cand.memory_misses < DROP_AFTER_VIEWS:
            keep.append(cand)
            continue
        cleared = clear_place(vssm, cand)
        event = {
            "step": step,
            "candidate": cand.id,
            "label": cand.label,
            "xy": [round(cand.xy[0], 3), round(cand.xy[1], 3)],
            "from": cand.status,
            "to": "dropped",
            "why": "not_seen_again",
            "views": cand.memory_misses,
            "cells_cleared": cleared,
        }
        events.append(event)
    if events:
        for i, cand in enumerate(keep):
            cand.id = i
        verifier.candidates = keep
        verifier.events.extend(events)
    return events


__all__ = [
    "DROP_AFTER_VIEWS",
    "clear_place",
    "decay_evidence",
    "decay_factor",
    "forget_unseen",
]
