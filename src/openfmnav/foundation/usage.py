"""Per-role usage accounting: calls, tokens, estimated cost, cache hits, fallbacks, errors.

Each backend holds the :class:`~openfmnav.foundation.roles.Usage` record of its role and adds to
it. A :class:`UsageBook` groups the four records so the agent can take a snapshot at the end of
an episode and reset them for the next one.

Counting rules: ``calls`` counts requests actually answered by a model or an offline backend
(a reply served from the response cache counts in ``cache_hits`` instead, so a fully cached rerun
shows ``calls == 0``); ``prompt_tokens``/``completion_tokens`` are the server's counts (0 for
offline backends); ``cost_usd`` is estimated from the per-1k-token prices in the role's config;
``fallbacks`` counts answers that could not be used and were replaced by a recorded fallback;
``errors`` counts failures by kind (``"timeout"``, ``"http_500"``, ``"parse"``, ...).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

from openfmnav.foundation.roles import Usage

ROLE_NAMES: tuple[str, ...] = ("propose", "discover", "percept", "reason", "verify")


def add_error(usage: Usage, kind: str) -> None:
    """Count one error of ``kind`` in ``usage``."""
    usage.errors[kind] = usage.errors.get(kind, 0) + 1


def usage_to_dict(usage: Usage) -> dict[str, Any]:
    """A JSON-able copy of ``usage``."""
    out = dataclasses.asdict(usage)
    out["errors"] = dict(usage.errors)
    return out


def reset_usage(usage: Usage) -> None:
    """Zero ``usage`` in place (backends keep their reference to the same object)."""
    usage.calls = 0
    usage.prompt_tokens = 0
    usage.completion_tokens = 0
    usage.cost_usd = 0.0
    usage.cache_hits = 0
    usage.fallbacks = 0
    usage.errors.clear()


@dataclass
class UsageBook:
    """The usage records of the four roles, keyed ``propose | discover | percept | reason``."""

    roles: dict[str, Usage] = field(default_factory=lambda: {r: Usage() for r in ROLE_NAMES})

    def __getitem__(self, role: str) -> Usage:
        if role not in self.roles:
            raise KeyError(f"unknown role {role!r} (known: {', '.join(self.roles)})")
        return self.roles[role]

    def snapshot(self) -> dict[str, dict[str, Any]]:
        """JSON-able copy of every role's usage plus a ``"total"`` entry."""
        out = {name: usage_to_dict(u) for name, u in self.roles.items()}
        total = Usage()
        for u in self.roles.values():
            total.calls += u.calls
            total.prompt_tokens += u.prompt_tokens
            total.completion_tokens += u.completion_tokens
            total.cost_usd += u.cost_usd
            total.cache_hits += u.cache_hits
            total.fallbacks += u.fallbacks
            for k, n in u.errors.items():
                total.errors[k] = total.errors.get(k, 0) + n
        out["total"] = usage_to_dict(total)
        return out

    def reset(self) -> None:
        """Zero every role's record in place (call at the start of each episode)."""
        for u in self.roles.values():
            reset_usage(u)
