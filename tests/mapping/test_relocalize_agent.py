"""The agent with ``map.relocalize``: its matcher goes with the map across goals and through
the map file, so a loaded map goes on exactly as an unbroken session."""

from __future__ import annotations

import numpy as np

from openfmnav.config import Config, with_overrides
from tests.test_memory import HOUSE, drive, make_env, new_agent


def _agent():
    return new_agent(with_overrides(Config(), {"map.relocalize": True}))


def test_the_matcher_is_kept_across_goals_and_through_the_map_file(tmp_path):
    a = _agent()
    env_a, obs_a = make_env()
    a.reset("bed")
    obs_a, _ = drive(a, env_a, obs_a)
    matcher = a._matcher
    assert matcher is not None and matcher.hits.any()  # it saw the room's walls
    a.new_task("chair")
    assert a._matcher is matcher  # kept with the map

    b = _agent()
    env_b, obs_b = make_env()
    b.reset("bed")
    obs_b, _ = drive(b, env_b, obs_b)
    path = b.save_map(tmp_path / "house.npz", house_id=HOUSE)
    c = _agent()
    c.load_map(path, house_id=HOUSE)
    assert np.array_equal(c._matcher.hits, b._matcher.hits)
    assert np.array_equal(c._matcher.offset_rc, b._matcher.offset_rc)
    c.new_task("chair")
    _, infos_c = drive(c, env_b, obs_b)
    _, infos_a = drive(a, env_a, obs_a)
    assert [i.action for i in infos_c] == [i.action for i in infos_a]

    a.reset("bed")  # a new house: the matcher starts again with the next map
    a.act(make_env()[1])
    assert a._matcher is not matcher


def test_off_by_default_no_matcher():
    a = new_agent()
    env, obs = make_env()
    a.reset("bed")
    a.act(obs)
    assert a._matcher is None
