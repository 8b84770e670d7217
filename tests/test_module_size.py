"""No module of the package passes 600 lines, except data modules (tables).

The rule, checked mechanically so it cannot be bent by hand: a *data module* has a module
docstring that begins with ``Data:`` and defines no function or class anywhere (only imports and
assignments, e.g. ``envs/sim/catalog_data.py``). Every other module counts all its physical
lines, comments and docstrings included.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import openfmnav

MAX_LINES = 600
PACKAGE = Path(openfmnav.__file__).resolve().parent


def is_data_module(source: str) -> bool:
    """Whether ``source`` is a data module: a ``Data:`` docstring and no function or class."""
    tree = ast.parse(source)
    doc = ast.get_docstring(tree) or ""
    if not doc.startswith("Data:"):
        return False
    code = (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Lambda)
    return not any(isinstance(node, code) for node in ast.walk(tree))


def oversized_modules(root: Path, max_lines: int = MAX_LINES) -> list[str]:
    """``"relative/path.py: N lines"`` for each non-data module under ``root`` over the limit."""
    over = []
    for path in sorted(root.rglob("*.py")):
        source = path.read_text(encoding="utf-8")
        n_lines = len(source.splitlines())
        if n_lines > max_lines and not is_data_module(source):
            over.append(f"{path.relative_to(root).as_posix()}: {n_lines} lines")
    return over


def test_no_non_data_module_is_over_600_lines() -> None:
    over = oversized_modules(PACKAGE)
    assert not over, f"modules over {MAX_LINES} lines (split them): " + ", ".join(over)


def test_the_catalog_table_is_a_data_module() -> None:
    # The exemption exists for this table; if it stops qualifying, the rule above needs a look.
    source = (PACKAGE / "envs" / "sim" / "catalog_data.py").read_text(encoding="utf-8")
    assert is_data_module(source)


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ('"""Data: a table."""\nTABLE = {"a": 1}\n', True),
        ('"""Data: a table."""\nTABLE = sorted([3, 1], key=lambda v: -v)\n', False),
        ('"""Data: a table."""\ndef helper() -> int:\n    return 1\n', False),
        ('"""Data: a table."""\nclass Row:\n    pass\n', False),
        ('"""A table."""\nTABLE = {"a": 1}\n', False),
        ('TABLE = {"a": 1}\n', False),
    ],
)
def test_data_module_rule(source: str, expected: bool) -> None:
    assert is_data_module(source) is expected


def test_oversized_modules_names_each_long_code_module(tmp_path: Path) -> None:
    (tmp_path / "sub").mkdir()
    (tmp_path / "short.py").write_text("x = 1\n" * 600)
    (tmp_path / "sub" / "long.py").write_text("x = 1\n" * 601)
    (tmp_path / "table.py").write_text('"""Data: rows."""\n' + "x = 1\n" * 700)
    (tmp_path / "fake_table.py").write_text(
        '"""Data: rows."""\ndef f() -> None:\n    pass\n' + "x = 1\n" * 700
    )
    assert oversized_modules(tmp_path) == ["fake_table.py: 703 lines", "sub/long.py: 601 lines"]
