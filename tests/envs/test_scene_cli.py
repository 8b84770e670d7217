import json
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

from openfmnav.cli import main
from openfmnav.envs.sim.house import generate_house
from openfmnav.viz.topdown import draw_topdown


def test_scene_command_writes_plan_frames_and_json(tmp_path: Path) -> None:
    args = ["scene", "--seed", "7", "--width", "160", "--height", "120", "--views", "2"]
    assert main([*args, "--out", str(tmp_path / "a")]) == 0
    assert main([*args, "--out", str(tmp_path / "b")]) == 0
    a, b = tmp_path / "a", tmp_path / "b"
    assert (a / "scene.json").read_bytes() == (b / "scene.json").read_bytes()
    assert json.loads((a / "scene.json").read_text())["seed"] == 7
    plan = iio.imread(a / "topdown.png")
    assert plan.ndim == 3 and plan.shape[0] > 500 and plan.shape[1] > 500
    for k in range(2):
        rgb = iio.imread(a / f"view_{k}_rgb.png")
        assert rgb.shape == (120, 160, 3) and rgb.std() > 5
        assert iio.imread(a / f"view_{k}_depth.png").shape == (120, 160, 3)
        assert iio.imread(a / f"view_{k}_instances.png").shape == (120, 160, 3)
    views = json.loads((a / "views.json").read_text())
    assert len(views) == 2 and all(v["visible"] for v in views)


def test_scene_command_rejects_bad_seed(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["scene", "--seed", "-3", "--out", str(tmp_path)]) == 2
    assert "-3" in capsys.readouterr().err


def test_topdown_picture_marks_view_points() -> None:
    house = generate_house(2)
    plain = draw_topdown(house, targets=[], px_per_m=40)
    bed = [o.instance_id for o in house.objects if o.category == "bed"]
    marked = draw_topdown(house, targets=bed, px_per_m=40)
    assert plain.shape == marked.shape

    def greenish(img: np.ndarray) -> int:
        r, g, b = (img[..., i].astype(int) for i in range(3))
        return int(((g - r > 50) & (g - b > 25)).sum())

    assert greenish(marked) > greenish(plain) + 50
    assert np.any(marked != plain)
