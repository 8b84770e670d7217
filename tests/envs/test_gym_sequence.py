"""openfmnav/ObjectNavSequence-v0: a goal sequence as one Gymnasium episode (next goal after a
STOP, same house, same pose), checked by Gymnasium's own env checker."""

import dataclasses
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

TINY = {"width_px": 64, "height_px": 48, "max_steps": 12}


def two_goals():
    from openfmnav.envs.sim.sequences import load_sequences

    seq = load_sequences("sim-seq")[0]
    return dataclasses.replace(seq, goals=seq.goals[:2])


def make(sequences, **config):
    import openfmnav.envs  # noqa: F401

    return gymnasium.make(
        "openfmnav/ObjectNavSequence-v0", config={**TINY, **config}, sequences=sequences
    )


def test_sequence_env_passes_check_env():
    env = make([two_goals()])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped, skip_render_check=True)
    problems = [str(w.message) for w in caught if "openfmnav" not in str(w.filename)]
    assert not [p for p in problems if "observation" in p.lower() or "action" in p.lower()]
    env.close()


def test_the_next_goal_starts_where_the_first_stopped_and_the_last_ends_it():
    seq = two_goals()
    env = make([seq])
    obs, info = env.reset(seed=0)
    assert obs["instruction"] == seq.goals[0].instruction
    assert info["goal_index"] == 0 and info["goals"] == 2 and info["new_goal"]
    assert info["sequence_id"] == seq.sequence_id and not info["goal_done"]
    sim = env.unwrapped.sim
    for _ in range(3):
        obs, _r, terminated, truncated, info = env.step(2)  # TURN_LEFT
        assert not (terminated or truncated or info["goal_done"])
    for _ in range(4):
        obs, *_ = env.step(1)  # MOVE_FORWARD (may bump; the pose is whatever it is)
    before = sim.pose
    assert sim.steps == 7
    obs, _r, terminated, truncated, info = env.step(0)  # STOP: goal 0 is scored
    assert not (terminated or truncated), "a goal that is not the last does not end the episode"
    assert info["goal_done"] and info["ended_goal_index"] == 0 and info["new_goal"]
    assert info["goal_index"] == 1 and obs["instruction"] == seq.goals[1].instruction
    assert info["metrics"]["success"] in (0.0, 1.0) and info["results"] == [info["metrics"]]
    assert info["ended_episode"]["episode_id"].endswith("-g00")
    assert info["episode"]["episode_id"].endswith("-g01") and info["step"] == 0
    # Same house, same pose: the second goal begins exactly where the first stopped.
    assert sim.house.scene_id == seq.scene_id and sim.steps == 0
    after = sim.pose
    assert (after.x_m, after.y_m, after.yaw_rad) == (before.x_m, before.y_m, before.yaw_rad)
    assert np.allclose(obs["pose"], [before.x_m, before.y_m, before.yaw_rad], atol=1e-5)
    assert info["episode"]["start_position"][:2] == [round(before.x_m, 3), round(before.y_m, 3)]
    assert env.unwrapped.observation.pose == after
    # The last goal runs out of steps: that ends the episode (truncated), with both results.
    for k in range(TINY["max_steps"]):
        obs, _r, terminated, truncated, info = env.step(2)
        if k < TINY["max_steps"] - 1:
            assert not (terminated or truncated or info["goal_done"])
    assert truncated and not terminated and info["goal_done"] and info["ended_goal_index"] == 1
    assert len(info["results"]) == 2 and not info["new_goal"] and info["goal_index"] == 1
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(0)
    # A STOP on the last goal terminates.
    env.reset(seed=0)
    env.step(0)
    _obs, _r, terminated, truncated, info = env.step(0)
    assert terminated and not truncated and len(info["results"]) == 2
    env.close()


def test_sources_and_options_are_checked():
    from openfmnav.envs.gym_sequence import load_sequence_source

    seqs = load_sequence_source("sim-seq")
    assert len(seqs) == 40
    assert [s.sequence_id for s in load_sequence_source("sim-seq:3")] == [seqs[3].sequence_id]
    with pytest.raises(ValueError, match="has sequences 0-39"):
        load_sequence_source("sim-seq:40")
    with pytest.raises(FileNotFoundError, match="sequence file not found: 'no-such-split'"):
        load_sequence_source("no-such-split:1")
    with pytest.raises(ValueError, match="no sequences"):
        load_sequence_source([])
    env = make([two_goals()]).unwrapped  # (the checker wrapper cannot reset after a refusal)
    with pytest.raises(ValueError, match=r"unknown reset option\(s\) \['episode'\]"):
        env.reset(options={"episode": None})
    with pytest.raises(ValueError, match="no sequence with id 'nope'"):
        env.reset(options={"sequence_id": "nope"})
    with pytest.raises(ValueError, match="must be a SequenceEpisode, got int"):
        env.reset(options={"sequence": 3})
    # A sequence given at reset, as a dict, wins over the source.
    other = dataclasses.replace(seqs[1], goals=seqs[1].goals[:1])
    obs, info = env.reset(options={"sequence": other.to_dict()})
    assert info["sequence_id"] == other.sequence_id and info["goals"] == 1
    _obs, _r, terminated, _t, info = env.step(0)
    assert terminated and info["goal_done"]
    env.close()
