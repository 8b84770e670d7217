"""``openfmnav session``: goals in a row in one house, one agent keeping its map."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from openfmnav.cli import main
from openfmnav.envs.sim.sequences import load_sequences, sequences_json

TINY = ["--set", "sim.width_px=160", "--set", "sim.height_px=120", "--set", "sim.max_steps=40"]


def _read(path: Path) -> dict:
    return json.loads(path.read_text(encoding="utf-8"))


@pytest.mark.slow
def test_two_goals_continue_from_where_the_first_stopped(tmp_path: Path, capsys) -> None:
    out, map_file = tmp_path / "s", tmp_path / "house.npz"
    args = ["session", "--seed", "7", "find a bed", "find a toilet", "--no-progress", *TINY]
    assert main([*args, "--out", str(out), "--map", str(map_file)]) == 0
    printed = capsys.readouterr().out
    assert "goal  1:" in printed and "goal  2:" in printed and "session.json" in printed

    for d in ("goal_01", "goal_02"):
        assert (out / d / "map.png").stat().st_size > 0
    video = [p for p in (out / "session.mp4", out / "session.gif") if p.exists()]
    assert video and video[0].stat().st_size > 0
    first, second = _read(out / "goal_01" / "episode.json"), _read(out / "goal_02" / "episode.json")
    assert first["instruction"] == "find a bed" and second["instruction"] == "find a toilet"
    assert first["episode"]["scene_id"] == second["episode"]["scene_id"] == "house-00007"
    # The second goal starts where the first stopped (true pose, rounded as in the records).
    end = first["trajectory"][-1]
    assert second["episode"]["start_position"][:2] == pytest.approx(end[:2], abs=1e-3)
    assert second["episode"]["start_yaw_rad"] == pytest.approx(end[2], abs=1e-3)
    assert second["trajectory"][0] == end
    assert 1 <= first["steps"] <= 40 and 1 <= second["steps"] <= 40

    session = _read(out / "session.json")
    goals = session["goals"]
    assert [g["instruction"] for g in goals] == ["find a bed", "find a toilet"]
    assert [g["steps"] for g in goals] == [first["steps"], second["steps"]]
    assert [g["success"] for g in goals] == [
        bool(first["metrics"]["success"]),
        bool(second["metrics"]["success"]),
    ]
    assert goals[1]["start_position"] == second["episode"]["start_position"]
    assert session["summary"]["steps"] == first["steps"] + second["steps"]
    assert session["summary"]["spl"] == pytest.approx(
        (first["metrics"]["spl"] + second["metrics"]["spl"]) / 2
    )
    assert session["map_loaded"] is None
    # The map file holds both goals' exploration (the second began with the first's map).
    with np.load(map_file) as z:
        head = json.loads(z["header"].tobytes())
    assert head["house_id"] == "house-00007" and head["session"]["goal_counter"] == 2


def test_sequence_arg_names_a_sequence_of_the_split() -> None:
    from openfmnav.commands.session_cli import pick_sequence

    assert pick_sequence("sim-seq:1") == load_sequences("sim-seq")[1]


@pytest.mark.slow
def test_a_sequence_file_runs_all_its_goals_from_its_start(tmp_path: Path) -> None:
    # sim-seq:1 cut to its ObjectNav and attribute goals: the demand phrasings would make the
    # embedding proposer embed its whole vocabulary, minutes on a cold cache.
    seq = load_sequences("sim-seq")[1]
    kept = tuple(
        dataclasses.replace(g, repeat_of=None, seen_before_likely=False)
        for g in seq.goals
        if g.kind in ("objectnav", "attribute")
    )
    seq = dataclasses.replace(seq, sequence_id="cut-000", goals=kept[:3])
    assert len(seq.goals) == 3
    path = tmp_path / "cut.json"
    path.write_text(sequences_json([seq], name="cut", version=1), encoding="utf-8")
    out = tmp_path / "s"
    tiny = [*TINY[:-1], "sim.max_steps=6"]
    code = main(["session", "--sequence", f"{path}:0", "--no-video", "--no-progress", *tiny,
                 "--out", str(out)])  # fmt: skip
    assert code == 0
    session = _read(out / "session.json")
    assert session["sequence"] == seq.to_dict()
    assert len(session["goals"]) == 3 and not (out / "goal_04").exists()
    first = _read(out / "goal_01" / "episode.json")
    assert first["episode"]["start_position"] == list(seq.start_position)
    assert first["targets"] == list(seq.goals[0].targets)
    for i in (1, 2):  # each goal begins at the end of the one before
        prev = _read(out / f"goal_{i:02d}" / "episode.json")
        nxt = _read(out / f"goal_{i + 1:02d}" / "episode.json")
        assert nxt["trajectory"][0] == prev["trajectory"][-1]
        assert nxt["instruction"] == seq.goals[i].instruction
    assert not (out / "session.mp4").exists()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ([], "give either instructions or --sequence"),
        (["bed", "--sequence", "sim-seq:0"], "give either instructions or --sequence"),
        (["--sequence", "sim-seq"], "--sequence expects SPLIT:N"),
        (["--sequence", "sim-seq:400"], "sim-seq has sequences 0-39"),
        (["--sequence", "sim-nope:1"], "sim-nope"),
        (["bed", "--agent", "fbe"], "session needs the openfmnav agent"),
        (["bed", "--size", "huge"], "huge"),
    ],
)
def test_bad_input_is_one_line_before_any_work(
    tmp_path: Path, capsys, args: list[str], message: str
) -> None:
    out = tmp_path / "s"
    assert main(["session", *args, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_an_unrelated_nonempty_out_dir_is_refused(tmp_path: Path, capsys) -> None:
    (tmp_path / "notes.txt").write_text("mine", encoding="utf-8")
    assert main(["session", "bed", "--out", str(tmp_path)]) == 2
    assert "holds no earlier session (notes.txt)" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]


def test_a_session_json_that_is_not_an_openfmnav_session_is_not_overwritten(
    tmp_path: Path, capsys
) -> None:
    foreign = tmp_path / "session.json"
    foreign.write_text('{"user": "somebody else\'s file"}', encoding="utf-8")
    assert main(["session", "bed", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "holds session.json, which is not an openfmnav session record" in err
    assert foreign.read_text(encoding="utf-8") == '{"user": "somebody else\'s file"}'
