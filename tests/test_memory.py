"""Memory across goals in one house: new_task, the map file and ``run --map``.

The agent is the real one (VSSM, frontiers, FMM planner, verifier) with the simulator's
oracle detector and fixed proposer / reasoner answers, driven in the analytic box world: a
6 m x 4 m room with a bed and a chair.
"""

from __future__ import annotations

import hashlib
import json
import zipfile
from pathlib import Path

import numpy as np
import pytest

from openfmnav.agent import OpenFMNavAgent
from openfmnav.config import Config, with_overrides
from openfmnav.envs.boxworld import Box, BoxWorld, BoxWorldEnv
from openfmnav.factory import make_agent
from openfmnav.foundation.roles import Proposal, Scores
from openfmnav.mapping.persist import MAP_FORMAT, MAP_VERSION, MapFileError
from openfmnav.types import Action, CameraIntrinsics, Pose, TargetObject

HOUSE = "box-house"
STEPS = 60  # per goal; each goal below ends with STOP in about 20


class Roles:
    """The instruction is the object; every area scores 0.5; the detector is the oracle."""

    def __init__(self):
        from openfmnav.config import OraclePerceptConfig
        from openfmnav.foundation.backends.oracle import OraclePerceiver
        from openfmnav.foundation.usage import UsageBook

        # The oracle detector alone: the text roles are these fixed answers.
        self.perceiver = OraclePerceiver(OraclePerceptConfig(), UsageBook()["percept"])
        self.proposer = self.reasoner = self.discoverer = self
        self.verifier = None
        self.seeds = []

    def reset(self, seed=None):
        self.seeds.append(seed)

    def snapshot(self):
        return {}

    def propose(self, instruction):
        return Proposal((TargetObject(instruction),), f"a {instruction}")

    def score(self, goal, thought, descriptions):
        return Scores(tuple(0.5 for _ in descriptions))


START = Pose(1.0, 1.0, 0.0)


def room_env(world: BoxWorld, pose: Pose = START):
    """The box-world env of these tests (160x120 camera) at ``pose``, reset: (env, obs)."""
    env = BoxWorldEnv(world, pose, CameraIntrinsics(160, 120, 79.0))
    obs, _ = env.reset()
    return env, obs


def make_env():
    world = BoxWorld(
        0,
        6,
        0,
        4,
        boxes=[
            Box(4.6, 5.6, 0.4, 1.4, 0, 0.6, label="bed"),
            Box(1.0, 1.5, 3.0, 3.5, 0, 0.9, label="chair"),
        ],
    )
    return room_env(world)


def new_agent(cfg=None) -> OpenFMNavAgent:
    agent = make_agent("openfmnav", cfg or Config(), roles=Roles())
    assert isinstance(agent, OpenFMNavAgent)
    agent.config = type(agent.config)(discover_frequency=0.0)
    return agent


def drive(agent, env, obs, steps=STEPS):
    """Act until STOP or ``steps``; returns the last observation and the step infos."""
    infos = []
    for _ in range(steps):
        action, info = agent.act(obs)
        infos.append(info)
        obs, *_ = env.step(action)
        if action == Action.STOP:
            break
    return obs, infos


def first_goal(goal="bed"):
    env, obs = make_env()
    agent = new_agent()
    agent.reset(goal)
    obs, _ = drive(agent, env, obs)
    return agent, env, obs


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def rewrite_header(src: Path, dst: Path, change) -> None:
    """Copy a map file with ``change(header)`` applied to its JSON header."""
    with np.load(src, allow_pickle=False) as z:
        members = {k: z[k] for k in z.files}
    header = json.loads(members["header"].tobytes())
    change(header)
    members["header"] = np.frombuffer(json.dumps(header).encode(), np.uint8)
    with open(dst, "wb") as fh:
        np.savez_compressed(fh, **members)


# ---------------------------------------------------------------------------------- (a)
def test_saved_and_loaded_map_gives_the_same_next_goal_as_an_unbroken_session(tmp_path):
    # Unbroken session: bed, then chair.
    a, env_a, obs_a = first_goal("bed")
    a.new_task("chair")
    _, infos_a = drive(a, env_a, obs_a)
    # Broken session: bed, save, a new agent (another process) loads and goes on with chair.
    b, env_b, obs_b = first_goal("bed")
    pose, tilt = env_b.pose, env_b.tilt
    path = b.save_map(tmp_path / "house.npz", house_id=HOUSE)
    c = new_agent()
    c.load_map(path, house_id=HOUSE)
    c.new_task("chair")
    _, infos_c = drive(c, env_b, obs_b)

    assert [i.action for i in infos_c] == [i.action for i in infos_a]
    assert infos_a[-1].action == Action.STOP and infos_a[-1].goal_label == "chair"
    # Not only the actions: the whole record of the goal and the map at its end.
    assert c.episode_record() == a.episode_record()
    assert c.roles.seeds[-1] == a.roles.seeds[-1]  # default seeds count on across the file
    assert np.array_equal(c.vssm.explored, a.vssm.explored)
    assert c.vssm.labels == a.vssm.labels
    for label in a.vssm.labels:
        assert np.array_equal(c.vssm.channel(label), a.vssm.channel(label)), label

    # The map matters: without it, the same goal from the same place goes otherwise.
    env_d = BoxWorldEnv(env_b.world, pose, env_b.intrinsics)
    env_d.tilt = tilt
    d = new_agent()
    d.reset("chair")
    _, infos_d = drive(d, env_d, obs_b)
    assert [i.action for i in infos_d] != [i.action for i in infos_a]


# ---------------------------------------------------------------------------------- (c)
def test_new_task_keeps_the_map_and_evidence_and_clears_the_goal():
    agent, env, obs = first_goal("bed")
    vssm = agent.vssm
    explored = vssm.explored.copy()
    steps = agent.step_count
    cand = agent.verifier.candidates[0]
    assert cand.label == "bed" and cand.status == "confirmed"
    last_hit = cand.last_hit_step
    agent.new_task("chair")

    # Kept: the very map, its labels in the prompt, the evidence (steps rebased).
    assert agent.vssm is vssm and np.array_equal(vssm.explored, explored)
    assert "bed" in agent.prompt() and agent.proposal_labels() == ["chair"]
    assert agent.verifier.candidates[0] is cand and cand.status == "confirmed"
    assert cand.last_hit_step == last_hit - steps and cand.first_step < 0
    # Cleared: the goal and everything about the way to it.
    assert agent.step_count == 0 and agent.goal is None and agent.endgame_step is None
    assert agent.decisions == [] and agent.goal_changes == [] and agent.actions == []
    assert agent.trajectory == [] and agent._blocked_xy == [] and agent.verifier.events == []
    rec = agent.episode_record()
    assert (
        rec["instruction"] == "chair" and rec["steps"] == 0 and rec["verification"]["events"] == []
    )

    obs, _ = drive(agent, env, obs, steps=1)
    assert not (explored & ~agent.vssm.explored).any()  # still explored at goal 2

    # The bed again: known and confirmed, it is the goal at the first step.
    agent.new_task("bed")
    _, infos = drive(agent, env, obs, steps=1)
    assert infos[0].mode == "object" and infos[0].goal_label == "bed"
    fresh = new_agent()
    fresh.reset("bed")
    _, infos = drive(fresh, env, obs, steps=1)
    assert infos[0].mode != "object"  # seen once only: waits for a second view

    # reset still forgets everything.
    agent.reset("bed")
    assert agent.vssm is None and agent.verifier.candidates == [] and agent.prompt()[-1] != "bed"


def test_new_task_validates_and_reset_behaves_as_before():
    agent = new_agent()
    with pytest.raises(ValueError, match="non-empty string"):
        agent.new_task("  ")
    with pytest.raises(RuntimeError, match="no map to save"):
        agent.save_map("unused.npz", house_id=HOUSE)
    # Two plain episodes: the second is the first again (reset keeps nothing).
    runs = []
    for _ in range(2):
        env, obs = make_env()
        agent.reset("bed", seed=3)
        _, infos = drive(agent, env, obs)
        runs.append([i.action for i in infos])
    assert runs[0] == runs[1]


# ---------------------------------------------------------------------------------- (b)
def test_bad_map_files_are_refused_and_change_nothing(tmp_path):
    agent, _env, _obs = first_goal("bed")
    good = agent.save_map(tmp_path / "good.npz", house_id=HOUSE)
    with np.load(good) as z:
        header = json.loads(z["header"].tobytes())
    assert header["format"] == MAP_FORMAT and header["version"] == MAP_VERSION
    assert header["house_id"] == HOUSE and header["grid"]["rows"] == agent.vssm.grid.rows
    assert any(i["label"] == "bed" for i in header["instances"])

    truncated = tmp_path / "truncated.npz"
    truncated.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    future = tmp_path / "future.npz"
    rewrite_header(good, future, lambda h: h.update(version=MAP_VERSION + 1))
    corrupt = tmp_path / "corrupt.npz"
    with np.load(good) as z:
        members = {k: z[k] for k in z.files}
    members["header"] = np.frombuffer(b'{"format": "openfmnav.map", "vers', np.uint8)
    with open(corrupt, "wb") as fh:
        np.savez(fh, **members)
    bad_label = tmp_path / "bad_label.npz"
    rewrite_header(good, bad_label, lambda h: h.update(labels=h["labels"][:-1]))
    flipped = tmp_path / "flipped.npz"
    data = bytearray(good.read_bytes())
    with zipfile.ZipFile(good) as zf:
        info = zf.getinfo("explored.npy")
    data[info.header_offset + 30 + len(info.filename) + 40] ^= 0xFF  # inside the deflate data
    flipped.write_bytes(bytes(data))

    cases = [
        (good, "other-house", "is of house 'box-house', not of 'other-house'"),
        (truncated, HOUSE, "truncated or corrupt"),
        (future, HOUSE, f"format version {MAP_VERSION + 1}, newer"),
        (corrupt, HOUSE, "corrupt header"),
        (bad_label, HOUSE, "is corrupt"),
        (flipped, HOUSE, "truncated or corrupt"),
        (tmp_path / "missing.npz", HOUSE, "does not exist"),
    ]
    vssm, explored = agent.vssm, agent.vssm.explored.copy()
    cands = [c.record() for c in agent.verifier.candidates]
    sums = {p: digest(p) for p, _h, _m in cases if p.exists()}
    for path, house, message in cases:
        with pytest.raises(MapFileError, match=message) as err:
            agent.load_map(path, house_id=house)
        assert "\n" not in str(err.value) and str(path) in str(err.value)
        assert agent.vssm is vssm and np.array_equal(agent.vssm.explored, explored)
        assert [c.record() for c in agent.verifier.candidates] == cands
        assert agent.step_count > 0  # still the goal it was in
    assert {p: digest(p) for p in sums} == sums  # no file was rewritten

    # Another grid geometry (map.map_size_m) is refused before anything changes.
    small = new_agent(with_overrides(Config(), {"map.map_size_m": 24.0}))
    with pytest.raises(MapFileError, match="has a grid of 960x960 cells.*480x480"):
        small.load_map(good, house_id=HOUSE)
    assert small.vssm is None


def test_a_failed_write_leaves_the_old_file_and_no_temporary_file(tmp_path, monkeypatch):
    agent, _env, _obs = first_goal("bed")
    path = agent.save_map(tmp_path / "house.npz", house_id=HOUSE)
    before = digest(path)

    def boom(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(np, "savez_compressed", boom)
    with pytest.raises(OSError, match="disk full"):
        agent.save_map(path, house_id=HOUSE)
    assert digest(path) == before and sorted(p.name for p in tmp_path.iterdir()) == ["house.npz"]


# ---------------------------------------------------------------------------------- (d)
@pytest.mark.slow
def test_run_map_round_trip_through_the_cli(tmp_path, capsys):
    from openfmnav.cli import main

    tiny = ["--set", "sim.width_px=160", "--set", "sim.height_px=120", "--set", "sim.max_steps=30"]
    base = ["run", "bed", "--no-video", "--no-progress", *tiny]
    path = tmp_path / "maps" / "house.npz"

    assert main([*base, "--out", str(tmp_path / "r1"), "--map", str(path)]) == 0
    rec1 = json.loads((tmp_path / "r1" / "episode.json").read_text())
    with np.load(path) as z:
        head1 = json.loads(z["header"].tobytes())
        explored1 = z["explored"].copy()
    assert head1["house_id"] == rec1["episode"]["scene_id"] and explored1.any()

    assert main([*base, "--out", str(tmp_path / "r2"), "--map", str(path)]) == 0
    assert str(path) in capsys.readouterr().out
    with np.load(path) as z:
        explored2 = z["explored"].copy()
        head2 = json.loads(z["header"].tobytes())
    # The second episode began with the first one's map: nothing it knew is lost.
    assert not (explored1 & ~explored2).any()
    assert head2["session"]["goal_counter"] > head1["session"]["goal_counter"]

    # A map of another house is refused in one line, before the episode, and kept as it was.
    other = tmp_path / "other.npz"
    rewrite_header(path, other, lambda h: h.update(house_id="house-99999"))
    before = digest(other)
    code = main([*base, "--out", str(tmp_path / "r3"), "--map", str(other)])
    err = capsys.readouterr().err
    assert code == 2 and "is of house 'house-99999'" in err and "Traceback" not in err
    assert digest(other) == before and not (tmp_path / "r3" / "episode.json").exists()
