"""Failure categories of an episode, assigned automatically (the paper's failure analysis).

Categories, checked in this order:

``error``
    The episode raised (recorded with its traceback; counted as a failure).
``success``
    Habitat success: STOP within 0.1 m of a view point of a target.
``collision``
    Timed out stuck against geometry: at least ``stuck_collisions`` collisions in the last
    ``stuck_window`` steps and less than ``stuck_displacement_m`` of net movement in them.
``exploration``
    Timed out without a target ever in view (the search did not reach it).
``stop_too_far``
    Stopped, or timed out, within ``near_m`` of a target's view points but not within the
    success radius: the target was found and approached, the final approach failed.
``detection``
    Stopped at (or was heading to) something that is not a target, or a target was in view and
    the agent never went to it (a false or a missed detection).

A STOP on the last allowed step (``steps >= max_steps`` when the record has ``max_steps``)
is the agent running out of time, not a decision: it is categorized as if the agent had not
stopped (the random baseline stops there by construction).

"In view" is ground truth from the simulator (``target_first_seen_step`` in the record: the
first step at which target pixels covered at least a small share of the frame).

:func:`detection_kind` splits ``detection`` failures by what went wrong
(:data:`DETECTION_KINDS`), from ground truth the agent never sees:

``lookalike``
    Stopped within ``near_m`` of a non-target instance of a target's category (a wrong colour)
    or of a look-alike category (:func:`openfmnav.foundation.profiles.lookalikes`): the
    persistent confusion of a real detector.
``false_positive``
    Stopped near no target and no look-alike: a random false detection (or a stop at nothing).
``missed_in_view``
    Did not stop, and a target had been in view within detectable range
    (``target_seen_near_step``, 3 m) at some step: the detector missed it, or the agent did
    not go to it.
``other``
    Did not stop and a target was in view only from farther away; stopped without an object
    goal (the last ``modes`` entry is not ``"object"``: it gave up); or a record without the
    ground truth for the split (``final_nearby``, older records).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

CATEGORIES: tuple[str, ...] = (
    "success",
    "collision",
    "exploration",
    "detection",
    "stop_too_far",
    "error",
)


DETECTION_KINDS: tuple[str, ...] = ("lookalike", "false_positive", "missed_in_view", "other")


def _stopped(record: Mapping[str, Any]) -> bool:
    """Whether the agent called STOP as a decision (not on the last allowed step)."""
    called_stop = bool(record.get("called_stop"))
    max_steps = record.get("max_steps")
    steps = int(record.get("steps") or 0)
    if called_stop and max_steps and steps >= int(max_steps):
        return False
    return called_stop


def detection_kind(record: Mapping[str, Any], *, near_m: float = 1.0) -> str | None:
    """The kind of a ``detection`` failure (see the module docstring); None for others.

    Parameters
    ----------
    record : mapping
        An episode record; besides what :func:`categorize` reads it uses
        ``target_categories``, ``final_nearby`` (objects near the final true position:
        ``category``, ``distance_m``, ``target``) and ``target_seen_near_step``.
    near_m : float
        Distance (m, agent centre to footprint) within which the agent stopped "at" an object.
    """
    category = record.get("failure") or categorize(record)
    if category != "detection":
        return None
    if not _stopped(record):
        return "missed_in_view" if record.get("target_seen_near_step") is not None else "other"
    nearby = record.get("final_nearby")
    modes = record.get("modes") or []
    last = modes[-1] if modes else None
    # Modes are named objects ({"mode": ...}); records written before were [mode, ...] lists.
    last_mode = last.get("mode") if isinstance(last, Mapping) else (last[0] if last else None)
    if nearby is None or (last is not None and last_mode != "object"):
        return "other"  # no ground truth, or a stop that was no object decision (gave up)
    from openfmnav.foundation.profiles import lookalikes

    wanted = {str(c) for c in record.get("target_categories") or ()}
    wanted |= {str(o["category"]) for o in nearby if o.get("target")}
    alike = set(wanted)
    for c in wanted:
        alike |= lookalikes(c)
    for o in nearby:
        close = float(o.get("distance_m", math.inf)) <= near_m
        if close and not o.get("target") and str(o.get("category")) in alike:
            return "lookalike"
    return "false_positive"


def categorize(
    record: Mapping[str, Any],
    *,
    stuck_window: int = 50,
    stuck_collisions: int = 10,
    stuck_displacement_m: float = 1.0,
    near_m: float = 1.0,
) -> str:
    """The failure category of one episode record (see the module docstring).

    Parameters
    ----------
    record : mapping
        An episode record of :func:`openfmnav.eval.runner.run_episode`: ``status``,
        ``metrics`` (``success``, ``distance_to_goal_m``), ``called_stop``,
        ``target_first_seen_step``, ``trajectory`` ((x, y, yaw) per step) and
        ``collision_steps`` (the steps at which a move was blocked).

    Returns
    -------
    str
        One of :data:`CATEGORIES`.
    """
    if record.get("status") != "ok":
        return "error"
    metrics = record.get("metrics") or {}
    if metrics.get("success"):
        return "success"
    steps = int(record.get("steps") or 0)
    raw = metrics.get("distance_to_goal_m")  # null in a record: no path (was inf)
    dtg = math.inf if raw is None else float(raw)
    if not math.isfinite(dtg):
        dtg = math.inf
    called_stop = _stopped(record)  # a STOP on the last step: time was up
    seen = record.get("target_first_seen_step") is not None
    if called_stop:
        return "stop_too_far" if dtg <= near_m else "detection"
    traj: Sequence[Sequence[float]] = record.get("trajectory") or []
    collisions = [int(s) for s in record.get("collision_steps") or []]
    recent = [s for s in collisions if s >= steps - stuck_window]
    if len(recent) >= stuck_collisions and len(traj) >= 2:
        a = traj[max(0, len(traj) - stuck_window)]
        b = traj[-1]
        if math.hypot(b[0] - a[0], b[1] - a[1]) < stuck_displacement_m:
            return "collision"
    if not seen:
        return "exploration"
    if dtg <= near_m:
        return "stop_too_far"
    return "detection"
