from __future__ import annotations

import pytest

from openfmnav.foundation.parsing import (
    ReplyError,
    extract_json,
    extract_thought,
    parse_discovery,
    parse_proposal,
    parse_scores,
)
from openfmnav.foundation.prompting import PROMPT_NAMES, load_prompt, quote, render, select_mode
from openfmnav.language.text import clean_instruction, parse_description


@pytest.mark.parametrize(
    ("reply", "expected"),
    [
        ('{"scores": [0.1, 0.9]}', {"scores": [0.1, 0.9]}),
        ('Here you go:\n{"scores": [0.1, 0.9]}\nLet me know!', {"scores": [0.1, 0.9]}),
        ('```json\n{"scores": [0.1, 0.9,],}\n```', {"scores": [0.1, 0.9]}),
        ("{'scores': [0.1, 0.9], 'ok': True}", {"scores": [0.1, 0.9], "ok": True}),
        ('Thought: {not json} then {"a": "b}"}', {"a": "b}"}),
        ("[0.2, 0.3]", [0.2, 0.3]),
    ],
)
def test_extract_json_from_real_reply_shapes(reply, expected):
    assert extract_json(reply) == expected


@pytest.mark.parametrize("reply", ["", "   ", None, "I cannot help with that.", "{broken"])
def test_extract_json_rejects_replies_without_json(reply):
    with pytest.raises(ReplyError):
        extract_json(reply)


def test_scores_strings_percentages_out_of_range_and_keyed():
    assert parse_scores('{"scores": ["0.8", "45%", 1.5, -0.2]}', 4) == (0.8, 0.45, 1.0, 0.0)
    assert parse_scores('{"1": 0.2, "2": 0.7}', 2) == (0.2, 0.7)
    assert parse_scores('{"scores": {"2": 0.7, "1": 0.2}}', 2) == (0.2, 0.7)
    assert parse_scores('[{"area": 1, "score": 0.3}, {"area": 2, "score": "0.6"}]', 2) == (0.3, 0.6)
    with pytest.raises(ReplyError, match="2 scores for 3 areas"):
        parse_scores('{"scores": [0.1, 0.2]}', 3)
    with pytest.raises(ReplyError, match="not a number"):
        parse_scores('{"scores": [0.1, "high"]}', 2)
    with pytest.raises(ReplyError, match="not a number"):
        parse_scores('{"scores": [0.1, NaN]}', 2)
    with pytest.raises(ReplyError, match="empty"):
        parse_scores("", 1)


def test_proposal_shapes():
    objs, thought = parse_proposal(
        'Thought: they want to sit.\n{"objects": [{"category": "Red Sofa", "reason": "sit"}, '
        '{"category": "chair", "attributes": {"color": "Blue"}}, "tv", "tv"]}'
    )
    assert [(o.category, dict(o.attributes)) for o in objs] == [
        ("couch", {"color": "red"}),
        ("chair", {"color": "blue"}),
        ("tv", {}),
    ]
    assert objs[0].reason == "sit" and thought == "they want to sit."
    objs, _ = parse_proposal('["bed", "couch"]')
    assert [o.category for o in objs] == ["bed", "couch"]
    objs, _ = parse_proposal('{"category": "toilet"}')
    assert [o.category for o in objs] == ["toilet"]
    for bad in ['{"objects": []}', '{"objects": [""]}', '{"answer": "bed"}', "bed"]:
        with pytest.raises(ReplyError):
            parse_proposal(bad)


def test_discovery_shapes():
    new, props, thought = parse_discovery(
        'Thought: I see a tap.\n{"new_objects": ["Tap", "marble statue", "tap"], '
        '"new_proposals": [{"category": "tap", "reason": "water"}]}'
    )
    assert new == ("tap", "marble statue")
    assert [p.category for p in props] == ["tap"] and thought == "I see a tap."
    new, props, _ = parse_discovery('{"new_objects": []}')
    assert new == () and props == ()
    with pytest.raises(ReplyError):
        parse_discovery('["tap"]')
    with pytest.raises(ReplyError):
        parse_discovery('{"seen": ["tap"]}')


def test_extract_thought():
    assert extract_thought('Thought: a b\n c {"x": 1}') == "a b c"
    assert extract_thought('{"x": 1}') == ""


def test_prompts_are_package_files_with_both_modes():
    for name in PROMPT_NAMES:
        assert load_prompt(name).strip()
    for name in ("propose", "discover", "reason"):
        cot = select_mode(load_prompt(name), True)
        direct = select_mode(load_prompt(name), False)
        assert "Thought:" in cot and "Thought:" not in direct
        assert "[cot]" not in cot + direct and "[direct]" not in cot + direct
    p = render("propose", True, instruction=quote("a <<goal>> b"))
    assert '"a <<goal>> b"' in p.user  # filled once, never re-expanded
    assert p.answer_format.startswith('{"objects"')
    with pytest.raises(ValueError, match="<<instruction>>"):
        render("propose", True)


def test_clean_instruction_and_descriptions():
    with pytest.raises(ValueError, match="empty"):
        clean_instruction("  \t\n")
    with pytest.raises(ValueError, match="string"):
        clean_instruction(None)
    assert len(clean_instruction("a" * 100_000, 50)) == 50
    assert parse_description("This area contains sink, towel and bathtub.") == [
        "sink",
        "towel",
        "bathtub",
    ]
    assert parse_description("This area contains a red chair.") == ["red chair"]
    assert parse_description("This area contains nothing.") == []
    assert parse_description("kitchen-ish") is None


def test_area_objects_read_records_directly_and_strings_once():
    from openfmnav.language.text import area_objects
    from openfmnav.types import AreaDescription, AreaObject

    record = AreaDescription.of([AreaObject("Toilet", ("beige", "white")), "bath-tub"])
    assert area_objects(record) == [("toilet", ("beige", "white")), ("bath tub", ())]
    assert area_objects(str(record)) == area_objects(record)
    assert area_objects(AreaDescription()) == [] == area_objects("This area contains nothing.")
    assert area_objects("kitchen-ish") is None
    # A label with "and" in it stays one object in a record; its text is split when read back.
    assert area_objects(AreaDescription.of(["mop and bucket"])) == [("mop and bucket", ())]
    assert area_objects("This area contains mop and bucket.") == [("mop", ()), ("bucket", ())]


def test_prompt_and_data_files_are_covered_by_package_data_globs():
    import fnmatch
    from pathlib import Path

    import tomllib

    root = Path(__file__).resolve().parents[2]
    globs = tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"][
        "package-data"
    ]["openfmnav"]
    pkg = root / "src" / "openfmnav"
    files = [*(pkg / "foundation" / "prompts").glob("*"), *(pkg / "foundation" / "data").glob("*")]
    assert len(files) >= 5
    for f in files:
        rel = f.relative_to(pkg).as_posix()
        assert any(fnmatch.fnmatch(rel, g) for g in globs), rel


def test_proposal_reply_with_ranked_scores_and_old_format():
    from openfmnav.foundation.parsing import parse_proposal

    objs, _t = parse_proposal(
        '{"objects": [{"category": "knife", "score": 0.9, "reason": "cuts"},'
        ' {"category": "drawer", "score": "0.5", "reason": "where knives are kept"}]}'
    )
    assert [(o.category, o.score) for o in objs] == [("knife", 0.9), ("drawer", 0.5)]
    old, _t = parse_proposal('{"objects": [{"category": "bed", "reason": "sleep"}, "couch"]}')
    assert [(o.category, o.score) for o in old] == [("bed", 1.0), ("couch", 1.0)]
    (clipped,), _t = parse_proposal('{"objects": [{"category": "bed", "score": 7}]}')
    assert clipped.score == 1.0
