"""The ``openfmnav`` command line: ``scene | run | session | eval | compare | report | propose |
bench | catalog``.

Each command lives in ``openfmnav.commands.<name>_cli`` and provides ``register(subparsers)``, which
adds its parser and sets ``func(args) -> int`` as the parser default. Commands import their heavy
dependencies inside ``func`` so that ``openfmnav --help`` stays fast.

Exit status of every command: 0 done; 1 a model backend failed (server unreachable, refused,
timed out after its retries) or an output could not be written (disk full, file-size limit, a
directory in the way: one line naming the file, what was written before kept); 2 bad input
(instruction, config, episode file, output directory); 3 a missing extra or system library;
4 (``eval``) one or more episodes errored; 130 interrupted. Expected errors are one line on
stderr, never a traceback (``-v`` logs more); secrets in them are masked and control characters
escaped.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import os
import sys
from collections.abc import Sequence

from openfmnav import __version__
from openfmnav.redact import RedactingFilter, redact_text, terminal_safe

COMMANDS: tuple[str, ...] = (
    "scene",
    "run",
    "eval",
    "compare",
    "report",
    "propose",
    "bench",
    "catalog",
    "session",
)


class PlainHelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Help in plain text: the reStructuredText marks of the docstrings the descriptions come
    from (````code````, ``::``) are dropped; line breaks of the description are kept."""

    @staticmethod
    def plain(text: str) -> str:
        return text.replace("``", "").replace("::\n", ":\n")

    def _format_text(self, text: str) -> str:
        return super()._format_text(self.plain(text))

    def _expand_help(self, action: argparse.Action) -> str:
        return self.plain(super()._expand_help(action))


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="openfmnav",
        description="Open-set zero-shot object navigation with foundation models (OpenFMNav).",
        formatter_class=PlainHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"openfmnav {__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more log output")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"openfmnav.commands.{name}_cli")
        except ModuleNotFoundError as exc:
            if exc.name != f"openfmnav.commands.{name}_cli":
                raise
            continue
        module.register(sub)
    for p in sub.choices.values():
        p.formatter_class = PlainHelpFormatter
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    level = logging.WARNING - 10 * min(int(args.verbose), 2)
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    for handler in logging.getLogger().handlers:
        handler.addFilter(RedactingFilter())
    if not getattr(args, "func", None):
        parser.print_help()
        return 2

    # The CLI prefers MuJoCo's offscreen OpenGL backend even with a display (before any import);
    # headless, the simulator picks one itself when it is first made (envs/sim/mj.py).
    from openfmnav.commands.gl import use_offscreen_gl

    use_offscreen_gl()
    # Imported after parsing: the foundation package is not needed for --help.
    from openfmnav.foundation.errors import FoundationError

    def error(exc: BaseException, code: int) -> int:
        text = terminal_safe(redact_text(str(exc)))
        print(f"openfmnav {args.command}: error: {text}", file=sys.stderr)
        return code

    try:
        code = int(args.func(args) or 0)
        # A closed pipe or a full device shows here, not at interpreter exit.
        from openfmnav.commands.common import flush_out

        flush_out()
        return code
    except BrokenPipeError:
        # `openfmnav compare --json | head`: the reader has gone; stop quietly. Point stdout
        # at devnull so that the interpreter's own final flush does not raise again.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
        return 0
    except FoundationError as exc:
        # A model server that cannot be reached or refuses: what, where, and no traceback.
        return error(exc, 1)
    except (ValueError, FileNotFoundError, FileExistsError, PermissionError) as exc:
        # Bad input or an unusable output path: say what was wrong, no traceback.
        return error(exc, 2)
    except ImportError as exc:
        # A missing optional extra or system library: the message names what to install.
        return error(exc, 3)
    except OSError as exc:
        # A write that failed while working (disk full, file-size limit, a directory in the
        # way): one line naming the file; what was written before it is intact.
        from openfmnav.commands.common import as_write_error

        return error(as_write_error(exc), 1)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
