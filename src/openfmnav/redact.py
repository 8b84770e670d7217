"""Redaction of secrets in anything the package writes: records, run files, logs, errors.

API keys belong in environment variables (``RoleConfig.api_key_env`` names one). When a user puts
a key where a name or URL was expected, or a server echoes the key it was sent in an error body
("Incorrect API key provided: sk-..."), it must still never reach ``run.json``,
``episodes.jsonl``, ``episode.json``, a log line or stderr. :func:`redact_text` masks, in order:

* the exact values of the environment variables that hold keys: every variable whose name says
  so (``*KEY*``, ``*TOKEN*``, ``*SECRET*``, ``*PASSWORD*``, ...) and every name given to
  :func:`watch_env` (the config's ``api_key_env`` names), whatever the value looks like;
* URL credentials, with any characters in the password (a raw ``@``, ``/`` or ``:``):
  ``http://user:p@ss@host`` → ``http://***@host``;
* URL query values whose parameter name suggests a secret (``key``, ``api-key``, ``token``,
  ``access_token``, ``secret``, ``password``, ``sig``, ``signature``, ``auth``, ...);
* key-shaped strings of the common providers (OpenAI ``sk-``/``sk-proj-``, Anthropic
  ``sk-ant-``, Hugging Face ``hf_``, Google ``AIza``, Groq, xAI, GitHub, GitLab, AWS, Slack,
  Stripe, Replicate, NVIDIA, Perplexity), JWTs, bearer and basic credentials, the value of an
  ``api_key=...`` / ``"password": ...`` pair, and generic long tokens (24+ characters mixing
  upper case, lower case and digits);

:func:`redact` applies it to every string of a JSON-like container and, for a value whose key
names a URL (``base_url``, ``*_url``), also masks every query value except the known harmless
ones (``api-version``): a query on an endpoint is most often an access token of some form, and
nothing downstream needs its value. Long hex digests (content hashes) are not keys and are left
alone. :func:`is_env_var_name` is the check of ``api_key_env``: a variable's name, not a key.
"""

from __future__ import annotations

import logging
import os
import re
from collections.abc import Iterable, Mapping
from typing import Any
from urllib.parse import quote

MASK = "***"

# Characters that end a URL in running text (and in JSON or a Python repr of a dict).
_URL_END = r"\s'\"<>"
_SCHEME = r"(?P<scheme>[a-zA-Z][a-zA-Z0-9+.-]*://)"
# user:password@ where the password may hold anything up to the last "@" of the URL (a raw "@",
# "/" or "?" in a pasted password is common); tried first.
_URL_USER_PASSWORD = re.compile(_SCHEME + rf"[^{_URL_END}/?#@:]*:[^{_URL_END}]*@")
# token@ (no colon): the authority's last "@".
_URL_USER = re.compile(_SCHEME + rf"[^{_URL_END}/?#]*@")

_SECRET_WORDS = (
    r"key|token|secret|passw(?:or)?d|pwd|pass|sig|signature|auth|credentials?|session|jwt"
)
_QUERY_SECRET = re.compile(
    rf"(?i)(?P<name>[?&;][A-Za-z0-9_.\-]*?(?:{_SECRET_WORDS})[A-Za-z0-9_.\-]*=)"
    rf"(?P<value>[^&#{_URL_END}]+)"
)

_PROVIDER_KEYS = (
    r"sk-(?:proj-|ant-|svcacct-|admin-)?[A-Za-z0-9_\-]{6,}",  # OpenAI, Anthropic, DeepSeek
    r"hf_[A-Za-z0-9]{16,}",  # Hugging Face (hf_ + 34)
    r"api_org_[A-Za-z0-9]{16,}",  # Hugging Face organisation
    r"AIza[0-9A-Za-z_\-]{20,}",  # Google (AIza + 35)
    r"ya29\.[0-9A-Za-z_\-]{20,}",  # Google OAuth access token
    r"gsk_[A-Za-z0-9]{16,}",  # Groq
    r"xai-[A-Za-z0-9]{16,}",  # xAI
    r"gh[pousr]_[A-Za-z0-9]{20,}",  # GitHub
    r"github_pat_[A-Za-z0-9_]{20,}",
    r"glpat-[A-Za-z0-9_\-]{16,}",  # GitLab
    r"(?:AKIA|ASIA)[0-9A-Z]{16}",  # AWS access key id
    r"xox[abposr]-[A-Za-z0-9\-]{10,}",  # Slack
    r"[sr]k_(?:live|test)_[A-Za-z0-9]{16,}",  # Stripe
    r"r8_[A-Za-z0-9]{16,}",  # Replicate
    r"nvapi-[A-Za-z0-9_\-]{16,}",  # NVIDIA
    r"pplx-[A-Za-z0-9]{16,}",  # Perplexity
    r"eyJ[A-Za-z0-9_\-]{6,}\.eyJ[A-Za-z0-9_\-]{6,}\.[A-Za-z0-9_\-]*",  # JWT
)
_KEY_LIKE = re.compile(r"(?<![A-Za-z0-9])(?:" + "|".join(_PROVIDER_KEYS) + r")")
_BEARER = re.compile(r"(?i)\b(bearer\s+)[A-Za-z0-9._\-~+/=]{8,}")
_AUTH_HEADER = re.compile(
    r"(?i)\b(authorization['\"]?\s*[:=]\s*['\"]?(?:basic|bearer|token|digest)?\s*)"
    r"(?!\*\*\*)[^\s'\",;]+"
)
# "api_key=...", "x-api-key: ...", "'password': '...'", "access_token=...". A bare "key" is not
# enough ("Key: the bed is in the bedroom" in a reasoning text); "key" needs a qualifier.
_PAIR_NAME = (
    r"(?:[A-Za-z0-9]+[_-])+key|apikey|(?:[A-Za-z0-9]+[_-])*(?:token|secret|passw(?:or)?d|pwd"
    r"|signature|credentials?)"
)
_KEY_PAIR = re.compile(
    rf"(?i)(?<![A-Za-z0-9])(['\"]?(?:{_PAIR_NAME})['\"]?\s*[=:]\s*['\"]?)"
    r"(?!\*\*\*)[^\s,;&'\"<>)}\]]*[^\s,;&'\"<>)}\].]"
)
# OpenAI's (and compatible servers') 401 body, whatever the key looks like.
_KEY_PROVIDED = re.compile(r"(?i)(\bapi key provided:\s*)(?!\*\*\*)[^\s,;'\"]*[^\s,;'\".]")
_GENERIC_RUN = re.compile(r"(?<![A-Za-z0-9_\-])[A-Za-z0-9_\-]{24,}(?![A-Za-z0-9_\-])")

# Variables whose value is a secret by their name (OPENAI_API_KEY, HF_TOKEN, DB_PASSWORD, ...).
_SECRET_ENV_NAME = re.compile(r"(?i)KEY|TOKEN|SECRET|PASSW|CREDENTIAL|AUTH")
_MIN_SECRET_LEN = 8  # shorter values ("1", "true") would mask ordinary words
# Names added by watch_env: the process's api_key_env names (a name like LLM_CRED says nothing).
# Module state on purpose: records may be written far from where the config was read.
_WATCHED: set[str] = set()

# Query parameters of a base_url that are kept (part of reproducing a call, never secret).
_HARMLESS_QUERY = frozenset({"api-version", "api_version"})
_URL_KEYS = re.compile(r"(?i)^(?:base_?url|url|endpoint|address|.*_url)$")


def watch_env(names: Iterable[str]) -> None:
    """Also mask the values of these environment variables (read when redacting).

    Parameters
    ----------
    names : iterable of str
        Variable names, e.g. the ``api_key_env`` of each role; empty names are ignored.
    """
    _WATCHED.update(n for n in names if n)


def watch_config(config: Any) -> None:
    """:func:`watch_env` every ``api_key_env`` found in a config dict (any depth)."""
    if isinstance(config, Mapping):
        for k, v in config.items():
            if k == "api_key_env" and isinstance(v, str):
                watch_env([v])
            else:
                watch_config(v)
    elif isinstance(config, (list, tuple)):
        for v in config:
            watch_config(v)


def _env_secrets() -> list[str]:
    """Values of the key-holding environment variables, longest first (read at call time)."""
    out = set()
    for name, value in os.environ.items():
        if not (name in _WATCHED or _SECRET_ENV_NAME.search(name)):
            continue
        # A path (SSH_AUTH_SOCK, GIT_ASKPASS) or a sentence is not a key.
        if len(value) < _MIN_SECRET_LEN or value[0] in "/.~" or any(c.isspace() for c in value):
            continue
        out.add(value)
        encoded = quote(value, safe="")
        if encoded != value:
            out.add(encoded)
    return sorted(out, key=len, reverse=True)


def _generic(match: re.Match[str]) -> str:
    run = match.group(0)
    mixed = any(c.isupper() for c in run) and any(c.islower() for c in run)
    return MASK if mixed and any(c.isdigit() for c in run) else run


def _redact_text(text: str, secrets: list[str]) -> str:
    for value in secrets:
        if value in text:
            text = text.replace(value, MASK)
    text = _URL_USER_PASSWORD.sub(lambda m: m.group("scheme") + MASK + "@", text)
    text = _URL_USER.sub(lambda m: m.group("scheme") + MASK + "@", text)
    text = _QUERY_SECRET.sub(lambda m: m.group("name") + MASK, text)
    text = _KEY_LIKE.sub(MASK, text)
    text = _BEARER.sub(lambda m: m.group(1) + MASK, text)
    text = _AUTH_HEADER.sub(lambda m: m.group(1) + MASK, text)
    text = _KEY_PAIR.sub(lambda m: m.group(1) + MASK, text)
    text = _KEY_PROVIDED.sub(lambda m: m.group(1) + MASK, text)
    return _GENERIC_RUN.sub(_generic, text)


def redact_text(text: str) -> str:
    """``text`` with secrets masked (see the module docstring for what counts)."""
    if not text:
        return text
    return _redact_text(text, _env_secrets())


def _redact_query(url: str) -> str:
    """``url`` (already credential-masked) with every query value but the harmless ones masked."""
    head, sep, rest = url.partition("?")
    if not sep:
        return url
    query, hash_sep, fragment = rest.partition("#")
    parts = []
    for item in query.split("&"):
        name, eq, value = item.partition("=")
        keep = not eq or not value or name.lower() in _HARMLESS_QUERY or value == MASK
        parts.append(item if keep else f"{name}={MASK}")
    return head + "?" + "&".join(parts) + (hash_sep + MASK if fragment else hash_sep)


def redact_url(url: str) -> str:
    """A URL for display: credentials and every query value masked (``api-version`` kept).

    ``http://u:p@ss@h:8000/v1?key=abc&api-version=1`` → ``http://***@h:8000/v1?key=***&api-version=1``.
    """
    return _redact_query(redact_text(url)) if url else url


def _redact(obj: Any, secrets: list[str], key: Any = None) -> Any:
    if isinstance(obj, str):
        text = _redact_text(obj, secrets)
        if isinstance(key, str) and _URL_KEYS.match(key) and "://" in text:
            text = _redact_query(text)
        return text
    if isinstance(obj, Mapping):
        return {
            (_redact_text(k, secrets) if isinstance(k, str) else k): _redact(v, secrets, k)
            for k, v in obj.items()
        }
    if isinstance(obj, (list, tuple)):
        return [_redact(v, secrets, key) for v in obj]
    return obj


def redact(obj: Any) -> Any:
    """``obj`` with every string in it (keys and values) redacted; URL-valued keys (``base_url``,
    ``*_url``) also get every query value masked (see :func:`redact_url`)."""
    return _redact(obj, _env_secrets())


_ENV_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def looks_like_key(text: str) -> bool:
    """Whether ``text`` has the shape of an API key or token (of any provider, or generic).

    Stricter than the redaction of running text: a name of 20+ characters (or a part of one
    between underscores) that mixes letters with digits and upper with lower case is taken
    for a key, since no one names a variable ``hf_AbC123...``.
    """
    if _KEY_LIKE.search(text) or _redact_text(text, []) != text:
        return True
    for part in text.split("_"):
        letters = any(c.isalpha() for c in part)
        digits = any(c.isdigit() for c in part)
        mixed_case = any(c.isupper() for c in part) and any(c.islower() for c in part)
        if len(part) >= 32 and letters and (digits or mixed_case):
            return True
        if len(part) >= 20 and digits and mixed_case:
            return True
    return False


def is_env_var_name(text: str) -> bool:
    """Whether ``text`` can be ``api_key_env``: a variable's name, not a pasted key.

    ``OPENAI_API_KEY``, ``HF_TOKEN`` and ``MY_LLM_KEY_2`` are names; ``sk-...``, ``hf_AbC...``,
    ``AIzaSy...`` and a generic 32-character token are keys (:func:`looks_like_key`).
    """
    return bool(_ENV_NAME.fullmatch(text)) and not looks_like_key(text)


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
