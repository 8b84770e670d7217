"""The goal-sequence episodes and the shipped split ``sim-seq`` (envs/sim/sequences.py)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from openfmnav.envs.sim import sequences as S
from openfmnav.envs.sim.episodes import check_against_houses
from openfmnav.envs.sim.house import generate_house
from openfmnav.envs.sim.make_split import VERSIONS as SIM_VAL_VERSIONS

EVAL_DATA = Path(S.__file__).parents[2] / "eval" / "data"


@pytest.fixture(scope="module")
def split() -> list[S.SequenceEpisode]:
    return S.load_sequences("sim-seq")


def _house_seeds(obj: object) -> set[int]:
    """Every ``house_seed`` in a JSON document, at any depth."""
    out: set[int] = set()
    if isinstance(obj, dict):
        for k, v in obj.items():
            if k == "house_seed" and isinstance(v, int):
                out.add(v)
            else:
                out |= _house_seeds(v)
    elif isinstance(obj, list):
        for v in obj:
            out |= _house_seeds(v)
    return out


def test_split_shape(split: list[S.SequenceEpisode]) -> None:
    assert len(split) == 40
    assert len({s.sequence_id for s in split}) == 40
    houses = {(s.house_seed, s.house_size) for s in split}
    assert len(houses) == 20 and {size for _, size in houses} == {"large"}
    for s in split:
        assert S.MIN_GOALS <= len(s.goals) <= S.MAX_GOALS, s.sequence_id
        kinds = {g.kind for g in s.goals}
        assert len(kinds) >= 3 and "objectnav" in kinds, (s.sequence_id, kinds)
        repeats = [g for g in s.goals if g.repeat_of is not None]
        assert repeats, f"{s.sequence_id} has no repeat"
        for i, g in enumerate(s.goals):
            if g.repeat_of is not None:
                assert g.repeat_of < i and s.goals[g.repeat_of].targets == g.targets
        assert any(g.seen_before_likely for g in s.goals), s.sequence_id
        assert s.info["geodesic_distance"] >= 1.0
    kinds_all = [g.kind for s in split for g in s.goals]
    assert {k: kinds_all.count(k) for k in set(kinds_all)}.keys() == {
        "objectnav",
        "demand",
        "attribute",
        "where",
    }


def test_split_targets_exist_and_flags_follow_their_definition(
    split: list[S.SequenceEpisode],
) -> None:
    # Every goal as an episode from the sequence start: targets in the house, categories right.
    check_against_houses(s.goal_episode(i, _start(s)) for s in split for i in range(len(s.goals)))
    for s in split[::5]:
        house = generate_house(s.house_seed, s.house_size)
        earlier: set[int] = set()
        for g in s.goals:
            rooms = {house.object(t).room_id for t in g.targets}
            assert g.seen_before_likely == (g.repeat_of is None and bool(rooms & earlier))
            earlier |= rooms


def _start(s: S.SequenceEpisode) -> tuple[float, float, float]:
    return (s.start_position[0], s.start_position[1], s.start_yaw_rad)


def test_split_seeds_are_its_own(split: list[S.SequenceEpisode]) -> None:
    seeds = {s.house_seed for s in split}
    assert not any(5000 <= x <= 9999 for x in seeds)
    others: set[int] = set(range(300, 310))  # the benches
    for v in SIM_VAL_VERSIONS.values():
        others |= set(v["seeds"])
    files = [*EVAL_DATA.rglob("*.json"), *(Path(S.__file__).parent / "data").glob("sim-val*.json")]
    assert len(files) >= 9
    for f in files:
        others |= _house_seeds(json.loads(f.read_text(encoding="utf-8")))
    assert {100, 200, 400, 800, 830, 900} <= others  # the scan found the other sets
    assert not seeds & others


def test_json_round_trip(split: list[S.SequenceEpisode], tmp_path: Path) -> None:
    again = [S.SequenceEpisode.from_dict(json.loads(json.dumps(s.to_dict()))) for s in split]
    assert again == split
    text = S.sequences_json(split, name="sim-seq", version=1)
    assert text == S.split_path("sim-seq").read_text(encoding="utf-8")
    p = tmp_path / "seq.json"
    p.write_text(text, encoding="utf-8")
    assert S.load_sequences(p) == split


def test_shipped_split_regenerates_byte_identical(tmp_path: Path) -> None:
    out = tmp_path / "sim-seq-v1.json"
    assert S.main(["--version", "1", "--out", str(out)]) == 0
    assert out.read_bytes() == S.split_path("sim-seq-v1").read_bytes()


def test_generator_is_deterministic_in_its_arguments() -> None:
    a = S.make_sequence_split([600], 1, 5)
    assert a == S.make_sequence_split([600], 1, 5)
    assert a != S.make_sequence_split([600], 1, 6)
    with pytest.raises(ValueError, match="per_house"):
        S.make_sequence_split([600], 0, 5)


def test_goal_episode_needs_a_start_after_the_first(split: list[S.SequenceEpisode]) -> None:
    s = split[0]
    first = s.goal_episode(0)
    assert first.start_position == s.start_position and first.instruction == s.goals[0].instruction
    assert first.episode_id == f"{s.sequence_id}-g00"
    with pytest.raises(ValueError, match="where the agent stopped"):
        s.goal_episode(1)
    ep = s.goal_episode(1, (1.5, 2.5, 0.25))
    assert ep.start_xy == (1.5, 2.5) and ep.start_yaw_rad == 0.25 and ep.info == {}
    with pytest.raises(ValueError, match="not 99"):
        s.goal_episode(99, (1.0, 1.0, 0.0))


def test_bad_records_name_the_sequence_and_the_field(
    split: list[S.SequenceEpisode], tmp_path: Path
) -> None:
    rec = split[0].to_dict()
    bad = dict(rec, goals=[])
    with pytest.raises(ValueError, match=r"sequence 'sim-seq-v1-000': no goals"):
        S.SequenceEpisode.from_dict(bad)
    bad = {k: v for k, v in rec.items() if k != "start_yaw_rad"}
    with pytest.raises(ValueError, match="missing field 'start_yaw_rad'"):
        S.SequenceEpisode.from_dict(bad)
    goals = [dict(g) for g in rec["goals"]]
    goals[1]["repeat_of"] = 3
    with pytest.raises(ValueError, match="goal 1: repeat_of 3 is not an earlier goal"):
        S.SequenceEpisode.from_dict(dict(rec, goals=goals))
    goals = [dict(g) for g in rec["goals"]]
    goals[0]["kind"] = "teleport"
    with pytest.raises(ValueError, match="unknown kind 'teleport'"):
        S.SequenceEpisode.from_dict(dict(rec, goals=goals))
    with pytest.raises(ValueError, match="unknown sequence split 'sim-nope'"):
        S.split_path("sim-nope")
    episodes_file = S.split_path("sim-seq").parent / "sim-val-v1.json"
    with pytest.raises(ValueError, match="not a sequence file"):
        S.load_sequences(episodes_file)
    with pytest.raises(FileNotFoundError):
        S.load_sequences(tmp_path / "missing.json")
