"""openfmnav/ObjectNav-v0 through gymnasium.make, checked by Gymnasium's own env checker."""

import subprocess
import sys
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env


@pytest.mark.parametrize("env_id", ["ENV_ID", "SEQUENCE_ENV_ID"])
def test_registration_imports_no_simulator(env_id):
    code = (
        "import sys, gymnasium, openfmnav.envs as e; "
        f"assert e.{env_id} in gymnasium.registry; "
        "assert 'mujoco' not in sys.modules and 'openfmnav.envs.sim.env' not in sys.modules"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_gymnasium_make_passes_check_env():
    import openfmnav.envs  # noqa: F401
    from openfmnav.envs.sim.episodes import load_episodes

    episodes = load_episodes("sim-val-v1")[:2]
    env = gymnasium.make(
        "openfmnav/ObjectNav-v0",
        config={"width_px": 64, "height_px": 48, "max_steps": 20},
        episodes=episodes,
    )
    assert env.action_space == gymnasium.spaces.Discrete(6)
    assert set(env.observation_space.spaces) == {"rgb", "depth", "pose", "tilt", "instruction"}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped, skip_render_check=True)
    problems = [str(w.message) for w in caught if "openfmnav" not in str(w.filename)]
    assert not [p for p in problems if "observation" in p.lower() or "action" in p.lower()]
    obs, info = env.reset(seed=3)
    assert obs["instruction"] == env.unwrapped.sim.episode.instruction != ""
    assert env.unwrapped.observation.rgb.shape == (48, 64, 3)
    assert obs["rgb"].shape == (48, 64, 3) and obs["depth"].shape == (48, 64, 1)
    done = False
    steps = 0
    while not done:
        obs, reward, terminated, truncated, info = env.step(1)  # MOVE_FORWARD
        assert obs in env.observation_space
        done = terminated or truncated
        steps += 1
    assert steps == 20 and truncated and not terminated
    env.close()
    assert np.isfinite(obs["pose"]).all()
