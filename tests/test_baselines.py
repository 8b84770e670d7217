"""FBE and random baselines in closed loop on a two-room box world."""

import json

import numpy as np

from openfmnav.agent.baselines import FBEAgent, RandomAgent
from openfmnav.envs.boxworld import Box, BoxWorld, BoxWorldEnv
from openfmnav.types import Action, Detection, Observation, Pose, StepInfo


class FakePerceiver:
    """Detects instances from the world's ids; records which labels it was asked for."""

    def __init__(self, score=0.9):
        self.score = score
        self.asked = []

    def detect(self, observation: Observation, labels):
        self.asked.append(tuple(labels))
        sem = observation.semantic
        out = []
        for i, lab in sem.objects.items():
            m = sem.instance_ids == i
            if lab.category in labels and m.sum() >= 4:
                out.append(Detection(lab.category, self.score, m))
        return out


def two_rooms():
    boxes = [
        Box(3.9, 4.1, 0.0, 2.5),  # wall x = 4 with a door at y 2.5-3.5
        Box(3.9, 4.1, 3.5, 6.0),
        Box(6.5, 7.0, 4.5, 5.0, 0.0, 0.8, "chair"),
        Box(1.0, 2.0, 4.0, 5.0, 0.0, 0.7, "table"),
    ]
    return BoxWorld(0.0, 8.0, 0.0, 6.0, boxes=boxes)


def _run(agent, env, instruction, targets, steps=300):
    obs, _ = env.reset()
    agent.reset(instruction, target_categories=targets)
    infos = []
    for _ in range(steps):
        action, info = agent.act(obs)
        infos.append(info)
        obs, _, term, trunc, _ = env.step(action)
        if term or trunc:
            break
    return infos


def test_fbe_finds_the_chair_in_the_other_room_and_stops_in_reach():
    env = BoxWorldEnv(two_rooms(), Pose(1.0, 1.0, 0.3))
    perceiver = FakePerceiver()
    agent = FBEAgent(perceiver)
    infos = _run(agent, env, "find a chair", ["chair"])
    assert infos[-1].action is Action.STOP and infos[-1].mode == "object"
    assert env.distance_to_box(2) < 0.95  # Habitat view points: within 1.0 m of the object
    assert env.collisions <= 2
    assert len(infos) < 150
    # Only the target category was ever asked for.
    assert set(perceiver.asked) == {("chair",)}
    assert all(isinstance(i, StepInfo) for i in infos)
    rec = agent.episode_record()
    json.dumps(rec)
    assert rec["stop_reason"] == "object" and rec["targets"] == ["chair"]
    assert any(g["kind"] == "object" for g in rec["goals"])


def test_fbe_without_the_target_explores_both_rooms():
    env = BoxWorldEnv(two_rooms(), Pose(1.0, 1.0, 0.3))
    agent = FBEAgent(FakePerceiver())
    infos = _run(agent, env, "find a bathtub", ["bathtub"], steps=250)
    v = agent.vssm
    g = v.grid
    xs, ys = g.cell_to_world(np.arange(g.rows)[:, None], np.arange(g.cols)[None, :])
    left = (xs > 0.3) & (xs < 3.7) & (ys > 0.3) & (ys < 5.7)
    right = (xs > 4.3) & (xs < 7.7) & (ys > 0.3) & (ys < 5.7)
    assert v.explored[left].mean() > 0.85
    assert v.explored[right].mean() > 0.85
    # It ends by giving up (no frontier left) rather than wandering to the step limit.
    assert infos[-1].action is Action.STOP
    assert agent.episode_record()["stop_reason"] == "no_frontier"


def test_fbe_ignores_a_false_detection_that_fades():
    class OneShot(FakePerceiver):
        def detect(self, observation, labels):
            self.asked.append(tuple(labels))
            if len(self.asked) == 1:  # a wrong "chair" on the first frame only
                m = np.zeros(observation.depth_m.shape, bool)
                m[50:70, 70:90] = True
                return [Detection("chair", 0.7, m)]
            return []

    env = BoxWorldEnv(BoxWorld(0, 6, 0, 5), Pose(1.0, 2.5, 0.0))
    agent = FBEAgent(OneShot())
    infos = _run(agent, env, "chair", ["chair"], steps=40)
    assert infos[0].goal_label == "chair"
    assert not any(i.action is Action.STOP and i.mode == "object" for i in infos)
    assert agent.vssm.instances("chair") == []


def test_random_agent_is_seeded_and_stops_at_the_limit():
    env = BoxWorldEnv(BoxWorld(0, 6, 0, 5), Pose(1.0, 2.5, 0.0), max_steps=1000)
    a = RandomAgent(seed=3, max_steps=40)
    b = RandomAgent(seed=3, max_steps=40)
    ia = _run(a, env, "x", None, steps=100)
    ib = _run(b, env, "x", None, steps=100)
    assert [i.action for i in ia] == [i.action for i in ib]
    assert len(ia) == 40 and ia[-1].action is Action.STOP
    assert Action.STOP not in [i.action for i in ia[:-1]]
    c = RandomAgent(seed=4, max_steps=40)
    assert [i.action for i in _run(c, env, "x", None)] != [i.action for i in ia]
    json.dumps(a.episode_record())
