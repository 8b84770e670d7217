import math

import numpy as np
import pytest

from openfmnav.config import Config, ConfigError, dump_config, load_config, with_overrides
from openfmnav.foundation.roles import object_prompt
from openfmnav.mapping.grid import Grid
from openfmnav.types import Action, CameraIntrinsics, Detection, ObjectLabel, Observation, Pose


def test_action_parse_accepts_enum_int_and_name_and_rejects_others():
    assert Action.parse(Action.STOP) is Action.STOP
    assert Action.parse(1) is Action.MOVE_FORWARD
    assert Action.parse("turn_left") is Action.TURN_LEFT
    for bad in (7, "jump", 1.0, True, None):
        with pytest.raises(ValueError, match="not an Action"):
            Action.parse(bad)


def test_pose_rejects_nan():
    with pytest.raises(ValueError, match="Pose.x_m"):
        Pose(float("nan"), 0.0, 0.0)


def test_intrinsics_focal_length_from_hfov():
    k = CameraIntrinsics(640, 480, 90.0)
    assert k.fx == pytest.approx(320.0)
    assert k.vfov_deg == pytest.approx(2 * math.degrees(math.atan(240 / 320)))


def test_observation_checks_shapes():
    k = CameraIntrinsics(8, 6, 79.0)
    rgb = np.zeros((6, 8, 3), np.uint8)
    with pytest.raises(ValueError, match="depth_m must have shape"):
        Observation(rgb, np.zeros((5, 8), np.float32), Pose(0, 0, 0), 0.0, k)


def test_detection_score_clipped_and_label_text():
    d = Detection("chair", 1.7, np.zeros((2, 2), bool))
    assert d.score == 1.0
    assert ObjectLabel("chair", {"color": "red"}).text == "red chair"


def test_grid_round_trip_and_bad_cell_size():
    g = Grid.centered((1.0, -2.0), size_m=4.0, cell_m=0.05)
    assert g.shape == (80, 80)
    r, c = g.world_to_cell(1.0 + 0.01, -2.0 + 0.01)
    assert (int(r), int(c)) == (40, 40)
    x, y = g.cell_to_world(40, 40)
    assert float(x) == pytest.approx(1.025) and float(y) == pytest.approx(-1.975)
    # rows grow with +y, columns with +x
    assert g.point_to_cell(1.0, -1.0)[0] > g.point_to_cell(1.0, -3.0)[0]
    with pytest.raises(ValueError, match="cell_m"):
        Grid(cell_m=-0.05, rows=10, cols=10)


def test_config_defaults_are_the_papers():
    c = Config()
    assert c.agent.discover_frequency == 0.01
    assert c.agent.reason_interval == 20
    assert c.agent.detection_threshold == 0.55
    assert c.sim.hfov_deg == 79.0 and c.sim.max_steps == 500


def test_config_errors_name_the_key():
    with pytest.raises(
        ConfigError, match=r"agent\.reason_intervall.*did you mean 'reason_interval'"
    ):
        load_config({"agent": {"reason_intervall": 3}})
    with pytest.raises(ConfigError, match=r"foundation\.reason\.backend: 'gpt4'"):
        load_config({"foundation": {"reason": {"backend": "gpt4"}}})
    with pytest.raises(ConfigError, match=r"agent\.discover_frequency: 2\.0 is outside"):
        load_config({"agent": {"discover_frequency": 2.0}})
    with pytest.raises(ConfigError, match=r"sim\.max_steps: expected an integer"):
        load_config({"sim": {"max_steps": "many"}})


def test_config_yaml_round_trip(tmp_path):
    c = with_overrides(Config(), {"agent.seed": 3, "map.cell_m": 0.1})
    p = tmp_path / "c.yaml"
    p.write_text(dump_config(c))
    assert load_config(p) == c
    p.write_text("agent: [1, 2")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_config(p)


def test_object_prompt_is_dot_joined_without_repeats():
    assert object_prompt(["chair", "bed ", "chair", "potted  plant."]) == "chair.bed.potted plant"
