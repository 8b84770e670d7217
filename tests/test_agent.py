"""The OpenFMNav loop with fake roles, map, frontiers and planner (no simulator)."""

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
import pytest

from openfmnav.agent import Agent, NavParts, OpenFMNavAgent
from openfmnav.config import AgentConfig
from openfmnav.foundation.roles import Discovery, Proposal, Scores
from openfmnav.types import (
    Action,
    AreaDescription,
    AreaObject,
    CameraIntrinsics,
    Detection,
    Observation,
    Pose,
    TargetObject,
)

K = CameraIntrinsics(4, 3, 79.0)


def obs(x=0.0, y=0.0):
    return Observation(
        np.zeros((3, 4, 3), np.uint8), np.ones((3, 4), np.float32), Pose(x, y, 0.0), 0.0, K
    )


@dataclass
class Inst:
    label: str
    score: float
    center_xy: tuple
    cells: np.ndarray = field(default_factory=lambda: np.zeros((1, 2), np.int64))


@dataclass
class Fr:
    id: int
    goal_xy: tuple
    distance_m: float
    labels: tuple = ()
    cells: np.ndarray = field(default_factory=lambda: np.zeros((1, 2), np.int64))

    @property
    def area(self):
        return AreaDescription.of(self.labels)

    @property
    def description(self):
        return self.area.text


class FakeMap:
    def __init__(self, center):
        self.center = center
        self._labels = []
        self.updates = 0
        self.objects = {}  # label -> (from_update, score, center)

    @property
    def labels(self):
        return list(self._labels)

    def add_channel(self, label):
        self._labels.append(label)

    def update(self, observation, detections):
        self.updates += 1
        self.last_detections = list(detections)

    def instances(self, label, threshold):
        out = []
        for lab, (since, score, c) in self.objects.items():
            if lab == label and self.updates >= since and score >= threshold:
                out.append(Inst(lab, score, c))
        return out


class FakePlanner:
    def __init__(self):
        self.goals = []
        self.unreachable_xy = set()
        self.stop_after = None

    def reset(self):
        self.goals.clear()

    def act(self, vssm, observation, goal):
        if goal is None:
            return type(
                "R",
                (),
                {
                    "action": Action.TURN_LEFT,
                    "reached": False,
                    "unreachable": False,
                    "collision": False,
                },
            )()
        self.goals.append(goal)
        kind, xy = goal
        if kind == "point" and xy in self.unreachable_xy:
            return type(
                "R",
                (),
                {
                    "action": Action.MOVE_FORWARD,
                    "reached": False,
                    "unreachable": True,
                    "collision": False,
                },
            )()
        obj_steps = sum(1 for g in self.goals if g[0] == "object")
        if kind == "object" and self.stop_after is not None and obj_steps >= self.stop_after:
            return type(
                "R",
                (),
                {"action": Action.STOP, "reached": True, "unreachable": False, "collision": False},
            )()
        return type(
            "R",
            (),
            {
                "action": Action.MOVE_FORWARD,
                "reached": False,
                "unreachable": False,
                "collision": False,
            },
        )()


class FakeRoles:
    def __init__(
        self,
        proposals=("bed",),
        thought="beds are for lying",
        discoveries=None,
        reason_fallback=None,
    ):
        self.proposals = proposals
        self.thought = thought
        self.discoveries = discoveries or {}
        self.reason_fallback = reason_fallback
        self.reason_calls = []
        self.discover_calls = []
        self.detect_calls = []
        self.reset_seeds = []
        self.proposer = self
        self.discoverer = self
        self.perceiver = self
        self.reasoner = self
        self.verifier = None

    def reset(self, seed=None):
        self.reset_seeds.append(seed)

    def snapshot(self):
        return {"reason": {"calls": len(self.reason_calls), "prompt_tokens": 3}}

    def propose(self, instruction):
        return Proposal(tuple(TargetObject(p) for p in self.proposals), self.thought)

    def discover(self, observation, instruction, known):
        self.discover_calls.append(list(known))
        new = self.discoveries.get(len(self.discover_calls), ((), ()))
        return Discovery(new[0], tuple(TargetObject(p) for p in new[1]), "saw things")

    def detect(self, observation, labels):
        self.detect_calls.append(list(labels))
        return [Detection(labels[0], 0.9, np.zeros((3, 4), bool))]

    def score(self, goal, thought, descriptions):
        self.reason_calls.append((goal, thought, list(descriptions)))
        vals = tuple(0.9 if "bed" in str(d) else 0.1 for d in descriptions)
        return Scores(vals, "bed near bedroom", self.reason_fallback)


def make(
    roles=None, frontiers=None, config=None, ablations=(), frontier_open=None, step_budget=None
):
    roles = roles or FakeRoles()
    planner = FakePlanner()
    maps = []

    def new_map(center):
        m = FakeMap(center)
        maps.append(m)
        return m

    fr_fn = frontiers or (lambda vssm, pose: [Fr(0, (1.0, 0.0), 1.0, ())])
    nav = NavParts(
        new_map=new_map,
        find_frontiers=fr_fn,
        planner=planner,
        point_goal=lambda f: ("point", tuple(f.goal_xy)),
        object_goal=lambda inst: ("object", tuple(inst.center_xy)),
        frontier_open=frontier_open,
    )
    config = config or AgentConfig(discover_frequency=0.0, initial_scan=False)
    if config.verification is None:
        # The fake map has no real detections to verify: these tests pin Algorithm 1's loop
        # (stop at the first proposed object); verification has its own tests.
        config = dataclasses.replace(config, verification=False)
    agent = OpenFMNavAgent(roles, config, nav=nav, ablations=ablations, step_budget=step_budget)
    return agent, roles, planner, maps


def test_follows_the_agent_protocol_and_rejects_bad_input():
    agent, *_ = make()
    assert isinstance(agent, Agent)
    with pytest.raises(ValueError, match="unknown ablation 'gpt4'"):
        make(ablations=("gpt4",))
    with pytest.raises(ValueError, match="non-empty"):
        agent.reset("   ")
    with pytest.raises(RuntimeError, match="before reset"):
        make()[0].act(obs())


def test_goes_to_a_proposed_object_on_the_map_and_stops_there():
    agent, roles, planner, maps = make()
    planner.stop_after = 3
    agent.reset("I'm exhausted, I need to lie down")
    # The prompt holds the proposal first, then the prior objects, without repeats.
    actions = []
    for t in range(30):
        if t == 1:
            maps[0].objects["bed"] = (5, 0.8, (2.0, 1.0))
            maps[0].objects["couch"] = (1, 0.99, (0.5, 0.0))  # not proposed: ignored
        a, info = agent.act(obs())
        actions.append(a)
        if a == Action.STOP:
            break
    assert roles.detect_calls[0][0] == "bed"
    assert roles.detect_calls[0].count("bed") == 1 and "chair" in roles.detect_calls[0]
    # The bed appears at the 5th map update (t=4); the planner stops at its 3rd object step.
    assert actions[:4] == [Action.MOVE_FORWARD] * 4
    assert len(actions) == 7 and actions[-1] == Action.STOP
    assert info.mode == "object" and info.goal_label == "bed" and info.goal_xy == (2.0, 1.0)
    assert planner.goals[-1] == ("object", (2.0, 1.0))
    rec = agent.episode_record()
    assert rec["goal_changes"][-1]["reason"] == "object_found"
    assert rec["proposals"][0]["category"] == "bed"
    assert rec["actions"][-1] == "STOP"
    assert rec["usage"]["reason"]["calls"] == len(roles.reason_calls)


def test_object_below_the_detection_threshold_is_not_a_goal():
    agent, roles, planner, maps = make()
    agent.reset("bed")
    agent.act(obs())
    maps[0].objects["bed"] = (0, 0.5, (2.0, 1.0))  # below 0.55
    for _ in range(5):
        _a, info = agent.act(obs())
    assert info.mode == "frontier"


def test_reasoner_every_delta_steps_and_skipped_when_descriptions_unchanged():
    # Descriptions change at every step: the reasoner is called at t = 0, 20, 40.
    def changing(vssm, pose):
        n = vssm.updates
        return [
            Fr(0, (1.0, 0.0), 1.0, (f"{n} towels",)),
            Fr(1, (0.0, 2.0), 2.0, ("bed",)),
        ]

    agent, roles, *_ = make(frontiers=changing)
    agent.reset("bed")
    for _ in range(50):
        agent.act(obs())
    assert len(roles.reason_calls) == 3
    rec = agent.episode_record()
    assert [d["step"] for d in rec["decisions"]] == [0, 20, 40]
    assert rec["calls"]["reason"] == 3 and rec["calls"]["reason_schedule"] == 3
    # The frontier described with the goal object wins over the nearer one.
    assert rec["decisions"][0]["frontiers"][rec["decisions"][0]["chosen"]]["goal_xy"] == [0.0, 2.0]
    assert rec["decisions"][0]["frontiers"][1]["score"] == pytest.approx(0.9)
    assert roles.reason_calls[0][1] == "beds are for lying"

    # The same descriptions every time: one call, two reuses.
    agent, roles, *_ = make()
    agent.reset("bed")
    for _ in range(50):
        agent.act(obs())
    assert len(roles.reason_calls) == 1
    rec = agent.episode_record()
    assert rec["calls"]["reason_skipped"] == 2
    assert [d["how"] for d in rec["decisions"]] == ["reasoner", "reused", "reused"]


def test_ties_go_to_the_nearest_frontier_and_scoring_ablation_never_calls_the_reasoner():
    def two(vssm, pose):
        return [
            Fr(0, (0.0, 3.0), 3.0, ("bed",)),
            Fr(1, (1.0, 0.0), 1.0, ()),
        ]

    agent, roles, planner, _ = make(frontiers=two, ablations=("scoring",))
    agent.reset("bed")
    agent.act(obs())
    assert roles.reason_calls == []
    assert planner.goals[-1] == ("point", (1.0, 0.0))  # nearest
    assert agent.episode_record()["decisions"][0]["how"] == "nearest"


def test_cot_ablation_passes_no_thought():
    agent, roles, *_ = make(ablations=("cot",))
    agent.reset("bed")
    agent.act(obs())
    assert roles.reason_calls[0][1] == ""


def test_fallbacks_are_recorded_per_step_and_counted():
    roles = FakeRoles(reason_fallback="unparsed")
    agent, roles, *_ = make(roles=roles)
    agent.reset("bed")
    _a, info = agent.act(obs())
    # A short code in the step and the totals; the role's own text as the detail.
    assert "reason:fallback" in info.fallbacks
    rec = agent.episode_record()
    assert rec["fallbacks"]["reason:fallback"] == 1
    assert rec["fallback_details"] == [{"step": 0, "code": "reason:fallback", "detail": "unparsed"}]
    # No frontier at all: turn in place, recorded; stop after two full turns.
    agent, *_ = make(frontiers=lambda v, p: [])
    agent.reset("bed")
    acts = []
    for _ in range(30):
        a, info = agent.act(obs())
        acts.append(a)
        if a == Action.STOP:
            break
    assert acts[0] == Action.TURN_LEFT
    assert acts[-1] == Action.STOP and "no_frontier_stop" in info.fallbacks
    rec = agent.episode_record()
    assert rec["fallbacks"]["no_frontier_turn"] == 24
    assert rec["fallbacks"]["no_frontier_stop"] == 1


def test_unreachable_frontier_is_replaced_in_the_same_step():
    def two(vssm, pose):
        return [
            Fr(0, (0.0, 3.0), 3.0, ("bed",)),
            Fr(1, (1.0, 0.0), 1.0, ()),
        ]

    agent, roles, planner, _ = make(frontiers=two)
    planner.unreachable_xy.add((0.0, 3.0))
    agent.reset("bed")
    a, info = agent.act(obs())
    assert a == Action.MOVE_FORWARD
    assert "frontier_unreachable" in info.fallbacks
    assert planner.goals[-1] == ("point", (1.0, 0.0))
    rec = agent.episode_record()
    assert [g["reason"] for g in rec["goal_changes"]] == [
        "start",
        "frontier_unreachable",
        "frontier_unreachable",
    ]


def test_explored_goal_frontier_triggers_an_early_replan():
    state = {"open": True}
    agent, roles, *_ = make(frontier_open=lambda vssm, f: state["open"])
    agent.reset("bed")
    for _ in range(5):
        agent.act(obs())
    state["open"] = False
    agent.act(obs())
    rec = agent.episode_record()
    assert [d["step"] for d in rec["decisions"]] == [0, 5]
    assert rec["decisions"][1]["reason"] == "frontier_explored"


def test_discovery_with_sigma_is_seeded_and_extends_prompt_and_proposals():
    roles = FakeRoles(discoveries={1: (("marble statue",), ("hammock",))})
    agent, roles, _p, maps = make(
        roles=roles, config=AgentConfig(discover_frequency=1.0, initial_scan=False)
    )
    agent.reset("I need to lie down")
    agent.act(obs())
    agent.act(obs())
    assert "marble statue" in roles.detect_calls[1] and "hammock" in roles.detect_calls[1]
    assert agent.proposal_labels() == ["bed", "hammock"]
    maps[0].objects["hammock"] = (0, 0.9, (3.0, 3.0))
    _a, info = agent.act(obs())
    assert info.goal_label == "hammock"

    def count(seed, ablations=()):
        agent, roles, *_ = make(
            config=AgentConfig(discover_frequency=0.01, initial_scan=False), ablations=ablations
        )
        agent.reset("bed", seed=seed)
        for _ in range(500):
            agent.act(obs())
        return len(roles.discover_calls)

    n = count(5)
    assert n == count(5)  # same seed, same draws
    assert 0 < n < 20  # about σ · 500 = 5
    assert count(5, ablations=("discovery",)) == 0
    draws = np.random.default_rng(5).random(500)
    assert n == int((draws < 0.01).sum())


def test_roles_are_reset_with_the_episode_seed():
    agent, roles, *_ = make()
    agent.reset("bed", seed=11)
    assert roles.reset_seeds == [11]
    assert math.isclose(agent.config.detection_threshold, 0.55)


def test_initial_scan_turns_a_full_circle_before_the_first_reasoning_unless_it_sees_the_goal():
    agent, roles, planner, maps = make(config=AgentConfig(discover_frequency=0.0))
    agent.reset("bed")
    acts = [agent.act(obs())[0] for _ in range(14)]
    assert acts[:12] == [Action.TURN_LEFT] * 12 and acts[12] == Action.MOVE_FORWARD
    assert [d["step"] for d in agent.episode_record()["decisions"]] == [12]
    agent.reset("bed")
    agent.act(obs())
    maps[-1].objects["bed"] = (0, 0.9, (2.0, 0.0))
    _a, info = agent.act(obs())
    assert info.mode == "object"


def test_proposed_objects_win_over_nearer_discovered_ones():
    roles = FakeRoles(discoveries={1: ((), ("hammock",))})
    cfg = AgentConfig(discover_frequency=1.0, initial_scan=False)
    agent, roles, _p, maps = make(roles=roles, config=cfg)
    agent.reset("I need to lie down")
    agent.act(obs())
    maps[0].objects["hammock"] = (0, 0.9, (0.5, 0.0))  # near, discovered
    maps[0].objects["bed"] = (0, 0.9, (5.0, 0.0))  # far, proposed
    _a, info = agent.act(obs())
    assert info.goal_label == "bed"


def test_unreachable_object_is_set_aside_then_retried():
    agent, roles, planner, maps = make()
    agent.reset("bed")
    agent.act(obs())
    maps[0].objects["bed"] = (0, 0.9, (2.0, 1.0))
    planner_act = planner.act

    def unreachable_object(vssm, observation, goal):
        if goal is not None and goal[0] == "object":
            return type(
                "R",
                (),
                {
                    "action": Action.TURN_LEFT,
                    "reached": False,
                    "unreachable": True,
                    "collision": False,
                },
            )()
        return planner_act(vssm, observation, goal)

    planner.act = unreachable_object
    _a, info = agent.act(obs())
    assert "object_unreachable" in info.fallbacks and info.mode == "frontier"
    planner.act = planner_act
    for _ in range(30):
        _a, info = agent.act(obs())
    assert info.mode == "frontier"  # still set aside
    for _ in range(40):
        _a, info = agent.act(obs())
    assert info.mode == "object" and info.goal_label == "bed"  # retried


def test_trapped_agent_asks_to_unstick_after_no_path_to_two_goals():
    def two(vssm, pose):
        return [
            Fr(0, (0.0, 3.0), 3.0, ("bed",)),
            Fr(1, (1.0, 0.0), 1.0, ()),
        ]

    agent, roles, planner, _ = make(frontiers=two)
    planner.unreachable_xy.update({(0.0, 3.0), (1.0, 0.0)})
    calls = []
    agent.nav.unstick = lambda vssm, pose: calls.append(pose) or 5
    agent.reset("bed")
    a, info = agent.act(obs())
    assert a == Action.TURN_LEFT
    assert "replan_limit" in info.fallbacks and "unstick" in info.fallbacks and len(calls) == 1


def test_step_extra_is_a_typed_record_with_the_old_json_form():
    agent, *_ = make()
    agent.reset("bed")
    _a, info = agent.act(obs())
    d = info.extra.to_dict()
    assert d["detections"] == info.extra.detections
    assert "collision" not in d and "scan" not in d  # only what happened at this step
    assert set(d) <= {f for f in info.extra.__dataclass_fields__}


def test_frontier_labels_of_another_colour_are_described_as_not_the_goal():
    # Goal "beige toilet"; the frontier's area holds a toilet mapped without a "beige toilet"
    # detection: the Reasoner is told it is not beige (it scored as an exact match before).
    roles = FakeRoles(proposals=())
    roles.propose = lambda instruction: Proposal(
        (TargetObject("toilet", {"color": "beige"}),), "a beige toilet"
    )
    fr = Fr(0, (1.0, 0.0), 1.0, ("toilet", "bathtub"))
    agent, roles, _planner, _maps = make(roles=roles, frontiers=lambda vssm, pose: [fr])
    agent.reset("Find the beige toilet.")
    agent.act(obs())
    (_goal, _thought, areas) = roles.reason_calls[0]
    # The Reasoner gets the record: the marking is data, its text is today's description.
    assert areas == [AreaDescription((AreaObject("toilet", ("beige",)), AreaObject("bathtub")))]
    assert [str(a) for a in areas] == ["This area contains toilet that is not beige and bathtub."]
    (entry,) = agent.episode_record()["decisions"][0]["frontiers"]
    assert entry["description"] == "This area contains toilet that is not beige and bathtub."
    assert entry["objects"] == ["toilet that is not beige", "bathtub"]


def test_a_confirmed_object_comes_before_a_nearer_unconfirmed_one():
    # sim-val-v2-0006 at realistic: a confirmed TV 9.8 m away, an unconfirmed "tv" 6 m away;
    # the agent left the confirmed one for the nearer doubtful one and never came back.
    agent, roles, planner, maps = make(
        config=AgentConfig(discover_frequency=0.0, initial_scan=False, verification=True)
    )
    agent.reset("I'm exhausted, I need to lie down")
    agent.act(obs())
    near, far = Inst("bed", 0.9, (2.0, 0.0)), Inst("bed", 0.9, (9.0, 0.0))
    maps[0].instances = lambda label, thr: [near, far] if label == "bed" else []
    status = {(2.0, 0.0): "candidate", (9.0, 0.0): "confirmed"}
    v = agent.verifier
    assert v is not None
    v.is_rejected = lambda label, xy: False
    v.weak = lambda label, xy: False
    v.is_confirmed = lambda label, xy: status[xy] == "confirmed"
    assert agent._best_instance(Pose(0.0, 0.0, 0.0))[1] is far
    status[(9.0, 0.0)] = "candidate"  # neither confirmed: the nearer one
    assert agent._best_instance(Pose(0.0, 0.0, 0.0))[1] is near


class SettlingRoles(FakeRoles):
    """Fake roles whose DiscoverVLM can also settle: it names the first seen label it likes."""

    def __init__(self, likes=("couch",), **kw):
        super().__init__(**kw)
        self.likes = likes
        self.settle_calls = []

    def settle(self, instruction, seen):
        self.settle_calls.append(list(seen))
        best = [s for s in seen if s in self.likes][:1]
        return Discovery((), tuple(TargetObject(s, {}, "best on the map", 0.5) for s in best), "")


def test_after_a_long_search_the_agent_settles_for_the_best_object_on_the_map():
    roles = SettlingRoles(proposals=("hammock",))
    cfg = AgentConfig(
        discover_frequency=0.0, initial_scan=False, settle_after_steps=5, settle_every_steps=3
    )
    agent, roles, _p, maps = make(roles=roles, config=cfg)
    agent.reset("I need to lie down")
    agent.act(obs())
    maps[0].objects["couch"] = (0, 0.9, (2.0, 0.0))  # on the map, never proposed
    modes = [agent.act(obs())[1] for _ in range(3)]
    assert [i.mode for i in modes] == ["frontier"] * 3 and roles.settle_calls == []
    _a, info = agent.act(obs())  # step 4: still searching
    _a, info = agent.act(obs())  # step 5: settle
    assert roles.settle_calls and "couch" in roles.settle_calls[0]
    assert "hammock" not in roles.settle_calls[0]  # proposals are not asked about again
    assert info.mode == "object" and info.goal_label == "couch"
    rec = agent.episode_record()
    assert rec["chosen"]["reason"] == "best on the map"
    assert any(d.get("settle") and d["new_proposals"] == ["couch"] for d in rec["discoveries"])
    # A proposal found later wins over the settled object.
    maps[0].objects["hammock"] = (0, 0.9, (6.0, 0.0))
    _a, info = agent.act(obs())
    assert info.goal_label == "hammock"


def test_settling_can_be_switched_off_and_is_part_of_the_discovery_ablation():
    for cfg_kw, ablations in (
        ({"settle_after_steps": 0}, ()),
        ({"settle_after_steps": 3}, ("discovery",)),
    ):
        roles = SettlingRoles(proposals=("hammock",))
        cfg = AgentConfig(discover_frequency=0.0, initial_scan=False, **cfg_kw)
        agent, roles, _p, maps = make(roles=roles, config=cfg, ablations=ablations)
        agent.reset("I need to lie down")
        agent.act(obs())
        maps[0].objects["couch"] = (0, 0.9, (2.0, 0.0))
        infos = [agent.act(obs())[1] for _ in range(10)]
        assert roles.settle_calls == [] and all(i.mode == "frontier" for i in infos)


def test_a_weak_proposal_waits_for_better_ones_until_the_agent_settles():
    class Scored(FakeRoles):
        def propose(self, instruction):
            objs = (TargetObject("bed", {}, "best", 1.0), TargetObject("couch", {}, "weak", 0.3))
            return Proposal(objs, "")

    cfg = AgentConfig(discover_frequency=0.0, initial_scan=False, settle_after_steps=6)
    agent, roles, _p, maps = make(roles=Scored(), config=cfg)
    agent.reset("I need to lie down")
    agent.act(obs())
    maps[0].objects["couch"] = (0, 0.9, (2.0, 0.0))
    early = [agent.act(obs())[1].mode for _ in range(4)]  # steps 1-4
    assert early == ["frontier"] * 4  # 0.3 < 0.6 x 1.0: passed over while frontiers remain
    agent.act(obs())  # step 5
    _a, info = agent.act(obs())  # step 6: settling, every proposal counts
    assert info.mode == "object" and info.goal_label == "couch"


def test_by_default_the_agent_settles_only_once_the_house_is_explored():
    roles = SettlingRoles(proposals=("hammock",))
    cfg = AgentConfig(discover_frequency=0.0, initial_scan=False)
    assert cfg.settle_after_steps == 0
    left = {"frontiers": [Fr(0, (1.0, 0.0), 1.0, ())]}
    agent, roles, _p, maps = make(
        roles=roles, config=cfg, frontiers=lambda vssm, pose: list(left["frontiers"])
    )
    agent.reset("I need to lie down")
    agent.act(obs())
    maps[0].objects["couch"] = (0, 0.9, (2.0, 0.0))
    assert all(agent.act(obs())[1].mode == "frontier" for _ in range(30))
    assert roles.settle_calls == []
    left["frontiers"] = []  # explored: nothing proposed was found
    modes = [agent.act(obs())[1] for _ in range(40)]  # the last frontier goal runs out first
    assert roles.settle_calls and modes[-1].goal_label == "couch"


class ScoredRoles(FakeRoles):
    def __init__(self, scored, **kw):
        super().__init__(**kw)
        self.scored = scored

    def propose(self, instruction):
        return Proposal(tuple(TargetObject(c, {}, "", s) for c, s in self.scored), "")


def test_rank_patience_waits_early_for_the_best_proposal_that_stays_put():
    cfg = AgentConfig(discover_frequency=0.0, initial_scan=False, rank_patience_steps=6)
    agent, roles, _p, maps = make(roles=ScoredRoles((("desk", 1.0), ("chair", 0.69))), config=cfg)
    agent.reset("somewhere to study")
    agent.act(obs())
    maps[0].objects["chair"] = (0, 0.9, (1.0, 0.0))  # the weaker one, seen at once
    early = [agent.act(obs())[1].mode for _ in range(5)]  # steps 1-5
    assert early == ["frontier"] * 5  # 0.69 < 0.8 x 1.0 (desk)
    _a, info = agent.act(obs())  # step 6: patience over, 0.69 >= 0.6 x 1.0
    assert info.mode == "object" and info.goal_label == "chair"
    # A carried thing first (a pencil may never be found): its place is the best that stays put.
    agent, roles, _p, maps = make(roles=ScoredRoles((("pencil", 1.0), ("desk", 0.8))), config=cfg)
    agent.reset("I need a pencil")
    agent.act(obs())
    maps[0].objects["desk"] = (0, 0.9, (1.0, 0.0))
    _a, info = agent.act(obs())
    assert info.mode == "object" and info.goal_label == "desk"


def test_the_endgame_settles_for_a_lower_ranked_object_the_steps_left_still_reach():
    cfg = AgentConfig(discover_frequency=0.0, initial_scan=False, endgame_margin_steps=5)
    scored = (("bed", 1.0), ("couch", 0.3))
    agent, roles, _p, maps = make(roles=ScoredRoles(scored), config=cfg, step_budget=40)
    agent.reset("I need to lie down")
    agent.act(obs())
    maps[0].objects["couch"] = (0, 0.9, (2.0, 0.0))  # 0.3 < 0.6 x 1.0: passed over
    # Steps to the couch: 1.4 x 2 m / 0.25 m + a half turn (6) = 17.2; + 5 of margin.
    modes = [agent.act(obs())[1] for _ in range(20)]  # steps 1-20
    first = next(i.step for i in modes if i.mode == "object")
    assert first == 40 - 22  # the first step with 22.2 steps or fewer left
    assert all(i.mode == "frontier" for i in modes if i.step < first)
    assert modes[-1].goal_label == "couch"
    assert agent.episode_record()["endgame_step"] == first == agent.endgame_step
    # No budget (a robot with no time out), or the endgame off: the search goes on.
    for budget, margin in ((None, 5), (40, 0)):
        cfg_b = dataclasses.replace(cfg, endgame_margin_steps=margin)
        agent, roles, _p, maps = make(roles=ScoredRoles(scored), config=cfg_b, step_budget=budget)
        agent.reset("I need to lie down")
        agent.act(obs())
        maps[0].objects["couch"] = (0, 0.9, (2.0, 0.0))
        assert all(agent.act(obs())[1].mode == "frontier" for _ in range(38))
        assert agent.episode_record()["endgame_step"] is None
    with pytest.raises(ValueError, match="step_budget"):
        make(step_budget=0)


def test_with_nothing_proposed_on_the_map_the_endgame_asks_what_on_the_map_serves():
    roles = SettlingRoles(proposals=("hammock",))
    cfg = AgentConfig(discover_frequency=0.0, initial_scan=False, endgame_margin_steps=5)
    agent, roles, _p, maps = make(roles=roles, config=cfg, step_budget=40)
    agent.reset("I need to lie down")
    agent.act(obs())
    maps[0].objects["couch"] = (0, 0.9, (2.0, 0.0))  # on the map, never proposed
    modes = [agent.act(obs())[1] for _ in range(30)]  # steps 1-30
    assert roles.settle_calls and all(i.step >= 40 - 15 for i in modes if i.mode == "object")
    assert modes[-1].mode == "object" and modes[-1].goal_label == "couch"


class RoomRoles(FakeRoles):
    """Proposes a sink that serves in the kitchen (TargetObject.rooms)."""

    def propose(self, instruction):
        return Proposal((TargetObject("sink", {}, "", 1.0, ("kitchen",)),), "")


class RoomMap(FakeMap):
    """A FakeMap whose instances have surroundings: center -> labels in sight."""

    around: dict = {}

    def labels_in_sight(self, cells, radius_m, threshold):
        return list(self.around.get(int(cells[0, 0]), []))


def test_an_instance_in_another_room_waits_while_frontiers_remain():
    cfg = AgentConfig(discover_frequency=0.0, initial_scan=False, room_patience_steps=6)
    agent, _roles, _p, maps = make(roles=RoomRoles(), config=cfg)
    agent.reset("the pans need scrubbing")
    agent.act(obs())
    m = maps[0]
    m.__class__ = RoomMap
    m.around = {1: ["toilet", "shower", "sink"], 2: ["refrigerator", "stove"]}
    bath = Inst("sink", 0.9, (1.0, 0.0), np.array([[1, 0]]))
    kitchen = Inst("sink", 0.9, (8.0, 0.0), np.array([[2, 0]]))
    shown = [bath]
    m.instances = lambda label, thr: list(shown) if label == "sink" else []
    # Room-telling objects join the prompt for such a proposal.
    assert {"stove", "dishwasher", "washing machine"} <= set(agent.prompt())
    assert [agent.act(obs())[1].mode for _ in range(3)] == ["frontier"] * 3  # steps 1-3
    shown.append(kitchen)  # farther, but in a kitchen
    _a, info = agent.act(obs())
    assert info.mode == "object" and agent.goal.xy == (8.0, 0.0)
    assert agent.chosen["rooms"] == ["kitchen"] and agent.chosen["room_fit"] == 1.0
    shown.remove(kitchen)
    while agent.step_count < 6:
        assert agent.act(obs())[1].mode == "frontier"
    _a, info = agent.act(obs())  # patience over: the bathroom sink after all
    assert info.mode == "object" and agent.goal.xy == (1.0, 0.0)
    assert agent.chosen["room_fit"] == 0.0
    # Without rooms (or with room_patience_steps = 0) the near sink is taken at once.
    off = dataclasses.replace(cfg, room_patience_steps=0)
    agent, _roles, _p, maps = make(roles=RoomRoles(), config=off)
    agent.reset("the pans need scrubbing")
    agent.act(obs())
    maps[0].__class__ = RoomMap
    maps[0].around = {1: ["toilet", "shower"]}
    maps[0].instances = lambda label, thr: [bath] if label == "sink" else []
    assert "stove" not in agent.prompt()
    _a, info = agent.act(obs())
    assert info.mode == "object" and "rooms" not in agent.chosen
