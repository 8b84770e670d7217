"""Evaluation of goal sequences (issue #28) on a toy corridor: resume, summary names, the
``memory`` ablation, seen-before, compare and report.

The corridor runs along x. Marker ``k`` stands at ``MARKERS[k]``; it is in view (and within
3 m, at depth 1 m) while the agent is less than 1 m from it. The agent reads ``"walk N"``
(forward N steps of 0.25 m, then STOP) or ``"back N"`` (turn round first). Goals start where
the goal before ended, so every outcome below is known in advance.
"""

from __future__ import annotations

import json
import math
import sys
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pytest

from openfmnav.eval.records import read_records
from openfmnav.eval.runner import RunSpec, compare_table, evaluate, load_summary
from openfmnav.eval.sequence_run import NOT_RUN, PARTIAL, near_instances
from openfmnav.types import (
    Action,
    CameraIntrinsics,
    ObjectLabel,
    Observation,
    Pose,
    SemanticFrame,
    StepInfo,
)

STEP_M = 0.25
MARKERS = {1: 1.0, 2: 1.5, 3: 5.0}
BUILDER = f"{__name__}:build"


@dataclass(frozen=True)
class Goal:
    instruction: str
    targets: tuple[int, ...]
    kind: str = "objectnav"
    object_category: str | None = "marker"
    target_categories: tuple[str, ...] = ("marker",)
    repeat_of: int | None = None
    seen_before_likely: bool = False


@dataclass(frozen=True)
class GoalEpisode:
    episode_id: str
    instruction: str
    targets: tuple[int, ...]
    start_x_m: float
    start_yaw_rad: float
    kind: str = "objectnav"
    object_category: str | None = "marker"
    target_categories: tuple[str, ...] = ("marker",)
    scene_id: str = "corridor"
    info: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Seq:
    sequence_id: str
    goals: tuple[Goal, ...]
    start_position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    start_yaw_rad: float = 0.0
    info: dict[str, float] = field(default_factory=dict)

    def goal_episode(self, index: int, start: tuple[float, float, float] | None = None) -> Any:
        if start is None:
            assert index == 0, "a later goal needs the pose where the one before ended"
            start = (self.start_position[0], self.start_position[1], self.start_yaw_rad)
        g = self.goals[index]
        return GoalEpisode(
            f"{self.sequence_id}-g{index:02d}", g.instruction, g.targets, start[0], start[2]
        )


class CorridorEnv:
    def __init__(self, max_steps: int = 40) -> None:
        self.max_steps = max_steps
        self.ep: GoalEpisode | None = None
        self.x = self.yaw = self.path_m = 0.0
        self.t = 0

    @property
    def pose(self) -> Pose:
        return Pose(self.x, 0.0, self.yaw)

    def _obs(self) -> Observation:
        ids = np.full((6, 8), -1, np.int32)
        for k, mx in MARKERS.items():
            if abs(mx - self.x) < 1.0:
                ids[:, k] = k
        return Observation(
            rgb=np.zeros((6, 8, 3), np.uint8),
            depth_m=np.ones((6, 8), np.float32),
            pose=self.pose,
            tilt_rad=0.0,
            intrinsics=CameraIntrinsics(8, 6, 79.0),
            semantic=SemanticFrame(ids, {k: ObjectLabel("marker") for k in MARKERS}),
        )

    def _distance(self) -> float:
        assert self.ep is not None
        return min(abs(MARKERS[t] - self.x) for t in self.ep.targets)

    def reset(self, *, seed: Any = None, options: Any = None) -> tuple[Observation, dict]:
        self.ep = options["episode"]
        self.x, self.yaw = self.ep.start_x_m, self.ep.start_yaw_rad
        self.t, self.path_m = 0, 0.0
        self.d0 = self._distance()
        return self._obs(), {"distance_to_goal_m": self.d0}

    def step(self, action: Any) -> tuple[Observation, float, bool, bool, dict]:
        action = Action.parse(action)
        self.t += 1
        if action == Action.MOVE_FORWARD:
            self.x += STEP_M * math.cos(self.yaw)
            self.path_m += STEP_M
        elif action == Action.TURN_LEFT:
            self.yaw = math.pi - self.yaw
        d = self._distance()
        info: dict[str, Any] = {"collision": False, "distance_to_goal_m": d}
        done = action == Action.STOP
        cut = not done and self.t >= self.max_steps
        if done or cut:
            ok = float(done and d < 0.1)
            info["metrics"] = {
                "success": ok,
                "success_1m": float(done and d < 1.0),
                "spl": ok * self.d0 / max(self.d0, self.path_m) if self.d0 > 0 else ok,
                "soft_spl": 0.0,
                "distance_to_goal_m": d,
                "path_length_m": self.path_m,
                "shortest_m": self.d0,
            }
        return self._obs(), 0.0, done, cut, info

    def close(self) -> None:
        pass


class CorridorAgent:
    """Walks as told; notes whether each goal began with ``reset`` or ``new_task``."""

    def __init__(self) -> None:
        self.plan: list[Action] = []
        self.started_by: list[str] = []
        self.t = 0
        self.instruction = ""

    def _begin(self, instruction: str, how: str) -> None:
        self.instruction, self.t = instruction, 0
        self.started_by.append(how)
        verb, n = instruction.split()
        turn = [Action.TURN_LEFT] if verb == "back" else []
        self.plan = turn + [Action.MOVE_FORWARD] * int(n) + [Action.STOP]

    def reset(self, instruction: str, *, target_categories: Any = None, seed: Any = None) -> None:
        self.started_by.clear()  # a reset forgets the session
        self._begin(instruction, "reset")

    def new_task(self, instruction: str, *, seed: Any = None) -> None:
        self._begin(instruction, "new_task")

    def act(self, observation: Observation) -> tuple[Action, StepInfo]:
        if self.instruction.startswith("walk 13") and self.t == 2:
            raise RuntimeError("corridor agent crashed on purpose")
        action = self.plan[min(self.t, len(self.plan) - 1)]
        self.t += 1
        return action, StepInfo(step=self.t - 1, action=action, mode="walk")

    def episode_record(self) -> dict[str, Any]:
        return {"agent": "corridor", "started_by": list(self.started_by)}


def build(spec: Any) -> tuple[CorridorEnv, CorridorAgent]:
    return CorridorEnv(), CorridorAgent()


def hand_made() -> Seq:
    """Goal 0 walks to marker 1 (x=1), passing near marker 2 (x=1.5); goal 1 to marker 3
    (x=5, first seen during goal 1); goal 2 turns round and walks back to marker 2 (seen
    during goal 0); goal 3 on to marker 1 again (a repeat)."""
    return Seq(
        "seq-a",
        (
            Goal("walk 4", (1,)),
            Goal("walk 16", (3,)),
            Goal("back 14", (2,)),
            Goal("walk 2", (1,), repeat_of=0),
        ),
    )


def spec(*ablations: str) -> RunSpec:
    return RunSpec(agent="corridor", builder=BUILDER, ablations=tuple(ablations), seed=1)


def strip_timing(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if k != "timing"}


def three_sequences() -> list[Seq]:
    b = Seq("seq-b", (Goal("walk 4", (1,)), Goal("walk 3", (3,))))  # goal 2 stops short
    c = Seq("seq-c", (Goal("walk 20", (3,)), Goal("back 14", (2,)), Goal("walk 2", (1,))))
    return [hand_made(), b, c]


def test_seen_before_start_pose_spl_and_memory_on_a_hand_made_sequence(tmp_path):
    res = evaluate(spec(), [hand_made()], tmp_path / "a", episodes_source="hand", progress=False)
    recs = read_records(tmp_path / "a" / "episodes.jsonl")
    assert [r["episode_id"] for r in recs] == [f"seq-a-g{i:02d}" for i in range(4)]
    assert [r["goal_index"] for r in recs] == [0, 1, 2, 3]
    assert all(r["metrics"]["success"] for r in recs)
    # Marker 2 was passed during goal 0, marker 3 first came into view during goal 1.
    assert [r["seen_before"] for r in recs] == [False, False, True, True]
    assert recs[0]["instances_seen_near"] == [1, 2]
    # Each goal starts where the one before stopped: SPL's shortest path is from there.
    assert [r["trajectory"][0][0] for r in recs] == [0.0, 1.0, 5.0, 1.5]
    assert [r["shortest_path_m"] for r in recs] == [1.0, 4.0, 3.5, 0.5]
    assert [r["memory"] for r in recs] == [False, True, True, True]
    assert recs[3]["agent"]["started_by"] == ["reset", "new_task", "new_task", "new_task"]
    assert recs[3]["repeat_of"] == 0 and recs[3]["n_goals"] == 4
    seq = res.summary["sequence"]
    assert seq["n_sequences"] == 1 and seq["goals_with_memory"] == 3
    assert seq["seen_before"]["n"] == 2 and seq["never_seen"]["n"] == 2
    # "back" goals turn round first (no distance): path / shortest is exactly 1 everywhere.
    assert seq["seen_before"]["path_ratio"]["mean"] == pytest.approx(1.0)


def test_memory_ablation_resets_at_every_goal_still_from_where_the_last_stopped(tmp_path):
    evaluate(spec("memory"), [hand_made()], tmp_path / "b", episodes_source="h", progress=False)
    recs = read_records(tmp_path / "b" / "episodes.jsonl")
    assert [r["memory"] for r in recs] == [False] * 4
    assert [r["agent"]["started_by"] for r in recs] == [["reset"]] * 4
    assert [r["trajectory"][0][0] for r in recs] == [0.0, 1.0, 5.0, 1.5]
    # Seen-before is simulator truth, the same whether or not the agent keeps its map.
    assert [r["seen_before"] for r in recs] == [False, False, True, True]


def test_memory_ablation_is_refused_for_runs_of_episodes(tmp_path, capsys):
    from toy_world import toy_episodes

    from openfmnav.cli import main
    from openfmnav.factory import check_agent

    with pytest.raises(ValueError, match="memory.*sequences"):
        evaluate(spec("memory"), toy_episodes(2), tmp_path / "e", episodes_source="t")
    assert not (tmp_path / "e").exists()
    with pytest.raises(ValueError, match="single episodes or of goal sequences"):
        evaluate(spec(), [hand_made(), *toy_episodes(1)], tmp_path / "m", episodes_source="t")
    with pytest.raises(ValueError, match="memory.*sequences"):
        check_agent("openfmnav", ["memory"])
    check_agent("openfmnav", ["memory"], sequences=True)
    with pytest.raises(ValueError, match="openfmnav agent only"):
        check_agent("fbe", ["memory"], sequences=True)
    assert main(["run", "bed", "--ablate", "memory", "--out", str(tmp_path / "r")]) == 2
    assert "--ablate memory" in capsys.readouterr().err


def test_summary_names_and_figures(tmp_path):
    s = evaluate(
        spec(), three_sequences(), tmp_path / "s", episodes_source="3", progress=False
    ).summary
    seq = s["sequence"]
    # 9 goals; seq-b goal 1 stops 3.25 m short (x=1.75, marker 3 at 5): 8 of 9 succeed.
    assert s["n"] == 9 and seq["n_goals"] == 9 and seq["n_sequences"] == 3
    assert seq["goals"]["success"]["mean"] == pytest.approx(8 / 9, abs=1e-4)
    lo, hi = seq["goals"]["success"]["ci95"]
    assert lo < 8 / 9 < hi <= 1.0
    assert seq["goals"]["spl"]["mean"] == pytest.approx(8 / 9, abs=1e-4)
    assert seq["later_goals"]["n"] == 6
    assert seq["later_goals"]["spl"]["mean"] == pytest.approx(5 / 6, abs=1e-4)
    assert seq["seen_before"]["path_ratio"]["mean"] == pytest.approx(1.0)
    # Path / shortest counts successful goals only (seq-b's second goal gave up short).
    assert seq["never_seen"]["n"] == 5 and seq["never_seen"]["n_path_ratio"] == 4
    assert seq["by_position"]["1"]["n"] == 3 and seq["by_position"]["3"]["n"] == 2
    assert seq["by_position"]["2"]["success"]["mean"] == pytest.approx(2 / 3, abs=1e-4)
    assert seq["sequences_all_success"] == pytest.approx(2 / 3, abs=1e-4)
    assert seq["failures"]["success"] == 8 and sum(seq["failures"].values()) == 9
    on_disk = json.loads((tmp_path / "s" / "summary.json").read_text())
    for path in (
        "sequence.goals.success.mean",
        "sequence.goals.spl.mean",
        "sequence.later_goals.spl.mean",
        "sequence.seen_before.path_ratio.mean",
    ):
        node: Any = on_disk
        for key in path.split("."):
            node = node[key]
        assert isinstance(node, float), path


def test_resume_reruns_a_part_recorded_sequence_whole(tmp_path):
    out = tmp_path / "r"
    full = evaluate(spec(), three_sequences(), out, episodes_source="3", progress=False).summary
    f = out / "episodes.jsonl"
    lines = f.read_text().splitlines(keepends=True)
    assert len(lines) == 9
    # Killed while writing seq-c's goals: two of its three records and half the third.
    f.write_text("".join(lines[:8]) + lines[8][:20])
    res = evaluate(spec(), three_sequences(), out, episodes_source="3", progress=False, resume=True)
    assert (res.ran, res.skipped) == (1, 2)
    recs = read_records(f)
    assert len(recs) == 9 and [r["episode_id"] for r in recs[-3:]] == [
        "seq-c-g00",
        "seq-c-g01",
        "seq-c-g02",
    ]
    moved = read_records(out / "errors.jsonl")
    assert [r["episode_id"] for r in moved] == ["seq-c-g00", "seq-c-g01"]
    assert all(r["taken_out"] == PARTIAL for r in moved)
    assert strip_timing(res.summary) == strip_timing(full)
    # A complete run resumed: nothing to do.
    again = evaluate(
        spec(), three_sequences(), out, episodes_source="3", progress=False, resume=True
    )
    assert (again.ran, again.skipped) == (0, 3)


def test_errored_goal_records_the_rest_as_not_run_and_resume_reruns_the_sequence(tmp_path):
    out = tmp_path / "x"
    bad = Seq("seq-x", (Goal("walk 4", (1,)), Goal("walk 13", (3,)), Goal("walk 2", (2,))))
    res = evaluate(spec(), [bad], out, episodes_source="x", progress=False)
    recs = read_records(out / "episodes.jsonl")
    assert [r["status"] for r in recs] == ["ok", "error", "error"]
    assert "crashed on purpose" in recs[1]["error"] and recs[2]["error"] == NOT_RUN
    assert recs[2]["seen_before"] is None and res.summary["n_errors"] == 2
    # Without retrying errors the sequence is complete: skipped.
    kept = evaluate(
        spec(), [bad], out, episodes_source="x", progress=False, resume=True, retry_errors=False
    )
    assert (kept.ran, kept.skipped) == (0, 1)
    # Retrying: the errored goals go to errors.jsonl and so does the good first goal; the
    # whole sequence runs again.
    again = evaluate(spec(), [bad], out, episodes_source="x", progress=False, resume=True)
    assert (again.ran, again.skipped) == (1, 0)
    moved = read_records(out / "errors.jsonl")
    assert sorted(r["episode_id"] for r in moved) == ["seq-x-g00", "seq-x-g01", "seq-x-g02"]
    assert [r["goal_index"] for r in read_records(out / "episodes.jsonl")] == [0, 1, 2]


def test_compare_and_report_of_a_memory_run_and_its_ablation(tmp_path, capsys):
    from openfmnav.cli import main

    a, b = tmp_path / "mem", tmp_path / "nomem"
    evaluate(spec(), three_sequences(), a, episodes_source="3", progress=False)
    evaluate(spec("memory"), three_sequences(), b, episodes_source="3", progress=False)
    table = compare_table([a, b])
    assert "Goal sequences" in table and "Per position in the sequence" in table
    rows = [ln for ln in table.splitlines() if ln.startswith("corridor")]
    assert any(ln.startswith("corridor w/o memory (nomem)") for ln in rows)
    assert "88.9 [" in table  # goal SR of both runs
    assert load_summary(a)["sequence"]["goals_with_memory"] == 6
    assert load_summary(b)["sequence"]["goals_with_memory"] == 0
    assert main(["compare", str(a), str(b)]) == 0
    assert "goals 2+ SPL" in capsys.readouterr().out
    assert main(["report", str(a), str(b), "--out", str(tmp_path / "r.html")]) == 0
    page = (tmp_path / "r.html").read_text()
    assert 'id="sequences"' in page and 'id="by-position"' in page
    assert "sequence seq-b in corridor: 1 of 2 goals succeeded" in page
    assert "goal 3 of 4; target seen before; map kept" in page
    assert "goal 3 of 4; target seen before; empty map" in page
    # Goals of a sequence appear in their order.
    assert page.index("seq-a-g00") < page.index("seq-a-g01") < page.index("seq-a-g03")


def test_near_instances_needs_share_of_frame_and_range():
    ids = np.full((10, 10), -1, np.int32)
    ids[0, 0] = 4  # 1 % of the frame: above VISIBLE_SHARE
    ids[5:, :] = 7
    depth = np.ones((10, 10), np.float32)
    depth[5:, :] = 4.0  # instance 7 fills half the frame but stands 4 m away
    obs = Observation(
        rgb=np.zeros((10, 10, 3), np.uint8),
        depth_m=depth,
        pose=Pose(0.0, 0.0, 0.0),
        tilt_rad=0.0,
        intrinsics=CameraIntrinsics(10, 10, 79.0),
        semantic=SemanticFrame(ids, {}),
    )
    assert near_instances(obs, [4, 7, 9]) == {4}
    assert near_instances(obs, [7], range_m=5.0) == {7}
    assert near_instances(obs, []) == set()


def test_eval_cli_loads_a_sequence_file_and_limit_counts_sequences(tmp_path):
    from openfmnav.commands.eval_cli import load_episode_list
    from openfmnav.envs.sim.sequences import load_sequences, sequences_json

    two = load_sequences("sim-seq")[:2]
    path = tmp_path / "two.json"
    path.write_text(sequences_json(two, name="mine", version=1))
    got = load_episode_list(str(path), 1)
    assert [s.sequence_id for s in got] == [two[0].sequence_id]
    assert len(load_episode_list("sim-seq", 2)) == 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(pytest.main([__file__, "-q"]))
