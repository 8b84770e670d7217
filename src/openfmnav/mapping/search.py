"""Which part of a remembered map has been searched for the current goal's objects.

A map kept across goals (:meth:`openfmnav.agent.OpenFMNavAgent.new_task`) is explored
everywhere the robot has been, but the detector only marks what its prompt asked for: a room
crossed while the prompt held "bed" and "sink" says nothing of a "mug" asked for later. So the
VSSM keeps, per cell, the map step at which it was last seen (``VSSM.last_seen``, free space
carved by a frame and the agent's footprint), and a goal may set ``VSSM.search_from``: the
step from which every label it looks for was in the prompt. Frontiers (the boundary between
searched and unsearched space) are then those of the cells seen since that step; the planner
still uses every obstacle known. ``search_from = None`` (the default, and every single-goal
episode) is the plain explored area.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from openfmnav.mapping.projection import FrameCells

Box = tuple[int, int, int, int]


def note_seen(last_seen: np.ndarray, fc: FrameCells, footprint: Box | None, step: int) -> None:
    """Stamp the cells this frame saw as free, and the agent's footprint box, with ``step``."""
    view = last_seen[fc.rows, fc.cols]
    view[fc.free] = step
    if footprint is not None:
        r0, r1, c0, c1 = footprint
        last_seen[r0:r1, c0:c1] = step


def frontier_explored(
    explored: np.ndarray, last_seen: np.ndarray, since: int | None, box: Box
) -> np.ndarray:
    """(r, c) bool of ``box``: the explored cells that count as searched for frontiers.

    ``explored`` and ``last_seen`` are a VSSM's arrays, ``since`` its ``search_from``.
    """
    r0, r1, c0, c1 = box
    if since is None:
        return explored[r0:r1, c0:c1]
    return explored[r0:r1, c0:c1] & (last_seen[r0:r1, c0:c1] >= since)


def searched_since(since: Mapping[str, int], labels: Sequence[str], steps: int) -> int | None:
    """The first map step at which every one of ``labels`` was in the prompt.

    ``since`` maps a label to the step its channel was made (the step it was first asked for);
    a label without one has not been asked for yet, so the search starts with the next step
    (``steps + 1``). None when every label was asked for from the first step (or no label):
    the whole explored area counts as searched.
    """
    first = max((since.get(lb, steps + 1) for lb in labels), default=1)
    return None if first <= 1 else int(first)


def channel_since(raw: object, n: int) -> list[int]:
    """The ``channel_since`` list of a map file (one step per label), checked.

    A file written before the list was kept has none: every label counts as asked for from the
    first step, as that file's maps were used.
    """
    if raw is None:
        return [1] * n
    if not (
        isinstance(raw, list)
        and len(raw) == n
        and all(isinstance(v, int) and not isinstance(v, bool) and v >= 1 for v in raw)
    ):
        raise ValueError(f"map state channel_since must be {n} steps >= 1, got {raw!r}")
    return [int(v) for v in raw]
