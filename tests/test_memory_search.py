"""A kept map is searched again for an object the earlier goals never asked for.

Goal 1 looks for a plant the 10 m room does not hold, so the agent explores the whole room and runs
out of frontiers. Goal 2 asks for a lamp that stood in view all along but was never in the
detector's prompt: the kept map says nothing of it, so the frontiers of goal 2 are those of
what it has seen itself (``VSSM.search_from``), and the agent finds the lamp instead of
stopping on a map with no frontier.
"""

from __future__ import annotations

import dataclasses

from openfmnav.config import Config
from openfmnav.envs.boxworld import Box, BoxWorld
from openfmnav.mapping.vssm import VSSM
from openfmnav.types import Action, Pose
from tests.test_memory import drive, new_agent, room_env


def _room():
    world = BoxWorld(
        0,
        10,
        0,
        4,
        boxes=[
            Box(4.6, 5.6, 0.4, 1.4, 0, 0.6, label="bed"),
            Box(9.2, 9.6, 3.2, 3.6, 0, 1.4, label="lamp"),
        ],
    )
    env, obs = room_env(world)
    return env, obs


def _session(monkeypatch=None):
    env, obs = _room()
    agent = new_agent()
    assert "lamp" not in agent.config.prior_objects and "plant" in agent.config.prior_objects
    agent.reset("plant")
    obs, infos1 = drive(agent, env, obs, steps=400)
    if monkeypatch is not None:  # the map as it was before: every explored cell searched
        monkeypatch.setattr(VSSM, "searched_since", lambda self, labels: None)
    steps_before = agent.vssm.steps
    # Goal 2 starts at the far end of the room from the lamp (beyond the depth range), as
    # after a goal that ended there.
    env.pose, env.tilt = Pose(0.8, 0.8, 3.14159), 0.0
    obs = env._obs()
    agent.new_task("lamp")
    obs, infos2 = drive(agent, env, obs, steps=200)
    return agent, env, infos1, infos2, steps_before


def test_an_object_never_asked_for_is_searched_for_on_the_kept_map():
    agent, env, infos1, infos2, steps_before = _session()
    # Goal 1 found no plant: it explored the room and stopped with no frontier left.
    assert infos1[-1].action == Action.STOP
    assert "no_frontier_stop" in agent_fallbacks(infos1)
    # Goal 2: frontiers count only cells seen from its own first step on ...
    assert agent.vssm.search_from == steps_before + 1
    assert agent.episode_record()["search_from"] == steps_before + 1
    # ... so it looks again and stops at the lamp.
    assert infos2[-1].action == Action.STOP and infos2[-1].goal_label == "lamp"
    assert env.distance_to_box(1) < 1.0


def test_without_it_the_kept_map_has_no_frontier_and_the_lamp_waits_for_the_search_again(
    monkeypatch,
):
    _agent, _env, _infos1, infos2, _ = _session()
    steps_with = len(infos2)
    _agent, env, _infos1, infos2, _ = _session(monkeypatch)
    # No frontier on the kept map: only the last resort, searching again what this goal has
    # not seen itself, finds the lamp, and later.
    assert "search_again" in agent_fallbacks(infos2)
    assert len(infos2) > steps_with


def test_an_object_asked_for_from_the_first_step_searches_the_whole_kept_map():
    env, obs = _room()
    agent = new_agent()
    agent.reset("plant")
    obs, _ = drive(agent, env, obs, steps=400)
    agent.new_task("bed")  # a prior object: in every prompt since the first step
    assert agent.vssm.search_from is None


def agent_fallbacks(infos):
    return {f for i in infos for f in (i.fallbacks or ())}


def test_a_fresh_map_counts_every_explored_cell():
    assert VSSM(Config().map, center_xy=(0.0, 0.0)).search_from is None


def test_a_kept_map_that_missed_the_object_is_searched_again(monkeypatch):
    """Goal 1 asks for the lamp's label all along, but the detector misses the lamp (as one
    that errs may): the kept map has no lamp and no frontier for goal 2. Rather than stop, the
    agent searches again what goal 2 has not seen itself, and finds it."""
    from openfmnav.foundation.backends.oracle import OraclePerceiver

    env, obs = _room()
    agent = new_agent()
    agent.config = dataclasses.replace(agent.config, prior_objects=("plant", "lamp"))
    real_detect = OraclePerceiver.detect
    blind = {"on": True}

    def detect(self, observation, labels):
        out = real_detect(self, observation, labels)
        return [d for d in out if not (blind["on"] and d.label == "lamp")]

    monkeypatch.setattr(OraclePerceiver, "detect", detect)
    agent.reset("plant")
    obs, infos1 = drive(agent, env, obs, steps=400)
    assert infos1[-1].action == Action.STOP and not agent.vssm.instances("lamp")
    blind["on"] = False  # the lamp is seen when looked at again
    env.pose, env.tilt = Pose(0.8, 0.8, 3.14159), 0.0
    obs = env._obs()
    agent.new_task("lamp")
    assert agent.vssm.search_from is None  # asked for from the first step: all searched
    obs, infos2 = drive(agent, env, obs, steps=300)
    assert "search_again" in agent_fallbacks(infos2)
    assert agent.episode_record()["searched_again_step"] is not None
    assert infos2[-1].action == Action.STOP and infos2[-1].goal_label == "lamp"
    assert env.distance_to_box(1) < 1.0
