"""Options and config loading shared by the commands that run an agent (``run``, ``eval``), and
the guarded writing of the commands' outputs (standard output that is a file the command
reads, a full device)."""

from __future__ import annotations

import argparse
import os
import stat
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import Any


def add_agent_arguments(p: argparse.ArgumentParser) -> None:
    """``--agent``, ``--ablate``, ``--config`` and ``--set KEY=VALUE``."""
    p.add_argument("--agent", default="openfmnav", help="openfmnav (default), fbe or random")
    p.add_argument(
        "--ablate",
        action="append",
        default=[],
        metavar="NAME",
        help="ablation of openfmnav: discovery, scoring, cot or verification (repeatable)",
    )
    p.add_argument("--config", help="YAML config file (default: offline defaults)")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a config value, e.g. sim.width_px=320 (repeatable)",
    )


def load_cli_config(path: str | None, sets: list[str]) -> Any:
    """Config from ``--config`` and ``--set key=value`` (values parsed as YAML scalars)."""
    import yaml

    from openfmnav.config import load_config, with_overrides
    from openfmnav.yaml_io import load_yaml

    cfg = load_config(path)
    overrides: dict[str, Any] = {}
    for item in sets:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"--set expects KEY=VALUE, got {item!r}")
        try:
            overrides[key.strip()] = load_yaml(value)
        except yaml.YAMLError as exc:
            raise ValueError(
                f"--set {item!r}: not a valid YAML value: {' '.join(str(exc).split())}"
            ) from exc
    return with_overrides(cfg, overrides) if overrides else cfg


def stdout_name() -> str:
    """``standard output`` and, where the system says, what it is (``/dev/full``, a file)."""
    try:
        target = os.readlink(f"/proc/self/fd/{sys.stdout.fileno()}")
    except (AttributeError, OSError, ValueError):
        return "standard output"
    return f"standard output ({target})"


def check_stdout_not_read(files: Iterable[Path], command: str) -> None:
    """Refuse to print when standard output is one of the files the command reads.

    ``openfmnav compare DIR --json >> DIR/episodes.jsonl`` would append a summary to the
    records; with ``>`` the shell has emptied the file before the command started.

    Raises
    ------
    RunDirError
        Naming the file.
    """
    from openfmnav.eval.records import RunDirError

    try:
        out = os.fstat(sys.stdout.fileno())
    except (AttributeError, OSError, ValueError):  # no real file descriptor (tests, IDEs)
        return
    if not stat.S_ISREG(out.st_mode):
        return
    for f in files:
        try:
            st = os.stat(f)
        except OSError:
            continue
        if (st.st_dev, st.st_ino) == (out.st_dev, out.st_ino):
            raise RunDirError(
                f"standard output is {str(f)!r}, which {command} reads; nothing was written "
                "(with '>' the shell has already emptied it)"
            )


def discard_stdout() -> bool:
    """Flush standard output; if that fails, point it at the null device (so that the
    interpreter's own flush at exit does not fail again with a traceback). Returns whether it
    failed."""
    try:
        sys.stdout.flush()
        return False
    except OSError:
        pass
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):
        return True
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, fd)
    os.close(devnull)
    return True


def print_out(text: str) -> None:
    """Print ``text`` (and a newline) to standard output and flush it.

    Raises
    ------
    OutputWriteError
        Naming standard output (``/dev/full``, a file on a full disk).
    """
    from openfmnav.eval.records import OutputWriteError

    try:
        sys.stdout.write(text + "\n")
        sys.stdout.flush()
    except BrokenPipeError:
        raise  # the reader has gone: the CLI stops quietly
    except OSError as exc:
        name = stdout_name()
        discard_stdout()
        raise OutputWriteError(name, exc) from exc


def flush_out() -> None:
    """Flush standard output; a failure is an :class:`OutputWriteError` naming it."""
    try:
        sys.stdout.flush()
    except BrokenPipeError:
        raise
    except OSError as exc:
        from openfmnav.eval.records import OutputWriteError

        name = stdout_name()
        discard_stdout()
        raise OutputWriteError(name, exc) from exc


def as_write_error(exc: OSError) -> OSError:
    """``exc`` as an :class:`OutputWriteError` (one line naming the file) where it is not one.

    An error with no file name is taken for standard output when that cannot be flushed
    either (a ``print`` into ``/dev/full``); otherwise it is returned as it is.
    """
    from openfmnav.eval.records import OutputWriteError

    if isinstance(exc, OutputWriteError):
        return exc
    if exc.filename is not None:
        return OutputWriteError(exc.filename, exc)
    name = stdout_name()
    if discard_stdout():
        return OutputWriteError(name, exc)
    return exc
