"""An object the kept map holds from an earlier goal is driven to at once, though it was never
verified: its label was only in the prompt then, so no verification candidate speaks for it,
and a new candidate seen once would otherwise wait for a second view while frontiers remain.

Goal 1 finds the bed at the far end of a 12 m room and sees a couch on the way (a prior object,
so mapped). Goal 2 asks for the couch.
"""

from __future__ import annotations

from openfmnav.envs.boxworld import Box, BoxWorld
from openfmnav.types import Action
from tests.test_memory import drive, new_agent, room_env


def _second_goal():
    world = BoxWorld(
        0,
        12,
        0,
        6,
        boxes=[
            Box(10.4, 11.4, 0.4, 1.4, 0, 0.6, label="bed"),
            Box(1.4, 2.4, 4.8, 5.6, 0, 0.8, label="couch"),
            Box(6.0, 6.2, 0.0, 3.5, 0, 2.5),  # a partition: the room is not seen at once
        ],
    )
    env, obs = room_env(world)
    agent = new_agent()
    agent.reset("bed")
    obs, first = drive(agent, env, obs, steps=200)
    assert first[-1].action == Action.STOP and first[-1].goal_label == "bed"
    assert agent.vssm.instances("couch", agent.config.detection_threshold)  # seen on the way
    agent.new_task("couch")
    _, infos = drive(agent, env, obs, steps=200)
    return infos


def test_a_kept_object_is_driven_to_at_once():
    infos = _second_goal()
    assert (infos[0].mode, infos[0].goal_label) == ("object", "couch")
    assert infos[-1].action == Action.STOP and infos[-1].goal_label == "couch"


def test_without_the_rule_the_kept_object_waits_for_a_second_view(monkeypatch):
    steps_with = len(_second_goal())
    from openfmnav.agent.goal_choice import GoalMixin

    monkeypatch.setattr(GoalMixin, "_kept_near", lambda self, label, x, y: False)
    infos = _second_goal()
    assert infos[0].mode != "object"  # it looks around and explores first
    assert len(infos) > steps_with
