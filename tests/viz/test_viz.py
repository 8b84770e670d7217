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


class CrowdedMap:
    """6 m x 6 m at 5 cm, all explored, 18 labels with 2 instances each packed in 2 m x 2 m."""

    def __init__(self):
        self.grid = Grid.centered((0.0, 0.0), 6.0, 0.05)
        shape = self.grid.shape
        self.explored = np.ones(shape, bool)
        self.occupied = np.zeros(shape, bool)
        self.explored_box = (0, shape[0], 0, shape[1])
        rng = np.random.default_rng(0)
        self.labels = [f"object{i}" for i in range(18)]
        self._inst = {}
        self._ch = {}
        for lab in self.labels:
            ch = np.zeros(shape, np.float32)
            insts = []
            for _ in range(2):
                x, y = (float(v) for v in rng.uniform(-1.0, 1.0, 2))
                r, c = self.grid.point_to_cell(x, y)
                ch[r - 2 : r + 3, c - 2 : c + 3] = 0.9
                insts.append(Inst(lab, 0.9, np.zeros((0, 2)), (x, y)))
            self._inst[lab] = insts
            self._ch[lab] = ch

    def channel(self, label):
        return self._ch[label]

    def instances(self, label, threshold):
        return self._inst[label]


def test_crowded_map_labels_never_overlap_and_stay_inside():
    from openfmnav.viz.map import boxes_overlap, draw_map

    m = CrowdedMap()
    d = draw_map(
        m,
        trajectory=[(-2.0, -2.0, 0.0), (0.0, 0.0, 1.0)],
        goal_xy=(0.2, 0.1),
        goal_text="object3",
        markers=[(0.3, 0.3, "target")],
        looking_for=["object3"],
        title="x" * 300,
        max_px=480,
    )
    boxes = [lab.box for lab in d.labels]
    assert len(boxes) >= 10  # most labels written ...
    assert d.dropped  # ... and, this crowded, some dropped rather than piled up
    for i, a in enumerate(boxes):
        assert 0 <= a[0] < a[2] <= 480 and 0 <= a[1] < a[3] <= 480
        for b in boxes[i + 1 :]:
            assert not boxes_overlap(a, b), (d.labels[i], b)
    assert any(lab.text == "goal: object3" for lab in d.labels)
    assert any(lab.text == "target" for lab in d.labels)


def test_boxes_overlap():
    from openfmnav.viz.map import boxes_overlap

    assert boxes_overlap((0, 0, 10, 10), (9, 9, 20, 20))
    assert not boxes_overlap((0, 0, 10, 10), (10, 0, 20, 10))  # touching edges share no pixel


def test_legend_colours_are_all_different():
    from skimage.color import rgb2lab

    from openfmnav.viz.map import FIXED_COLORS, PALETTE

    colours = list(FIXED_COLORS.values()) + list(PALETTE)
    assert len(set(colours)) == len(colours)
    lab = rgb2lab(np.array([colours], float) / 255)[0]
    d = np.linalg.norm(lab[:, None] - lab[None], axis=2)  # CIE76 ΔE
    np.fill_diagonal(d, np.inf)
    k = len(FIXED_COLORS)
    assert d[k:].min() > 25  # every label colour far from every other legend colour
    assert d[:k, :k].min() > 8  # unexplored grey vs free white is the closest fixed pair


def test_long_title_fits_in_two_lines():
    from openfmnav.viz.map import FONT, _title_band

    band = _title_band("word " * 80, 500)
    assert band.shape[0] == 48  # two lines
    import cv2

    assert cv2.getTextSize("final distance 0.00 m", FONT, 0.45, 1)[0][0] < 500


def test_wrap_lines_marks_cut_text_with_an_ellipsis():
    from openfmnav.viz.video import wrap_lines

    rows = wrap_lines(["a " * 400], 300, 3)
    assert len(rows) == 3 and rows[-1].endswith("...")
    assert wrap_lines(["short"], 300, 3) == ["short"]


def test_goal_phrase_reads_as_exploring():
    from openfmnav.types import AreaDescription
    from openfmnav.viz.video import goal_phrase

    # The phrase is built from the area's objects (no text is cut apart).
    assert goal_phrase("frontier", AreaDescription()) == "exploring (area: no objects seen yet)"
    assert goal_phrase("frontier", AreaDescription.of(["bed", "lamp"])) == (
        "exploring (area with bed and lamp)"
    )
    assert goal_phrase("object", "bed") == "going to 'bed'"


def test_area_phrase_reads_the_objects_of_a_decision_entry():
    from openfmnav.types import AreaDescription, AreaObject
    from openfmnav.viz.video import area_phrase

    area = AreaDescription.of([AreaObject("toilet", ("beige",)), "sink", "tv"])
    assert area_phrase(area) == "area with toilet that is not beige, sink and tv"
    entry = {"description": area.text, "objects": list(area.names)}
    assert area_phrase(entry) == area_phrase(area)
    assert area_phrase({"description": "ignored", "objects": []}) == "area: no objects seen yet"
    # An entry recorded before objects were: its text as is.
    assert area_phrase({"description": "This area contains bed."}) == "This area contains bed."


def test_video_extent_is_fixed_by_bounds_and_grows_in_steps_without():
    from openfmnav.viz.video import VideoExtent

    g = Grid.centered((0.0, 0.0), 20.0, 0.05)
    fixed = VideoExtent(g, (-3.0, -2.0, 3.0, 2.0))
    b = fixed.update((10, 20, 10, 20))
    assert fixed.update((0, 400, 0, 400)) == b
    grow = VideoExtent(g, None, step_m=4.0)
    b0 = grow.update((100, 200, 100, 200))
    assert grow.update((110, 190, 110, 190)) == b0  # inside: unchanged
    b1 = grow.update((100, 201, 100, 200))
    assert b1[1] == 200 + 80  # one 4 m step (80 cells), not one cell


def test_video_frames_keep_their_size_when_the_map_changes(tmp_path):
    v = EpisodeVideo(tmp_path / "ep.gif", fps=4)
    rgb = np.zeros((120, 160, 3), np.uint8)
    v.add(rgb, np.zeros((100, 100, 3), np.uint8))
    v.add(rgb, np.zeros((100, 120, 3), np.uint8))
    v.add(rgb, np.zeros((100, 300, 3), np.uint8))
    frames = v._gif
    assert frames is not None and len({f.shape for f in frames}) == 1
