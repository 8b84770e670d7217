"""Evidence from the fitted detector model (``agent.verify_model: fitted``).

The same candidates, association and look-alike bookkeeping as the hand-set test of
:mod:`openfmnav.verification.verifier`, but each view's evidence is the log-likelihood ratio of
the fitted model (:class:`openfmnav.verification.belief.DetectorModel`): a candidate's
``llr`` is the log-odds of its belief P(its object is of its label), the prior included, and
its ``shared_llr`` the log-odds of "a look-alike" against "a random false positive" (the two
ways of not being the label, which the model tells apart by how often they come back).
Status follows the belief: **confirmed** while ``P >= agent.verify_accept_p``, **rejected** at
``P <= agent.verify_reject_p`` (and kept rejected, so the agent does not come back, until views
bring P up to the accept threshold again), an open **candidate** in between. No rival,
dominance or distance-weight rules: the model's rates by distance and look-alike history stand
for them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from openfmnav.tuning import tuned
from openfmnav.types import Detection, Observation
from openfmnav.verification.geometry import Placed, box_iou, place_detection
from openfmnav.verification.state import Candidate, status_event

#: The verifier this module works on (:class:`openfmnav.verification.verifier.TargetVerifier`,
#: which imports this module: naming it here would be an import cycle).
TargetVerifier = Any

#: Bound of the log-odds of "look-alike" against "random false positive" (a candidate's
#: ``shared_llr`` in this mode): far beyond any decision, only to keep the numbers finite.
SPLIT_BOUND = tuned("fitted.split_bound")


def set_evidence(
    v: TargetVerifier, cand: Candidate, delta: float, step: int, why: str
) -> dict[str, Any] | None:
    """Add ``delta`` to ``cand``'s log-odds (clamped) and move its status with its belief;
    the status-change event (with ``p_label``), or None."""
    cand.llr = min(v._hi, max(v._lo, cand.llr + delta))
    old = cand.status
    if cand.llr >= v._accept:
        cand.status = "confirmed"
    elif cand.llr <= v._reject and old != "rejected":
        cand.status = "rejected"
    elif old == "confirmed":
        cand.status = "candidate"  # the belief fell below the bar: no stop there for now
    if cand.status == old:
        return None
    event = status_event(cand, old, step, why)
    v.events.append(event)
    return event


def _associate(
    v: TargetVerifier, p: Placed, step: int, taken: set[int] | dict[int, Placed]
) -> tuple[Candidate, bool] | None:
    """The candidate a goal-label detection ``p`` goes to (a new one if none is near), and
    whether it is new; None when it is one of ``taken`` (a second mask of one candidate in one
    frame is one view)."""
    best: Candidate | None = None
    for cand in v.candidates:
        gap = v._near(cand, p)
        if cand.label == p.label and gap <= 0.0 and (best is None or gap < v._near(best, p)):
            best = cand
    if best is None:
        best = Candidate(
            len(v.candidates), p.label, p.xy, p.z_m, p.radius_m, p.pixels * p.distance_m**2, step
        )
        llr, split = v.model.prior(p.score, p.distance_m, p.pixels)
        best.llr, best.shared_llr = min(v._hi, max(v._lo, llr)), split
        v.candidates.append(best)
        return best, True
    if best.id in taken:
        return None
    a = v.position_blend
    best.xy = ((1 - a) * best.xy[0] + a * p.xy[0], (1 - a) * best.xy[1] + a * p.xy[1])
    best.z_m = (1 - a) * best.z_m + a * p.z_m
    best.radius_m = max(best.radius_m, p.radius_m)
    best.size_px_m2 = max(best.size_px_m2, p.pixels * p.distance_m**2)
    return best, False


def update_fitted(
    v: TargetVerifier, obs: Observation, detections: Sequence[Detection], step: int
) -> list[dict[str, Any]]:
    """:meth:`TargetVerifier.update` with the fitted model's evidence (see the module doc)."""
    goals = set(v.goal_labels)
    placed = [p for p in (place_detection(d, obs) for d in detections) if p is not None]
    covered = {
        c.id for c in v.candidates for p in placed if p.label == c.label and v._near(c, p) <= 0.0
    }
    hit_of: dict[int, Placed] = {}
    new: set[int] = set()
    for p in placed:
        if p.label not in goals:
            continue
        found = _associate(v, p, step, hit_of)
        if found is None:
            continue
        cand, is_new = found
        if is_new:
            new.add(cand.id)
        cand.note_hit(p.box_xyxy, step, close=p.distance_m <= v.config.verify_close_m)
        hit_of[cand.id] = p
    events: list[dict[str, Any]] = []
    for cand in list(v.candidates):
        if cand.label not in goals:
            continue
        hit = hit_of.get(cand.id)
        look = {
            p.label
            for p in placed
            if p.label in v._alike.get(cand.label, ())
            and v._same_place(cand, p)
            and (hit is None or box_iou(p.box_xyxy, hit.box_xyxy) >= v.same_box_iou)
        }
        if hit is None and (cand.id in covered or (not look and not v._in_view(cand, obs))):
            continue  # no view of it (or a neighbour's detection covers it): no evidence
        dist = math.hypot(cand.xy[0] - obs.pose.x_m, cand.xy[1] - obs.pose.y_m)
        if hit is not None:
            dist, pixels = hit.distance_m, float(hit.pixels)
        else:
            pixels = cand.size_px_m2 / max(dist, 0.3) ** 2
        before = cand.lookalike_views > 0
        if look:
            cand.lookalike_views += 1
            cand.lookalikes_seen |= look
            for lab in look:
                cand.alike_views[lab] = cand.alike_views.get(lab, 0) + 1
        if hit is None:
            cand.misses += 1
            cand.lookalike_only += int(bool(look))
        elif not look:
            cand.goal_only += 1
        # A new candidate's prior holds its first detection: only the look-alike part counts.
        seen = None if cand.id in new else hit is not None
        llr, split = v.model.update(
            cand.llr, cand.shared_llr, seen, bool(look), dist, pixels, before
        )
        cand.shared_llr = min(SPLIT_BOUND, max(-SPLIT_BOUND, split))
        delta = llr - cand.llr
        why = (
            "detected"
            if hit is not None and not look
            else f"lookalike:{','.join(sorted(look))}"
            if look
            else "not_detected_in_view"
        )
        e = set_evidence(v, cand, delta, step, why)
        if e:
            events.append(e)
    return events


__all__ = ["set_evidence", "update_fitted"]
