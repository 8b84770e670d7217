"""Episode files that contradict themselves are refused at load, naming the episode and field."""

from __future__ import annotations

import copy
import json

import pytest

from openfmnav.cli import main
from openfmnav.envs.sim.episodes import check_against_houses, load_episodes, split_path

pytestmark = pytest.mark.reliability


@pytest.fixture(scope="module")
def base_record():
    doc = json.loads(split_path("sim-val-v1").read_text())
    return doc, doc["episodes"][0]


def write(tmp_path, doc, record):
    d = copy.deepcopy(doc)
    d["episodes"] = [record]
    p = tmp_path / "eps.json"
    p.write_text(json.dumps(d))
    return p


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"scene_id": "house-99999"}, "scene_id 'house-99999' is not the house of house_seed"),
        ({"instruction": "", "object_category": None}, "instruction is empty"),
        ({"instruction": "  "}, None),  # a bare ObjectNav record: "Find a CATEGORY."
        ({"episode_id": None}, "episode_id must be a string, got None"),
        ({"episode_id": ""}, "episode_id: must be a non-empty string"),
    ],
)
def test_load_refuses_contradictions(tmp_path, base_record, change, message):
    doc, rec = base_record
    path = write(tmp_path, doc, {**rec, **change})
    if message is None:
        (ep,) = load_episodes(path)
        assert ep.instruction == f"Find a {rec['object_category']}."
        return
    with pytest.raises(ValueError, match=message):
        load_episodes(path)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            {"target_categories": ["bathtub"]},
            "target_categories \\['bathtub'\\] are not the targets",
        ),
        ({"targets": [987654]}, "targets \\[987654\\] are not objects of"),
        ({"start_position": [-40.0, -40.0, 0.0]}, "start_position \\(-40.00, -40.00\\) is outside"),
    ],
)
def test_house_checks_name_the_episode_and_field(tmp_path, base_record, change, message):
    doc, rec = base_record
    (ep,) = load_episodes(write(tmp_path, doc, {**rec, **change}))
    with pytest.raises(ValueError, match=message) as info:
        check_against_houses([ep])
    assert rec["episode_id"] in str(info.value)


def test_eval_refuses_a_contradictory_file_before_running(tmp_path, base_record, capsys):
    doc, rec = base_record
    path = write(tmp_path, doc, {**rec, "start_position": [-40.0, -40.0, 0.0]})
    out = tmp_path / "run"
    assert main(["eval", "--episodes", str(path), "--out", str(out), "--no-progress"]) == 2
    assert "is outside the house" in capsys.readouterr().err
    assert not out.exists()


def test_shipped_splits_are_consistent():
    for name in ("sim-val-v1", "sim-val-v2", "sim-val-v3"):
        check_against_houses(load_episodes(name))
