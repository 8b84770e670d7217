"""Runner builder for the fault-injection test: the toy corridor with an agent whose first act
asks ProposeLLM on an OpenAI-compatible server (``spec.options["base_url"]``)."""

from __future__ import annotations

from typing import Any

from toy_world import ToyAgent, ToyEnv

from openfmnav.config import RoleConfig


class ProposingToyAgent(ToyAgent):
    def __init__(self, base_url: str) -> None:
        super().__init__()
        from openfmnav.foundation.backends.openai_backend import OpenAIProposer

        role = RoleConfig(
            backend="openai", model="m", base_url=base_url, max_retries=1, backoff_s=0.0
        )
        self.proposer = OpenAIProposer(role)
        self.proposed: list[str] = []

    def reset(self, instruction: str, **kw: Any) -> None:
        super().reset(instruction, **kw)
        # Raises FoundationError when the server is down: the runner records an errored episode.
        self.proposed = [o.category for o in self.proposer.propose(instruction).objects]

    def episode_record(self) -> dict[str, Any]:
        return {**super().episode_record(), "proposed": self.proposed}


def build(spec: Any) -> tuple[ToyEnv, ProposingToyAgent]:
    return ToyEnv(max_steps=12), ProposingToyAgent(spec.options["base_url"])
