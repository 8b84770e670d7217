"""One config key per physical quantity: the simulator, the map and the planner read robot.*."""

from __future__ import annotations

import math

import pytest

from openfmnav.cli import main
from openfmnav.config import ConfigError, config_to_dict, load_config, with_overrides

pytestmark = pytest.mark.reliability

COPIES = {
    "sim": (
        "hfov_deg",
        "camera_height_m",
        "min_depth_m",
        "max_depth_m",
        "agent_radius_m",
        "inflation_margin_m",
        "forward_step_m",
        "turn_deg",
        "tilt_deg",
        "max_tilt_deg",
    ),
    "planner": ("agent_radius_m", "inflation_margin_m", "forward_step_m", "turn_deg", "tilt_deg"),
    "map": ("min_depth_m", "max_depth_m"),
}


@pytest.mark.parametrize(("section", "key"), [(s, k) for s, keys in COPIES.items() for k in keys])
def test_old_keys_are_refused_naming_the_robot_key(section, key):
    with pytest.raises(ConfigError, match=rf"{section}\.{key}: moved to robot\.{key}"):
        load_config({section: {key: 1.0}})


def test_one_robot_key_reaches_simulator_map_and_planner():
    cfg = with_overrides(load_config(), {"robot.turn_deg": 45, "robot.max_depth_m": 4.0})
    assert cfg.sim.turn_deg == cfg.planner.turn_deg == 45.0
    assert cfg.sim.max_depth_m == cfg.map.max_depth_m == 4.0
    data = config_to_dict(cfg)
    assert "turn_deg" not in data["sim"] and "turn_deg" not in data["planner"]
    assert load_config(data) == cfg


def test_set_robot_turn_turns_the_simulated_robot_and_its_planner():
    from openfmnav.factory import make_env, make_nav_parts

    cfg = with_overrides(
        load_config(), {"robot.turn_deg": 45, "sim.width_px": 64, "sim.height_px": 48}
    )
    env = make_env(cfg)
    try:
        env.reset(seed=0)
        yaw0 = env.pose.yaw_rad
        env.step(2)  # TURN_LEFT
        turned = math.degrees((env.pose.yaw_rad - yaw0 + math.pi) % (2 * math.pi) - math.pi)
    finally:
        env.close()
    assert turned == pytest.approx(45.0)
    parts = make_nav_parts(cfg)
    assert parts.planner.config.turn_deg == 45.0


def test_cli_set_of_an_old_key_is_one_line(capsys):
    assert main(["eval", "--out", "x", "--set", "sim.turn_deg=45"]) == 2
    err = capsys.readouterr().err
    assert "sim.turn_deg: moved to robot.turn_deg" in err and "Traceback" not in err
