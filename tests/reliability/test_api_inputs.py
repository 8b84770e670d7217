"""The Python API refuses what it cannot use: act before reset, millimetre depth, wrong dtypes."""

from __future__ import annotations

import dataclasses
import time

import numpy as np
import pytest

from openfmnav.agent import OpenFMNavAgent
from openfmnav.agent.baselines import FBEAgent, RandomAgent
from openfmnav.config import AgentConfig, Config, RobotConfig, with_overrides
from openfmnav.factory import make_nav_parts
from openfmnav.foundation.roles import Discovery, Proposal, Scores
from openfmnav.sensors import (
    DEPTH_UNITS,
    DepthUnitsError,
    SensorFault,
    SensorMonitor,
    check_depth_units,
    depth_from_millimetres,
)
from openfmnav.types import Action, CameraIntrinsics, Observation, Pose, TargetObject

pytestmark = pytest.mark.reliability

K = CameraIntrinsics(32, 24, 79.0)
RGB = np.zeros((24, 32, 3), np.uint8)


def obs(depth: float | np.ndarray = 2.0, rgb: np.ndarray = RGB) -> Observation:
    d = np.full((24, 32), depth, np.float32) if np.isscalar(depth) else depth
    return Observation(rgb, d, Pose(0.0, 0.0, 0.0), 0.0, K)


class Roles:
    """Just enough of the four roles for a step: propose a bed, detect nothing."""

    def __init__(self) -> None:
        self.proposer = self.discoverer = self.perceiver = self.reasoner = self
        self.verifier = None

    def reset(self, seed: int | None = None) -> None:
        pass

    def propose(self, instruction: str) -> Proposal:
        return Proposal((TargetObject("bed"),), "")

    def discover(self, observation: Observation, instruction: str, known: list) -> Discovery:
        return Discovery((), (), "")

    def detect(self, observation: Observation, labels: list) -> list:
        return []

    def score(self, goal: str, thought: str, descriptions: list) -> Scores:
        return Scores(tuple(0.5 for _ in descriptions), "")


def openfmnav_agent(cfg: Config | None = None) -> OpenFMNavAgent:
    cfg = cfg or Config()
    agent_cfg = dataclasses.replace(cfg.agent, discover_frequency=0.0, verification=False)
    return OpenFMNavAgent(Roles(), agent_cfg, nav=make_nav_parts(cfg))


AGENTS = {
    "OpenFMNavAgent": openfmnav_agent,
    "FBEAgent": lambda: FBEAgent(None),
    "RandomAgent": lambda: RandomAgent(seed=0),
}


# ---------------------------------------------------------------------------- act before reset


@pytest.mark.parametrize("name", sorted(AGENTS))
def test_every_agent_refuses_act_before_reset_with_the_same_message(name):
    agent = AGENTS[name]()
    with pytest.raises(RuntimeError, match=rf"^{name}\.act called before reset\(instruction\)$"):
        agent.act(obs())
    agent.reset("find a bed", target_categories=["bed"])
    action, info = agent.act(obs())
    assert isinstance(action, Action) and info.step == 0


@pytest.mark.parametrize("name", sorted(AGENTS))
def test_every_agent_refuses_what_is_not_an_observation(name):
    agent = AGENTS[name]()
    agent.reset("find a bed", target_categories=["bed"])
    gym_obs = {"rgb": RGB, "depth": np.ones((24, 32, 1), np.float32)}
    with pytest.raises(
        TypeError, match=rf"{name}\.act expects an openfmnav.types.Observation, got dict"
    ):
        agent.act(gym_obs)  # type: ignore[arg-type]


# ---------------------------------------------------------------------------- depth units


def test_millimetre_depth_as_float_is_a_depth_units_fault_under_every_policy():
    for policy in ("warn", "stop", "raise"):
        cfg = with_overrides(Config(), {"agent.sensor_fault": policy})
        agent = FBEAgent(None, cfg)
        agent.reset("find a bed", target_categories=["bed"])
        with pytest.raises(DepthUnitsError) as info:
            agent.act(obs(2000.0))  # a RealSense frame in millimetres, cast to float32
        msg = str(info.value)
        assert "Observation.depth_m: median reading 2000" in msg
        assert "robot.max_depth_m = 5 m" in msg and "is this millimetres?" in msg
        assert "openfmnav.sensors.depth_from_millimetres" in msg
        err = info.value
        assert isinstance(err, SensorFault) and isinstance(err, ValueError)
        assert err.fault == DEPTH_UNITS == "depth_units"


def test_the_converted_frame_is_accepted():
    agent = FBEAgent(None)
    agent.reset("find a bed", target_categories=["bed"])
    metres = depth_from_millimetres(np.full((24, 32), 2000.0, np.float32))
    assert metres.dtype == np.float32 and float(metres[0, 0]) == pytest.approx(2.0)
    action, info = agent.act(obs(metres))
    assert info.faults == []


def test_openfmnav_checks_against_the_range_of_its_map():
    # 700 is 140x the default 5 m range (refused) but only 70x a 10 m sensor's (accepted).
    agent = openfmnav_agent()
    agent.reset("find a bed")
    with pytest.raises(DepthUnitsError, match="robot.max_depth_m = 5 m"):
        agent.act(obs(700.0))
    far = with_overrides(Config(), {"robot.max_depth_m": 10.0})
    agent = openfmnav_agent(far)
    agent.reset("find a bed")
    agent.act(obs(700.0))
    assert agent.sensors.monitor.max_depth_m == 10.0
    with pytest.raises(DepthUnitsError, match="robot.max_depth_m = 10 m"):
        agent.act(obs(2000.0))


def test_the_units_check_is_a_median_over_valid_pixels():
    rng = np.random.default_rng(0)
    depth = rng.uniform(0.5, 5.0, (480, 640)).astype(np.float32)
    depth[:, :300] = 0.0  # no reading: not counted
    depth[:5] = np.nan
    check_depth_units(depth, 5.0)  # metres pass
    spikes = depth.copy()
    spikes[:, 300:450] = 1e6  # under half of the valid pixels far beyond range: the median holds
    check_depth_units(spikes, 5.0)
    with pytest.raises(DepthUnitsError):
        check_depth_units(depth * 1000.0, 5.0)
    check_depth_units(np.zeros((480, 640), np.float32), 5.0)  # blind: depth_dead's business
    check_depth_units(np.full((480, 640), np.nan, np.float32), 5.0)


def test_the_units_check_costs_little_per_step():
    depth = np.random.default_rng(1).uniform(0.5, 5.0, (480, 640)).astype(np.float32)
    m = SensorMonitor(max_depth_m=5.0)
    k = CameraIntrinsics(640, 480, 79.0)
    full = Observation(np.zeros((480, 640, 3), np.uint8), depth, Pose(0, 0, 0), 0.0, k)
    best = min(_time(lambda: check_depth_units(depth, 5.0)) for _ in range(5))
    median_full = min(_time(lambda: np.median(depth[depth > 0])) for _ in range(5))
    assert best < median_full / 3  # a subsample, not the whole image
    assert m.check(full) == []


def _time(fn) -> float:
    t0 = time.perf_counter()
    for _ in range(20):
        fn()
    return time.perf_counter() - t0


# ---------------------------------------------------------------------------- dtypes


def test_float_rgb_in_unit_range_is_refused_with_how_to_convert():
    with pytest.raises(TypeError) as info:
        obs(rgb=np.full((24, 32, 3), 0.5, np.float32))
    msg = str(info.value)
    assert msg.startswith("Observation.rgb must be uint8 (0 to 255), got dtype float32")
    assert "values in [0.5, 0.5]" in msg and "(rgb * 255).round().astype(np.uint8)" in msg


@pytest.mark.parametrize("dtype", [np.uint16, np.int64, np.float64, bool])
def test_other_rgb_dtypes_are_refused(dtype):
    with pytest.raises(
        TypeError, match=rf"Observation.rgb must be uint8 .*got dtype {np.dtype(dtype)}"
    ):
        obs(rgb=np.zeros((24, 32, 3), dtype))


def test_object_arrays_are_refused_with_the_expected_type():
    depth = np.empty((24, 32), object)
    depth[:] = 2.0
    with pytest.raises(
        TypeError,
        match=r"Observation.depth_m must be float metres \(float32\), got dtype object "
        r"\(an array of Python objects: build it with np.asarray\(x, dtype=np.float32\)\)",
    ):
        obs(depth)
    rgb = np.empty((24, 32, 3), object)
    rgb[:] = 0
    with pytest.raises(
        TypeError, match=r"Observation.rgb must be uint8.*got dtype object.*np.uint8"
    ):
        obs(rgb=rgb)


@pytest.mark.parametrize("dtype", [bool, np.complex64])
def test_depth_that_is_not_a_float_is_refused(dtype):
    with pytest.raises(
        TypeError, match=rf"depth_m must be float metres \(float32\), got dtype {np.dtype(dtype)}"
    ):
        obs(np.ones((24, 32), dtype))


def test_float64_depth_in_metres_is_accepted():
    # Not the documented float32, but metres all the same: the map reads it unchanged.
    o = obs(np.full((24, 32), 2.0, np.float64))
    assert o.depth_m.dtype == np.float64
    assert RobotConfig().max_depth_m == 5.0  # the range the default agent checks against
    agent = FBEAgent(None, Config(agent=AgentConfig()))
    agent.reset("bed")
    agent.act(o)
