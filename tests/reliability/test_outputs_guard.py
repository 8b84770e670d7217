"""Outputs never overwrite inputs: ``report``, ``compare`` and ``run`` refuse an output path that
is one of a run's records or a file they read, and ``run`` reuses a directory only for its own
earlier record (issue: data loss)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from toy_world import toy_episodes

from openfmnav.cli import main
from openfmnav.eval.records import EPISODE_FORMAT, EPISODE_FORMAT_KEY, is_episode_record
from openfmnav.eval.runner import RunSpec, evaluate

pytestmark = pytest.mark.reliability


@pytest.fixture
def run_dir(tmp_path: Path) -> Path:
    out = tmp_path / "run"
    evaluate(
        RunSpec(agent="toy", builder="toy_world:build"),
        toy_episodes(3),
        out,
        episodes_source="toy3",
        progress=False,
    )
    return out


def snapshot(d: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(d.iterdir()) if p.is_file()}


@pytest.mark.parametrize("name", ["episodes.jsonl", "run.json", "summary.json", "errors.jsonl"])
def test_report_refuses_to_write_over_a_record_of_the_run(run_dir, name, capsys):
    before = snapshot(run_dir)
    assert main(["report", str(run_dir), "--out", str(run_dir / name)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and name in err and "one of its records" in err
    assert snapshot(run_dir) == before
    assert main(["compare", str(run_dir)]) == 0  # the run is still readable


def test_report_refuses_a_link_to_the_records_and_a_record_of_another_run(
    run_dir, tmp_path, capsys
):
    link = tmp_path / "report.html"
    link.symlink_to(run_dir / "episodes.jsonl")
    before = snapshot(run_dir)
    assert main(["report", str(run_dir), "--out", str(link)]) == 2
    assert "episodes.jsonl" in capsys.readouterr().err
    other = tmp_path / "other"
    evaluate(
        RunSpec(agent="toy", builder="toy_world:build"),
        toy_episodes(1),
        other,
        episodes_source="toy1",
        progress=False,
    )
    other_before = snapshot(other)
    # Not an input of this report, but still a run's records.
    assert main(["report", str(run_dir), "--out", str(other / "episodes.jsonl")]) == 2
    assert "one of its records" in capsys.readouterr().err
    assert snapshot(run_dir) == before and snapshot(other) == other_before


def test_report_replaces_only_an_earlier_report(run_dir, tmp_path, capsys):
    notes = tmp_path / "notes.html"
    notes.write_text("<html>my notes</html>")
    assert main(["report", str(run_dir), "--out", str(notes)]) == 2
    assert "not an openfmnav report" in capsys.readouterr().err
    assert notes.read_text() == "<html>my notes</html>"
    out = tmp_path / "r.html"
    assert main(["report", str(run_dir), "--out", str(out)]) == 0
    out.write_text(out.read_text().replace("</body>", "<p>stale</p></body>"))
    assert main(["report", str(run_dir), "--out", str(out)]) == 0  # its own report: replaced
    assert "stale" not in out.read_text() and "<title>openfmnav report</title>" in out.read_text()
    assert not list(tmp_path.glob(".*.tmp"))


def test_compare_refuses_a_stdout_that_appends_to_the_records(run_dir):
    before = (run_dir / "episodes.jsonl").read_bytes()
    with open(run_dir / "episodes.jsonl", "ab") as fh:
        proc = subprocess.run(
            [sys.executable, "-m", "openfmnav.cli", "compare", str(run_dir), "--json"],
            stdout=fh,
            stderr=subprocess.PIPE,
            text=True,
            timeout=120,
        )
    assert proc.returncode == 2, proc.stderr
    assert "standard output is" in proc.stderr and "episodes.jsonl" in proc.stderr
    assert "Traceback" not in proc.stderr
    assert (run_dir / "episodes.jsonl").read_bytes() == before


def habitat_episode_file(path: Path) -> str:
    text = json.dumps(
        {
            "episodes": [
                {
                    "episode_id": "0",
                    "scene_id": "mp3d/x/x.glb",
                    "start_position": [0, 0, 0],
                    "start_rotation": [0, 0, 0, 1],
                    "info": {"geodesic_distance": 3.2},
                    "goals": [],
                    "object_category": "bed",
                }
            ]
        }
    )
    path.write_text(text)
    return text


@pytest.fixture
def no_simulation(monkeypatch):
    import openfmnav.factory as factory

    def no_env(*a, **k):
        raise AssertionError("the episode must not start")

    monkeypatch.setattr(factory, "make_env", no_env)


def test_run_does_not_overwrite_a_habitat_episode_json(tmp_path, capsys, no_simulation):
    out = tmp_path / "data"
    out.mkdir()
    text = habitat_episode_file(out / "episode.json")
    assert main(["run", "find a bed", "--out", str(out), "--no-video"]) == 2
    err = capsys.readouterr().err
    assert "not an openfmnav run record" in err and "episode.json" in err
    assert (out / "episode.json").read_text() == text
    assert sorted(p.name for p in out.iterdir()) == ["episode.json"]


@pytest.mark.parametrize("content", ["", "not json", "[1, 2]", '{"episode_id": "x"}'])
def test_run_does_not_overwrite_an_episode_json_that_is_not_a_record(
    tmp_path, capsys, no_simulation, content
):
    out = tmp_path / "d"
    out.mkdir()
    (out / "episode.json").write_text(content)
    assert main(["run", "find a bed", "--out", str(out), "--no-video"]) == 2
    assert "not an openfmnav run record" in capsys.readouterr().err
    assert (out / "episode.json").read_text() == content


def test_run_refuses_to_write_over_its_episode_file(tmp_path, capsys, no_simulation):
    out = tmp_path / "d"
    out.mkdir()
    text = habitat_episode_file(out / "episode.json")
    args = ["run", "--episode", "0", "--episodes", str(out / "episode.json"), "--out", str(out)]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "which this command reads" in err and "episode.json" in err
    assert (out / "episode.json").read_text() == text


@pytest.mark.parametrize("video", ["../elsewhere.mp4", "episode.json", "map.png", "clip.avi"])
def test_run_video_must_be_a_plain_video_name(tmp_path, capsys, no_simulation, video):
    assert main(["run", "find a bed", "--out", str(tmp_path / "o"), "--video", video]) == 2
    assert "--video" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_run_reuses_a_directory_holding_its_own_record(tmp_path):
    from openfmnav.commands.run_cli import prepare_out_dir

    legacy = {
        "episode_id": "sim-val-0001",
        "instruction": "find a bed",
        "status": "ok",
        "metrics": {"success": 1.0},
        "steps": 40,
        "failure": "success",
        "trajectory": [[0.0, 0.0, 0.0]],
        "agent": {"proposals": []},
        "config": {"sim": {}},
        "episode_choice": "sim-val episode sim-val-0001",
    }
    for name, record in (("marked", {EPISODE_FORMAT_KEY: EPISODE_FORMAT}), ("legacy", legacy)):
        out = tmp_path / name
        out.mkdir()
        (out / "episode.json").write_text(json.dumps(record))
        (out / "map.png").write_bytes(b"png")
        assert prepare_out_dir(out) == out
    assert is_episode_record(legacy)
    assert not is_episode_record({k: v for k, v in legacy.items() if k != "trajectory"})
    assert not is_episode_record({EPISODE_FORMAT_KEY: "habitat.episode/1"})


def test_run_record_carries_the_format_marker_and_its_directory_is_reused(tmp_path, capsys):
    out = tmp_path / "r"
    args = ["run", "find a bed", "--out", str(out), "--no-video", "--no-progress"]
    args += ["--set", "sim.max_steps=3"]
    assert main(args) == 0
    record = json.loads((out / "episode.json").read_text())
    assert record[EPISODE_FORMAT_KEY] == EPISODE_FORMAT and is_episode_record(record)
    assert main(args) == 0  # its own earlier run: reused
    capsys.readouterr()
