"""Episode videos: the RGB view beside the growing map, with the goal and the reasoning.

:class:`EpisodeVideo` composes one frame per call of :meth:`EpisodeVideo.add` and writes an MP4
through imageio-ffmpeg (H.264), or an animated GIF when the path ends in ``.gif`` or ffmpeg is
missing.
"""

from __future__ import annotations

import logging
import textwrap
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import cv2
import numpy as np

log = logging.getLogger(__name__)


def _fit(img: np.ndarray, height: int) -> np.ndarray:
    h, w = img.shape[:2]
    if h == height:
        return img
    width = max(1, int(round(w * height / h)))
    return cv2.resize(img, (width, height), interpolation=cv2.INTER_AREA)


def compose_frame(
    rgb: np.ndarray,
    map_img: np.ndarray,
    lines: Sequence[str],
    *,
    height: int = 360,
    text_rows: int = 4,
    width_chars: int = 110,
) -> np.ndarray:
    """One video frame: ``rgb`` and ``map_img`` side by side at ``height``, text below.

    Returns
    -------
    np.ndarray
        (H, W, 3) uint8 with H and W multiples of 16 (what H.264 encoders want).
    """
    left = _fit(np.asarray(rgb, np.uint8), height)
    right = _fit(np.asarray(map_img, np.uint8), height)
    top = np.concatenate([left, np.full((height, 6, 3), 255, np.uint8), right], axis=1)
    wrapped: list[str] = []
    for line in lines:
        wrapped += textwrap.wrap(str(line), width_chars) or [""]
    wrapped = wrapped[:text_rows]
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

    def __init__(self, path: str | Path, *, fps: float = 8.0) -> None:
        self.path = Path(path)
        self.fps = float(fps)
        self.n_frames = 0
        self._shape: tuple[int, ...] | None = None
        self._writer: Any = None
        self._gif: list[Any] | None = None
        self.first_frame: np.ndarray | None = None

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
            log.warning("cannot write MP4 (%s); writing a GIF instead", exc)
            self.path = self.path.with_suffix(".gif")
            self._gif = []

    def add(self, rgb: np.ndarray, map_img: np.ndarray, lines: Sequence[str] = ()) -> None:
        """Add one frame: ``rgb`` beside ``map_img``, ``lines`` of text below."""
        frame = compose_frame(rgb, map_img, lines)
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
