"""The run directory of an evaluation: its identity, its append-only episode records.

Layout of ``DIR``::

    run.json         what was run (agent, ablations, config, episode source, seed); checked on
                     --resume so a run is never continued with another agent or config
    episodes.jsonl   one JSON object per finished episode, appended, flushed and fsync'ed
    summary.json     aggregate metrics (rewritten at the end of each run)

A killed run loses only the episodes in flight: every finished episode is on disk before the
next result is waited for. A torn last line (the process died while writing it) is ignored on
reading and overwritten on resume.
"""

from __future__ import annotations

import json
import logging
import os
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

log = logging.getLogger(__name__)

RUN_FILE = "run.json"
RECORDS_FILE = "episodes.jsonl"
SUMMARY_FILE = "summary.json"

# Keys of run.json that must match for --resume (the rest is informational).
IDENTITY_KEYS: tuple[str, ...] = ("agent", "ablations", "config", "episodes", "seed", "builder")


class RunDirError(ValueError):
    """An output directory that cannot be used as asked (exists, other run, unreadable)."""


def _json_default(value: Any) -> Any:
    try:
        import numpy as np

        if isinstance(value, np.generic):
            return value.item()
        if isinstance(value, np.ndarray):
            return value.tolist()
    except ImportError:  # pragma: no cover
        pass
    if isinstance(value, (set, frozenset, tuple)):
        return list(value)
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"not JSON-serialisable: {type(value).__name__}")


def dumps(obj: Any) -> str:
    """Compact JSON of ``obj`` (numpy scalars and arrays become numbers and lists)."""
    return json.dumps(obj, default=_json_default, separators=(",", ":"), allow_nan=True)


def write_json(path: Path, obj: Any) -> None:
    """Write ``obj`` as indented JSON atomically (temp file, fsync, rename)."""
    tmp = path.with_suffix(path.suffix + ".tmp")
    with open(tmp, "w", encoding="utf-8") as fh:
        json.dump(obj, fh, default=_json_default, indent=2, sort_keys=True)
        fh.write("\n")
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def read_records(path: Path) -> list[dict[str, Any]]:
    """All complete records of an ``episodes.jsonl`` (a torn last line is skipped).

    Raises
    ------
    RunDirError
        If a line other than the last does not parse (the file was edited or corrupted).
    """
    if not path.exists():
        return []
    lines = path.read_text(encoding="utf-8").splitlines()
    out: list[dict[str, Any]] = []
    for i, line in enumerate(lines):
        if not line.strip():
            continue
        try:
            rec = json.loads(line)
        except json.JSONDecodeError as exc:
            if i == len(lines) - 1:
                log.warning("%s: ignoring a torn last line (%d chars)", path, len(line))
                continue
            raise RunDirError(f"{path}: line {i + 1} is not JSON: {exc.msg}") from exc
        if not isinstance(rec, dict) or "episode_id" not in rec:
            raise RunDirError(f"{path}: line {i + 1} is not an episode record")
        out.append(rec)
    return out


class RunDir:
    """An evaluation output directory (see the module docstring).

    Parameters
    ----------
    path : path-like
        The directory (created by :meth:`open`).
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self._fh: Any = None

    @property
    def run_file(self) -> Path:
        return self.path / RUN_FILE

    @property
    def records_file(self) -> Path:
        return self.path / RECORDS_FILE

    @property
    def summary_file(self) -> Path:
        return self.path / SUMMARY_FILE

    def open(self, identity: Mapping[str, Any], *, resume: bool) -> list[dict[str, Any]]:
        """Prepare the directory for writing; return the records already there.

        Parameters
        ----------
        identity : mapping
            What is being run (``run.json``); must be JSON-able.
        resume : bool
            Continue a run in a non-empty directory. Without it a non-empty directory is refused.

        Raises
        ------
        RunDirError
            The directory is not empty and ``resume`` is false; or ``resume`` is true and the
            directory holds another run (different agent, ablations, config, episodes or seed),
            naming the first key that differs.
        """
        identity = json.loads(dumps(dict(identity)))
        if self.path.exists() and not self.path.is_dir():
            raise RunDirError(f"output path {str(self.path)!r} exists and is not a directory")
        entries = sorted(p.name for p in self.path.iterdir()) if self.path.exists() else []
        done: list[dict[str, Any]] = []
        if entries and not resume:
            raise RunDirError(
                f"output directory {str(self.path)!r} is not empty ({', '.join(entries[:3])}"
                f"{', ...' if len(entries) > 3 else ''}); use --resume to continue that run "
                "or choose another directory"
            )
        if entries and resume:
            if not self.run_file.exists():
                raise RunDirError(
                    f"cannot resume in {str(self.path)!r}: no {RUN_FILE} (not an eval run dir)"
                )
            try:
                old = json.loads(self.run_file.read_text(encoding="utf-8"))
            except json.JSONDecodeError as exc:
                raise RunDirError(f"{self.run_file}: not JSON: {exc.msg}") from exc
            for key in IDENTITY_KEYS:
                if old.get(key) != identity.get(key):
                    raise RunDirError(
                        f"cannot resume in {str(self.path)!r}: it holds another run "
                        f"({key} was {_short(old.get(key))}, now {_short(identity.get(key))})"
                    )
            done = read_records(self.records_file)
            self._drop_torn_tail()
        self.path.mkdir(parents=True, exist_ok=True)
        if not self.run_file.exists():
            write_json(self.run_file, identity)
        return done

    def _drop_torn_tail(self) -> None:
        """Truncate a partial last line so new records start on a fresh line."""
        f = self.records_file
        if not f.exists():
            return
        data = f.read_bytes()
        if data and not data.endswith(b"\n"):
            cut = data.rfind(b"\n") + 1
            with open(f, "r+b") as fh:
                fh.truncate(cut)

    def append(self, record: Mapping[str, Any]) -> None:
        """Append one record durably (write, flush, fsync)."""
        if self._fh is None:
            self._fh = open(self.records_file, "a", encoding="utf-8")  # noqa: SIM115
        self._fh.write(dumps(dict(record)) + "\n")
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def records(self) -> list[dict[str, Any]]:
        return read_records(self.records_file)

    def close(self) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None

    def __enter__(self) -> RunDir:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _short(value: Any) -> str:
    text = dumps(value)
    return text if len(text) <= 80 else text[:77] + "..."


def iter_run_dirs(paths: list[str]) -> Iterator[Path]:
    """The given run directories, checked to exist."""
    for p in paths:
        path = Path(p)
        if not path.is_dir():
            raise FileNotFoundError(f"no such run directory: {p!r}")
        yield path
