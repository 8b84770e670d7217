"""In the simulator, with odometry that drifts, the scan matcher keeps the pose the map is drawn
in near the true one while the raw odometry walks away; without drift it moves nothing."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from openfmnav.config import MapConfig, SimConfig
from openfmnav.envs.sim.env import SimEnv
from openfmnav.mapping.relocalize import ScanMatcher
from openfmnav.mapping.vssm import VSSM
from openfmnav.types import Action, Pose
from tests.envs.conftest import box_house, make_object
from tests.envs.test_env import _episode

#: Back and forth along the room three times: 1.5 m out, turn round, 1.5 m back, turn round.
ROUTE = ([Action.MOVE_FORWARD] * 6 + [Action.TURN_LEFT] * 6) * 6


def _drive(drift_m_per_m: float, relocalize: bool = True) -> tuple[float, float, int]:
    """(raw odometry error, error of the pose the map was drawn in, corrections) at the end."""
    cab = make_object(0, "cabinet", 3.0, 3.6, yaw=-math.pi / 2, size=(0.9, 0.45, 0.85))
    sofa = make_object(1, "couch", 0.6, 0.5, yaw=0.0, size=(1.6, 0.8, 0.8))
    house = box_house(objects=(cab, sofa))
    env = SimEnv(SimConfig(width_px=160, height_px=120, pose_drift_m_per_m=drift_m_per_m))
    obs, _ = env.reset(seed=5, options={"episode": _episode(1.2, 2.0, 0.0), "house": house})
    vssm = VSSM(MapConfig(map_size_m=12.0), center_xy=(2.0, 2.0))
    matcher = ScanMatcher(vssm.grid, window_cells=2)
    try:
        for action in ROUTE:
            dx, dy = matcher.offset_xy
            p = obs.pose
            vssm.update(replace(obs, pose=Pose(p.x_m + dx, p.y_m + dy, p.yaw_rad)))
            if relocalize:
                matcher.observe(vssm.last_frame)
            obs, *_ = env.step(action)
        true, p = env.pose, obs.pose
        dx, dy = matcher.offset_xy
        raw = math.hypot(p.x_m - true.x_m, p.y_m - true.y_m)
        mapped = math.hypot(p.x_m + dx - true.x_m, p.y_m + dy - true.y_m)
    finally:
        env.close()
    return raw, mapped, matcher.corrections


@pytest.mark.parametrize("drift", [0.05, 0.1])
def test_the_matcher_keeps_the_mapped_pose_near_the_true_one(drift):
    raw, mapped, corrections = _drive(drift)
    assert raw > 0.4  # 9 m at 5% or 10%: the odometry is far off
    assert mapped < 0.15, f"raw odometry {raw:.2f} m off, corrected {mapped:.2f} m"
    assert corrections >= 5
    raw_off, mapped_off, _ = _drive(drift, relocalize=False)
    assert mapped_off == pytest.approx(raw_off)  # without it the map is drawn in the raw pose


def test_without_drift_nothing_is_corrected():
    raw, mapped, corrections = _drive(0.0)
    assert (raw, mapped, corrections) == (0.0, 0.0, 0)
