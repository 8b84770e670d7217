"""Role implementations composed from parts, and the ``none`` backends of the ablations."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

from openfmnav.foundation.roles import Discovery, Proposal, Scores, Usage
from openfmnav.language.text import clean_instruction
from openfmnav.language.vocabulary import (
    load_vocabulary,
    normalize,
    parse_label,
    target_from_label,
)
from openfmnav.types import AreaDescription, Detection, Observation, TargetObject


class Seer(Protocol):
    def see(self, observation: Observation) -> list[str]: ...


class Judge(Protocol):
    def judge(self, instruction: str, candidates: Sequence[str]) -> list[TargetObject]: ...


class SeeAndJudgeDiscoverer:
    """DiscoverVLM from a seer (what is in view) and a judge (what of it serves the instruction).

    New objects are the seen categories not in ``known``; new proposals are the new objects the
    judge accepts. With the oracle seer and the embedding judge this is the offline default.
    """

    def __init__(
        self, seer: Seer, judge: Judge, usage: Usage | None = None, *, chain_of_thought: bool = True
    ) -> None:
        self.seer = seer
        self.judge = judge
        self.usage = usage if usage is not None else Usage()
        self.chain_of_thought = chain_of_thought

    def reset(self, seed: int | None = None) -> None:
        reset = getattr(self.seer, "reset", None)
        if reset is not None:
            reset(seed)

    def discover(
        self, observation: Observation, instruction: str, known: Sequence[str]
    ) -> Discovery:
        self.usage.calls += 1
        vocab = load_vocabulary()
        known_set = {vocab.canonical(k) for k in known if normalize(k)}
        seen = self.seer.see(observation)
        new = [c for c in seen if c not in known_set]
        proposals = self.judge.judge(instruction, new) if new else []
        thought = ""
        if self.chain_of_thought:
            thought = f"In view: {', '.join(seen) or 'nothing recognisable'}."
            if new:
                thought += f" New: {', '.join(new)}."
            if proposals:
                thought += f" Could serve the instruction: {', '.join(p.text for p in proposals)}."
        return Discovery(new_objects=tuple(new), new_proposals=tuple(proposals), thought=thought)

    def settle(self, instruction: str, seen: Sequence[str]) -> Discovery:
        """Which object on the map serves best (see :class:`~openfmnav.foundation.Settler`).

        Asks the judge's ``settle`` (a judge without one settles for nothing).
        """
        settle = getattr(self.judge, "settle", None)
        if settle is None:
            return Discovery()
        self.usage.calls += 1
        proposals = list(settle(instruction, seen))
        thought = ""
        if self.chain_of_thought:
            thought = f"Nothing proposed was found. On the map: {', '.join(seen) or 'nothing'}."
            thought += (
                f" Best for the instruction: {', '.join(p.text for p in proposals)}."
                if proposals
                else " None of them serves the instruction."
            )
        return Discovery(new_proposals=tuple(proposals), thought=thought)


class NoDiscoverer:
    """``discover.backend: none`` (the paper's "w/o Discovery" ablation): never finds anything."""

    def __init__(self, usage: Usage | None = None) -> None:
        self.usage = usage if usage is not None else Usage()

    def discover(
        self, observation: Observation, instruction: str, known: Sequence[str]
    ) -> Discovery:
        return Discovery()


class NoPerceiver:
    """``percept.backend: none``: detects nothing (mapping of geometry only)."""

    def __init__(self, usage: Usage | None = None) -> None:
        self.usage = usage if usage is not None else Usage()

    def detect(self, observation: Observation, labels: Sequence[str]) -> list[Detection]:
        return []


class LiteralProposer:
    """``propose.backend: none``: the instruction itself is the object (classic ObjectNav).

    ``"chair"`` → chair; ``"red chair"`` → chair with colour red. No commonsense is applied.
    """

    def __init__(self, usage: Usage | None = None, max_instruction_chars: int = 2000) -> None:
        self.usage = usage if usage is not None else Usage()
        self.max_instruction_chars = max_instruction_chars

    def propose(self, instruction: str) -> Proposal:
        text = clean_instruction(instruction, self.max_instruction_chars)
        label = parse_label(text)
        return Proposal(objects=(target_from_label(label, "the instruction itself"),))


class UniformReasoner:
    """``reason.backend: none``: every frontier scores the same (the agent then takes the
    nearest one, i.e. plain frontier-based exploration)."""

    def __init__(self, usage: Usage | None = None, value: float = 0.5) -> None:
        self.usage = usage if usage is not None else Usage()
        self.value = value

    def score(
        self, goal: str, thought: str, descriptions: Sequence[AreaDescription | str]
    ) -> Scores:
        return Scores(values=tuple(self.value for _ in descriptions))
