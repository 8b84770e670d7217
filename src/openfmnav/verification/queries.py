"""Queries on the verifier's candidates: which one speaks for a map object, and its status.

:class:`CandidateQueries` is a base of :class:`openfmnav.verification.verifier.TargetVerifier`
(the goal choice asks these for every map object it may drive to).
"""

from __future__ import annotations

import math

from openfmnav.config import AgentConfig
from openfmnav.labels import normalize_label
from openfmnav.verification.state import Candidate


class CandidateQueries:
    """Read-only questions about ``candidates`` (filled by the verifier)."""

    candidates: list[Candidate]
    config: AgentConfig
    # Set by the verifier from its tuned numbers (verifier.associate_m, verifier.goal_reach_m).
    associate_m: float
    goal_reach_m: float
    #: Which of several candidates covering one place speaks for it (:meth:`candidate_at`).
    status_order: tuple[str, ...] = ("confirmed", "candidate", "rejected")

    def candidate_at(
        self, label: str, xy: tuple[float, float], radius_m: float = 0.0
    ) -> Candidate | None:
        """The candidate of ``label`` that covers ``xy``, or None: a confirmed one first, then
        an open one, then a rejected one, the nearest within each (one large object seen from
        several sides may hold several candidates; a rejected fragment must not hide a
        confirmed one from the agent)."""
        key = normalize_label(label)
        best: Candidate | None = None
        best_key = (math.inf, math.inf)
        for cand in self.candidates:
            if cand.label != key:
                continue
            d = math.hypot(cand.xy[0] - xy[0], cand.xy[1] - xy[1])
            if d > self.associate_m + max(cand.radius_m, radius_m):
                continue
            rank = (float(self.status_order.index(cand.status)), d)
            if rank < best_key:
                best, best_key = cand, rank
        return best

    def is_rejected(self, label: str, xy: tuple[float, float]) -> bool:
        """Whether the object of ``label`` at ``xy`` was rejected (the agent should not go):
        the candidate speaking for it (:meth:`goal_candidate`, the one the STOP re-check asks)
        is rejected. A map instance of a large rejected object centred a little off its
        detections is rejected too (sim-val-v2-0006 at ``realistic``: a painting taken for a TV,
        rejected, kept drawing the agent back through an instance 0.8 m from its candidate)."""
        cand = self.goal_candidate(label, xy)
        return cand is not None and cand.status == "rejected"

    def goal_candidate(self, label: str, xy: tuple[float, float]) -> Candidate | None:
        """The candidate speaking for a map object of ``label`` centred at ``xy``: one covering
        ``xy``, else one within ``verifier.goal_reach_m`` (the map's instance of a large object is
        centred where its cells are, not where its detections' median points were)."""
        return self.candidate_at(label, xy) or self.candidate_at(label, xy, self.goal_reach_m)

    def is_confirmed(self, label: str, xy: tuple[float, float]) -> bool:
        """Whether the candidate speaking for the object of ``label`` at ``xy`` is confirmed."""
        cand = self.goal_candidate(label, xy)
        return cand is not None and cand.status == "confirmed"

    def weak(self, label: str, xy: tuple[float, float]) -> bool:
        """Whether the object of ``label`` at ``xy`` has too little evidence to drive to yet:
        no candidate speaks for it, or its candidate was detected in fewer than
        ``verify_go_hits`` views and is not confirmed (a random false positive is seldom
        repeated at the same place)."""
        cand = self.goal_candidate(label, xy)
        return cand is None or (
            cand.status != "confirmed" and cand.hits < self.config.verify_go_hits
        )


__all__ = ["CandidateQueries"]
