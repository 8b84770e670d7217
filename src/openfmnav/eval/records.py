"""The run directory of an evaluation: its identity, its append-only episode records.

Layout of ``DIR``::

    run.json         what was run (agent, ablations, config, episode source and a content hash
                     of every episode, seed); checked on --resume so a run is never continued
                     with another agent, config or edited episode file
    episodes.jsonl   one JSON object per finished episode, appended, flushed and fsync'ed
                     (per goal of a goal sequence, a sequence's goals in one write:
                     openfmnav.eval.sequence_run)
    errors.jsonl     records of errored episodes that a resume took out to run again (history)
    summary.json     aggregate metrics (rewritten at the end of each run)

A killed run loses only the episodes in flight: every finished episode is on disk before the
next result is waited for. A torn last line (the process died while writing it) is ignored on
reading and overwritten on resume. A write that fails (disk full, file-size limit) is undone to
the last complete record and raised as :class:`OutputWriteError`, which names the file.

Everything written here goes through :func:`openfmnav.redact.redact`. :func:`read_json` names
the file it could not read. :func:`check_output_path` keeps the outputs of ``report``,
``compare`` and ``run`` off these files and off any file a command reads.
"""

from __future__ import annotations

import contextlib
import errno
import json
import logging
import math
import os
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import Any

from openfmnav.redact import redact, watch_config

log = logging.getLogger(__name__)

RUN_FILE = "run.json"
RECORDS_FILE = "episodes.jsonl"
ERRORS_FILE = "errors.jsonl"
SUMMARY_FILE = "summary.json"
#: The record ``openfmnav run`` writes (one episode; see ``docs/episode.md``).
EPISODE_FILE = "episode.json"
#: Files of a run directory that are its records: no output of any command may replace them.
RECORD_FILES: tuple[str, ...] = (RUN_FILE, RECORDS_FILE, ERRORS_FILE, SUMMARY_FILE, EPISODE_FILE)
#: ``record_format`` of an ``episode.json``: what ``run --out`` checks before reusing a directory.
EPISODE_FORMAT_KEY = "record_format"
EPISODE_FORMAT = "openfmnav.run-episode/1"
# Fields every openfmnav episode.json had before the marker existed (a Habitat episode file
# has episode_id and scene_id, never metrics, trajectory, failure, agent and config together).
_LEGACY_EPISODE_FIELDS = frozenset(
    {"episode_id", "status", "metrics", "steps", "failure", "trajectory", "agent", "config"}
)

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


class OutputWriteError(OSError):
    """Writing an output failed (disk full, file too large, a directory, no permission).

    ``str()`` is one line: ``cannot write PATH: No space left on device (ENOSPC)`` and, where
    given, what survived (``hint``). ``errno`` and ``filename`` are those of the cause.
    """

    def __init__(self, path: str | os.PathLike[str], exc: OSError, hint: str = "") -> None:
        reason = exc.strerror or str(exc) or type(exc).__name__
        super().__init__(exc.errno, reason, str(path))
        self.path = str(path)
        self.reason = reason
        self.hint = hint

    def __str__(self) -> str:
        code = errno.errorcode.get(self.errno) if self.errno else None
        text = f"cannot write {self.path}: {self.reason}" + (f" ({code})" if code else "")
        return text + (f"; {self.hint}" if self.hint else "")


@contextlib.contextmanager
def writing(path: str | os.PathLike[str], hint: str = "") -> Iterator[None]:
    """Turn any OSError raised inside into :class:`OutputWriteError` naming ``path``."""
    try:
        yield
    except OutputWriteError:
        raise
    except OSError as exc:
        raise OutputWriteError(path, exc, hint) from exc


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
    """Write ``obj`` as indented standard JSON atomically (temp file, fsync, rename).

    Raises
    ------
    OutputWriteError
        The write failed (``path`` is then as it was before; the temp file is removed).
    """
    path = Path(path)
    text = json.dumps(
        redact(finite(obj)), default=_json_default, indent=2, sort_keys=True, allow_nan=False
    )
    write_text_atomic(path, text + "\n")


def write_text_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temp file beside it (fsync, rename).

    A full disk or a file-size limit leaves ``path`` as it was. ``text`` is written as given
    (callers redact).

    Raises
    ------
    OutputWriteError
        Naming ``path``: the temp file or the rename failed (``path`` is a directory, ...).
    """
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    with writing(path):
        if path.is_dir():
            raise IsADirectoryError(errno.EISDIR, os.strerror(errno.EISDIR), str(path))
        try:
            with open(tmp, "w", encoding="utf-8") as fh:
                fh.write(text)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, path)
        except BaseException:
            with contextlib.suppress(OSError):
                tmp.unlink()
            raise


def read_json(path: Path) -> Any:
    """The JSON content of ``path``.

    Raises
    ------
    RunDirError
        Naming ``path``: it cannot be read, is not UTF-8 or is not JSON (with line and column).
    """
    try:
        text = Path(path).read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise RunDirError(f"{path}: not JSON (not UTF-8 text at byte {exc.start})") from None
    except OSError as exc:
        raise RunDirError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        where = f"line {exc.lineno} column {exc.colno}"
        what = "empty" if not text.strip() else f"not JSON ({exc.msg} at {where})"
        raise RunDirError(f"{path}: {what}") from None


def read_json_object(path: Path) -> dict[str, Any]:
    """:func:`read_json` of a file that must hold a JSON object (``run.json``, ...)."""
    data = read_json(path)
    if not isinstance(data, dict):
        raise RunDirError(f"{path}: expected a JSON object, got {type(data).__name__}")
    return data


def check_run_dir_readable(path: Path) -> None:
    """Read every record file of a run directory once, so that a damaged one is named.

    Raises
    ------
    RunDirError
        Naming the first file of ``path`` that is not readable JSON (or JSON lines).
    """
    path = Path(path)
    for name in (RUN_FILE, SUMMARY_FILE):
        if (path / name).exists():
            read_json_object(path / name)
    read_records(path / RECORDS_FILE)


def is_episode_record(obj: Any) -> bool:
    """Whether ``obj`` (a parsed ``episode.json``) is the record of an ``openfmnav run``.

    Either it carries the format marker, or (written before the marker existed) it has every
    field such a record has always had; a file of that name from elsewhere (a Habitat episode
    file) has neither.
    """
    if not isinstance(obj, Mapping):
        return False
    marker = obj.get(EPISODE_FORMAT_KEY)
    if isinstance(marker, str):
        return marker.split("/")[0] == EPISODE_FORMAT.split("/")[0]
    return obj.keys() >= _LEGACY_EPISODE_FIELDS


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve() or (a.exists() and b.exists() and a.samefile(b))
    except OSError:
        return False


def _looks_like_run_dir(path: Path) -> bool:
    return any((path / name).is_file() for name in (RUN_FILE, RECORDS_FILE, EPISODE_FILE))


def check_output_path(
    out: Path,
    *,
    reads: Iterable[Path] = (),
    run_dirs: Iterable[Path] = (),
    what: str = "--out",
    guard_parent: bool = True,
) -> None:
    """Refuse an output path that is one of the records of a run or a file the command reads.

    Parameters
    ----------
    out : Path
        The file the command would write.
    reads : iterable of Path
        Files the command reads (compared as files: a symlink or hard link to one is refused).
    run_dirs : iterable of Path
        Run directories the command reads: none of their record files may be ``out``.
    what : str
        How the output is named in the message (``--out``, ``standard output``).
    guard_parent : bool
        Also refuse a record name in a directory that holds a run (``run.json``,
        ``episodes.jsonl`` or ``episode.json``) though it is not among ``run_dirs``; ``run``,
        which rewrites its own ``episode.json``, turns this off.

    Raises
    ------
    RunDirError
        Naming ``out`` and the file it would replace.
    """
    out = Path(out)
    for f in reads:
        if _same_file(out, Path(f)):
            raise RunDirError(f"{what} {str(out)!r} is {str(f)!r}, which this command reads")
    dirs = [Path(d) for d in run_dirs]
    if guard_parent and _looks_like_run_dir(out.parent):
        dirs.append(out.parent)
    for d in dirs:
        for name in RECORD_FILES:
            rec = d / name
            if out.name == name and _same_file(out.parent, d) or _same_file(out, rec):
                raise RunDirError(
                    f"{what} {str(out)!r} is {name} of the run in {str(d)!r}, one of its "
                    "records; choose another file"
                )


def read_records(path: Path) -> list[dict[str, Any]]:
    """All complete records of an ``episodes.jsonl`` (a torn last line is skipped).

    Raises
    ------
    RunDirError
        If a line other than the last does not parse (the file was edited or corrupted).
    """
    if not path.exists():
        return []
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except UnicodeDecodeError as exc:
        raise RunDirError(f"{path}: not JSON lines (not UTF-8 text at byte {exc.start})") from None
    except OSError as exc:
        raise RunDirError(f"{path}: cannot be read ({exc.strerror or exc})") from None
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
        self._fd: int | None = None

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
        # The key variables the config names are masked wherever they show up (a server that
        # echoes the key in a 401 body ends up in a record's traceback).
        watch_config(identity.get("config"))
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
            old = read_json_object(self.run_file)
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

    def _rewrite_lines(self, path: Path, records: list[dict[str, Any]], *, append: bool) -> None:
        """Write ``records`` as JSON lines: appended durably, or replacing ``path`` atomically."""
        text = "".join(dumps(rec) + "\n" for rec in records)
        if not append:
            write_text_atomic(path, text)
            return
        with writing(path, "nothing was moved"):
            fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o666)
            try:
                _append_undoable(fd, text.encode("utf-8"))
            finally:
                os.close(fd)

    def _take_out_errors(self, records: list[dict[str, Any]]) -> list[dict[str, Any]]:
        """Move errored records to ``errors.jsonl`` and rewrite ``episodes.jsonl`` without them."""
        errored = [r for r in records if r.get("status") != "ok"]
        if not errored:
            return records
        kept = [r for r in records if r.get("status") == "ok"]
        # errors.jsonl first: if the rewrite below fails, the errored records are in both
        # files (a resume takes them out again), never in neither.
        self._rewrite_lines(self.errors_file, errored, append=True)
        self._rewrite_lines(self.records_file, kept, append=False)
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
            with writing(f), open(f, "r+b") as fh:
                fh.truncate(cut)

    def append(self, record: Mapping[str, Any]) -> None:
        """Append one record durably (write, fsync).

        Raises
        ------
        OutputWriteError
            The disk is full, the file-size limit is reached, ...: the partial line is cut off
            again, so the file ends with the last complete record (``--resume`` continues).
        """
        data = (dumps(dict(record)) + "\n").encode("utf-8")
        hint = "the records before this one are intact; --resume continues the run"
        with writing(self.records_file, hint):
            if self._fd is None:
                flags = os.O_WRONLY | os.O_APPEND | os.O_CREAT
                self._fd = os.open(self.records_file, flags, 0o666)
            _append_undoable(self._fd, data)

    def append_many(self, records: Iterable[Mapping[str, Any]]) -> None:
        """Append several records in one durable write (a goal sequence's, together); on a
        failed write none of them stays (as :meth:`append`)."""
        data = "".join(dumps(dict(r)) + "\n" for r in records).encode("utf-8")
        hint = "the records before these are intact; --resume continues the run"
        with writing(self.records_file, hint):
            if self._fd is None:
                flags = os.O_WRONLY | os.O_APPEND | os.O_CREAT
                self._fd = os.open(self.records_file, flags, 0o666)
            _append_undoable(self._fd, data)

    def records(self) -> list[dict[str, Any]]:
        return read_records(self.records_file)

    def close(self) -> None:
        if self._fd is not None:
            fd, self._fd = self._fd, None
            os.close(fd)

    def __enter__(self) -> RunDir:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _write_all(fd: int, data: bytes) -> None:
    """``os.write`` until all of ``data`` is written (a regular file may take it in parts)."""
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view) :]


def _append_undoable(fd: int, data: bytes) -> None:
    """Append ``data`` to the file open at ``fd`` (O_APPEND) and fsync; on failure cut the file
    back to its size before, so that a full disk leaves no partial line."""
    start = os.fstat(fd).st_size
    try:
        _write_all(fd, data)
        os.fsync(fd)
    except OSError:
        with contextlib.suppress(OSError):
            os.ftruncate(fd, start)
        raise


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
