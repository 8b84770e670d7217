"""Remembered objects across goals: old evidence fades (a half-life in steps), and an object that
is gone from its place is dropped after a few views of it (openfmnav.verification.remembered).

The agent is the real one (VSSM, frontiers, FMM planner, verifier) with the oracle detector and
fixed proposer / reasoner answers, in the analytic box world of tests/test_memory.py: a
6 m x 4 m room with a bed and a chair.
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from openfmnav.agent import OpenFMNavAgent
from openfmnav.config import Config, with_overrides
from openfmnav.envs.boxworld import Box, BoxWorld
from openfmnav.factory import make_agent
from openfmnav.types import Action, Pose
from openfmnav.verification import remembered
from openfmnav.verification.persist import carry_over, parse_verifier_state, verifier_state
from tests.test_memory import Roles, room_env
from tests.test_memory import drive as memory_drive

BED = Box(4.6, 5.6, 0.4, 1.4, 0, 0.6, label="bed")
CHAIR = Box(1.0, 1.5, 3.0, 3.5, 0, 0.9, label="chair")
BED_XY = (5.1, 0.9)


def new_agent(half_life_steps: int = 1000) -> OpenFMNavAgent:
    cfg = with_overrides(Config(), {"agent.memory_half_life_steps": half_life_steps})
    agent = make_agent("openfmnav", cfg, roles=Roles())
    assert isinstance(agent, OpenFMNavAgent)
    agent.config = dataclasses.replace(agent.config, discover_frequency=0.0)
    return agent


def drive(agent, env, obs, steps=80):
    """tests.test_memory's drive with a longer default budget per goal."""
    return memory_drive(agent, env, obs, steps)


def bed_then_chair(remove_bed: bool, half_life_steps: int = 1000):
    """Goal 1 finds the bed; (the bed may then be taken away); goal 2 finds the chair."""
    world = BoxWorld(0, 6, 0, 4, boxes=[BED, CHAIR])
    env, obs = room_env(world)
    agent = new_agent(half_life_steps)
    agent.reset("bed")
    obs, infos = drive(agent, env, obs)
    assert infos[-1].action == Action.STOP and infos[-1].goal_label == "bed"
    if remove_bed:
        world.boxes = [CHAIR]  # between the goals, someone carries the bed away
        obs, *_ = env.step(Action.LOOK_UP)  # a fresh frame of the changed world
        obs, *_ = env.step(Action.LOOK_DOWN)
    agent.new_task("chair")
    obs, infos = drive(agent, env, obs)
    assert infos[-1].action == Action.STOP and infos[-1].goal_label == "chair"
    return agent, env, obs


def near(info, xy, radius_m=1.5):
    return info.goal_xy is not None and math.dist(info.goal_xy, xy) < radius_m


# ------------------------------------------------------------------------------------- drop
def test_an_object_taken_away_is_dropped_and_not_driven_to_again():
    agent, env, obs = bed_then_chair(remove_bed=True)
    assert [c.label for c in agent.verifier.candidates] == ["bed", "chair"]
    agent.new_task("bed")  # the bed again: the agent remembers where it stood
    obs, infos = drive(agent, env, obs, steps=200)

    # It sets out for the remembered bed, looks, does not see it, and forgets it.
    assert infos[0].mode == "object" and near(infos[0], BED_XY)
    drops = [e for i in infos for e in (i.extra.verification or []) if e["to"] == "dropped"]
    assert len(drops) == 1 and drops[0]["label"] == "bed"
    assert drops[0]["views"] == remembered.DROP_AFTER_VIEWS and drops[0]["cells_cleared"] > 0
    dropped_at = drops[0]["step"]
    assert dropped_at < 30
    assert [c.label for c in agent.verifier.candidates] == ["chair"]
    assert [c.id for c in agent.verifier.candidates] == [0]
    # Its map scores are gone (not merely faded below the threshold), and it is never the
    # goal again: the agent explores and does not stop at the old place.
    assert not agent.vssm.cells_above("bed", 1e-6).size
    assert not [i for i in infos[dropped_at + 1 :] if i.mode == "object"]
    last = infos[-1]
    assert math.dist((env.pose.x_m, env.pose.y_m), BED_XY) > 1.0 or last.action != Action.STOP
    events = agent.episode_record()["verification"]["events"]
    assert [e["label"] for e in events if e["to"] == "dropped"] == ["bed"]


def test_an_object_still_there_is_found_at_once_and_kept():
    agent, env, obs = bed_then_chair(remove_bed=False)
    agent.new_task("bed")
    _obs, infos = drive(agent, env, obs)
    assert all(i.mode == "object" and near(i, BED_XY) for i in infos)
    assert infos[-1].action == Action.STOP and env.distance_to_box(0) < 1.0
    assert not [e for i in infos for e in (i.extra.verification or []) if e["to"] == "dropped"]
    bed = [c for c in agent.verifier.candidates if c.label == "bed"]
    assert len(bed) == 1 and bed[0].memory_misses == 0 and bed[0].status == "confirmed"


# ------------------------------------------------------------------------------------ decay
def test_decay_factor_is_a_half_life():
    f = remembered.decay_factor
    assert f(1000, 1000) == 0.5 and f(3000, 1000) == 0.125 and f(0, 1000) == 1.0
    assert f(500, 0) == 1.0  # 0: no decay
    assert f(250, 1000) * f(750, 1000) == pytest.approx(f(1000, 1000))  # goal by goal


def test_decay_orders_a_fresh_sighting_before_an_old_one_of_the_same_evidence():
    outcome = {}
    for half_life in (1000, 0):
        agent, env, obs = bed_then_chair(remove_bed=False, half_life_steps=half_life)
        old = next(c for c in agent.verifier.candidates if c.label == "bed")
        assert old.status == "confirmed"
        # A second bed with exactly the old one's evidence and map scores, 3 m farther from
        # the agent, detected at the last step of a long goal; the old one at its start.
        vssm = agent.vssm
        ch = vssm.channel("bed")
        r0, c0 = vssm.grid.point_to_cell(3.0, 2.5)
        ch[r0 : r0 + 10, c0 : c0 + 10] = ch.max()
        vssm.refresh()
        agent._t = 3000
        fresh = dataclasses.replace(old, id=2, xy=(3.25, 2.75), last_hit_step=2999)
        old.last_hit_step = 10
        agent.verifier.candidates.append(fresh)
        agent.new_task("bed")
        pose = Pose(5.0, 2.0, 0.0)  # nearer the old bed
        label, inst = agent._best_instance(pose)
        outcome[half_life] = (old.status, fresh.status, inst.center_xy)
        assert label == "bed" and not agent.verifier.weak("bed", old.xy)
    # With decay the old bed (11 x 0.5**2.99 < the accept bound) waits for a fresh view and
    # the freshly confirmed one is chosen; without decay the nearer (old) one is.
    (old_s, fresh_s, chosen), (old_0, fresh_0, chosen_0) = outcome[1000], outcome[0]
    assert (old_s, fresh_s) == ("candidate", "confirmed") and math.dist(chosen, (3.25, 2.75)) < 1
    assert (old_0, fresh_0) == ("confirmed", "confirmed") and math.dist(chosen_0, BED_XY) < 1


def test_decay_is_the_same_through_a_map_file_and_old_files_still_load():
    agent, _env, _obs = bed_then_chair(remove_bed=False)
    v = agent.verifier
    for c in v.candidates:
        c.last_hit_step = 5  # both seen early in a goal of 2000 steps
    before = [c.llr for c in v.candidates]
    written = verifier_state(v, steps_done=2000)
    carry_over(v, 2000, ["bed"])
    assert [c["llr"] for c in written["candidates"]] == [c.llr for c in v.candidates]
    want = [b * 0.5 ** (1995 / 1000) for b in before]
    assert [c.llr for c in v.candidates] == pytest.approx(want) and min(before) > 10
    # Both confirmed at about 11; 11 / 4 is above the accept bound 2.2: still confirmed.
    assert [c.status for c in v.candidates] == ["confirmed", "confirmed"]
    # A file from before memory_misses existed reads as 0 misses.
    for c in written["candidates"]:
        del c["memory_misses"]
    parsed = parse_verifier_state(json.loads(json.dumps(written)))
    assert [c.memory_misses for c in parsed["candidates"]] == [0, 0]


def test_nothing_changes_within_one_episode(monkeypatch):
    # No candidate of an episode is a memory: the drop never runs its view test in one.
    calls = []
    monkeypatch.setattr(remembered, "in_view", lambda *a: calls.append(a) or True)
    world = BoxWorld(0, 6, 0, 4, boxes=[BED, CHAIR])
    env, obs = room_env(world)
    agent = new_agent()
    agent.reset("bed")
    _obs, infos = drive(agent, env, obs)
    assert infos[-1].action == Action.STOP and calls == []
    assert np.all([c.memory_misses == 0 for c in agent.verifier.candidates])
