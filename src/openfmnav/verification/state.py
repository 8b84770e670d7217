"""State of target verification: the evidence kept per candidate object and the verdict of a
close-range re-check (:mod:`openfmnav.verification.verifier` fills and reads them)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from openfmnav.verification.belief import belief


@dataclass
class Candidate:
    """Evidence about one place where a goal label was detected.

    Attributes
    ----------
    id : int
        Order of creation in the episode.
    label : str
        The goal label (normalised text).
    xy : tuple of float
        Estimated world position of the object, metres (running mean of detections).
    z_m : float
        Height of its detected points above the floor (median), metres.
    radius_m : float
        Horizontal extent of its detected points around ``xy``, metres.
    size_px_m2 : float
        Largest ``mask pixels × distance²`` seen: the mask expected at distance d is this / d².
    """

    id: int
    label: str
    xy: tuple[float, float]
    z_m: float
    radius_m: float
    size_px_m2: float
    first_step: int
    llr: float = 0.0
    hits: int = 0
    misses: int = 0
    missed_w: float = 0.0  # sum of the misses' distance weights
    lookalike_views: int = 0
    lookalike_only: int = 0  # views with the look-alike at its place and not the goal label
    goal_only: int = 0  # views with the goal label and no look-alike at its place
    status: str = "candidate"  # candidate | confirmed | rejected
    last_hit_step: int = -1
    last_close_hit_step: int = -1
    rechecks: int = 0
    lookalikes_seen: set[str] = field(default_factory=set)
    # Views in which each look-alike label was detected at its place (per label: a true bed
    # asked for with four look-alikes is taken for one of them in many views, but for any one
    # of them less often than it is seen as a bed).
    alike_views: dict[str, int] = field(default_factory=dict)
    # LLR credited for goal detections in views that also saw a look-alike there (taken back
    # while a look-alike is a rival: its first views came before the rivalry showed). With
    # agent.verify_model "fitted": the log-odds that a false candidate is a look-alike rather
    # than a random false positive (openfmnav.verification.fitted).
    shared_llr: float = 0.0
    last_box: tuple[float, float, float, float] | None = None  # in the last view that hit
    vlm: list[dict[str, Any]] = field(default_factory=list)  # VerifyVLM answers
    # Views since an earlier goal in which the object was in view and not detected
    # (openfmnav.verification.remembered drops it after a few).
    memory_misses: int = 0

    def note_hit(self, box: tuple[float, float, float, float], step: int, *, close: bool) -> None:
        """Count a detection of the label at this place in the view of ``step`` (``close``:
        within ``agent.verify_close_m``)."""
        self.last_box = box
        self.hits += 1
        self.last_hit_step = step
        if close:
            self.last_close_hit_step = step

    def record(self) -> dict[str, Any]:
        """JSON-able summary."""
        return {
            "id": self.id,
            "label": self.label,
            "xy": [round(self.xy[0], 3), round(self.xy[1], 3)],
            "status": self.status,
            "llr": round(self.llr, 3),
            # Belief that the object is of its label: with agent.verify_model "fitted" the
            # posterior (llr is its log-odds); with "hand" that of the hand-set test's LLR
            # from even odds.
            "p_label": round(belief(self.llr), 3),
            "hits": self.hits,
            "misses": self.misses,
            "lookalike_views": self.lookalike_views,
            "lookalike_only": self.lookalike_only,
            "goal_only": self.goal_only,
            "lookalikes_seen": sorted(self.lookalikes_seen),
            "alike_views": dict(sorted(self.alike_views.items())),
            "first_step": self.first_step,
            "vlm": list(self.vlm),
        }


@dataclass(frozen=True)
class StopVerdict:
    """Answer of :meth:`TargetVerifier.check_stop`: ``"stop"``, ``"look"`` or ``"reject"``."""

    kind: str
    reason: str
    candidate: int | None
    llr: float

    def record(self) -> dict[str, Any]:
        return {
            "verdict": self.kind,
            "reason": self.reason,
            "candidate": self.candidate,
            "llr": round(self.llr, 3),
            "p_label": round(belief(self.llr), 3),
        }


__all__ = ["Candidate", "StopVerdict"]


def status_event(cand: Candidate, old: str, step: int, why: str) -> dict[str, Any]:
    """The record of ``cand`` changing from status ``old`` at ``step`` (both tests' events)."""
    return {
        "step": step,
        "candidate": cand.id,
        "label": cand.label,
        "xy": [round(cand.xy[0], 3), round(cand.xy[1], 3)],
        "from": old,
        "to": cand.status,
        "why": why,
        "llr": round(cand.llr, 3),
        "p_label": round(belief(cand.llr), 3),
        "hits": cand.hits,
        "misses": cand.misses,
        "lookalike_views": cand.lookalike_views,
    }
