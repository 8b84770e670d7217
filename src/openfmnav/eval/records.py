"""The run directory of an evaluation: its identity, its append-only episode records.

Layout of ``DIR``::

    run.json         what was run (agent, ablations, config, episode source and a content hash
                     of every episode, seed); checked on --resume so a run is never continued
                     with another agent, config or edited episode file
    episodes.jsonl   one JSON object per finished episode, appended, flushed and fsync'ed
    errors.jsonl     records of errored episodes that a resume took out to run again (history)
    summary.json     aggregate metrics (rewritten at the end of each run)

A killed run loses only the episodes in flight: every finished episode is on disk before the
next result is waited for. A torn last line (the process died while writing it) is ignored on
reading and overwritten on resume.
"""

from __future__ import annotations

import json
import logging
import math
import os
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

from openfmnav.redact import redact

log = logging.getLogger(__name__)

RUN_FILE = "run.json"
RECORDS_FILE = "episodes.jsonl"
ERRORS_FILE = "errors.jsonl"
SUMMARY_FILE = "summary.json"

# Keys of run.json that must match for --resume (the rest is informational). A run.json written
# before episode hashes existed has no "episode_sha256"; it is then not compared.
IDENTITY_KEYS: tuple[str, ...] = (
    "agent",
    "ablations",
    "config",
    "episodes",
    "episode_sha256",
    "seed",
    "builder",
)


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


def finite(obj: Any) -> Any:
    """``obj`` with every non-finite float (NaN, inf) replaced by None, recursively.

    Records are standard JSON: a distance that is infinite (no path) or undefined is ``null``.
    """
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, Mapping):
        return {k: finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite(v) for v in obj]
    try:
        import numpy as np

        if isinstance(obj, np.floating):
            return finite(float(obj))
        if isinstance(obj, np.ndarray):
            return finite(obj.tolist())
    except ImportError:  # pragma: no cover
        pass
    return obj


def dumps(obj: Any) -> str:
    """Compact standard JSON of ``obj``: numpy values become numbers and lists, NaN/inf null,
    and anything that looks like a secret is redacted (:func:`openfmnav.redact.redact`)."""
    return json.dumps(
        redact(finite(obj)), default=_json_default, separators=(",", ":"), allow_nan=False
    )


def write_json(path: Path, obj: Any) -> None:
    """Write ``obj`` as indented standard JSON atomically (temp file, fsync, rename)."""
    tmp = path.with_suffix(path.suffix + ".tmp")
    with open(tmp, "w", encoding="utf-8") as fh:
        json.dump(
            redact(finite(obj)),
            fh,
            default=_json_default,
            indent=2,
            sort_keys=True,
            allow_nan=False,
        )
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

    @property
    def errors_file(self) -> Path:
        return self.path / ERRORS_FILE

    def open(
        self, identity: Mapping[str, Any], *, resume: bool, retry_errors: bool = True
    ) -> list[dict[str, Any]]:
        """Prepare the directory for writing; return the records already there.

        Parameters
        ----------
        identity : mapping
            What is being run (``run.json``); must be JSON-able.
        resume : bool
            Continue a run in a non-empty directory. Without it a non-empty directory is refused.
        retry_errors : bool
            With ``resume``: take the records of errored episodes out of ``episodes.jsonl`` (they
            are appended to ``errors.jsonl``, nothing is lost) so that those episodes run again.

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
                if key == "episode_sha256" and key not in old:
                    continue
                if old.get(key) != identity.get(key):
                    raise RunDirError(
                        f"cannot resume in {str(self.path)!r}: it holds another run "
                        f"({_difference(key, old, identity)})"
                    )
            done = read_records(self.records_file)
            self._drop_torn_tail()
            if retry_errors:
                done = self._take_out_errors(done)
        self.path.mkdir(parents=True, exist_ok=True)
        if not self.run_file.exists():
            write_json(self.run_file, identity)
        return done

    def _take_out_errors(self, records: list[dict[str, Any]]) -> list[dict[str, Any]]:
        """Move errored records to ``errors.jsonl`` and rewrite ``episodes.jsonl`` without them."""
        errored = [r for r in records if r.get("status") != "ok"]
        if not errored:
            return records
        kept = [r for r in records if r.get("status") == "ok"]
        with open(self.errors_file, "a", encoding="utf-8") as fh:
            for rec in errored:
                fh.write(dumps(rec) + "\n")
            fh.flush()
            os.fsync(fh.fileno())
        tmp = self.records_file.with_suffix(".jsonl.tmp")
        with open(tmp, "w", encoding="utf-8") as fh:
            for rec in kept:
                fh.write(dumps(rec) + "\n")
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, self.records_file)
        log.info("resume: %d errored episode(s) will run again", len(errored))
        return kept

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


def _flatten(value: Any, prefix: str = "") -> dict[str, Any]:
    """``{"sim": {"turn_deg": 30}}`` → ``{"sim.turn_deg": 30}`` (non-mappings are leaves)."""
    if not isinstance(value, Mapping):
        return {prefix: value}
    out: dict[str, Any] = {}
    for k, v in value.items():
        out.update(_flatten(v, f"{prefix}.{k}" if prefix else str(k)))
    return out


def _difference(key: str, old: Mapping[str, Any], new: Mapping[str, Any]) -> str:
    """What differs between two run identities at ``key``, in words a user can act on."""
    a, b = old.get(key), new.get(key)
    if key == "config" and isinstance(a, Mapping) and isinstance(b, Mapping):
        fa, fb = _flatten(a), _flatten(b)
        keys = sorted(k for k in fa.keys() | fb.keys() if fa.get(k) != fb.get(k))
        shown = ", ".join(f"{k} was {_short(fa.get(k))}, now {_short(fb.get(k))}" for k in keys[:3])
        more = f" and {len(keys) - 3} more" if len(keys) > 3 else ""
        return f"config differs at {shown}{more}"
    if key == "episode_sha256" and isinstance(a, Mapping) and isinstance(b, Mapping):
        changed = sorted(i for i in a.keys() & b.keys() if a[i] != b[i])
        added = sorted(b.keys() - a.keys())
        removed = sorted(a.keys() - b.keys())
        parts = []
        for what, ids in (("edited", changed), ("added", added), ("removed", removed)):
            if ids:
                parts.append(f"{what}: {', '.join(ids[:3])}{' ...' if len(ids) > 3 else ''}")
        return "the episode file's content changed (" + "; ".join(parts) + ")"
    return f"{key} was {_short(a)}, now {_short(b)}"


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
