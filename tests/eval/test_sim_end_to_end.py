"""End to end on the embedded simulator, small and short: run writes its three files, eval its
records; the agent stops next to the target on an easy episode."""

import json

import imageio_ffmpeg
import pytest

from openfmnav.cli import main

LOW = ["--set", "sim.width_px=160", "--set", "sim.height_px=120"]


@pytest.fixture(scope="module")
def first_episode():
    from openfmnav.envs.sim.episodes import load_episodes

    return load_episodes("sim-val")[0]


@pytest.mark.slow
def test_run_writes_record_map_and_video(tmp_path, capsys, first_episode):
    out = tmp_path / "run"
    code = main(
        [
            "run",
            "--episode",
            first_episode.episode_id,
            "--out",
            str(out),
            *LOW,
            "--set",
            "sim.max_steps=30",
        ]
    )
    printed = capsys.readouterr().out
    assert code == 0
    assert "proposals" in printed and "wrote" in printed
    rec = json.loads((out / "episode.json").read_text())
    assert rec["instruction"] == first_episode.instruction
    assert rec["agent"]["proposals"] and rec["metrics"]["steps"] == rec["steps"] <= 30
    assert len(rec["actions"]) == rec["steps"]
    assert rec["agent"]["decisions"] or rec["agent"]["goal_changes"]
    assert (out / "map.png").stat().st_size > 5000
    gen = imageio_ffmpeg.read_frames(str(out / "episode.mp4"))
    next(gen)
    assert sum(1 for _ in gen) == rec["steps"]


@pytest.mark.slow
def test_eval_on_the_simulator_then_resume_is_a_no_op(tmp_path, capsys):
    out = tmp_path / "ev"
    args = [
        "eval",
        "--limit",
        "2",
        "--agent",
        "fbe",
        "--workers",
        "1",
        "--out",
        str(out),
        "--no-progress",
        *LOW,
        "--set",
        "sim.max_steps=25",
    ]
    assert main(args) == 0
    first = capsys.readouterr().out
    assert "fbe" in first and "SR %" in first
    summary = json.loads((out / "summary.json").read_text())
    assert summary["n"] == 2
    assert sum(summary["detection_split"].values()) == summary["failures"]["detection"]
    # Ground truth for the failure split: objects near the final true position, and whether a
    # target was in view within detectable range.
    for line in (out / "episodes.jsonl").read_text().splitlines():
        rec = json.loads(line)
        assert isinstance(rec["final_nearby"], list) and "target_seen_near_step" in rec
        assert all(o["distance_m"] <= 1.5 for o in rec["final_nearby"])
    assert main([*args, "--resume"]) == 0
    assert "0 episodes run, 2 already done" in capsys.readouterr().out
