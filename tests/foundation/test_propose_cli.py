from __future__ import annotations

import json
import sys

import pytest

from openfmnav.cli import main


def test_single_instruction_text_and_json(encoder, capsys):
    assert main(["propose", "I need to wash my hands"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("I need to wash my hands\n  objects: ") and "sink" in out
    assert main(["propose", "find the red chair", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["instruction"] == "find the red chair"
    assert rec["objects"] == [
        {
            "category": "chair",
            "attributes": {"color": "red"},
            "reason": "named in the instruction",
            "score": 1.0,
        }
    ]
    assert set(rec) == {"instruction", "objects", "thought", "confidence"}


def test_file_gives_one_json_object_per_line(encoder, tmp_path, capsys):
    f = tmp_path / "ins.txt"
    f.write_text("I'm exhausted, I need to lie down\n\n  \nI want to watch a movie\n")
    assert main(["propose", "--file", str(f), "--json", "--no-cot"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    recs = [json.loads(line) for line in lines]
    assert [r["instruction"] for r in recs] == [
        "I'm exhausted, I need to lie down",
        "I want to watch a movie",
    ]
    assert {"bed", "couch"} <= {o["category"] for o in recs[0]["objects"]}
    # Ranked proposals (top_k = 5): the tv first, then weaker candidates with lower scores.
    assert recs[1]["objects"][0]["category"] == "tv"
    assert all(o["score"] < 1.0 for o in recs[1]["objects"][1:])
    assert all(r["thought"] == "" for r in recs)


def test_bad_input_is_a_clear_error(tmp_path, capsys):
    assert main(["propose", "   "]) == 2
    assert "empty" in capsys.readouterr().err
    assert main(["propose"]) == 2
    assert "either an instruction or --file" in capsys.readouterr().err
    assert main(["propose", "--file", str(tmp_path / "missing.txt")]) == 2
    assert "no such instructions file" in capsys.readouterr().err


def test_openai_backend_through_the_cli(fake_server, capsys, monkeypatch):
    pytest.importorskip("openai", reason='needs the openai extra: pip install -e ".[openai]"')
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    fake_server.script = [("reply", 'Thought: toilets are in bathrooms.\n{"objects": ["toilet"]}')]
    args = ["propose", "I need to pee", "--backend", "openai", "--model", "m", "--json"]
    assert main([*args, "--base-url", fake_server.base_url]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert [o["category"] for o in rec["objects"]] == ["toilet"]
    assert rec["thought"] == "toilets are in bathrooms."
    fake_server.script = [("status", 400)]
    assert main([*args, "--base-url", fake_server.base_url]) == 1
    assert "HTTP 400" in capsys.readouterr().err


@pytest.mark.parametrize("flag", ["--backend", "--model"])
def test_help_lists_options(flag, capsys):
    with pytest.raises(SystemExit):
        main(["propose", "--help"])
    assert flag in capsys.readouterr().out


def test_missing_openai_extra_names_the_install(capsys, monkeypatch):
    # As on a machine with only the README's install line: importing openai fails.
    monkeypatch.setitem(sys.modules, "openai", None)
    args = ["propose", "I need to pee", "--backend", "openai", "--model", "m"]
    assert main([*args, "--base-url", "http://127.0.0.1:9/v1"]) == 3
    err = capsys.readouterr().err
    assert 'pip install "openfmnav[openai]"' in err
    assert "Traceback" not in err


def test_json_carries_scores_confidence_and_warns_when_low(encoder, capsys):
    assert main(["propose", "the lamp next to the sofa", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["confidence"] == 1.0 and rec["objects"][0]["score"] == 1.0
    assert rec["context"] == [{"target": "lamp", "relation": "next to", "anchor": "couch"}]
    assert main(["propose", "Je cherche une chaise", "--json"]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["confidence"] < 0.5
    assert "low confidence" in captured.err
