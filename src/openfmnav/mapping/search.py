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

from typing import TYPE_CHECKING

import numpy as np

from openfmnav.mapping.projection import FrameCells

if TYPE_CHECKING:
    from openfmnav.mapping.vssm import VSSM

Box = tuple[int, int, int, int]


def note_seen(last_seen: np.ndarray, fc: FrameCells, footprint: Box | None, step: int) -> None:
    """Stamp the cells this frame saw as free, and the agent's footprint box, with ``step``."""
    view = last_seen[fc.rows, fc.cols]
    view[fc.free] = step
    if footprint is not None:
        r0, r1, c0, c1 = footprint
        last_seen[r0:r1, c0:c1] = step


def frontier_explored(vssm: VSSM, box: Box) -> np.ndarray:
    """(r, c) bool of ``box``: the explored cells that count as searched for frontiers."""
    r0, r1, c0, c1 = box
    explored = vssm.explored[r0:r1, c0:c1]
    since = vssm.search_from
    if since is None:
        return explored
    return explored & (vssm.last_seen[r0:r1, c0:c1] >= since)
