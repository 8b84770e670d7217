"""On-disk store of sentence embeddings that are costly to recompute (the vocabulary's use phrases).

Embedding the ~5,000 use phrases of the household vocabulary takes tens of seconds on a CPU; it
is done once and kept as an ``.npz`` file in a cache folder, keyed by a SHA-256 hash of the
encoder's identity (model folder name and the sizes and hashes of its config files) and of the
texts themselves. A change of vocabulary text or model gives a new key, so a stale file is never
read. A missing, unreadable or malformed file is rebuilt; a folder that cannot be written just
means no caching (logged at debug level). Nothing is written outside the given folder.

The folder comes from ``foundation.embedding_cache_dir``: ``"auto"`` is
:func:`default_cache_dir` (``$XDG_CACHE_HOME/openfmnav``, else ``~/.cache/openfmnav``), ``""``
turns the store off.
"""

from __future__ import annotations

import contextlib
import hashlib
import logging
import os
import tempfile
import zipfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

log = logging.getLogger(__name__)

_FORMAT = "openfmnav-embeddings-v1"


def default_cache_dir() -> Path:
    """``$XDG_CACHE_HOME/openfmnav`` where that variable is set, else ``~/.cache/openfmnav``.

    Read at call time (never at import); nothing is created here.
    """
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "openfmnav"


def resolve_cache_dir(setting: str) -> Path | None:
    """The folder for ``foundation.embedding_cache_dir``: ``"auto"``, ``""`` (off) or a path."""
    if not setting:
        return None
    if setting == "auto":
        return default_cache_dir()
    return Path(setting).expanduser()


def store_key(identity: str, texts: Sequence[str]) -> str:
    """Hex SHA-256 of the format, the encoder identity and every text (order matters)."""
    h = hashlib.sha256()
    h.update(_FORMAT.encode())
    h.update(b"\0")
    h.update(identity.encode("utf-8"))
    for t in texts:
        h.update(b"\0")
        h.update(t.encode("utf-8"))
    return h.hexdigest()


def _read(path: Path, key: str, n: int) -> np.ndarray | None:
    try:
        with np.load(path, allow_pickle=False) as data:
            if str(data["key"]) != key:
                return None
            vecs = np.asarray(data["vectors"], dtype=np.float32)
    except FileNotFoundError:
        return None
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
        log.warning("embedding cache %s unreadable (%s): rebuilding it", path, exc)
        return None
    if vecs.ndim != 2 or vecs.shape[0] != n or not np.all(np.isfinite(vecs)):
        log.warning("embedding cache %s malformed (shape %s): rebuilding it", path, vecs.shape)
        return None
    return vecs


def _write(path: Path, key: str, vecs: np.ndarray) -> None:
    tmp = ""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=path.stem, suffix=".tmp", dir=path.parent)
        with os.fdopen(fd, "wb") as f:
            np.savez(f, key=np.asarray(key), vectors=vecs.astype(np.float32))
        # Atomic on POSIX: a concurrent reader sees the old file or the whole new one.
        os.replace(tmp, path)
        tmp = ""
        log.info("embedding cache written: %s (%d vectors)", path, len(vecs))
    except OSError as exc:
        log.debug("embedding cache %s not written (%s): no caching", path, exc)
    finally:
        if tmp:
            with contextlib.suppress(OSError):
                os.unlink(tmp)


def encode_stored(
    encoder: Any, texts: Sequence[str], cache_dir: Path | None, name: str = "phrases"
) -> np.ndarray:
    """``encoder.encode(texts)``, read from / written to ``cache_dir`` when possible.

    Parameters
    ----------
    encoder : TextEncoder
        Its ``identity`` attribute (str) names the model; an encoder without one (a test double)
        is never cached on disk.
    texts : sequence of str
        Texts to embed, in order.
    cache_dir : Path or None
        Folder of the store; None: no disk caching.
    name : str
        File-name prefix (``{name}-{key[:20]}.npz``).

    Returns
    -------
    np.ndarray
        (len(texts), D) float32, rows as the encoder returns them (unit length).
    """
    identity = getattr(encoder, "identity", None)
    if cache_dir is None or not isinstance(identity, str) or not identity or not texts:
        return np.asarray(encoder.encode(list(texts)), dtype=np.float32)
    key = store_key(identity, texts)
    path = Path(cache_dir) / f"{name}-{key[:20]}.npz"
    vecs = _read(path, key, len(texts))
    if vecs is not None:
        log.debug("embedding cache hit: %s", path)
        return vecs
    vecs = np.asarray(encoder.encode(list(texts)), dtype=np.float32)
    _write(path, key, vecs)
    return vecs
