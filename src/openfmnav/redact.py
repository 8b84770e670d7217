"""Redaction of secrets in anything the package writes: records, run files, logs, errors.

API keys belong in environment variables (``RoleConfig.api_key_env`` names one). When a user puts
a key where a name or URL was expected, it must still never reach ``run.json``,
``episodes.jsonl``, a log line or stderr. :func:`redact` replaces

* the password (and user) of URL credentials: ``http://user:pw@host`` → ``http://***@host``;
* strings that look like API keys: the usual prefixes (``sk-``, ``sk-proj-``, ``hf_``, ``gsk_``,
  ``xai-``, ``AKIA``, ``ghp_``), bearer tokens, and the value of an ``api_key=...`` pair.

It works on strings and, recursively, on JSON-like containers. Long hex digests (content
hashes) are not keys and are left alone.
"""

from __future__ import annotations

import logging
import re
from collections.abc import Mapping
from typing import Any

MASK = "***"

_URL_CREDENTIALS = re.compile(r"(?P<scheme>[a-zA-Z][a-zA-Z0-9+.-]*://)[^/\s:@]+(?::[^/\s@]*)?@")
_KEY_LIKE = re.compile(
    r"(?<![A-Za-z0-9])(?:sk-(?:proj-|ant-)?|hf_|gsk_|xai-|ghp_|github_pat_|AKIA)"
    r"[A-Za-z0-9_\-]{12,}"
)
_BEARER = re.compile(r"(?i)\b(bearer\s+)[A-Za-z0-9._\-~+/=]{8,}")
_KEY_PAIR = re.compile(r"(?i)\b((?:api[_-]?key|token|secret|password)\s*[=:]\s*)[^\s,;&'\"]{4,}")


def redact_text(text: str) -> str:
    """``text`` with URL credentials and key-looking substrings masked."""
    if not text:
        return text
    text = _URL_CREDENTIALS.sub(lambda m: m.group("scheme") + MASK + "@", text)
    text = _KEY_LIKE.sub(MASK, text)
    text = _BEARER.sub(lambda m: m.group(1) + MASK, text)
    return _KEY_PAIR.sub(lambda m: m.group(1) + MASK, text)


def redact(obj: Any) -> Any:
    """``obj`` with :func:`redact_text` applied to every string in it (keys and values)."""
    if isinstance(obj, str):
        return redact_text(obj)
    if isinstance(obj, Mapping):
        return {redact(k) if isinstance(k, str) else k: redact(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [redact(v) for v in obj]
    return obj


class RedactingFilter(logging.Filter):
    """A logging filter that redacts each record's formatted message (and its arguments)."""

    def filter(self, record: logging.LogRecord) -> bool:
        try:
            message = record.getMessage()
        except Exception:  # a bad format string is the logging module's to report
            return True
        clean = redact_text(message)
        if clean != message:
            record.msg, record.args = clean, None
        return True


_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f-\x9f\u200b-\u200f\u2028-\u202e\u2066-\u2069]")


def terminal_safe(text: str) -> str:
    """``text`` with control, escape and bidi-override characters shown escaped (``\\x1b``).

    Other languages and emoji are kept; only characters that would move the cursor, recolour the
    terminal or reorder text are replaced by their escape. Newlines and tabs are kept.
    """
    return _CONTROL.sub(lambda m: m.group(0).encode("unicode_escape").decode("ascii"), str(text))
