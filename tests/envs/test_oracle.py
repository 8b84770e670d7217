import math

import pytest

from openfmnav.config import SimConfig
from openfmnav.envs.sim.env import SimEnv
from openfmnav.envs.sim.episodes import Episode, load_episodes
from openfmnav.envs.sim.shortest_path import ShortestPathFollower, run_oracle_episode
from tests.envs.conftest import box_house, make_object

TINY = SimConfig(width_px=32, height_px=24)


def test_follower_goes_around_a_wall() -> None:
    # Goal object behind a partition: the follower must use the gap at y > 3.
    cab = make_object(0, "cabinet", 3.5, 0.5, yaw=math.pi, size=(0.9, 0.45, 0.85))
    house = box_house(objects=(cab,), partition=(2.0, 0.0, 3.0))
    ep = Episode("o", "h", 0, (1.0, 0.8, 0.0), 0.0, None, "x", (0,), ("cabinet",), "demand")
    with SimEnv(TINY) as env:
        env.reset(options={"episode": ep, "house": house})
        d0 = env.distance_to_goal()
        follower = ShortestPathFollower(env)
        ys = []
        for _ in range(200):
            _, _, term, _, info = env.step(follower.act())
            ys.append(env.pose.y_m)
            if term:
                break
        m = info["metrics"]
        assert m["success"] == 1.0
        assert max(ys) > 3.0  # went through the gap
        assert m["collisions"] == 0
        assert 0.6 < m["spl"] <= 1.0
        assert d0 > 3.0


@pytest.mark.slow
@pytest.mark.parametrize("split", ["sim-val-v1", "sim-val-v2", "sim-val-v3"])
def test_every_sim_val_episode_can_be_finished_with_discrete_actions(split: str) -> None:
    eps = load_episodes(split)
    with SimEnv(TINY) as env:
        for e in eps:
            m = run_oracle_episode(env, e)
            assert m["success"] == 1.0, (e.episode_id, m)
            assert m["steps"] < 200
