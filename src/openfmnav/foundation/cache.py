"""On-disk response cache (SQLite) for model replies.

Keyed by backend, model, the full prompt (messages), the SHA-256 of any image, temperature and
the token limit, so a rerun at temperature 0 is answered from disk: it costs nothing and gives
the same replies. API keys and base URLs are never part of a key or a row.

Safe to share between processes (SQLite locking, WAL journal). The database is opened on first
use, not in the constructor.
"""

from __future__ import annotations

import hashlib
import json
import logging
import sqlite3
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

log = logging.getLogger(__name__)

_SCHEMA = """
CREATE TABLE IF NOT EXISTS responses (
    key TEXT PRIMARY KEY,
    backend TEXT NOT NULL,
    model TEXT NOT NULL,
    reply TEXT NOT NULL,
    prompt_tokens INTEGER NOT NULL,
    completion_tokens INTEGER NOT NULL,
    created_unix REAL NOT NULL
)
"""


def image_sha256(data: bytes) -> str:
    """Hex SHA-256 of encoded image bytes."""
    return hashlib.sha256(data).hexdigest()


def cache_key(
    backend: str,
    model: str,
    messages: Any,
    *,
    image_hashes: tuple[str, ...] = (),
    temperature: float = 0.0,
    max_tokens: int = 0,
) -> str:
    """Hex SHA-256 over the request's identity (messages must hold no image bytes)."""
    blob = json.dumps(
        {
            "backend": backend,
            "model": model,
            "messages": messages,
            "images": list(image_hashes),
            "temperature": float(temperature),
            "max_tokens": int(max_tokens),
        },
        sort_keys=True,
        ensure_ascii=False,
    )
    return hashlib.sha256(blob.encode("utf-8")).hexdigest()


@dataclass(frozen=True)
class CachedReply:
    """A reply as stored: text and the token counts it cost the first time."""

    reply: str
    prompt_tokens: int
    completion_tokens: int


class ResponseCache:
    """SQLite cache of model replies at ``path`` (a file; parent folders are created)."""

    def __init__(self, path: str | Path) -> None:
        if not str(path).strip():
            raise ValueError("cache path is empty")
        self.path = Path(path)
        self._conn: sqlite3.Connection | None = None
        self._lock = threading.Lock()

    def _db(self) -> sqlite3.Connection:
        if self._conn is None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            conn = sqlite3.connect(str(self.path), timeout=30.0, check_same_thread=False)
            conn.execute("PRAGMA journal_mode=WAL")
            conn.execute(_SCHEMA)
            conn.commit()
            self._conn = conn
        return self._conn

    def get(self, key: str) -> CachedReply | None:
        """The stored reply for ``key``, or None."""
        with self._lock:
            row = (
                self._db()
                .execute(
                    "SELECT reply, prompt_tokens, completion_tokens FROM responses WHERE key = ?",
                    (key,),
                )
                .fetchone()
            )
        return CachedReply(row[0], int(row[1]), int(row[2])) if row else None

    def put(
        self,
        key: str,
        reply: str,
        *,
        backend: str,
        model: str,
        prompt_tokens: int = 0,
        completion_tokens: int = 0,
    ) -> None:
        """Store ``reply`` under ``key`` (replacing any earlier one)."""
        with self._lock:
            db = self._db()
            db.execute(
                "INSERT OR REPLACE INTO responses VALUES (?, ?, ?, ?, ?, ?, ?)",
                (key, backend, model, reply, prompt_tokens, completion_tokens, time.time()),
            )
            db.commit()

    def __len__(self) -> int:
        with self._lock:
            return int(self._db().execute("SELECT COUNT(*) FROM responses").fetchone()[0])

    def close(self) -> None:
        """Close the database (it reopens on next use)."""
        with self._lock:
            if self._conn is not None:
                self._conn.close()
                self._conn = None

    def __getstate__(self) -> dict[str, Any]:
        # Picklable for process workers: each process opens its own connection.
        return {"path": self.path}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.path = state["path"]
        self._conn = None
        self._lock = threading.Lock()
