"""One writer per run directory: an OS file lock on ``DIR/eval.lock``.

``eval`` holds an exclusive :func:`fcntl.flock` on ``eval.lock`` in its run directory from before
it reads the directory until it has written its summary; the file holds the holder's PID. A
second ``eval`` on the same directory, fresh or ``--resume``, is refused naming that PID. The
operating system drops the lock when the holder's process ends in any way (SIGKILL and power
loss included), so a stale lock file never blocks a later run: only a live holder does. The file
is left in place after the run (removing it would open a window in which two writers lock two
different files of the same name).

On platforms without :mod:`fcntl` (Windows) no lock is taken and a warning is logged once.
"""

from __future__ import annotations

import errno
import logging
import os
from pathlib import Path
from types import TracebackType

from openfmnav.eval.records import RunDirError

log = logging.getLogger(__name__)

LOCK_FILE = "eval.lock"


class RunLockedError(RunDirError):
    """The run directory is being written by another live process."""

    def __init__(self, directory: Path, pid: int | None) -> None:
        self.directory = directory
        self.pid = pid
        holder = f"another eval (pid {pid})" if pid else "another eval"
        super().__init__(
            f"output directory {str(directory)!r} is in use by {holder}; wait for it to finish "
            "or stop it, or choose another directory"
        )


class RunLock:
    """The exclusive lock of one run directory (see the module docstring).

    Parameters
    ----------
    directory : path-like
        The run directory; the lock file is ``directory / LOCK_FILE``.
    """

    def __init__(self, directory: str | os.PathLike[str]) -> None:
        self.directory = Path(directory)
        self.path = self.directory / LOCK_FILE
        self._fd: int | None = None

    @property
    def held(self) -> bool:
        """Whether this object holds the lock."""
        return self._fd is not None

    def acquire(self, *, create: bool = True) -> bool:
        """Take the lock without waiting.

        Parameters
        ----------
        create : bool
            Create the lock file (and the directory) if missing. With ``False`` a missing lock
            file is left missing and nothing is locked (a probe that writes nothing, for a
            directory that must stay as it is until it has been checked).

        Returns
        -------
        bool
            True if the lock is held now (also when it already was).

        Raises
        ------
        RunLockedError
            If another open file description holds the lock (another process, or another
            :class:`RunLock` of the same directory in this process), naming the holder's PID.
        """
        if self._fd is not None:
            return True
        try:
            import fcntl
        except ImportError:  # pragma: no cover - Windows
            log.warning("no fcntl on this platform: %s is not locked", self.directory)
            return False
        flags = os.O_RDWR | (os.O_CREAT if create else 0)
        if create:
            self.directory.mkdir(parents=True, exist_ok=True)
        try:
            fd = os.open(self.path, flags, 0o644)  # non-inheritable (PEP 446): workers lack it
        except FileNotFoundError:
            if create:
                raise
            return False
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            pid = _read_pid(fd)
            os.close(fd)
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise RunLockedError(self.directory, pid) from None
            raise
        # The PID is for the message of a refused second writer; the lock itself is the flock.
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode("ascii"), 0)
        self._fd = fd
        return True

    def release(self) -> None:
        """Drop the lock (closing the file releases it); a no-op when not held."""
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def __enter__(self) -> RunLock:
        self.acquire()
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.release()


def _read_pid(fd: int) -> int | None:
    """The PID written in a lock file, None if it holds none yet (the holder is starting)."""
    try:
        text = os.pread(fd, 32, 0).decode("ascii", "replace").strip()
    except OSError:
        return None
    return int(text) if text.isdigit() else None
