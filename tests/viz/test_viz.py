from dataclasses import dataclass

import imageio.v2 as imageio
import imageio_ffmpeg
import numpy as np
import pytest

from openfmnav.mapping.grid import Grid
from openfmnav.viz.map import FREE, GOAL, OBSTACLE, TRAJECTORY, UNEXPLORED, render_map
from openfmnav.viz.video import EpisodeVideo, compose_frame


@dataclass
class Inst:
    label: str
    score: float
    cells: np.ndarray
    center_xy: tuple


class TinyMap:
    """4 m x 4 m at 10 cm: left half explored, a wall at x = 1.0 m, a bed at (-1, 1)."""

    def __init__(self):
        self.grid = Grid.centered((0.0, 0.0), 4.0, 0.1)
        shape = self.grid.shape
        self.explored = np.zeros(shape, bool)
        self.explored[:, :20] = True
        self.occupied = np.zeros(shape, bool)
        self.occupied[:, 30] = True
        self.blocked = np.zeros(shape, bool)
        self.explored_box = (0, 40, 0, 40)
        self._bed = np.zeros(shape, np.float32)
        self._bed[28:32, 8:12] = 0.9  # rows 28-31 -> y 0.8..1.2, cols 8-11 -> x -1.2..-0.8
        self.labels = ["bed"]

    def channel(self, label):
        return self._bed

    def instances(self, label, threshold):
        rr, cc = np.nonzero(self._bed >= threshold)
        return [Inst("bed", 0.9, np.stack([rr, cc], 1), (-1.0, 1.0))]


@dataclass
class Fr:
    cells: np.ndarray
    goal_xy: tuple


def test_render_map_puts_things_where_they_are():
    m = TinyMap()
    fr = Fr(np.stack([np.arange(40), np.full(40, 20)], 1), (0.05, -1.0))
    img = render_map(
        m,
        trajectory=[(-1.5, -1.5, 0.0), (-0.5, -1.5, 1.57)],
        frontiers=[fr],
        goal_xy=(1.5, 1.5),
        goal_text="bed",
        looking_for=["bed"],
        legend=False,
        labels_on_map=False,
        box=(0, 40, 0, 40),
        max_px=400,
    )
    assert img.shape == (400, 400, 3)
    s = 10  # pixels per cell

    def px(x, y):  # world -> (row, col) pixel, north up
        return int((2.0 - y) / 0.1 * s), int((x + 2.0) / 0.1 * s)

    r, c = px(-1.9, 1.9)
    assert tuple(img[r, c]) == FREE  # explored, top-left
    r, c = px(1.9, -1.2)
    assert tuple(img[r, c]) == UNEXPLORED
    r, c = px(1.05, -0.5)
    assert tuple(img[r, c]) == OBSTACLE  # the wall column x in [1.0, 1.1)
    r, c = px(-1.0, 1.0)
    bed = img[r, c].astype(int)
    assert bed.tolist() != list(FREE) and bed.max() - bed.min() > 40  # coloured
    r, c = px(-1.0, -1.5)
    assert tuple(img[r, c]) == TRAJECTORY
    # The goal ring at (1.5, 1.5): some pure goal-red pixels within 1 m px radius.
    r, c = px(1.5, 1.5)
    patch = img[r - 40 : r + 40, c - 40 : c + 40].reshape(-1, 3)
    assert (patch == np.array(GOAL)).all(axis=1).any()


def test_render_map_with_legend_and_title_is_a_readable_picture():
    img = render_map(
        TinyMap(), trajectory=[(-1.5, -1.5, 0.0)], title="find a bed", looking_for=["bed"]
    )
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[1] > img.shape[0] * 0.9


@pytest.mark.parametrize("suffix", [".mp4", ".gif"])
def test_video_writes_frames(tmp_path, suffix):
    rgb = np.zeros((120, 160, 3), np.uint8)
    rgb[:, :80] = (200, 0, 0)
    m = render_map(TinyMap(), legend=False)
    v = EpisodeVideo(tmp_path / f"ep{suffix}", fps=4)
    for i in range(5):
        v.add(rgb, m, [f"step {i}", "goal: bed"])
    path = v.close()
    assert path.exists() and path.stat().st_size > 1000
    if suffix == ".gif":
        frames = imageio.mimread(path)
        assert len(frames) == 5
        h, w = frames[0].shape[:2]
    else:
        gen = imageio_ffmpeg.read_frames(str(path))
        w, h = next(gen)["size"]
        assert sum(1 for _ in gen) == 5
    assert h % 2 == 0 and w > h


def test_compose_frame_sizes_are_multiples_of_16():
    f = compose_frame(
        np.zeros((480, 640, 3), np.uint8), np.zeros((300, 300, 3), np.uint8), ["x" * 300]
    )
    assert f.shape[0] % 16 == 0 and f.shape[1] % 16 == 0
    with pytest.raises(ValueError, match="no frames"):
        EpisodeVideo("/tmp/none.mp4").close()
