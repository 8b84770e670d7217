"""The factory: names in, agents out; one closed-loop episode with the real navigation parts."""

import pytest

from openfmnav.agent import Agent, OpenFMNavAgent
from openfmnav.config import Config
from openfmnav.envs.boxworld import Box, BoxWorld, BoxWorldEnv
from openfmnav.factory import check_agent, foundation_config, make_agent
from openfmnav.foundation.roles import Proposal, Scores
from openfmnav.types import Action, CameraIntrinsics, Pose, TargetObject


def test_unknown_names_are_refused_with_the_allowed_ones():
    with pytest.raises(ValueError, match="unknown agent 'vlfm' .*openfmnav, fbe, random"):
        check_agent("vlfm")
    with pytest.raises(ValueError, match="unknown ablation 'gpt4' .*discovery, scoring, cot"):
        make_agent("openfmnav", ablations=["gpt4"])
    with pytest.raises(ValueError, match="openfmnav agent only"):
        check_agent("fbe", ["cot"])


def test_cot_ablation_turns_chain_of_thought_off_in_every_text_role():
    fc = foundation_config(Config(), ["cot"])
    assert not fc.propose.chain_of_thought and not fc.reason.chain_of_thought
    assert not fc.discover.chain_of_thought
    assert foundation_config(Config()).reason.chain_of_thought


def test_every_agent_name_builds_an_agent():
    for name in ("openfmnav", "fbe", "random"):
        agent = make_agent(name)
        assert isinstance(agent, Agent), name
    assert isinstance(make_agent("openfmnav", ablations=["discovery"]), OpenFMNavAgent)


def test_the_openfmnav_agent_gets_the_simulator_step_limit_as_its_budget():
    from openfmnav.config import with_overrides

    agent = make_agent("openfmnav", with_overrides(Config(), {"sim.max_steps": 123}))
    assert isinstance(agent, OpenFMNavAgent) and agent.step_budget == 123
    assert make_agent("openfmnav").step_budget == 500


class KnownRoles:
    """Proposer and reasoner with fixed answers; the perceiver is the simulator oracle."""

    def __init__(self):
        from openfmnav.foundation import build_roles

        oracle = build_roles().perceiver
        self.proposer = self
        self.reasoner = self
        self.discoverer = self
        self.perceiver = oracle
        self.verifier = None

    def reset(self, seed=None):
        pass

    def snapshot(self):
        return {}

    def propose(self, instruction):
        return Proposal((TargetObject("bed"),), "a bed is for lying down")

    def score(self, goal, thought, descriptions):
        return Scores(tuple(0.5 for _ in descriptions))

    def discover(self, *a):  # pragma: no cover - σ = 0 below
        raise AssertionError


@pytest.mark.slow
def test_closed_loop_finds_the_bed_behind_a_wall_and_stops_next_to_it():
    # 8 m x 6 m room split by a wall with a 2 m gap at the top; the bed is behind the wall.
    world = BoxWorld(
        0,
        8,
        0,
        6,
        boxes=[Box(3.9, 4.1, 0.0, 4.0), Box(6.5, 7.5, 1.0, 2.0, 0, 0.6, label="bed")],
    )
    env = BoxWorldEnv(world, Pose(1.0, 1.0, 0.0), CameraIntrinsics(160, 120, 79.0))
    cfg = Config()
    agent = make_agent("openfmnav", cfg, roles=KnownRoles())
    agent.config = type(agent.config)(discover_frequency=0.0)
    obs, _ = env.reset()
    agent.reset("I need to lie down", seed=0)
    for _ in range(300):
        action, info = agent.act(obs)
        obs, _r, term, trunc, _i = env.step(action)
        if term or trunc:
            break
    assert action == Action.STOP
    assert info.mode == "object" and info.goal_label == "bed"
    assert env.distance_to_box(1) <= 1.0
    rec = agent.episode_record()
    assert rec["goal_changes"][-1]["reason"] == "object_found"
    assert env.collisions <= 3


def test_clear_blocked_near_forgets_marks_around_the_agent_first_then_everywhere():
    import numpy as np

    from openfmnav.config import MapConfig
    from openfmnav.factory import clear_blocked_near
    from openfmnav.mapping import VSSM

    v = VSSM(MapConfig(map_size_m=8.0, local_size_m=8.0), center_xy=(0.0, 0.0))
    xs = np.array([0.3, -0.3, 2.0])
    v.mark_blocked(xs, np.zeros(3))
    version = v.obstacle_version
    assert clear_blocked_near(v, Pose(0.0, 0.0, 0.0), radius_m=0.6) == 2
    r, c = v.grid.point_to_cell(2.0, 0.0)
    assert v.blocked[r, c] and v.blocked.sum() == 1
    assert v.obstacle_version > version
    # Nothing left near the agent: the marks elsewhere (a bump that sealed a doorway the
    # agent has since left, dev5-0037) are forgotten too.
    assert clear_blocked_near(v, Pose(0.0, 0.0, 0.0)) == 1
    assert not v.blocked.any()
    assert clear_blocked_near(v, Pose(0.0, 0.0, 0.0)) == 0
