"""A YAML file that writes a key or a section twice is refused, naming the key and both lines."""

from __future__ import annotations

import textwrap

import pytest
import yaml

from openfmnav.cli import main
from openfmnav.config import Config, ConfigError, dump_config, load_config
from openfmnav.yaml_io import DuplicateKeyError, load_yaml

pytestmark = pytest.mark.reliability


def _write(tmp_path, text: str):
    path = tmp_path / "cfg.yaml"
    path.write_text(textwrap.dedent(text).lstrip("\n"), encoding="utf-8")
    return path


def test_a_key_written_twice_in_a_section_is_refused_with_both_lines(tmp_path):
    path = _write(
        tmp_path,
        """
        sim:
          width_px: 320
          height_px: 240
          width_px: 400
        """,
    )
    with pytest.raises(ConfigError) as info:
        load_config(path)
    msg = str(info.value)
    assert msg.startswith(f"{path}: ")
    assert "line 4: duplicate key 'sim.width_px' (first at line 2)" in msg
    assert "\n" not in msg


def test_a_section_written_twice_is_refused(tmp_path):
    path = _write(
        tmp_path,
        """
        sim:
          width_px: 320
        agent:
          seed: 3
        sim:
          height_px: 240
        """,
    )
    with pytest.raises(ConfigError, match=r"line 5: duplicate section 'sim' \(first at line 1\)"):
        load_config(path)


def test_the_error_carries_the_key_and_lines():
    with pytest.raises(DuplicateKeyError) as info:
        load_yaml("a:\n  b: 1\n  c:\n    d: 1\n    d: 2\n")
    err = info.value
    assert (err.key, err.line, err.first_line, err.section) == ("a.c.d", 5, 4, False)
    assert isinstance(err, yaml.YAMLError)  # callers that catch YAML errors catch this too


@pytest.mark.parametrize(
    ("text", "key"),
    [
        ("{a: 1, a: 2}", "a"),  # flow mapping, one line
        ("items:\n  - x: 1\n    x: 2\n", "items[0].x"),  # a mapping inside a list
        ("1: a\ntrue: b\n", "True"),  # equal as Python keys: the dict would keep one
        ("a: 1\n'a': 2\n", "a"),  # quoting does not make a key different
    ],
)
def test_duplicates_are_found_wherever_they_are(text, key):
    with pytest.raises(DuplicateKeyError) as info:
        load_yaml(text)
    assert info.value.key == key


def test_valid_yaml_loads_as_safe_load_does(tmp_path):
    text = dump_config(Config())
    assert load_yaml(text) == yaml.safe_load(text)
    assert load_config(_write(tmp_path, text)) == Config()
    # A merge key whose mapping then overrides a merged key is YAML's intended use.
    merged = "base: &b {x: 1, y: 2}\nother:\n  <<: *b\n  x: 3\n"
    assert (
        load_yaml(merged)
        == yaml.safe_load(merged)
        == {
            "base": {"x": 1, "y": 2},
            "other": {"x": 3, "y": 2},
        }
    )
    recursive = "a: &a [1, *a]\n"  # an alias of an enclosing node: checked once, no loop
    out = load_yaml(recursive)
    assert out["a"][0] == 1 and out["a"][1] is out["a"]
    assert load_yaml("") is None and load_yaml("# only a comment\n") is None


def test_cli_refuses_the_config_in_one_line_with_status_2(tmp_path, capsys):
    path = _write(tmp_path, "sim:\n  width_px: 64\nsim:\n  height_px: 48\n")
    assert main(["run", "find a bed", "--config", str(path), "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "Traceback" not in err
    assert "duplicate section 'sim' (first at line 1)" in err
    assert not (tmp_path / "r").exists()


def test_a_set_value_with_a_duplicate_key_is_refused_in_one_line(tmp_path, capsys):
    """``--set`` values are YAML too: a mapping that names a key twice is refused, exit 2."""
    out = tmp_path / "r"
    args = ["run", "find a bed", "--set", "foundation.propose={backend: embedding, backend: none}"]
    assert main([*args, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "duplicate key 'backend'" in err
    assert not out.exists()


def test_a_malformed_set_value_is_one_line(tmp_path, capsys):
    assert (
        main(["run", "find a bed", "--set", "sim.width_px=[1", "--out", str(tmp_path / "r")]) == 2
    )
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "--set 'sim.width_px=[1': not a valid YAML value" in err
