"""The ``openfmnav`` command line: ``scene | run | eval | compare | propose | bench | catalog``.

Each command lives in ``openfmnav.commands.<name>`` and provides ``register(subparsers)``, which
adds its parser and sets ``func(args) -> int`` as the parser default. Commands import their heavy
dependencies inside ``func`` so that ``openfmnav --help`` stays fast.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import sys
from collections.abc import Sequence

from openfmnav import __version__

COMMANDS: tuple[str, ...] = (
    "scene",
    "run",
    "eval",
    "compare",
    "propose",
    "bench",
    "catalog",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="openfmnav",
        description="Open-set zero-shot object navigation with foundation models (OpenFMNav).",
    )
    parser.add_argument("--version", action="version", version=f"openfmnav {__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more log output")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"openfmnav.commands.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"openfmnav.commands.{name}":
                raise
            continue
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    level = logging.WARNING - 10 * min(int(args.verbose), 2)
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except (ValueError, FileNotFoundError, FileExistsError) as exc:
        # Bad input: say what was wrong, no traceback.
        print(f"openfmnav {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except ImportError as exc:
        # A missing optional extra or system library: the message names what to install.
        print(f"openfmnav {args.command}: error: {exc}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
