"""The close-range re-check before STOP (:meth:`TargetVerifier.check_stop`)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from openfmnav.labels import normalize_label
from openfmnav.verification.state import Candidate, StopVerdict

#: The verifier this module works on (:class:`openfmnav.verification.verifier.TargetVerifier`,
#: which imports this module: naming it here would be an import cycle).
TargetVerifier = Any


def check_stop(
    v: TargetVerifier,
    label: str,
    xy: tuple[float, float],
    step: int,
    ask: Callable[[tuple[float, float, float, float]], Any] | None = None,
) -> StopVerdict:
    """:meth:`TargetVerifier.check_stop` (see there): ``"stop"``, ``"look"`` or ``"reject"``."""
    cand = v.goal_candidate(label, xy)
    if cand is None:
        # No view ever placed a detection there: nothing to look again at. A rejected
        # stand-in keeps the agent from coming back (views of a real object revive it).
        key = normalize_label(label)
        ghost = Candidate(len(v.candidates), key, xy, 0.5, 0.3, 0.0, step, llr=v._lo)
        ghost.status = "rejected"
        v.candidates.append(ghost)
        v.events.append(
            {
                "step": step,
                "candidate": ghost.id,
                "label": key,
                "to": "rejected",
                "why": "no_candidate",
            }
        )
        return StopVerdict("reject", "no_candidate", ghost.id, ghost.llr)
    # Detected in this view or the one before (a close-range detector misses now and
    # then; one step ago the agent stood about where it stands now).
    seen_now = cand.last_hit_step >= step - 1
    if cand.status == "rejected":
        return StopVerdict("reject", "rejected", cand.id, cand.llr)
    if cand.status == "confirmed" and seen_now and ask is not None and cand.last_box:
        answer = ask(cand.last_box)
        conf = float(answer.confidence)
        delta = conf * (v.vlm_yes if answer.is_target else v.vlm_no)
        cand.vlm.append({"step": step, "yes": bool(answer.is_target), "confidence": round(conf, 3)})
        v._add(cand, delta, step, f"vlm:{'yes' if answer.is_target else 'no'}")
        if cand.status == "rejected":
            return StopVerdict("reject", "vlm_no", cand.id, cand.llr)
        if cand.llr < v._accept:
            cand.status = "candidate"  # needs more views before the next STOP
            cand.rechecks += 1
            return StopVerdict("look", "vlm_no", cand.id, cand.llr)
    if cand.status == "confirmed" and seen_now:
        return StopVerdict("stop", "confirmed_close", cand.id, cand.llr)
    if cand.rechecks >= v.config.verify_max_rechecks:
        # Close looks at a true target nearly always confirm it: still short of the bar
        # after all of them, only evidence halfway there (and not outnumbered by look-alike
        # views) is enough to stop.
        half = v.recheck_stop_share * v._accept
        if cand.llr >= half and not v.rivalled(cand):
            return StopVerdict("stop", "rechecks_done_positive", cand.id, cand.llr)
        if cand.llr >= half and v.rival_margin(cand) >= v.config.verify_rival_margin:
            # Rivalled, but seen as the goal in clearly more views than as the look-alike.
            return StopVerdict("stop", "rechecks_done_margin", cand.id, cand.llr)
        cand.status = "rejected"
        v.events.append(
            {
                "step": step,
                "candidate": cand.id,
                "label": cand.label,
                "xy": [round(cand.xy[0], 3), round(cand.xy[1], 3)],
                "from": "candidate",
                "to": "rejected",
                "why": "rechecks_done_undecided",
                "llr": round(cand.llr, 3),
                "hits": cand.hits,
                "misses": cand.misses,
                "lookalike_views": cand.lookalike_views,
            }
        )
        return StopVerdict("reject", "rechecks_done_undecided", cand.id, cand.llr)
    cand.rechecks += 1
    why = "not_detected_now" if not seen_now else "not_confirmed_yet"
    return StopVerdict("look", why, cand.id, cand.llr)


__all__ = ["check_stop"]
