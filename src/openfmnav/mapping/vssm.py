"""The Versatile Semantic Score Map (VSSM): occupied, explored and one score channel per label.

The map covers ``map_size_m`` (48 m) square around ``center_xy`` at ``cell_m`` (5 cm) cells
(960 × 960). The whole map is kept, but every update and query touches only a crop: a frame
updates the square of ``max_depth_m`` around the camera, queries use per-channel bounding boxes,
and the planner and frontier search work on the explored bounding box. This gives the speed of
the paper's re-centred 480 × 480 local window without moving data when the agent moves;
:meth:`VSSM.local_window` returns that 24 m window around any point for pictures.

:class:`VSSM` is the facade; the work is done by functions by concern:

* :mod:`~openfmnav.mapping.crops`: cell boxes, disc crops and the local window;
* :mod:`~openfmnav.mapping.geometry_update`: the geometry channels (``occupied``: obstacle
  points 0.25 m above the floor up to camera height + 0.5 m; ``tall``: obstacle points above
  ``tall_height_m``, walls and tall furniture that block the line of sight; ``blocked``:
  collision evidence written by the planner; ``explored``: free-space carving, hits and the
  agent's footprint of ``robot.agent_radius_m``), and the clearing of stale obstacles;
* :mod:`~openfmnav.mapping.score_fusion`: detections projected and fused per label
  (``max(s, S + (1 - S) * s * r)`` where detected, ``× score_decay`` where seen again without
  a detection and the object could have been in the vertical field of view), and the views
  each label was detected from;
* :mod:`~openfmnav.mapping.label_queries`: cells, blobs (:class:`MapInstance`) and labels above
  a threshold.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Iterable, Sequence

import numpy as np

from openfmnav.config import DETECTION_THRESHOLD, MapConfig
from openfmnav.labels import normalize_label
from openfmnav.mapping import geometry_update, label_queries, score_fusion, search
from openfmnav.mapping.crops import Box, box_of, local_window, union_box
from openfmnav.mapping.grid import Grid
from openfmnav.mapping.label_queries import LABELS_IN_SIGHT_SAMPLES, MapInstance
from openfmnav.mapping.projection import (
    FrameCells,
    ProjectedFrame,
    check_pose,
    project_depth,
    rasterize,
)
from openfmnav.mapping.score_fusion import VIEW_MEMORY, View
from openfmnav.types import Detection, Observation

log = logging.getLogger(__name__)

__all__ = ["LABELS_IN_SIGHT_SAMPLES", "VIEW_MEMORY", "VSSM", "Box", "MapInstance"]


def _normalise_label(label: str) -> str:
    if not isinstance(label, str):
        raise ValueError(f"label must be a string, got {label!r}")
    text = normalize_label(label)
    if not text:
        raise ValueError(f"label must not be empty, got {label!r}")
    return text


class VSSM:
    """Top-down score map. See the module docstring for the fusion rule.

    Parameters
    ----------
    config : MapConfig, optional
        Geometry and fusion settings (``agent_radius_m`` is ``robot.agent_radius_m``).
    center_xy : tuple of float
        World point at the centre of the map (use the episode's start position).

    Attributes
    ----------
    grid : Grid
        Geometry of every array below.
    occupied : np.ndarray
        (rows, cols) bool, obstacles seen by depth.
    blocked : np.ndarray
        (rows, cols) bool, cells marked by collisions (never cleared by depth).
    explored : np.ndarray
        (rows, cols) bool, cells the camera has seen (hits and carved free space).
    tall : np.ndarray
        (rows, cols) bool, obstacle cells with points at or above ``tall_height_m`` (walls,
        tall furniture): they block the line of sight on the map.
    """

    def __init__(
        self, config: MapConfig | None = None, center_xy: tuple[float, float] = (0, 0)
    ) -> None:
        cfg = config or MapConfig()
        if not (math.isfinite(cfg.cell_m) and cfg.cell_m > 0):
            raise ValueError(f"cell_m must be a positive number of metres, got {cfg.cell_m!r}")
        if cfg.min_depth_m >= cfg.max_depth_m:
            raise ValueError(
                f"min_depth_m {cfg.min_depth_m!r} must be below max_depth_m {cfg.max_depth_m!r}"
            )
        if not (math.isfinite(cfg.agent_radius_m) and cfg.agent_radius_m >= 0):
            raise ValueError(
                f"agent_radius_m must be a non-negative number of metres, "
                f"got {cfg.agent_radius_m!r}"
            )
        cx, cy = (float(v) for v in center_xy)
        if not (math.isfinite(cx) and math.isfinite(cy)):
            raise ValueError(f"center_xy must be finite, got {center_xy!r}")
        self.config = cfg
        self.grid = Grid.centered((cx, cy), cfg.map_size_m, cfg.cell_m)
        shape = self.grid.shape
        self.occupied = np.zeros(shape, bool)
        self.blocked = np.zeros(shape, bool)
        self.explored = np.zeros(shape, bool)
        self.tall = np.zeros(shape, bool)
        # Height range (metres) of the detection points that landed in each cell (NaN: none),
        # to tell whether a later frame could have seen the object there at all.
        self._det_zmin = np.full(shape, np.nan, np.float32)
        self._det_zmax = np.full(shape, np.nan, np.float32)
        self._clear_votes = np.zeros(shape, np.uint8)
        # The map step each cell was last seen at, and the step from which frontiers count
        # cells as searched (None: all explored cells): :mod:`openfmnav.mapping.search`.
        self.last_seen = np.zeros(shape, np.int32)
        self.search_from: int | None = None
        self._channels: dict[str, np.ndarray] = {}
        self._chan_box: dict[str, Box | None] = {}
        self._chan_since: dict[str, int] = {}  # the first map step each label was asked for
        self._explored_box: Box | None = None
        self.steps = 0
        #: Incremented whenever :attr:`occupied` or :attr:`blocked` changes.
        self.obstacle_version = 0
        self.last_frame: ProjectedFrame | None = None
        #: Cells (N, 2) ``(row, col)`` where each label's detections of the latest frame
        #: landed (normalised label -> cells); emptied at every :meth:`update`.
        self.last_detections: dict[str, np.ndarray] = {}
        # Per label, the latest views that detected it: (camera x, camera y, detection centre
        # x, detection centre y), world metres; which side an object was seen from.
        self._views: dict[str, list[View]] = {}

    # ------------------------------------------------------------------ channels
    @property
    def labels(self) -> list[str]:
        """Labels with a channel, in the order they were added."""
        return list(self._channels)

    def add_channel(self, label: str) -> np.ndarray:
        """Create the score channel of ``label`` (no-op if it exists) and return it."""
        key = _normalise_label(label)
        if key not in self._channels:
            self._channels[key] = np.zeros(self.grid.shape, np.float32)
            self._chan_box[key] = None
            self._chan_since[key] = self.steps + 1
            log.debug("VSSM channel %r added at step %d", key, self.steps)
        return self._channels[key]

    def searched_since(self, labels: Sequence[str]) -> int | None:
        """The map step from which every one of ``labels`` was asked for (None: from the
        first), to set :attr:`search_from` for a goal that looks for them."""
        return search.searched_since(self._chan_since, labels, self.steps)

    def has_channel(self, label: str) -> bool:
        return _normalise_label(label) in self._channels

    def channel(self, label: str) -> np.ndarray:
        """(rows, cols) float32 scores in [0, 1] of ``label``.

        Raises
        ------
        KeyError
            If the label has no channel (the message lists those that exist).
        """
        key = _normalise_label(label)
        if key not in self._channels:
            raise KeyError(f"no channel {key!r}; labels: {', '.join(self._channels) or 'none'}")
        return self._channels[key]

    @property
    def obstacles(self) -> np.ndarray:
        """(rows, cols) bool, ``occupied | blocked`` (see :meth:`obstacles_in`)."""
        return self.obstacles_in((0, self.grid.rows, 0, self.grid.cols))

    def obstacles_in(self, box: Box) -> np.ndarray:
        """The one obstacle view: cells seen as obstacles by depth or marked by a collision.

        Parameters
        ----------
        box : tuple of int
            ``(r0, r1, c0, c1)`` cell window (end-exclusive).

        Returns
        -------
        np.ndarray
            (r1 - r0, c1 - c0) bool, ``occupied | blocked`` there (a new array).
        """
        r0, r1, c0, c1 = box
        return self.occupied[r0:r1, c0:c1] | self.blocked[r0:r1, c0:c1]

    # ------------------------------------------------------------------ boxes
    @property
    def explored_box(self) -> Box | None:
        """(r0, r1, c0, c1) bounding box of explored cells, or None before the first frame."""
        return self._explored_box

    def refresh(self) -> None:
        """Recompute bounding boxes and versions after editing the arrays by hand."""
        self._explored_box = box_of(self.explored | self.occupied | self.blocked)
        for key, ch in self._channels.items():
            self._chan_box[key] = box_of(ch > 0)
        self.obstacle_version += 1

    def local_window(self, center_xy: tuple[float, float]) -> tuple[slice, slice]:
        """Row and column slices of the ``local_size_m`` window around ``center_xy``."""
        return local_window(self.grid, center_xy, self.config.local_size_m)

    # ------------------------------------------------------------------ update
    def update(
        self,
        observation: Observation,
        detections: Sequence[Detection] = (),
        labels: Iterable[str] | None = None,
    ) -> FrameCells | None:
        """Fuse one observation and its detections into the map.

        Parameters
        ----------
        observation : Observation
            Depth, pose, tilt and intrinsics are used.
        detections : sequence of Detection
            Masks of the same size as the depth image. A detection's label gets a channel if it
            has none.
        labels : iterable of str, optional
            The labels the detector was asked for in this frame (they get channels if new).
            Only these channels decay where they were not detected. ``None`` means every
            existing channel was asked for.

        Returns
        -------
        FrameCells or None
            What the frame said about its crop (None if the camera is outside the map).

        Raises
        ------
        ValueError
            Depth or mask of the wrong shape, non-finite pose.
        """
        cfg = self.config
        check_pose(observation.pose)
        frame = project_depth(
            observation.depth_m,
            observation.intrinsics,
            observation.pose,
            observation.tilt_rad,
            observation.camera_height_m,
            min_depth_m=cfg.min_depth_m,
            max_depth_m=cfg.max_depth_m,
            obstacle_min_height_m=cfg.obstacle_min_height_m,
            obstacle_above_camera_m=cfg.obstacle_above_camera_m,
            stride=cfg.depth_stride,
            carve_beyond_range=cfg.carve_beyond_range,
        )
        hw = observation.depth_m.shape
        for det in detections:
            if det.mask.shape != hw:
                raise ValueError(
                    f"detection mask for {det.label!r} has shape {det.mask.shape}, "
                    f"expected the depth shape {hw}"
                )
        asked = set(self._channels)
        if labels is not None:
            asked = {_normalise_label(lb) for lb in labels}
        for lb in sorted(asked):
            self.add_channel(lb)
        keyed: list[tuple[str, Detection]] = []
        for det in detections:
            key = _normalise_label(det.label)
            self.add_channel(key)
            asked.add(key)
            keyed.append((key, det))
        self.steps += 1
        self.last_frame = frame
        self.last_detections = {}
        fc = rasterize(self.grid, frame, cfg.max_depth_m, tall_height_m=cfg.tall_height_m)
        if fc is None:
            log.warning("observation at %s lies outside the map", observation.pose.xy)
            return None
        footprint = geometry_update.mark_footprint(
            self.explored, self.grid, observation.pose.xy, cfg.agent_radius_m
        )
        self._explored_box = union_box(self._explored_box, footprint)
        changed, free_box = geometry_update.fuse_geometry(
            occupied=self.occupied,
            tall=self.tall,
            explored=self.explored,
            clear_votes=self._clear_votes,
            grid=self.grid,
            fc=fc,
            frame=frame,
            obstacle_clear_views=cfg.obstacle_clear_views,
        )
        self._explored_box = union_box(self._explored_box, free_box)
        search.note_seen(self.last_seen, fc, footprint, self.steps)
        if changed:
            self.obstacle_version += 1
        self._fuse_detections(observation, keyed, asked, fc)
        return fc

    def _fuse_detections(
        self,
        observation: Observation,
        detections: Sequence[tuple[str, Detection]],
        asked: set[str],
        fc: FrameCells,
    ) -> None:
        cfg = self.config
        scores, hits = score_fusion.project_detections(observation, detections, self.grid, fc, cfg)
        for h in hits:
            self._note_view(h.label, observation, h.rows, h.cols)
        score_fusion.record_heights(self._det_zmin, self._det_zmax, hits)
        seen = fc.free & score_fusion.could_see_objects(
            self._det_zmin, self._det_zmax, self.grid, observation, fc
        )
        score_fusion.fuse_scores(
            self._channels,
            self._chan_box,
            scores,
            seen,
            asked,
            fc,
            decay=cfg.score_decay,
            reinforce=cfg.score_reinforce,
        )

    def _note_view(
        self, key: str, observation: Observation, rr: np.ndarray, cc: np.ndarray
    ) -> None:
        """Remember that ``key`` was detected in this frame on cells ``rr``, ``cc`` (full-map
        indices) and where the camera stood."""
        cells = np.stack([rr, cc], axis=1).astype(np.int64)
        prev = self.last_detections.get(key)
        self.last_detections[key] = cells if prev is None else np.concatenate([prev, cells])
        x, y = self.grid.cell_to_world(rr, cc)
        score_fusion.note_view(self._views.setdefault(key, []), observation.pose.xy, x, y)

    # ------------------------------------------------------------------ collisions
    def mark_blocked(self, x_m: np.ndarray, y_m: np.ndarray) -> int:
        """Mark the cells holding world points as blocked (collision evidence).

        Returns the number of cells newly blocked.
        """
        new = geometry_update.mark_blocked(self.blocked, self.explored, self.grid, x_m, y_m)
        if new:
            self.obstacle_version += 1
        return new

    def clear_collisions_near(
        self, xy: tuple[float, float], radius_m: float = 0.6, body_radius_m: float = 0.15
    ) -> int:
        """Forget collision marks within ``radius_m`` of ``xy`` and depth obstacles under the
        agent's own body (within ``body_radius_m``); returns the number of cells cleared.

        The marks of earlier bumps can close a doorway on the map; the agent calls this (as
        ``NavParts.unstick``) when the planner finds no path to any goal from where it stands.
        """
        cleared = geometry_update.clear_collisions_near(
            self.blocked, self.occupied, self.grid, xy, radius_m, body_radius_m
        )
        if cleared:
            self.obstacle_version += 1
        return cleared

    # ------------------------------------------------------------------ queries
    def seen_in_last_frame(self, label: str, cells: np.ndarray) -> bool:
        """Did the latest frame detect ``label`` on (or one cell next to) one of ``cells``?

        Parameters
        ----------
        label : str
        cells : np.ndarray
            (N, 2) int ``(row, col)`` cells of one object instance.
        """
        det = self.last_detections.get(_normalise_label(label))
        return label_queries.cells_touch(det, cells)

    def view_direction(
        self, label: str, xy: tuple[float, float], radius_m: float
    ) -> tuple[float, float] | None:
        """Mean unit vector (world frame) from ``xy`` towards the cameras that detected
        ``label`` within ``radius_m`` of ``xy`` (the side the object was seen from); None if
        no such view is remembered or the directions cancel out."""
        views = self._views.get(_normalise_label(label), [])
        return score_fusion.view_direction(views, xy, radius_m)

    def cells_above(self, label: str, threshold: float = DETECTION_THRESHOLD) -> np.ndarray:
        """(N, 2) int64 ``(row, col)`` cells of ``label`` with score >= ``threshold``."""
        key = _normalise_label(label)
        if key not in self._channels:
            return np.zeros((0, 2), np.int64)
        return label_queries.cells_above(self._channels[key], self._chan_box[key], threshold)

    def instances(self, label: str, threshold: float = DETECTION_THRESHOLD) -> list[MapInstance]:
        """Connected blobs (8-connected, gaps of one cell bridged) of ``label`` above threshold.

        Sorted by best score, highest first. An unknown label has no instances.
        """
        key = _normalise_label(label)
        if key not in self._channels:
            return []
        return label_queries.instances(
            key, self._channels[key], self._chan_box[key], self.grid, threshold
        )

    def labels_near(
        self, xy: tuple[float, float], radius_m: float, threshold: float = DETECTION_THRESHOLD
    ) -> list[str]:
        """Labels with a cell scoring >= ``threshold`` within ``radius_m`` of the point ``xy``."""
        return label_queries.labels_near(
            self._channels, self._chan_box, self.grid, xy, radius_m, threshold
        )

    def labels_in_sight(
        self,
        cells: np.ndarray,
        radius_m: float,
        threshold: float = DETECTION_THRESHOLD,
        samples: int = LABELS_IN_SIGHT_SAMPLES,
    ) -> list[str]:
        """Labels mapped within ``radius_m`` of an object that a straight line from it reaches
        over no tall cell (a wall, a wardrobe): what stands in the same room as it.

        Parameters
        ----------
        cells : np.ndarray
            (N, 2) int ``(row, col)`` cells of the object (a :class:`MapInstance`'s ``cells``);
            its own labels are not left out (the caller drops what it wants).
        radius_m : float
            Distance from the object's mean position, metres.
        threshold : float
            Least cell score of a label.
        samples : int
            Cells of each label tried (spread over its cells in the disc); one line in sight is
            enough.
        """
        return label_queries.labels_in_sight(
            self._channels,
            self._chan_box,
            self.grid,
            self.tall,
            cells,
            radius_m,
            threshold,
            samples,
        )

    def label_masks(self, threshold: float, box: Box) -> dict[str, np.ndarray]:
        """Per label, the bool mask of cells >= ``threshold`` inside ``box`` (only non-empty)."""
        return label_queries.label_masks(self._channels, self._chan_box, threshold, box)

    # ------------------------------------------------------------------ persistence
    #: Geometry and evidence arrays written by :meth:`export_state`, with their dtypes.
    STATE_ARRAYS = {
        "occupied": np.dtype(bool),
        "blocked": np.dtype(bool),
        "explored": np.dtype(bool),
        "tall": np.dtype(bool),
        "det_zmin": np.dtype(np.float32),
        "det_zmax": np.dtype(np.float32),
        "clear_votes": np.dtype(np.uint8),
        "last_seen": np.dtype(np.int32),
    }

    def export_state(self) -> tuple[dict[str, np.ndarray], dict[str, object]]:
        """Everything a later :meth:`import_state` needs, as arrays and JSON-able data.

        Returns
        -------
        arrays : dict of str to np.ndarray
            The (rows, cols) arrays of :data:`STATE_ARRAYS` and one float32 score channel per
            label, named ``channel_000``, ``channel_001``, ... in :attr:`labels` order (the
            map's own arrays, not copies).
        meta : dict
            ``labels``, ``explored_box`` and ``channel_boxes`` (``[r0, r1, c0, c1]`` or
            None), ``steps``, ``obstacle_version`` and ``views`` (label -> list of
            ``[camera x, camera y, detection x, detection y]``, world metres).
        """
        arrays: dict[str, np.ndarray] = {
            "occupied": self.occupied,
            "blocked": self.blocked,
            "explored": self.explored,
            "tall": self.tall,
            "det_zmin": self._det_zmin,
            "det_zmax": self._det_zmax,
            "clear_votes": self._clear_votes,
            "last_seen": self.last_seen,
        }
        for i, ch in enumerate(self._channels.values()):
            arrays[f"channel_{i:03d}"] = ch

        def box(b: Box | None) -> list[int] | None:
            return None if b is None else [int(v) for v in b]

        meta: dict[str, object] = {
            "labels": list(self._channels),
            "explored_box": box(self._explored_box),
            "channel_boxes": [box(self._chan_box[k]) for k in self._channels],
            "channel_since": [int(self._chan_since.get(k, 1)) for k in self._channels],
            "steps": int(self.steps),
            "obstacle_version": int(self.obstacle_version),
            "views": {k: [list(v) for v in views] for k, views in self._views.items()},
        }
        return arrays, meta

    def import_state(self, arrays: dict[str, np.ndarray], meta: dict[str, object]) -> None:
        """Replace the map's contents by an :meth:`export_state` of a map of this grid.

        Everything is checked before anything is changed: on an error the map is as it was.

        Raises
        ------
        ValueError
            An array missing or of the wrong shape or dtype, a label or box that does not
            parse (naming it).
        """
        shape = self.grid.shape
        labels_raw = meta.get("labels")
        if not isinstance(labels_raw, list):
            raise ValueError("map state lacks its list of labels")
        labels = [_normalise_label(lb) for lb in labels_raw]
        if len(set(labels)) != len(labels):
            raise ValueError(f"map state repeats a label: {labels}")
        want = dict(self.STATE_ARRAYS)
        for i in range(len(labels)):
            want[f"channel_{i:03d}"] = np.dtype(np.float32)
        got: dict[str, np.ndarray] = {}
        if "last_seen" not in arrays:  # a file written before cells were stamped
            arrays = {**arrays, "last_seen": np.zeros(shape, np.int32)}
        for name, dtype in want.items():
            if name not in arrays:
                raise ValueError(f"map state lacks the array {name!r}")
            a = np.asarray(arrays[name])
            if a.shape != shape or a.dtype != dtype:
                raise ValueError(
                    f"map array {name!r} is {a.dtype} {a.shape}, expected {dtype} {shape}"
                )
            got[name] = np.array(a, copy=True)

        def box(v: object, what: str) -> Box | None:
            if v is None:
                return None
            if not (isinstance(v, list) and len(v) == 4 and all(isinstance(x, int) for x in v)):
                raise ValueError(f"map state {what} must be [r0, r1, c0, c1] or null, got {v!r}")
            return (v[0], v[1], v[2], v[3])

        cboxes = meta.get("channel_boxes")
        if not isinstance(cboxes, list) or len(cboxes) != len(labels):
            raise ValueError("map state needs one channel box per label")
        chan_box = {k: box(b, f"box of {k!r}") for k, b in zip(labels, cboxes, strict=True)}
        since = search.channel_since(meta.get("channel_since"), len(labels))
        explored_box = box(meta.get("explored_box"), "explored_box")
        views_raw = meta.get("views", {})
        if not isinstance(views_raw, dict):
            raise ValueError("map state views must be an object of label -> views")
        views: dict[str, list[View]] = {}
        for k, vs in views_raw.items():
            if not isinstance(vs, list) or not all(isinstance(v, list) and len(v) == 4 for v in vs):
                raise ValueError(f"map state views of {k!r} must be lists of 4 numbers")
            views[_normalise_label(k)] = [
                (float(a), float(b), float(c), float(d)) for a, b, c, d in vs
            ]
        steps, version = meta.get("steps", 0), meta.get("obstacle_version", 0)
        if not (isinstance(steps, int) and isinstance(version, int)):
            raise ValueError("map state steps and obstacle_version must be integers")
        # All checked: now change the map.
        self.occupied, self.blocked = got["occupied"], got["blocked"]
        self.explored, self.tall = got["explored"], got["tall"]
        self._det_zmin, self._det_zmax = got["det_zmin"], got["det_zmax"]
        self._clear_votes = got["clear_votes"]
        self.last_seen = got["last_seen"]
        self._channels = {k: got[f"channel_{i:03d}"] for i, k in enumerate(labels)}
        self._chan_box = chan_box
        self._chan_since = dict(zip(labels, since, strict=True))
        self._explored_box = explored_box
        self._views = views
        self.steps = steps
        self.obstacle_version = version
        self.last_frame = None
        self.last_detections = {}
