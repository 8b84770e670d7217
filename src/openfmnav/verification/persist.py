"""Verification evidence across goals: carry it to the next goal and (de)serialise it as JSON.

:meth:`openfmnav.agent.OpenFMNavAgent.new_task` keeps the candidates of
:class:`~openfmnav.verification.verifier.TargetVerifier` (their evidence is about objects in
the house, not about the instruction) and :mod:`openfmnav.agent.memory` writes them into the
map file. Steps in a candidate are those of the goal's own step counter, which starts at 0
again for every goal: :func:`carry_over` moves them back by the length of the goal that ended,
so a hit at the last step of goal 1 is step -1 of goal 2, and "seen in this view or the one
before" (:meth:`~openfmnav.verification.verifier.TargetVerifier.check_stop`) keeps its meaning.
The evidence of candidates not detected during the goal fades at the same time
(:func:`openfmnav.verification.remembered.decay_evidence`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from openfmnav.verification.remembered import decay_evidence
from openfmnav.verification.state import Candidate
from openfmnav.verification.verifier import TargetVerifier

#: Candidate fields that hold a step of the goal's step counter (-1: never).
STEP_FIELDS = ("first_step", "last_hit_step", "last_close_hit_step")
#: Candidate fields a map file written before they existed may lack (read as their default).
OPTIONAL_FIELDS = ("memory_misses",)


def carry_over(verifier: TargetVerifier, steps_done: int, goal_labels: Sequence[str]) -> None:
    """Keep the evidence for the next goal: rebase the steps, clear the per-goal parts.

    Parameters
    ----------
    verifier : TargetVerifier
        Changed in place.
    steps_done : int
        Steps of the goal that ended (its counter's final value); the candidates' steps are
        moved back by this many (a step of -1 meaning "never" stays -1).
    goal_labels : sequence of str
        The new goal's proposal labels (:meth:`TargetVerifier.set_goal_labels`).

    Notes
    -----
    Cleared: the event log (it belongs to the goal's record) and each candidate's re-check
    count (a budget of looks at STOP for one approach, like the endgame budget of a goal).
    Kept: every candidate with its position, status, LLR and view counts, and the look-alike
    tables of the goal labels seen so far (so the detector prompt is the one an uninterrupted
    session would build). Faded: the LLR of each candidate by the steps it went undetected
    (:func:`~openfmnav.verification.remembered.decay_evidence`, ``agent.memory_half_life_steps``).
    """
    _rebase(verifier.candidates, steps_done)
    decay_evidence(verifier, verifier.candidates, steps_done)
    verifier.events = []
    verifier.set_goal_labels(goal_labels)


def _rebase(cands: Sequence[Candidate], steps_done: int) -> None:
    """Move the candidates' steps back by ``steps_done`` and zero their re-check counts."""
    for cand in cands:
        for name in STEP_FIELDS:
            value = int(getattr(cand, name))
            if name == "first_step" or value >= 0:
                setattr(cand, name, value - int(steps_done))
        cand.rechecks = 0


def _plain(value: Any) -> Any:
    """``value`` with NumPy scalars as Python numbers and sets, tuples as lists (JSON)."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, set):
        return sorted(_plain(v) for v in value)
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    return value


def _candidate_json(cand: Candidate) -> dict[str, Any]:
    return {f.name: _plain(getattr(cand, f.name)) for f in dataclasses.fields(cand)}


def _candidate_from_json(data: Mapping[str, Any]) -> Candidate:
    names = {f.name for f in dataclasses.fields(Candidate)}
    defaults = {
        f.name: f.default for f in dataclasses.fields(Candidate) if f.name in OPTIONAL_FIELDS
    }
    data = {**defaults, **data}
    missing = sorted(names - set(data))
    if missing:
        raise ValueError(f"verification candidate lacks {', '.join(missing)}")
    xy = tuple(float(v) for v in data["xy"])
    if len(xy) != 2 or not all(math.isfinite(v) for v in xy):
        raise ValueError(f"verification candidate xy must be two finite numbers, got {data['xy']}")
    if data["status"] not in ("candidate", "confirmed", "rejected"):
        raise ValueError(f"verification candidate status {data['status']!r} is unknown")
    box = data["last_box"]
    return Candidate(
        id=int(data["id"]),
        label=str(data["label"]),
        xy=(xy[0], xy[1]),
        z_m=float(data["z_m"]),
        radius_m=float(data["radius_m"]),
        size_px_m2=float(data["size_px_m2"]),
        first_step=int(data["first_step"]),
        llr=float(data["llr"]),
        hits=int(data["hits"]),
        misses=int(data["misses"]),
        missed_w=float(data["missed_w"]),
        lookalike_views=int(data["lookalike_views"]),
        lookalike_only=int(data["lookalike_only"]),
        goal_only=int(data["goal_only"]),
        status=str(data["status"]),
        last_hit_step=int(data["last_hit_step"]),
        last_close_hit_step=int(data["last_close_hit_step"]),
        rechecks=int(data["rechecks"]),
        lookalikes_seen={str(x) for x in data["lookalikes_seen"]},
        alike_views={str(k): int(v) for k, v in dict(data["alike_views"]).items()},
        shared_llr=float(data["shared_llr"]),
        last_box=_box(box),
        vlm=[dict(v) for v in data["vlm"]],
        memory_misses=int(data["memory_misses"]),
    )


def _box(box: Any) -> tuple[float, float, float, float] | None:
    if box is None:
        return None
    x0, y0, x1, y1 = (float(v) for v in box)
    return (x0, y0, x1, y1)


def verifier_state(verifier: TargetVerifier, *, steps_done: int = 0) -> dict[str, Any]:
    """The verifier's evidence as JSON-able data (what :func:`restore_verifier` reads).

    Parameters
    ----------
    verifier : TargetVerifier
        Not changed.
    steps_done : int
        Steps of the current goal: the candidates' steps are written moved back by this many
        and without re-check counts, their evidence faded, as :func:`carry_over` would leave
        them, so that a file written at the end of a goal describes the start of the next one.
    """
    cands = [
        dataclasses.replace(
            cand,
            lookalikes_seen=set(cand.lookalikes_seen),
            alike_views=dict(cand.alike_views),
            vlm=list(cand.vlm),
        )
        for cand in verifier.candidates
    ]
    _rebase(cands, steps_done)
    decay_evidence(verifier, cands, steps_done)
    return {
        "goal_labels": list(verifier.goal_labels),
        "look": {k: list(v) for k, v in verifier._look.items()},
        "alike": {k: sorted(v) for k, v in verifier._alike.items()},
        "candidates": [_candidate_json(c) for c in cands],
    }


def parse_verifier_state(data: Any) -> dict[str, Any]:
    """Check and convert :func:`verifier_state` data without touching any verifier.

    Raises
    ------
    ValueError
        Naming what is missing or malformed.
    """
    if not isinstance(data, Mapping):
        raise ValueError(f"verification state must be a JSON object, got {type(data).__name__}")
    for key in ("goal_labels", "look", "alike", "candidates"):
        if key not in data:
            raise ValueError(f"verification state lacks {key!r}")
    try:
        cands = [_candidate_from_json(c) for c in data["candidates"]]
        return {
            "goal_labels": [str(x) for x in data["goal_labels"]],
            "look": {str(k): [str(x) for x in v] for k, v in dict(data["look"]).items()},
            "alike": {str(k): {str(x) for x in v} for k, v in dict(data["alike"]).items()},
            "candidates": cands,
        }
    except (TypeError, KeyError, IndexError, AttributeError) as exc:
        raise ValueError(f"verification state is malformed ({type(exc).__name__}: {exc})") from exc


def restore_verifier(verifier: TargetVerifier, parsed: Mapping[str, Any]) -> None:
    """Put :func:`parse_verifier_state` output into ``verifier`` (the event log is emptied)."""
    verifier.candidates = list(parsed["candidates"])
    verifier.events = []
    verifier.goal_labels = list(parsed["goal_labels"])
    verifier._look = {k: list(v) for k, v in parsed["look"].items()}
    verifier._alike = {k: set(v) for k, v in parsed["alike"].items()}


__all__ = [
    "OPTIONAL_FIELDS",
    "STEP_FIELDS",
    "carry_over",
    "parse_verifier_state",
    "restore_verifier",
    "verifier_state",
]
