"""The agent's goal choice under an instruction's constraints (fake roles, map and planner).

The instructions are dev7 writer items (src/openfmnav/eval/data/dev7/writer_*.jsonl) or written
like them; the real parser reads them, the fake proposer proposes what the offline proposer does
(and, for the relation, also the anchor, as a language-model proposer may).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from openfmnav.agent import NavParts, OpenFMNavAgent
from openfmnav.config import AgentConfig
from openfmnav.foundation.roles import Discovery, Proposal, Scores
from openfmnav.types import (
    Action,
    AreaDescription,
    CameraIntrinsics,
    Detection,
    Observation,
    Pose,
    TargetObject,
)

K = CameraIntrinsics(4, 3, 79.0)
TOWEL = "find us a towel that isnt pink, the pink ones are our Ellie's and she'll go mad"
LAMP = "Would you turn on the lamp by my bed, dear, it's the one with the fringe on the shade"


def obs() -> Observation:
    return Observation(
        np.zeros((3, 4, 3), np.uint8), np.ones((3, 4), np.float32), Pose(0.0, 0.0, 0.0), 0.0, K
    )


@dataclass
class Inst:
    label: str
    score: float
    center_xy: tuple[float, float]
    cells: np.ndarray = field(default_factory=lambda: np.zeros((1, 2), np.int64))


@dataclass
class Fr:
    id: int
    goal_xy: tuple[float, float]
    distance_m: float
    labels: tuple[str, ...] = ()
    cells: np.ndarray = field(default_factory=lambda: np.zeros((1, 2), np.int64))

    @property
    def area(self) -> AreaDescription:
        return AreaDescription.of(self.labels)

    @property
    def description(self) -> str:
        return self.area.text


class FakeMap:
    """Several instances per label, each on the map from a given update on (no grid)."""

    def __init__(self, center: tuple[float, float]) -> None:
        self._labels: list[str] = []
        self.updates = 0
        self.objects: list[tuple[str, int, tuple[float, float]]] = []  # label, since, centre

    @property
    def labels(self) -> list[str]:
        return list(self._labels)

    def add_channel(self, label: str) -> None:
        self._labels.append(label)

    def update(self, observation: Observation, detections: list[Detection]) -> None:
        self.updates += 1

    def instances(self, label: str, threshold: float) -> list[Inst]:
        return [
            Inst(lab, 0.9, c)
            for lab, since, c in self.objects
            if lab == label and self.updates >= since
        ]


class Result:
    def __init__(self, action: Action, reached: bool = False) -> None:
        self.action, self.reached, self.unreachable, self.collision = action, reached, False, False


class FakePlanner:
    """Stops at an object goal after three steps towards it (the same goal)."""

    def __init__(self) -> None:
        self.goals: list[tuple[str, tuple[float, float]]] = []

    def reset(self) -> None:
        self.goals.clear()

    def act(self, vssm: FakeMap, observation: Observation, goal: object) -> Result:
        if goal is None:
            return Result(Action.TURN_LEFT)
        self.goals.append(goal)  # type: ignore[arg-type]
        run = 0
        for g in reversed(self.goals):
            if g != goal:
                break
            run += 1
        if goal[0] == "object" and run >= 3:  # type: ignore[index]
            return Result(Action.STOP, reached=True)
        return Result(Action.MOVE_FORWARD)


class FakeRoles:
    def __init__(self, proposals: tuple[str, ...]) -> None:
        self.proposals = proposals
        self.detect_calls: list[list[str]] = []
        self.proposer = self.discoverer = self.perceiver = self.reasoner = self
        self.verifier = None

    def reset(self, seed: int | None = None) -> None:
        pass

    def snapshot(self) -> dict[str, object]:
        return {}

    def propose(self, instruction: str) -> Proposal:
        return Proposal(tuple(TargetObject(p) for p in self.proposals), "")

    def discover(self, observation: Observation, instruction: str, known: list[str]) -> Discovery:
        return Discovery()

    def detect(self, observation: Observation, labels: list[str]) -> list[Detection]:
        self.detect_calls.append(list(labels))
        return []

    def score(self, goal: str, thought: str, descriptions: list[AreaDescription]) -> Scores:
        return Scores(tuple(0.5 for _ in descriptions), "")


def make(
    proposals: tuple[str, ...], step_budget: int | None = None, **cfg: object
) -> tuple[OpenFMNavAgent, FakeRoles, FakePlanner, list[FakeMap]]:
    roles = FakeRoles(proposals)
    planner = FakePlanner()
    maps: list[FakeMap] = []

    def new_map(center: tuple[float, float]) -> FakeMap:
        maps.append(FakeMap(center))
        return maps[-1]

    nav = NavParts(
        new_map=new_map,
        find_frontiers=lambda vssm, pose: [Fr(0, (9.0, 9.0), 12.0)],
        planner=planner,
        point_goal=lambda f: ("point", tuple(f.goal_xy)),
        object_goal=lambda inst: ("object", tuple(inst.center_xy)),
    )
    config = AgentConfig(
        discover_frequency=0.0,
        initial_scan=False,
        verification=False,
        **cfg,  # type: ignore[arg-type]
    )
    agent = OpenFMNavAgent(roles, config, nav=nav, step_budget=step_budget)
    return agent, roles, planner, maps


def run(agent: OpenFMNavAgent, steps: int) -> list:
    infos = []
    for _ in range(steps):
        action, info = agent.act(obs())
        infos.append(info)
        if action == Action.STOP:
            break
    return infos


def test_the_ruled_out_colour_is_never_the_goal_when_both_towels_are_mapped():
    agent, roles, planner, maps = make(("towel",))
    agent.reset(TOWEL)
    agent.act(obs())
    # The pink towel is the nearer one: mapped as a towel and, in the same place, as pink.
    maps[0].objects += [
        ("towel", 0, (1.0, 0.0)),
        ("pink towel", 0, (1.0, 0.0)),
        ("towel", 0, (5.0, 0.0)),
    ]
    infos = run(agent, 20)
    assert "pink towel" in roles.detect_calls[0]  # the detector is asked for the colour
    assert infos[-1].action == Action.STOP and infos[-1].goal_xy == (5.0, 0.0)
    assert all(g != ("object", (1.0, 0.0)) for g in planner.goals)
    rec = agent.episode_record()
    assert rec["constraints"]["not_colors"] == {"towel": ["pink"]}
    (aside,) = rec["constraints"]["set_aside"]
    assert aside["label"] == "towel" and aside["xy"] == [1.0, 0.0]
    assert aside["constraint"] == "not_color" and aside["reason"] == "seen as pink towel"


def test_with_only_the_ruled_out_colour_mapped_the_agent_explores_on():
    agent, _roles, _planner, maps = make(("towel",))
    agent.reset(TOWEL)
    agent.act(obs())
    maps[0].objects += [("towel", 0, (1.0, 0.0)), ("pink towel", 0, (1.0, 0.0))]
    infos = run(agent, 15)
    assert len(infos) == 15 and all(i.mode == "frontier" for i in infos)


def test_a_goal_seen_in_the_ruled_out_colour_later_is_dropped_before_the_stop():
    agent, _roles, planner, maps = make(("towel",))
    agent.reset(TOWEL)
    agent.act(obs())
    maps[0].objects.append(("towel", 0, (1.0, 0.0)))
    maps[0].objects.append(("pink towel", 4, (1.1, 0.1)))  # its colour is seen at update 4
    infos = run(agent, 12)
    assert infos[0].mode == "object" and infos[0].goal_xy == (1.0, 0.0)
    assert all(i.action != Action.STOP for i in infos)
    assert infos[-1].mode == "frontier"
    reasons = [g["reason"] for g in agent.episode_record()["goal_changes"]]
    assert "object_excluded" in reasons


def test_the_anchor_is_never_the_goal_and_the_lamp_by_the_bed_is_chosen():
    # The proposer (wrongly) proposes the anchor too; the agent refuses it.
    agent, roles, planner, maps = make(("lamp", "bed"))
    agent.reset(LAMP)
    agent.act(obs())
    maps[0].objects += [
        ("bed", 0, (4.0, 0.0)),  # the nearest of all, and proposed: the anchor
        ("lamp", 0, (-2.0, 0.0)),  # a lamp far from any bed
        ("lamp", 0, (5.0, 0.5)),  # the lamp by the bed
    ]
    infos = run(agent, 20)
    assert roles.detect_calls[0].count("bed") == 1
    assert infos[-1].action == Action.STOP and infos[-1].goal_label == "lamp"
    assert infos[-1].goal_xy == (5.0, 0.5)
    assert all(i.goal_label != "bed" for i in infos)
    rec = agent.episode_record()
    assert rec["chosen"]["constraint"] == "by bed: 1.12 m"
    asides = {(a["label"], a["kind"], a["reason"]) for a in rec["constraints"]["set_aside"]}
    assert ("bed", "excluded", "anchor of lamp") in asides
    assert any(lab == "lamp" and kind == "wait" for lab, kind, _r in asides)


def test_a_lamp_with_no_bed_near_waits_and_is_taken_only_in_the_endgame():
    agent, _roles, _planner, maps = make(("lamp",), step_budget=60, endgame_margin_steps=5)
    agent.reset(LAMP)
    agent.act(obs())
    maps[0].objects += [("lamp", 0, (2.0, 0.0)), ("bed", 0, (8.0, 0.0))]
    infos = run(agent, 59)
    first = next(i.step for i in infos if i.mode == "object")
    # The endgame: the steps left only just reach the lamp (1.4 x 2 m / 0.25 m + a half turn
    # + 5 of margin = 22.2).
    assert first == 60 - 22 == agent.endgame_step
    assert infos[-1].action == Action.STOP and infos[-1].goal_xy == (2.0, 0.0)
    chosen = agent.episode_record()["chosen"]
    assert chosen["constraint"].endswith("taken while settling")
    assert "no bed within 1.5 m (nearest 6.00 m)" in chosen["constraint"]


def test_an_instruction_without_constraints_keeps_its_prompt_and_choice():
    agent, roles, planner, maps = make(("towel",))
    agent.reset("find a towel")
    agent.act(obs())
    maps[0].objects += [("towel", 0, (1.0, 0.0)), ("pink towel", 0, (1.0, 0.0))]
    infos = run(agent, 10)
    assert all("pink towel" not in call for call in roles.detect_calls)
    assert infos[-1].action == Action.STOP and infos[-1].goal_xy == (1.0, 0.0)
    rec = agent.episode_record()
    assert rec["constraints"] is None and "constraint" not in rec["chosen"]


def test_a_new_task_reads_its_own_constraints():
    agent, roles, _planner, maps = make(("towel",))
    agent.reset(TOWEL)
    agent.act(obs())
    assert agent.episode_record()["constraints"]["not_colors"] == {"towel": ["pink"]}
    agent.new_task("find a towel")
    maps[0].objects.append(("towel", 0, (1.0, 0.0)))
    maps[0].objects.append(("pink towel", 0, (1.0, 0.0)))
    _a, info = agent.act(obs())
    # Pink is no longer ruled out: the pink towel is the goal now.
    assert info.mode == "object" and info.goal_xy == (1.0, 0.0)
    assert agent.episode_record()["constraints"] is None
