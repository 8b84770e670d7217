"""Memory across goals in one house: the agent's map file (save and load) and a session view.

The goal-to-goal part is :meth:`openfmnav.agent.OpenFMNavAgent.new_task`; this module writes
what it keeps to a file and reads it back, so that a session can stop and go on later::

    agent.reset("find a bed")              # first goal: empty map
    ...act until done...
    agent.save_map("house-7.npz", house_id="house-00007")
    # later, maybe in another process:
    agent.load_map("house-7.npz", house_id="house-00007")
    agent.new_task("where can I wash my hands?")   # as if the session had never stopped

The file format is :mod:`openfmnav.mapping.persist`; the verification evidence is
:mod:`openfmnav.verification.persist`. See "Memory across goals" in ``docs/architecture.md``.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from openfmnav.agent.contracts import MapT
from openfmnav.agent.state import AgentState
from openfmnav.mapping.persist import (
    MapFileError,
    describe_grid,
    read_map_file,
    same_grid,
    write_map_file,
)
from openfmnav.mapping.relocalize import ScanMatcher
from openfmnav.verification.persist import (
    parse_verifier_state,
    restore_verifier,
    verifier_state,
)

log = logging.getLogger(__name__)


class MemoryMixin(AgentState[MapT]):
    """``save_map`` and ``load_map`` of :class:`~openfmnav.agent.OpenFMNavAgent`."""

    def save_map(self, path: str | os.PathLike[str], *, house_id: str) -> Path:
        """Write the map and the verification evidence of ``house_id`` to ``path`` (atomic).

        Written as they will be at the start of the next goal (:meth:`new_task`): the
        candidates' steps are moved back by this goal's steps.

        Parameters
        ----------
        path : path-like
            The map file (format ``openfmnav.map``, :mod:`openfmnav.mapping.persist`).
        house_id : str
            The house (scene id) the map is of; :meth:`load_map` refuses another.

        Raises
        ------
        RuntimeError
            Before the agent's first :meth:`act` (there is no map yet).
        TypeError
            If the agent's map is not a :class:`~openfmnav.mapping.VSSM`.
        """
        from openfmnav.mapping.vssm import VSSM

        vssm = self.vssm
        if vssm is None:
            raise RuntimeError("no map to save: the agent has not acted in this house yet")
        if not isinstance(vssm, VSSM):
            raise TypeError(f"only a VSSM map can be saved, not a {type(vssm).__name__}")
        arrays, meta = vssm.export_state()
        thr = self.config.detection_threshold
        instances = [
            {
                "label": inst.label,
                "center_xy": [round(float(v), 3) for v in inst.center_xy],
                "score": round(float(inst.score), 4),
                "cells": inst.size_cells,
            }
            for label in vssm.labels
            for inst in vssm.instances(label, thr)
        ]
        header: dict[str, Any] = {
            "labels": meta.pop("labels"),
            "map": meta,
            "instances": instances,
            "detection_threshold": thr,
            "verification": (
                None if self.verifier is None else verifier_state(self.verifier, steps_done=self._t)
            ),
            # The agent's goal counter: new_task's default seed counts on from it.
            "session": {"goal_counter": int(self._episode)},
        }
        matcher = self._matcher if self._matcher_map is vssm else None
        if matcher is not None:  # the odometry correction goes on where it was
            arrays = {**arrays, "relocalize_hits": matcher.hits}
            header["session"]["relocalize_offset_rc"] = [int(v) for v in matcher.offset_rc]
        out = write_map_file(path, house_id=house_id, grid=vssm.grid, arrays=arrays, header=header)
        log.info("map of %s written to %s (%d labels)", house_id, out, len(vssm.labels))
        return out

    def load_map(self, path: str | os.PathLike[str], *, house_id: str) -> None:
        """Read a map file of ``house_id``; the next goal is then begun with :meth:`new_task`.

        The file is read and checked in full before the agent changes: on an error the agent
        is as it was. After loading, :meth:`act` waits for :meth:`new_task` (a :meth:`reset`
        would clear the map again).

        Raises
        ------
        openfmnav.mapping.persist.MapFileError
            (a ``ValueError``) One line naming the file: missing, not a map file, truncated
            or corrupt, of a newer format version, of another house, or of another grid
            geometry than this agent's map config (``map.cell_m``, ``map.map_size_m``).
        TypeError
            If the agent's maps are not :class:`~openfmnav.mapping.VSSM`.
        """
        from openfmnav.mapping.vssm import VSSM

        mf = read_map_file(path, house_id=house_id)
        where = f"map file {str(path)!r}"
        g = mf.grid
        center = (g.x0_m + g.cols * g.cell_m / 2.0, g.y0_m + g.rows * g.cell_m / 2.0)
        vssm = self.nav.new_map(center)
        if not isinstance(vssm, VSSM):
            raise TypeError(f"only a VSSM map can be loaded, not a {type(vssm).__name__}")
        if not same_grid(vssm.grid, g):
            raise MapFileError(
                f"{where} has a grid of {describe_grid(g)}; this agent's map is "
                f"{describe_grid(vssm.grid)} (map.cell_m or map.map_size_m differ)"
            )
        vssm.grid = g  # the file's own origin, not one recomputed from its centre
        header = mf.header
        meta = dict(header.get("map") or {})
        meta["labels"] = header.get("labels")
        try:
            vssm.import_state(mf.arrays, meta)
        except ValueError as exc:
            raise MapFileError(f"{where} is corrupt ({exc})") from exc
        parsed = None
        state = header.get("verification")
        if state is not None:
            try:
                parsed = parse_verifier_state(state)
            except ValueError as exc:
                raise MapFileError(f"{where} is corrupt ({exc})") from exc
        session = header.get("session")
        goals = session.get("goal_counter") if isinstance(session, dict) else None
        if not isinstance(goals, int) or goals < 0:
            raise MapFileError(f"{where} is corrupt (session goal_counter {goals!r})")
        matcher = None
        hits = mf.arrays.get("relocalize_hits")
        if hits is not None and vssm.config.relocalize:
            matcher = ScanMatcher.for_map(vssm)
            try:
                matcher.restore(hits, session.get("relocalize_offset_rc"))  # type: ignore[union-attr]
            except ValueError as exc:
                raise MapFileError(f"{where} is corrupt ({exc})") from exc
        # Everything checked: from here nothing fails.
        self.vssm = vssm
        # Without saved evidence the matcher starts from the loaded obstacles (act).
        self._matcher, self._matcher_map = matcher, (vssm if matcher is not None else None)
        if self.verifier is not None:
            if parsed is None:
                self.verifier.reset([])
            else:
                restore_verifier(self.verifier, parsed)
        elif parsed is not None:
            log.info("%s: verification evidence ignored (verification is off)", where)
        self._episode = goals
        self._t = 0  # the file's steps are already those of the next goal
        self._started = False
        self.sensors.monitor.max_depth_m = float(vssm.config.max_depth_m)
        log.info("map of %s read from %s (%d labels)", house_id, path, len(vssm.labels))


def kept_objects(vssm: Any, threshold: float) -> dict[str, list[tuple[float, float]]]:
    """Label -> the centres of the objects on a kept map (at ``threshold``); empty without a
    map (or with a test's stand-in map that has no instances)."""
    if vssm is None or not hasattr(vssm, "instances"):
        return {}
    out: dict[str, list[tuple[float, float]]] = {}
    for label in vssm.labels:
        out[label] = [
            (float(c[0]), float(c[1]))
            for c in (i.center_xy for i in vssm.instances(label, threshold))
        ]
    return out


class ContinuingAgent:
    """An agent whose ``reset`` begins the next goal of its session (:meth:`new_task`).

    For runners that reset the agent at every episode
    (:func:`openfmnav.eval.worker.run_episode`): ``openfmnav run --map`` wraps the agent in
    this after loading the map. Every other attribute is the agent's own.
    """

    def __init__(self, agent: Any) -> None:
        self._agent = agent

    def reset(
        self,
        instruction: str,
        *,
        target_categories: Sequence[str] | None = None,
        seed: int | None = None,
    ) -> None:
        del target_categories  # OpenFMNav reads only the instruction (see reset)
        self._agent.new_task(instruction, seed=seed)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._agent, name)


__all__ = ["ContinuingAgent", "MemoryMixin", "kept_objects"]
