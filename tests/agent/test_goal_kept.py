"""An object taken as the goal when no frontier is left stays the goal though it was seen in only
one view: before, the next step (patient again, the goal having stopped the frontier search)
dropped it as weak, found no frontier and took it again, and the agent turned on the spot."""

from __future__ import annotations

from openfmnav.envs.boxworld import Box, BoxWorld
from openfmnav.types import Action, Pose
from tests.test_memory import drive, new_agent, room_env


def _episode(monkeypatch, keep_goal: bool):
    from openfmnav.agent.goal_choice import GoalMixin
    from openfmnav.verification.queries import CandidateQueries

    # Every object counts as seen once only: the case of a detector that finds the bed in one
    # view, which the small room makes certain.
    monkeypatch.setattr(CandidateQueries, "weak", lambda self, label, xy: True)
    if not keep_goal:
        monkeypatch.setattr(GoalMixin, "_is_goal", lambda self, label, x, y: False)
    world = BoxWorld(0, 4, 0, 3, boxes=[Box(2.8, 3.8, 0.3, 1.3, 0, 0.6, label="bed")])
    env, obs = room_env(world, Pose(1.0, 1.5, 3.14))
    agent = new_agent()
    agent.reset("bed")
    _, infos = drive(agent, env, obs, steps=150)
    lost = sum(1 for g in agent.goal_changes if g["reason"] == "object_lost")
    return infos, lost


def test_a_goal_taken_with_no_frontier_left_is_kept_and_reached(monkeypatch):
    infos, lost = _episode(monkeypatch, keep_goal=True)
    assert infos[-1].action == Action.STOP and infos[-1].goal_label == "bed"
    assert lost == 0


def test_without_it_the_goal_is_taken_and_dropped_in_turn(monkeypatch):
    infos, lost = _episode(monkeypatch, keep_goal=False)
    assert lost > 10
    assert infos[-1].goal_label != "bed"
