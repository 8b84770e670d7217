"""The planner's tuning numbers are config keys, validated at load."""

import pytest

from openfmnav.config import ConfigError, load_config
from openfmnav.planning import Planner


def test_planner_tuning_keys_load_and_reach_the_units():
    cfg = load_config({"planner": {"turn_cost_steps": 0.3, "stuck_window_steps": 20}})
    planner = Planner(cfg.planner)
    assert planner.controller.config.turn_cost_steps == 0.3
    assert planner.recovery.config.stuck_window_steps == 20


@pytest.mark.parametrize(
    "section, match",
    [
        ({"turn_cost_step": 0.3}, r"planner\.turn_cost_step: unknown key.*turn_cost_steps"),
        ({"stuck_collisions": 0}, r"planner\.stuck_collisions"),
        ({"squeeze_inflation_m": 0.2}, r"planner\.squeeze_inflation_m: .* robot\.agent_radius_m"),
        ({"stuck_min_steps": 20}, r"planner\.stuck_min_steps: .* stuck_window_steps"),
        ({"squeeze_margin_m": 0.15}, r"planner\.squeeze_margin_m"),
    ],
)
def test_bad_planner_keys_are_named(section, match):
    with pytest.raises(ConfigError, match=match):
        load_config({"planner": section})
