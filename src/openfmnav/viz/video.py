"""Episode videos: the RGB view beside the growing map, with the goal and the reasoning.

:class:`EpisodeVideo` composes one frame per call of :meth:`EpisodeVideo.add` and writes an MP4
through imageio-ffmpeg (H.264), or an animated GIF when the path ends in ``.gif`` or ffmpeg is
missing.
"""

from __future__ import annotations

import logging
import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from openfmnav.types import AreaDescription

log = logging.getLogger(__name__)


def _fit(img: np.ndarray, height: int) -> np.ndarray:
    h, w = img.shape[:2]
    if h == height:
        return img
    width = max(1, int(round(w * height / h)))
    return cv2.resize(img, (width, height), interpolation=cv2.INTER_AREA)


def area_phrase(area: AreaDescription | Mapping[str, Any]) -> str:
    """A frontier area as a reader wants it, from its record or its decision entry.

    Parameters
    ----------
    area : AreaDescription or mapping
        The record, or a frontier entry of a decision in ``episode.json`` (its ``objects``;
        an entry written before ``objects`` were recorded shows its ``description`` as is).

    >>> area_phrase(AreaDescription.of(["bed", "lamp"]))
    'area with bed and lamp'
    >>> area_phrase({"description": "This area contains nothing.", "objects": []})
    'area: no objects seen yet'
    """
    if isinstance(area, AreaDescription):
        return area.phrase()
    objects = area.get("objects")
    if objects is None:
        return str(area.get("description", ""))
    return AreaDescription.of(str(o) for o in objects).phrase()


def goal_phrase(mode: str | None, label: str | AreaDescription | None) -> str:
    """What the agent is doing, e.g. ``going to 'bed'``, ``exploring (area with sink)``.

    ``label`` is the object goal's label, or the frontier goal's area record (a frontier
    goal's label text is shown as is).

    >>> goal_phrase("frontier", AreaDescription())
    'exploring (area: no objects seen yet)'
    >>> goal_phrase("object", "bed")
    "going to 'bed'"
    """
    if mode == "object":
        return f"going to '{label}'"
    if mode == "frontier":
        shown = label.phrase() if isinstance(label, AreaDescription) else (label or "")
        return f"exploring ({shown})"
    if mode in (None, "", "none"):
        return "no goal yet (looking around)"
    return f"{mode}" + (f" ({label})" if label else "")


def wrap_lines(
    lines: Sequence[str], width_px: int, max_rows: int, scale: float = 0.45
) -> list[str]:
    """Wrap ``lines`` to ``width_px`` pixels (Hershey simplex at ``scale``) in at most
    ``max_rows`` rows; text that is cut ends in "..." (never mid-word without a mark)."""
    char_px = max(
        1,
        cv2.getTextSize("abcdefghijklmnopqrstuvwxyz", cv2.FONT_HERSHEY_SIMPLEX, scale, 1)[0][0]
        / 26,
    )
    width_chars = max(10, int(width_px / char_px))
    rows: list[str] = []
    cut = False
    for line in lines:
        wrapped = textwrap.wrap(str(line), width_chars) or [""]
        for w in wrapped:
            if len(rows) == max_rows:
                cut = True
                break
            rows.append(w)
        if cut:
            break
    if cut and rows:
        last = rows[-1]
        if len(last) + 3 > width_chars:
            last = last[: width_chars - 3].rsplit(" ", 1)[0]
        rows[-1] = last.rstrip(" ,;:") + "..."
    return rows


def compose_frame(
    rgb: np.ndarray,
    map_img: np.ndarray,
    lines: Sequence[str],
    *,
    height: int = 360,
    text_rows: int = 5,
    map_width: int | None = None,
) -> np.ndarray:
    """One video frame: ``rgb`` and ``map_img`` side by side at ``height``, text below.

    Text is wrapped to the frame's width; if it needs more than ``text_rows`` rows the last
    row ends in "...". With ``map_width`` the map is letterboxed into ``height`` × ``map_width``
    pixels (its aspect kept), so every frame of a video has the same size.

    Returns
    -------
    np.ndarray
        (H, W, 3) uint8 with H and W multiples of 16 (what H.264 encoders want).
    """
    left = _fit(np.asarray(rgb, np.uint8), height)
    right = _fit(np.asarray(map_img, np.uint8), height)
    if map_width is not None and right.shape[1] != map_width:
        if right.shape[1] > map_width:
            h2 = max(1, int(round(height * map_width / right.shape[1])))
            right = cv2.resize(right, (map_width, h2), interpolation=cv2.INTER_AREA)
        canvas = np.full((height, map_width, 3), 255, np.uint8)
        y0 = (height - right.shape[0]) // 2
        x0 = (map_width - right.shape[1]) // 2
        canvas[y0 : y0 + right.shape[0], x0 : x0 + right.shape[1]] = right
        right = canvas
    top = np.concatenate([left, np.full((height, 6, 3), 255, np.uint8), right], axis=1)
    wrapped = wrap_lines(lines, top.shape[1] - 12, text_rows)
    band = np.full((18 * text_rows + 8, top.shape[1], 3), 255, np.uint8)
    for i, line in enumerate(wrapped):
        cv2.putText(
            band, line, (6, 18 + 18 * i), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1, cv2.LINE_AA
        )
    frame = np.concatenate([top, band], axis=0)
    H = -(-frame.shape[0] // 16) * 16
    W = -(-frame.shape[1] // 16) * 16
    out = np.full((H, W, 3), 255, np.uint8)
    out[: frame.shape[0], : frame.shape[1]] = frame
    return out


class VideoExtent:
    """The map cells a video shows: fixed, so the map does not rescale from frame to frame.

    Given the house's bounds (world metres) the extent is those bounds (padded) from the first
    frame. Without them it starts at ``min_size_m`` round the first box and grows in steps of
    ``step_m`` only when the explored area leaves it (a handful of jumps per episode, not one
    per frame).
    """

    def __init__(
        self,
        grid: Any,
        bounds_xy: tuple[float, float, float, float] | None = None,
        *,
        margin_m: float = 0.5,
        step_m: float = 4.0,
    ) -> None:
        self.grid = grid
        self.step = max(1, int(round(step_m / grid.cell_m)))
        self.box: tuple[int, int, int, int] | None = None
        self.fixed = bounds_xy is not None
        if bounds_xy is not None:
            x0, y0, x1, y1 = bounds_xy
            ra, ca = grid.point_to_cell(x0 - margin_m, y0 - margin_m)
            rb, cb = grid.point_to_cell(x1 + margin_m, y1 + margin_m)
            self.box = self._clip((min(ra, rb), max(ra, rb) + 1, min(ca, cb), max(ca, cb) + 1))

    def _clip(self, b: tuple[int, int, int, int]) -> tuple[int, int, int, int]:
        return (max(0, b[0]), min(self.grid.rows, b[1]), max(0, b[2]), min(self.grid.cols, b[3]))

    def update(self, want: tuple[int, int, int, int]) -> tuple[int, int, int, int]:
        """The box to draw given the box ``want`` the picture needs now (cells)."""
        if self.fixed and self.box is not None:
            return self.box
        if self.box is None:
            self.box = self._clip(want)
            return self.box
        r0, r1, c0, c1 = self.box
        s = self.step
        if want[0] < r0:
            r0 -= s * -(-(r0 - want[0]) // s)
        if want[1] > r1:
            r1 += s * -(-(want[1] - r1) // s)
        if want[2] < c0:
            c0 -= s * -(-(c0 - want[2]) // s)
        if want[3] > c1:
            c1 += s * -(-(want[3] - c1) // s)
        self.box = self._clip((r0, r1, c0, c1))
        return self.box


class EpisodeVideo:
    """Stream frames to an MP4 (or collect them for a GIF).

    MP4 frames go straight to ffmpeg, so a 500-step episode does not sit in memory. GIF frames
    are kept at half size. If ffmpeg cannot be started the video falls back to a GIF beside the
    requested path (logged; :meth:`close` returns the path written).

    Parameters
    ----------
    path : path-like
        ``.mp4`` or ``.gif``.
    fps : float
        Frames per second.
    """

    #: Height of the RGB view and of the map in a frame, pixels.
    HEIGHT_PX = 480

    def __init__(self, path: str | Path, *, fps: float = 8.0) -> None:
        self.path = Path(path)
        self.fps = float(fps)
        self.n_frames = 0
        self._shape: tuple[int, ...] | None = None
        self._writer: Any = None
        self._gif: list[Any] | None = None
        self.first_frame: np.ndarray | None = None
        self._map_width: int | None = None

    def _open(self) -> None:
        import imageio.v2 as imageio

        self.path.parent.mkdir(parents=True, exist_ok=True)
        if self.path.suffix.lower() == ".gif":
            self._gif = []
            return
        try:
            self._writer = imageio.get_writer(
                self.path,
                fps=self.fps,
                codec="libx264",
                quality=6,
                macro_block_size=16,
                pixelformat="yuv420p",
            )
        except Exception as exc:  # noqa: BLE001 - ffmpeg missing: GIF instead, logged
            log.warning(
                "cannot write MP4 (%s; ffmpeg comes with pip install 'openfmnav[sim]'); "
                "writing a GIF instead",
                exc,
            )
            self.path = self.path.with_suffix(".gif")
            self._gif = []

    def add(self, rgb: np.ndarray, map_img: np.ndarray, lines: Sequence[str] = ()) -> None:
        """Add one frame: ``rgb`` beside ``map_img``, ``lines`` of text below."""
        if self._map_width is None:
            h, w = map_img.shape[:2]
            # Room for the map to grow a little wider than it starts.
            self._map_width = int(round(w * self.HEIGHT_PX / h * 1.25))
        frame = compose_frame(rgb, map_img, lines, map_width=self._map_width, height=self.HEIGHT_PX)
        if self._shape is None:
            self._shape = frame.shape
            self.first_frame = frame
            self._open()
        elif frame.shape != self._shape:
            fixed = np.full(self._shape, 255, np.uint8)
            h, w = min(self._shape[0], frame.shape[0]), min(self._shape[1], frame.shape[1])
            fixed[:h, :w] = frame[:h, :w]
            frame = fixed
        self.n_frames += 1
        if self._gif is not None:
            self._gif.append(frame[::2, ::2].copy())
        else:
            self._writer.append_data(frame)

    def close(self) -> Path:
        """Finish the file and return its path.

        Raises
        ------
        ValueError
            If no frame was added.
        """
        import imageio.v2 as imageio

        if self.n_frames == 0:
            raise ValueError(f"no frames to write to {str(self.path)!r}")
        if self._writer is not None:
            self._writer.close()
            self._writer = None
        if self._gif is not None:
            imageio.mimsave(self.path, self._gif, duration=1.0 / self.fps, loop=0)
            self._gif = None
        return self.path
