"""The odometry of the embedded simulator goes on from goal to goal of a session."""

import math

from openfmnav.config import SimConfig
from openfmnav.envs.sim.env import SimEnv
from openfmnav.types import Action
from tests.envs.conftest import box_house, make_object
from tests.envs.test_env import _episode


def _offset_after_next_reset(continue_sensors: bool) -> tuple[float, float]:
    cab = make_object(0, "cabinet", 2.0, 3.7, yaw=-math.pi / 2, size=(0.9, 0.45, 0.85))
    house = box_house(objects=(cab,))
    env = SimEnv(SimConfig(width_px=64, height_px=48, pose_drift_m_per_m=0.2))
    env.reset(seed=3, options={"episode": _episode(1.0, 1.0, 0.0), "house": house})
    for _ in range(6):  # 1.5 m east: the reported pose drifts away from the true one
        env.step(Action.MOVE_FORWARD)
    true = env.pose
    nxt = _episode(true.x_m, true.y_m, true.yaw_rad)
    opts = {"episode": nxt, "house": house, "continue_sensors": continue_sensors}
    obs, _ = env.reset(seed=4, options=opts)
    offset = (obs.pose.x_m - env.pose.x_m, obs.pose.y_m - env.pose.y_m)
    env.close()
    return offset


def test_drift_goes_on_into_the_next_goal_and_restarts_without_the_option():
    dx, dy = _offset_after_next_reset(True)
    assert math.hypot(dx, dy) > 0.05  # the reported pose keeps the offset it had drifted by
    assert _offset_after_next_reset(False) == (0.0, 0.0)  # a fresh episode starts with none
