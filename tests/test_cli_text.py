"""What the command line shows: plain-text help, quiet exit on a closed pipe."""

import os
import sys

from toy_world import toy_episodes

from openfmnav.cli import build_parser
from openfmnav.eval.runner import RunSpec, evaluate


def test_help_is_plain_text_without_rst_backticks():
    parser = build_parser()
    texts = [parser.format_help()]
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    for p in sub.choices.values():
        texts.append(p.format_help())
    assert len(texts) >= 6
    for t in texts:
        assert "``" not in t


def test_compare_json_into_a_closed_pipe_exits_quietly(tmp_path, monkeypatch, capsys):
    from openfmnav.cli import main

    evaluate(
        RunSpec(agent="toy", builder="toy_world:build"),
        toy_episodes(4),
        tmp_path / "a",
        episodes_source="toy",
        progress=False,
    )
    r, w = os.pipe()
    os.close(r)  # the reader (`head`) has gone: every write raises BrokenPipeError
    stdout = os.fdopen(w, "w")
    with capsys.disabled():
        monkeypatch.setattr(sys, "stdout", stdout)
        code = main(["compare", "--json", str(tmp_path / "a")])
        monkeypatch.undo()
    stdout.close()  # would raise again were the fd not pointed at devnull
    assert code == 0
