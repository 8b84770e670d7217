"""Sensor faults: a dead depth camera, a pose jump, millimetre depth, the wrong array type."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from openfmnav.config import load_config, with_overrides
from openfmnav.sensors import (
    DEPTH_DEAD,
    POSE_JUMP,
    FaultWatch,
    SensorFault,
    SensorMonitor,
    depth_from_millimetres,
)
from openfmnav.types import Action, CameraIntrinsics, Observation, Pose

pytestmark = pytest.mark.reliability

K = CameraIntrinsics(8, 6, 79.0)


def obs(depth=1.0, x=0.0, **kw):
    return Observation(
        rgb=np.zeros((6, 8, 3), np.uint8),
        depth_m=np.full((6, 8), depth, np.float32),
        pose=Pose(x, 0.0, 0.0),
        tilt_rad=0.0,
        intrinsics=K,
        **kw,
    )


def test_dead_depth_is_named_after_the_configured_number_of_blind_frames():
    m = SensorMonitor(dead_depth_steps=3)
    assert [m.check(obs(0.0)) for _ in range(4)] == [[], [], [DEPTH_DEAD], [DEPTH_DEAD]]
    assert m.check(obs(1.0)) == []  # a valid frame resets the count
    assert m.check(obs(np.nan)) == []


def test_pose_jump_is_named():
    m = SensorMonitor(max_pose_jump_m=1.0)
    assert m.check(obs(x=0.0)) == [] and m.check(obs(x=0.25)) == []
    assert m.check(obs(x=100.0)) == [POSE_JUMP]
    assert m.check(obs(x=100.25)) == []


def test_watch_policies():
    with pytest.raises(ValueError, match="not one of warn, stop, raise"):
        FaultWatch("ignore")
    w = FaultWatch("raise", SensorMonitor(dead_depth_steps=1))
    with pytest.raises(SensorFault, match="step 7: depth_dead"):
        w.check(obs(0.0), 7)
    w = FaultWatch("warn", SensorMonitor(dead_depth_steps=1))
    assert w.check(obs(0.0), 3) == [DEPTH_DEAD] and not w.stops([DEPTH_DEAD])
    assert w.record() == {
        "policy": "warn",
        "first_step": {"depth_dead": 3},
        "steps": {"depth_dead": 1},
    }


def test_observation_names_the_field_for_wrong_types_and_units():
    depth = np.ones((6, 8), np.float32)
    with pytest.raises(TypeError, match="Observation.rgb must be a numpy array, got list"):
        Observation([[0]], depth, Pose(0, 0, 0), 0.0, K)  # type: ignore[arg-type]
    raw = np.full((6, 8), 1500, np.uint16)
    with pytest.raises(TypeError, match="depth_m must be float metres, got uint16.*millimetres"):
        Observation(np.zeros((6, 8, 3), np.uint8), raw, Pose(0, 0, 0), 0.0, K)
    metres = depth_from_millimetres(raw)
    assert metres.dtype == np.float32 and float(metres[0, 0]) == pytest.approx(1.5)
    Observation(np.zeros((6, 8, 3), np.uint8), metres, Pose(0, 0, 0), 0.0, K)


def _run_fbe_blind(policy: str, steps: int = 40):
    from openfmnav.factory import make_agent, make_env

    cfg = with_overrides(
        load_config(),
        {
            "sim.width_px": 64,
            "sim.height_px": 48,
            "agent.sensor_fault": policy,
            "agent.dead_depth_steps": 5,
        },
    )
    env, agent = make_env(cfg), make_agent("fbe", cfg)
    try:
        o, _ = env.reset(seed=1)
        agent.reset("find a bed", target_categories=["bed"])
        for t in range(steps):
            dead = dataclasses.replace(o, depth_m=np.zeros_like(o.depth_m))  # unplugged camera
            action, info = agent.act(dead)
            if action == Action.STOP:
                return t, info, agent.episode_record()
            o, *_ = env.step(action)
    finally:
        env.close()
    return None, info, agent.episode_record()


def test_agent_with_a_dead_depth_camera_stops_and_says_why():
    t, info, rec = _run_fbe_blind("stop")
    assert t == 4  # the 5th blind frame
    assert info.faults == [DEPTH_DEAD]
    assert rec["sensor_faults"]["first_step"] == {"depth_dead": 4}


def test_agent_with_a_dead_depth_camera_raises_under_raise_policy():
    with pytest.raises(SensorFault):
        _run_fbe_blind("raise")


def test_agent_under_warn_policy_goes_on_and_records():
    t, _info, rec = _run_fbe_blind("warn", steps=12)
    assert t is None or t > 4
    assert rec["sensor_faults"]["steps"]["depth_dead"] >= 7
