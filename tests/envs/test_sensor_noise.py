"""Depth noise and pose drift of the simulator (sim.depth_noise_m, sim.pose_drift_m_per_m)."""

import math

import numpy as np
import pytest

from openfmnav.config import SimConfig, config_from_dict
from openfmnav.envs.sim.env import SimEnv
from openfmnav.factory import make_env
from openfmnav.types import Action
from tests.envs.conftest import box_house, make_object
from tests.envs.test_env import _episode

SMALL = dict(width_px=160, height_px=120)


def _world():
    cab = make_object(0, "cabinet", 2.0, 3.7, yaw=-math.pi / 2, size=(0.9, 0.45, 0.85))
    return box_house(width=4.0, depth=8.0, objects=(cab,))


def _walk(env, house, seed, n=8):
    obs, _ = env.reset(
        seed=seed, options={"episode": _episode(2.0, 0.6, math.pi / 2), "house": house}
    )
    out = [obs]
    for _ in range(n):
        obs, *_ = env.step(Action.MOVE_FORWARD)
        out.append(obs)
    return out


def test_depth_noise_grows_with_depth_and_is_seeded() -> None:
    house = _world()
    with (
        SimEnv(SimConfig(**SMALL)) as clean,
        SimEnv(SimConfig(**SMALL, depth_noise_m=0.01)) as noisy,
    ):
        a = _walk(clean, house, seed=1, n=0)[0]
        b = _walk(noisy, house, seed=1, n=0)[0]
        c = _walk(noisy, house, seed=1, n=0)[0]
        d = _walk(noisy, house, seed=2, n=0)[0]
    assert np.array_equal(b.depth_m, c.depth_m)  # same seed, same noise
    assert not np.array_equal(b.depth_m, d.depth_m)
    both = (a.depth_m > 0) & (b.depth_m > 0)
    err = (b.depth_m - a.depth_m)[both]
    z = a.depth_m[both]
    near, far = err[z < 1.5], err[z > 2.5]
    # sd = 0.01 m * z^2: a few mm near, several cm far.
    assert np.std(near) < np.std(far)
    assert np.std(far / np.square(z[z > 2.5])) == pytest.approx(0.01, rel=0.2)
    assert abs(np.mean(err)) < 0.01


def test_pose_drift_moves_the_observed_pose_only() -> None:
    house = _world()
    cfg = SimConfig(**SMALL, pose_drift_m_per_m=0.05)
    with SimEnv(SimConfig(**SMALL)) as clean, SimEnv(cfg) as drifting:
        ref = _walk(clean, house, seed=3)
        obs = _walk(drifting, house, seed=3)
        true_pose = drifting.pose
        again = _walk(drifting, house, seed=3)
        dist_clean = clean.distance_to_goal()
        dist_drift = drifting.distance_to_goal()
    assert obs[0].pose == ref[0].pose  # no drift before moving
    assert true_pose == clean.pose and dist_drift == dist_clean  # metrics see the true pose
    err = math.hypot(obs[-1].pose.x_m - true_pose.x_m, obs[-1].pose.y_m - true_pose.y_m)
    travelled = 0.25 * 8
    assert 0 < err < 3 * 0.05 * travelled
    assert [o.pose for o in again] == [o.pose for o in obs]  # seeded
    assert np.array_equal(obs[-1].depth_m, ref[-1].depth_m)  # no depth noise asked for


def test_make_env_takes_the_sensor_errors_from_the_profile() -> None:
    env = make_env(config_from_dict({"foundation": {"percept": {"profile": "realistic"}}}))
    assert env.config.depth_noise_m > 0 and env.config.pose_drift_m_per_m > 0
    env.close()
    env = make_env(config_from_dict({}))
    assert env.config.depth_noise_m == 0.0 and env.config.pose_drift_m_per_m == 0.0
    env.close()
