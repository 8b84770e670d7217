"""The episode record of :class:`~openfmnav.agent.OpenFMNavAgent` (and per-role usage)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from openfmnav.agent.contracts import MapT, _label_text
from openfmnav.agent.state import AgentState
from openfmnav.types import Action


def _usage_dict(usage: Any) -> dict[str, Any]:
    """A JSON-able view of one role's usage object (a dataclass or a mapping)."""
    if usage is None:
        return {}
    if isinstance(usage, Mapping):
        return {str(k): v for k, v in usage.items()}
    fields = getattr(usage, "__dataclass_fields__", None)
    if fields:
        return {k: getattr(usage, k) for k in fields}
    return {"value": str(usage)}


class RecordMixin(AgentState[MapT]):
    """``usage`` and ``episode_record`` of the agent."""

    def usage(self) -> dict[str, Any]:
        """Per-role usage (calls, tokens, cost, cache hits, fallbacks) of this episode."""
        return {str(k): _usage_dict(v) for k, v in self.roles.snapshot().items()}

    # ------------------------------------------------------------------ record
    def episode_record(self) -> dict[str, Any]:
        """JSON-able record of the episode: proposals, decisions, actions, usage, fallbacks."""
        steps = self._t
        interval = self.config.reason_interval
        return {
            "agent": "openfmnav",
            "ablations": sorted(self.ablations),
            "instruction": self._instruction,
            "proposals": [
                {
                    "category": p.category,
                    "attributes": dict(p.attributes),
                    "text": _label_text(p),
                    "reason": p.reason,
                    "score": float(p.score),
                    **({"rooms": list(p.rooms)} if getattr(p, "rooms", ()) else {}),
                }
                for p in self.proposals
            ],
            "proposal_confidence": self._proposal_confidence,
            "chosen": dict(self.chosen) or None,
            # The step the endgame of the step budget began (every proposal counts), or None.
            "endgame_step": self._endgame_step,
            "thought": self.thought,
            "discovered": list(self.discovered),
            "discoveries": self.discoveries,
            "decisions": self.decisions,
            "goal_changes": self.goal_changes,
            "actions": [Action(a).name for a in self.actions],
            "steps": steps,
            "calls": {
                "reason": self.reason_calls,
                "reason_skipped": self.reason_skipped,
                "reason_schedule": math.ceil(steps / interval) if steps else 0,
                "discover": self.discover_calls,
                "discover_expected": round(steps * self.config.discover_frequency, 3),
                "perceive": self.perceive_calls,
                "propose": 1,
            },
            "usage": self.usage(),
            "fallbacks": dict(sorted(self.fallback_counts.items())),
            "fallback_details": list(self.fallback_details),
            "verification": self.verifier.record() if self.verifier is not None else None,
            # The instruction's goal constraints and the candidates they set aside, with why
            # (agent/constraints.py); None for an instruction without any.
            "constraints": self._constraints().record(),
            # A map kept from earlier goals: the map step from which frontiers count what was
            # seen (mapping/search.py); None: all of it, as in a fresh episode.
            "search_from": getattr(self.vssm, "search_from", None),
            "searched_again_step": self.searched_again_step,
            "sensor_faults": self.sensors.record(),
        }
