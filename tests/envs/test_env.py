import math

import numpy as np
import pytest

from openfmnav.config import SimConfig
from openfmnav.envs.base import NavEnv
from openfmnav.envs.sim.env import SimEnv
from openfmnav.envs.sim.episodes import Episode
from openfmnav.types import Action
from tests.envs.conftest import box_house, make_object

SMALL = SimConfig(width_px=160, height_px=120)


def _episode(
    x: float, y: float, yaw: float, targets: tuple[int, ...] = (0,), category: str = "cabinet"
) -> Episode:
    return Episode(
        "t-0",
        "house-00000",
        0,
        (x, y, 0.0),
        yaw,
        None,
        f"Find the {category}.",
        targets,
        (category,),
        "demand",
    )


@pytest.fixture
def world():
    # A 4 x 4 m room; a cabinet against the north wall, centred at x = 2.
    cab = make_object(0, "cabinet", 2.0, 3.7, yaw=-math.pi / 2, size=(0.9, 0.45, 0.85))
    house = box_house(objects=(cab,))
    env = SimEnv(SMALL)
    yield env, house
    env.close()


def test_simenv_follows_navenv_protocol(world) -> None:
    env, _ = world
    assert isinstance(env, NavEnv)


def test_depth_of_a_wall_at_known_distance(world) -> None:
    env, house = world
    obs, _ = env.reset(options={"episode": _episode(2.0, 2.0, 0.0), "house": house})
    # Facing +x from x = 2: the east wall's inner face is at x = 3.95, 1.95 m away. Depth is
    # along the optical axis, so it is 1.95 m at every pixel of the wall, not just the centre.
    h, w = obs.depth_m.shape
    band = obs.depth_m[h // 2 - 10 : h // 2 + 10, :]
    assert np.allclose(band, 1.95, atol=0.01)
    assert obs.rgb.dtype == np.uint8 and obs.rgb.shape == (h, w, 3)
    assert obs.semantic is not None
    assert (obs.semantic.instance_ids[h // 2] == -1).all()  # wall is background
    # Tilted down 30 degrees, the centre pixel sees the floor at 0.88 / sin(30 deg) = 1.76 m
    # along the ray, whose z-depth equals the ray length on the axis.
    obs, *_ = env.step(Action.LOOK_DOWN)
    assert obs.tilt_rad == pytest.approx(-math.pi / 6)
    assert obs.depth_m[h // 2, w // 2] == pytest.approx(0.88 / math.sin(math.pi / 6), abs=0.02)


def test_depth_matches_pinhole_intrinsics_on_the_floor(world) -> None:
    env, house = world
    obs, _ = env.reset(options={"episode": _episode(2.0, 2.0, 0.0), "house": house})
    k = obs.intrinsics
    # Level camera 0.88 m above the floor: row v sees the floor at z-depth 0.88 * fy / (v - cy).
    for v in (105, 112, 119):
        expected = obs.camera_height_m * k.fy / (v - k.cy)
        assert obs.depth_m[v, k.width_px // 2] == pytest.approx(expected, rel=1e-3)


def test_depth_outside_range_is_no_reading(world) -> None:
    env, house = world
    obs, _ = env.reset(options={"episode": _episode(3.6, 2.0, 0.0), "house": house})
    h, w = obs.depth_m.shape
    assert obs.depth_m[h // 2, w // 2] == 0.0  # wall 0.35 m away < min_depth 0.5 m


def test_instances_show_the_object(world) -> None:
    env, house = world
    obs, info = env.reset(options={"episode": _episode(2.0, 1.5, math.pi / 2), "house": house})
    ids = obs.semantic.instance_ids
    h, w = ids.shape
    # The cabinet (0.85 m tall, 1.75 m ahead) fills the centre just below the horizon.
    assert ids[int(h * 0.6), w // 2] == 0
    assert obs.semantic.objects[0].category == "cabinet"
    assert obs.semantic.objects[0].attributes["color"] == "red"
    # Its pixels' depth is the distance to its front face (3.7 - 0.225 - 1.5 = 1.975 m).
    d = obs.depth_m[ids == 0]
    assert np.median(d) == pytest.approx(1.975, abs=0.1)
    assert info["distance_to_goal_m"] > 0


def test_collision_walking_into_a_wall(world) -> None:
    env, house = world
    env.reset(options={"episode": _episode(3.4, 2.0, 0.0), "house": house})
    obs, _, _, _, info = env.step(Action.MOVE_FORWARD)
    assert not info["collision"]
    assert obs.pose.x_m == pytest.approx(3.65)
    obs, _, _, _, info = env.step(Action.MOVE_FORWARD)  # 3.90 + 0.18 > 3.95: blocked
    assert info["collision"]
    assert obs.pose.x_m == pytest.approx(3.65) and obs.pose.y_m == pytest.approx(2.0)


def test_turns_and_tilt_limits(world) -> None:
    env, house = world
    env.reset(options={"episode": _episode(2.0, 2.0, 0.0), "house": house})
    obs, *_ = env.step(Action.TURN_LEFT)
    assert obs.pose.yaw_rad == pytest.approx(math.radians(30))
    obs, *_ = env.step("TURN_RIGHT")
    obs, *_ = env.step(3)
    assert obs.pose.yaw_rad == pytest.approx(math.radians(-30))
    for _ in range(3):
        obs, *_ = env.step(Action.LOOK_UP)
    assert obs.tilt_rad == pytest.approx(math.radians(60))
    for _ in range(5):
        obs, *_ = env.step(Action.LOOK_DOWN)
    assert obs.tilt_rad == pytest.approx(math.radians(-60))


def test_stop_at_goal_gives_success_and_spl(world) -> None:
    env, house = world
    # Start 2 m south of the cabinet's view points, facing it.
    _, info = env.reset(options={"episode": _episode(2.0, 0.6, math.pi / 2), "house": house})
    d0 = info["distance_to_goal_m"]
    assert d0 == pytest.approx(3.7 - 0.225 - 1.0 - 0.6, abs=0.06)
    steps = 0
    while env.distance_to_goal() > 0.0:
        *_, info = env.step(Action.MOVE_FORWARD)
        steps += 1
    *_, term, trunc, info = env.step(Action.STOP)
    assert term and not trunc
    m = info["metrics"]
    assert m["success"] == 1.0 and m["success_1m"] == 1.0
    assert m["path_length_m"] == pytest.approx(0.25 * steps)
    assert m["spl"] == pytest.approx(d0 / max(d0, 0.25 * steps))
    assert m["soft_spl"] == pytest.approx(m["spl"])
    with pytest.raises(RuntimeError, match="reset"):
        env.step(Action.TURN_LEFT)


def test_stop_far_away_fails_and_truncation_at_max_steps(world) -> None:
    _, house = world
    env = SimEnv(SimConfig(width_px=64, height_px=48, max_steps=5))
    try:
        env.reset(options={"episode": _episode(2.0, 0.6, math.pi / 2), "house": house})
        *_, term, _, info = env.step(Action.STOP)
        assert term and info["metrics"]["success"] == 0.0 and info["metrics"]["spl"] == 0.0
        env.reset(options={"episode": _episode(2.0, 0.6, math.pi / 2), "house": house})
        for _ in range(5):
            *_, term, trunc, info = env.step(Action.TURN_LEFT)
        assert trunc and not term
        assert info["metrics"]["steps"] == 5 and info["metrics"]["success"] == 0.0
    finally:
        env.close()


@pytest.mark.parametrize("bad", ["JUMP", 9, 2.5, None])
def test_action_that_is_not_an_action(world, bad) -> None:
    env, house = world
    env.reset(options={"episode": _episode(2.0, 2.0, 0.0), "house": house})
    with pytest.raises(ValueError, match="not an Action"):
        env.step(bad)


def test_bad_reset_input(world) -> None:
    env, house = world
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(options={"episodes": 1})
    with pytest.raises(ValueError, match="start_position"):
        env.reset(
            options={
                "episode": {
                    "episode_id": "x",
                    "scene_id": "s",
                    "house_seed": 0,
                    "start_position": [1.0],
                    "start_yaw_rad": 0.0,
                    "targets": [0],
                }
            }
        )
    with pytest.raises(ValueError, match="not free"):
        env.reset(options={"episode": _episode(0.1, 2.0, 0.0), "house": house})
    with pytest.raises(ValueError, match=r"targets \[5\]"):
        env.reset(options={"episode": _episode(2.0, 2.0, 0.0, targets=(5,)), "house": house})


def test_same_episode_same_observations() -> None:
    from openfmnav.envs.sim.episodes import load_episodes

    ep = load_episodes("sim-val")[0]
    frames = []
    for _ in range(2):
        with SimEnv(SimConfig(width_px=80, height_px=60)) as env:
            obs, _ = env.reset(options={"episode": ep})
            for a in (Action.MOVE_FORWARD, Action.TURN_LEFT, Action.MOVE_FORWARD):
                obs, *_ = env.step(a)
            frames.append((obs.rgb.copy(), obs.depth_m.copy(), obs.pose))
    assert np.array_equal(frames[0][0], frames[1][0])
    assert np.array_equal(frames[0][1], frames[1][1])
    assert frames[0][2] == frames[1][2]


def test_reset_seed_draws_the_same_episode() -> None:
    with SimEnv(SimConfig(width_px=32, height_px=24)) as env:
        _, info_a = env.reset(seed=3)
        _, info_b = env.reset(seed=3)
        assert info_a["episode"] == info_b["episode"]
        assert info_a["episode"]["episode_id"].startswith("sim-val-")
        _, info_c = env.reset(options={"episode_id": info_a["episode"]["episode_id"]})
        assert info_c["episode"] == info_a["episode"]
        with pytest.raises(ValueError, match="no episode with id 'nope'"):
            env.reset(options={"episode_id": "nope"})
