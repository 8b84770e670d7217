"""Target verification: do not stop at an object until the views agree that it is the target.

A detector's single detection is weak evidence: a real open-set detector (or the oracle with its
error knobs) gives false positives, and some objects (an armchair asked for as "couch") are
detected under the wrong label again and again. :class:`TargetVerifier` keeps one
:class:`Candidate` per place where a goal label was detected and fuses every view of it:

* a view with a detection of the label at the candidate adds ``log(p_t / p_l)`` to its
  log-likelihood ratio (LLR), where ``p_t`` (``agent.verify_target_rate``, 0.7: real detectors
  miss a target in sight often) is how often a true target in sight is detected and ``p_l``
  (``agent.verify_lookalike_rate``) how often a look-alike is detected under the target's label;
* **negative evidence**: a view in which the candidate is in the picture, within
  ``verify_view_m``, not hidden behind something nearer (depth), large enough to be seen, and
  not detected adds ``log((1 - p_t) / (1 - p_l))``, weighted by distance (less at long range,
  where small objects are missed, and at very close range, where the object fills or leaves
  the frame: ``verify_miss_*``);
* a look-alike category (:func:`openfmnav.foundation.lookalikes.lookalikes`; other goal labels
  count too) detected at the candidate's very place, counted per look-alike label: a label
  seen there in ``verify_rival_ratio`` times as many views as the goal label or more is a
  *rival*; while there is one, views with both labels earn nothing (a true couch is taken for
  an armchair as often as an armchair for a couch; credit earned before is taken back,
  :meth:`TargetVerifier.effective_llr`), a view with only the look-alike is a miss that
  subtracts ``verify_lookalike_weight`` more and the bar is ``verify_lookalike_weight``
  higher; other look-alike-only views are plain misses (a true bed asked for with four
  look-alikes is taken for one of them in many views, for any one less often);
* hits closer than ``verify_close_m`` count ``verify_close_weight`` times;
* accumulated positive evidence dominates: ``verify_confirm_hits`` views with the goal label
  alone, ``verify_dominance`` times the (weighted) misses and look-alike-only views, confirm
  whatever the LLR (:meth:`TargetVerifier.dominant`).

This is Wald's sequential probability ratio test between "a target" and "a look-alike": the
candidate is **confirmed** at ``LLR >= verify_accept_llr`` and **rejected** at
``LLR <= verify_reject_llr``. A rejected candidate is remembered (the agent does not go there
again) and revived only if later views bring its LLR back to the accept threshold. The LLR is
clamped 0.5 below the reject bound (a wrongly rejected target can come back) and 8 above the
accept bound.

:meth:`TargetVerifier.check_stop` is the close-range re-check before STOP: the agent stops only
at a confirmed candidate detected in this view or the previous one; otherwise it looks again (up
to ``verify_max_rechecks`` times, then stops only with half the accept bound and no rival
look-alike, or with a rival seen ``verify_rival_margin`` fewer views than the goal label) or
rejects.
:meth:`TargetVerifier.weak` tells the agent not to drive to an object seen in fewer than
``verify_go_hits`` views (a random false positive is seldom repeated at one place).

With ``agent.verify_model: fitted`` the evidence is instead that of the detector model fitted
on dev houses (:mod:`openfmnav.verification.belief`, :mod:`openfmnav.verification.fitted`): a
candidate's ``llr`` is the log-odds of its belief P(its object is of its label), from a prior
at its first detection and one likelihood ratio per view by distance, mask size and look-alike
history; it is confirmed at ``P >= verify_accept_p`` and rejected at ``P <= verify_reject_p``,
and the rival, dominance and distance-weight rules above are off. Every candidate record and
status change carries ``p_label``.

The verifier reads only the observation (depth, pose, intrinsics) and the detections; it never
looks at ``observation.semantic``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

from openfmnav.config import AgentConfig
from openfmnav.tuning import tuned
from openfmnav.types import Detection, Observation
from openfmnav.verification.belief import DetectorModel, load_detector_model, logit
from openfmnav.verification.fitted import set_evidence, update_fitted
from openfmnav.verification.geometry import (  # noqa: F401 (constants re-exported)
    FRAME_MARGIN_X,
    FRAME_MARGIN_Y,
    MIN_EXPECTED_PX,
    OCCLUSION_M,
    Placed,
    box_iou,
    in_view,
    place_detection,
    world_to_pixel,
)
from openfmnav.verification.queries import CandidateQueries
from openfmnav.verification.state import Candidate, StopVerdict, status_event
from openfmnav.verification.stop import check_stop

#: Extra association distance (m) beyond the candidate's and the detection's radii.
ASSOCIATE_M = tuned("verifier.associate_m")
#: A look-alike detection is at a candidate's place when its centre is this near (m), plus a share
#: of the smaller radius (depth noise and partial views move a mask's median point).
LOOKALIKE_SAME_M = tuned("verifier.lookalike_same_m")
LOOKALIKE_SAME_RADIUS_SHARE = tuned("verifier.lookalike_same_radius_share")
#: How far (m, beyond a candidate's radius) a map object's centre may lie from the candidate
#: that speaks for it when none covers it (:meth:`TargetVerifier.goal_candidate`).
GOAL_REACH_M = tuned("verifier.goal_reach_m")
#: Box IoU above which a look-alike detection is on the same object as a goal detection.
SAME_BOX_IOU = tuned("verifier.same_box_iou")
#: Share by which a new view moves a candidate towards its detection.
POSITION_BLEND = tuned("verifier.position_blend")
#: Evidence is clamped this far below the reject bound and above accept + look-alike weight;
#: after the last re-check this share of the accept bound stops.
LLR_FLOOR_MARGIN = tuned("verifier.llr_floor_margin")
LLR_CEILING_HEADROOM = tuned("verifier.llr_ceiling_headroom")
RECHECK_STOP_SHARE = tuned("verifier.recheck_stop_share")
#: Which of several candidates covering one place speaks for it (:meth:`candidate_at`).
STATUS_ORDER: tuple[str, ...] = ("confirmed", "candidate", "rejected")
#: Log-likelihood of a VerifyVLM "yes" / "no" (times its confidence): a model that says "no" to
#: a target 10% and "yes" to a look-alike 30% of the time.
_VLM_TARGET_NO = tuned("verifier.vlm_target_no_rate")
_VLM_LOOKALIKE_YES = tuned("verifier.vlm_lookalike_yes_rate")
VLM_YES = math.log((1.0 - _VLM_TARGET_NO) / _VLM_LOOKALIKE_YES)
VLM_NO = math.log(_VLM_TARGET_NO / (1.0 - _VLM_LOOKALIKE_YES))


class TargetVerifier(CandidateQueries):
    """Per-candidate evidence over views for the goal labels (see the module docstring).

    Parameters
    ----------
    config : AgentConfig
        The ``verify_*`` fields.
    lookalikes : callable
        ``lookalikes(label) -> list[str]`` of categories that may be mistaken for ``label``.
    model : DetectorModel, optional
        With ``verify_model: fitted``: the detector model (default: the packaged fit).
    """

    # The module's tuned numbers that the helper modules (fitted.py, stop.py) read through
    # the instance, so that they need not import this module (no import cycle).
    associate_m = ASSOCIATE_M
    goal_reach_m = GOAL_REACH_M
    status_order = STATUS_ORDER
    position_blend = POSITION_BLEND
    same_box_iou = SAME_BOX_IOU
    recheck_stop_share = RECHECK_STOP_SHARE
    vlm_yes = VLM_YES
    vlm_no = VLM_NO

    def __init__(
        self, config: AgentConfig, lookalikes: Any, model: DetectorModel | None = None
    ) -> None:
        self.config = config
        self._lookalikes_fn = lookalikes
        #: The fitted detector model (``agent.verify_model: fitted``; None: the hand-set test).
        self.model: DetectorModel | None = None
        if config.verify_model == "fitted":
            self._init_fitted(model if model is not None else load_detector_model())
            self.reset([])
            return
        pt, pl = config.verify_target_rate, config.verify_lookalike_rate
        if pt <= pl:
            raise ValueError(
                f"agent.verify_target_rate {pt} must exceed agent.verify_lookalike_rate {pl}"
            )
        self.hit_llr = math.log(pt / pl)
        self.miss_llr = math.log((1.0 - pt) / (1.0 - pl))
        # Clamp: evidence never sinks far below the reject bound (a target rejected after a run
        # of misses comes back after a few clear views) nor far above the accept bound.
        self._lo = config.verify_reject_llr - LLR_FLOOR_MARGIN
        # Above, room for the evidence of many views: a target confirmed over 20 views is not
        # thrown away after three close misses (close masks are cut by the image edge).
        self._hi = config.verify_accept_llr + config.verify_lookalike_weight + LLR_CEILING_HEADROOM
        self._accept = config.verify_accept_llr
        self.reset([])

    def _init_fitted(self, model: DetectorModel) -> None:
        """Bounds of the belief test in log-odds (:mod:`openfmnav.verification.fitted`)."""
        cfg = self.config
        if cfg.verify_reject_p >= cfg.verify_accept_p:
            raise ValueError(
                f"agent.verify_reject_p {cfg.verify_reject_p} must be below "
                f"agent.verify_accept_p {cfg.verify_accept_p}"
            )
        self.model = model
        self._accept = logit(cfg.verify_accept_p)
        self._reject = logit(cfg.verify_reject_p)
        self._lo = self._reject - LLR_FLOOR_MARGIN
        self._hi = self._accept + LLR_CEILING_HEADROOM

    # ------------------------------------------------------------------ episode
    def reset(self, goal_labels: Sequence[str]) -> None:
        """Forget all candidates; verify ``goal_labels`` from now on."""
        self.candidates: list[Candidate] = []
        self.events: list[dict[str, Any]] = []
        self._look: dict[str, list[str]] = {}  # look-alikes to ask the detector for
        # Look-alikes whose detection at a candidate's place is evidence about it: other goal
        # labels too (a couch seen as "bed" when both are proposed is no bed).
        self._alike: dict[str, set[str]] = {}
        self.set_goal_labels(goal_labels)

    def set_goal_labels(self, goal_labels: Sequence[str]) -> None:
        """The labels whose detections make candidates (proposals may grow by discovery)."""
        self.goal_labels = list(dict.fromkeys(" ".join(g.lower().split()) for g in goal_labels))
        for g in self.goal_labels:
            if g not in self._look:
                self._alike[g] = {x for x in self._lookalikes_fn(g) if x != g}
                self._look[g] = [x for x in self._lookalikes_fn(g) if x not in self.goal_labels]

    def extra_labels(self) -> list[str]:
        """Look-alike labels to ask the detector for as well (not goal labels)."""
        out: dict[str, None] = {}
        for g in self.goal_labels:
            for x in self._look.get(g, []):
                if x not in self.goal_labels:
                    out.setdefault(x, None)
        return list(out)

    # ------------------------------------------------------------------ evidence
    def _weight(self, distance_m: float) -> float:
        return self.config.verify_close_weight if distance_m <= self.config.verify_close_m else 1.0

    def _miss_weight(self, distance_m: float) -> float:
        """Weight of a miss at ``distance_m`` (m): full at mid range, less at long range (the
        detector misses small far objects) and at very close range (the object fills or leaves
        the frame)."""
        cfg = self.config
        if distance_m <= cfg.verify_close_m:
            return cfg.verify_miss_close_weight
        if distance_m <= cfg.verify_miss_full_m:
            return 1.0
        span = max(cfg.verify_view_m - cfg.verify_miss_full_m, 1e-6)
        frac = min(1.0, (distance_m - cfg.verify_miss_full_m) / span)
        return 1.0 - frac * (1.0 - cfg.verify_miss_far_weight)

    def dominant(self, cand: Candidate) -> bool:
        """Whether ``cand``'s positive evidence dominates: detected (with no look-alike at its
        place) in ``verify_confirm_hits`` views or more, ``verify_dominance`` times as often as
        it was missed in view (misses
        weighted by distance as in the LLR) or seen only as a look-alike (counted in full:
        the one view that tells a target from a look-alike)."""
        cfg = self.config
        against = cand.missed_w + cand.lookalike_only
        return (
            self.model is None
            and not self.rivalled(cand)
            and cand.goal_only >= cfg.verify_confirm_hits
            and cand.goal_only >= cfg.verify_dominance * against
        )

    def _add(self, cand: Candidate, delta: float, step: int, why: str) -> dict[str, Any] | None:
        if self.model is not None:
            return set_evidence(self, cand, delta, step, why)
        cand.llr = min(self._hi, max(self._lo, cand.llr + delta))
        cfg = self.config
        old = cand.status
        llr = self.effective_llr(cand)
        if self.dominant(cand):
            cand.status = "confirmed"
        elif cand.llr <= cfg.verify_reject_llr and old != "rejected":
            cand.status = "rejected"
        elif llr >= self.accept_llr(cand) and old != "confirmed":
            cand.status = "confirmed"
        elif old == "confirmed" and self.rivalled(cand) and llr < self.accept_llr(cand):
            # Confirmed on its first close views, then a look-alike label caught up there:
            # doubtful again (a confusing look-alike earns its first hits as fast as a target).
            cand.status = "candidate"
        if cand.status == old:
            return None
        event = status_event(cand, old, step, why)
        self.events.append(event)
        return event

    def accept_llr(self, cand: Candidate) -> float:
        """The evidence ``cand`` needs to be confirmed: ``verify_accept_llr``, plus
        ``verify_lookalike_weight`` once a look-alike was detected at its place in more views
        than the goal label (a true couch taken for an armchair now and then is still mostly
        seen as a couch; an armchair taken for a couch is mostly seen as an armchair)."""
        extra = self.config.verify_lookalike_weight if self.rivalled(cand) else 0.0
        return self._accept + extra

    @staticmethod
    def top_alike(cand: Candidate) -> int:
        """Views of the look-alike label detected most often at ``cand``'s place."""
        return max(cand.alike_views.values(), default=0)

    @classmethod
    def rival_margin(cls, cand: Candidate) -> int:
        """Views with the goal label at ``cand``'s place less views with its most frequent
        look-alike label there: views with both labels cancel, so this is the number of views
        only the goal label explains minus those only the look-alike explains."""
        return cand.hits - cls.top_alike(cand)

    def effective_llr(self, cand: Candidate) -> float:
        """``cand.llr``, less the credit of views shared with a look-alike while it is a rival."""
        return cand.llr - (cand.shared_llr if self.rivalled(cand) else 0.0)

    def rivalled(self, cand: Candidate, views: int | None = None) -> bool:
        """Whether a look-alike label seen ``views`` times (default: the most seen one) at
        ``cand``'s place rivals the goal label: ``verify_rival_ratio`` times its views or more."""
        if self.model is not None:
            return False  # the fitted model weighs look-alike views itself
        n = self.top_alike(cand) if views is None else views
        return n > 0 and n >= self.config.verify_rival_ratio * cand.hits

    def _near(self, cand: Candidate, p: Placed) -> float:
        return math.hypot(cand.xy[0] - p.xy[0], cand.xy[1] - p.xy[1]) - (
            ASSOCIATE_M + max(cand.radius_m, p.radius_m)
        )

    def _same_place(self, cand: Candidate, p: Placed) -> bool:
        """Whether ``p`` is the very object of ``cand`` (a confused detection shares the
        object's mask), not a neighbour within the association radius."""
        d = math.hypot(cand.xy[0] - p.xy[0], cand.xy[1] - p.xy[1])
        return d <= LOOKALIKE_SAME_M + LOOKALIKE_SAME_RADIUS_SHARE * min(cand.radius_m, p.radius_m)

    def _in_view(self, cand: Candidate, obs: Observation) -> bool:
        """Would the detector have seen ``cand`` in this frame (:func:`in_view`)?"""
        return in_view(cand, obs, self.config.verify_view_m)

    def update(
        self, obs: Observation, detections: Sequence[Detection], step: int
    ) -> list[dict[str, Any]]:
        """Fuse one frame's detections (goal labels and look-alikes, already thresholded).

        Returns
        -------
        list of dict
            Status changes of candidates at this step (confirmed, rejected, revived).
        """
        if self.model is not None:
            return update_fitted(self, obs, detections, step)
        goals = set(self.goal_labels)
        look_of = {g: self._alike.get(g, set()) for g in goals}
        placed = [p for p in (place_detection(d, obs) for d in detections) if p is not None]
        events: list[dict[str, Any]] = []
        touched: set[int] = set()
        pending: dict[int, float] = {}  # candidate id -> LLR of this frame's detection
        # Candidates overlapped by a detection of their label this frame: no miss for them even
        # if the detection went to a neighbour (one large object may hold two candidates).
        covered = {
            c.id
            for c in self.candidates
            for p in placed
            if p.label == c.label and self._near(c, p) <= 0.0
        }
        # Positive evidence: each goal-label detection goes to the nearest candidate of its
        # label (or makes a new one).
        for p in placed:
            if p.label not in goals:
                continue
            best: Candidate | None = None
            for cand in self.candidates:
                gap = self._near(cand, p)
                if (
                    cand.label == p.label
                    and gap <= 0.0
                    and (best is None or gap < self._near(best, p))
                ):
                    best = cand
            if best is None:
                best = Candidate(
                    len(self.candidates),
                    p.label,
                    p.xy,
                    p.z_m,
                    p.radius_m,
                    p.pixels * p.distance_m**2,
                    step,
                )
                self.candidates.append(best)
            elif best.id in touched:
                continue  # two masks of one candidate in one frame: one view
            else:
                a = POSITION_BLEND
                best.xy = ((1 - a) * best.xy[0] + a * p.xy[0], (1 - a) * best.xy[1] + a * p.xy[1])
                best.z_m = (1 - a) * best.z_m + a * p.z_m
                best.radius_m = max(best.radius_m, p.radius_m)
                best.size_px_m2 = max(best.size_px_m2, p.pixels * p.distance_m**2)
            touched.add(best.id)
            best.note_hit(p.box_xyxy, step, close=p.distance_m <= self.config.verify_close_m)
            pending[best.id] = self._weight(p.distance_m) * self.hit_llr
        # Look-alikes at a candidate's place.
        lookalike_missed: set[int] = set()
        for cand in self.candidates:
            # A confused detection shares the object's mask: when the goal label was detected
            # there too, a look-alike counts only on about the same box (a dryer beside the
            # washing machine is no confusion of it).
            near_look = {
                p.label
                for p in placed
                if p.label in look_of.get(cand.label, ())
                and self._same_place(cand, p)
                and (
                    cand.id not in touched
                    or cand.last_box is None
                    or box_iou(p.box_xyxy, cand.last_box) >= SAME_BOX_IOU
                )
            }
            if near_look:
                # With a rival look-alike (seen there nearly as often as the goal label; one
                # of four look-alikes now and then is none) a view with both is no evidence
                # either way (a true couch is taken for an armchair as often as an armchair
                # for a couch) and a view with only the look-alike is evidence against.
                cand.lookalike_views += 1
                cand.lookalikes_seen |= near_look
                for lab in near_look:
                    cand.alike_views[lab] = cand.alike_views.get(lab, 0) + 1
                rival = self.rivalled(cand, max(cand.alike_views[lab] for lab in near_look))
                if rival and pending.pop(cand.id, None) is not None:
                    e = self._add(cand, 0.0, step, f"rival:{','.join(sorted(near_look))}")
                    if e:
                        events.append(e)
                elif cand.id in pending:
                    cand.shared_llr += pending[cand.id]
                if cand.id not in touched and cand.id not in covered:
                    # The look-alike's detection shows the object was in sight: a miss of the
                    # goal label as well, whatever the visibility estimate says.
                    cand.lookalike_only += 1
                    cand.misses += 1
                    dist = math.hypot(cand.xy[0] - obs.pose.x_m, cand.xy[1] - obs.pose.y_m)
                    w = self._miss_weight(dist)
                    cand.missed_w += w
                    lookalike_missed.add(cand.id)
                    e = self._add(
                        cand,
                        w * self.miss_llr - (self.config.verify_lookalike_weight if rival else 0.0),
                        step,
                        f"lookalike:{','.join(sorted(near_look))}",
                    )
                    if e:
                        events.append(e)
        for cand in self.candidates:
            if cand.id in pending:
                cand.goal_only += 1
                e = self._add(cand, pending[cand.id], step, "detected")
                if e:
                    events.append(e)
        # Negative evidence: in view, not detected.
        for cand in self.candidates:
            if cand.id in touched or cand.id in covered or cand.id in lookalike_missed:
                continue
            if cand.label not in goals:
                continue
            if not self._in_view(cand, obs):
                continue
            cand.misses += 1
            dist = math.hypot(cand.xy[0] - obs.pose.x_m, cand.xy[1] - obs.pose.y_m)
            w = self._miss_weight(dist)
            cand.missed_w += w
            e = self._add(cand, w * self.miss_llr, step, "not_detected_in_view")
            if e:
                events.append(e)
        return events

    # ------------------------------------------------------------------ queries
    def check_stop(
        self,
        label: str,
        xy: tuple[float, float],
        step: int,
        ask: Callable[[tuple[float, float, float, float]], Any] | None = None,
    ) -> StopVerdict:
        """The close-range re-check when the planner would STOP at the object at ``xy``.

        ``"stop"``: confirmed and detected in this very view. ``"look"``: not yet decided, look
        again. ``"reject"``: the evidence is against it (or it stayed undecided and negative
        after ``verify_max_rechecks`` looks); the candidate is marked rejected.

        ``ask`` (optional VerifyVLM): ``ask(box_xyxy) -> Verdict`` on this view's crop of a
        confirmed candidate; its answer is one more piece of evidence (see :data:`VLM_YES`).
        """
        return check_stop(self, label, xy, step, ask)

    def record(self) -> dict[str, Any]:
        """JSON-able account: candidates and every status change with its reason."""
        return {
            "candidates": [c.record() for c in self.candidates],
            "events": list(self.events),
            "rejected": sum(c.status == "rejected" for c in self.candidates),
            "confirmed": sum(c.status == "confirmed" for c in self.candidates),
        }


def verification_enabled(config: AgentConfig, agent: str, ablations: Sequence[str] = ()) -> bool:
    """Whether ``agent`` verifies targets: ``agent.verification`` if set, else on for
    openfmnav and off for the baselines; the ``verification`` ablation turns it off."""
    if "verification" in ablations:
        return False
    if config.verification is not None:
        return bool(config.verification)
    return agent == "openfmnav"


def make_verifier(config: AgentConfig) -> TargetVerifier:
    """A :class:`TargetVerifier` with the proposer-side look-alike table."""
    from openfmnav.foundation.lookalikes import lookalikes

    return TargetVerifier(config, lookalikes)


__all__ = [
    "Candidate",
    "StopVerdict",
    "TargetVerifier",
    "make_verifier",
    "place_detection",
    "verification_enabled",
    "world_to_pixel",
]
