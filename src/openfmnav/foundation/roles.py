"""The four foundation-model roles of OpenFMNav as protocols, with their typed results.

Every backend (OpenAI-compatible server, offline embeddings, simulator oracle, Grounded-SAM, ...)
implements one or more of these. The agent only ever sees these interfaces.

Vision roles take the whole :class:`~openfmnav.types.Observation` rather than a bare RGB array:
real backends read ``observation.rgb`` only, while the simulator oracle also reads
``observation.semantic``. This keeps one signature for both.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

from openfmnav.labels import normalize_label
from openfmnav.language.instruction import Relation
from openfmnav.types import AreaDescription, Detection, Observation, TargetObject


@dataclass(frozen=True)
class Proposal:
    """ProposeLLM's answer: the objects that could satisfy the instruction, and its reasoning.

    ``objects`` are ranked, best first, each with a ``score`` in [0, 1] and a ``reason``.
    ``confidence`` in [0, 1] says how well the instruction could be read at all (low for
    non-English text, emoji or gibberish); ``context`` holds the relations the instruction gives
    (``"the lamp next to the sofa"``: lamp next to couch), which are never targets. Each
    object may name the rooms where it serves (:attr:`TargetObject.rooms`, see
    :mod:`openfmnav.language.rooms`).
    """

    objects: tuple[TargetObject, ...]
    thought: str = ""
    fallback: str | None = None  # set when the reply could not be used and a fallback was taken
    confidence: float = 1.0
    context: tuple[Relation, ...] = ()


@dataclass(frozen=True)
class Discovery:
    """DiscoverVLM's answer for one frame."""

    new_objects: tuple[str, ...] = ()
    new_proposals: tuple[TargetObject, ...] = ()
    thought: str = ""
    fallback: str | None = None


@dataclass(frozen=True)
class Scores:
    """ReasonLLM's answer: one score in [0, 1] per frontier area, in order."""

    values: tuple[float, ...]
    thought: str = ""
    fallback: str | None = None


@dataclass(frozen=True)
class Verdict:
    """VerifyVLM's answer about one candidate: is the object in the crop the target?"""

    is_target: bool
    confidence: float = 0.5  # in [0, 1]
    thought: str = ""
    fallback: str | None = None


@dataclass
class Usage:
    """Calls, tokens and estimated cost of one role, accumulated over an episode."""

    calls: int = 0
    prompt_tokens: int = 0
    completion_tokens: int = 0
    cost_usd: float = 0.0
    cache_hits: int = 0
    fallbacks: int = 0
    errors: dict[str, int] = field(default_factory=dict)


@runtime_checkable
class Proposer(Protocol):
    def propose(self, instruction: str) -> Proposal: ...


@runtime_checkable
class Discoverer(Protocol):
    def discover(
        self, observation: Observation, instruction: str, known: Sequence[str]
    ) -> Discovery: ...


@runtime_checkable
class Settler(Protocol):
    """What a DiscoverVLM may also do: say which object already on the map serves best.

    Asked when the agent has searched a long time and found nothing it proposed: ``seen`` are
    the object labels on its map; the answer's ``new_proposals`` are the ones (usually one, or
    none) that serve the instruction, best first. A backend without ``settle`` is not asked.
    """

    def settle(self, instruction: str, seen: Sequence[str]) -> Discovery: ...


@runtime_checkable
class Perceiver(Protocol):
    def detect(self, observation: Observation, labels: Sequence[str]) -> list[Detection]: ...


@runtime_checkable
class Reasoner(Protocol):
    """ReasonLLM: one score per frontier area for reaching ``goal``.

    The agent passes :class:`~openfmnav.types.AreaDescription` records; a backend renders
    them (``str(area)`` is ``"This area contains A, B and C."``) or reads their objects. A
    plain string from a caller is accepted too and read once by the backend.
    """

    def score(
        self, goal: str, thought: str, descriptions: Sequence[AreaDescription | str]
    ) -> Scores: ...


@runtime_checkable
class Verifier(Protocol):
    """VerifyVLM (optional role): yes or no, with a confidence, on the image crop of a candidate.

    ``box_xyxy`` is the candidate's box in ``observation.rgb`` (pixels, x0, y0, x1, y1).
    """

    def verify(
        self, observation: Observation, label: str, box_xyxy: tuple[float, float, float, float]
    ) -> Verdict: ...


def object_prompt(labels: Sequence[str]) -> str:
    """Prompt for text-prompted detectors: ``"chair.bed.plant"`` (order kept, no repeats)."""
    seen: dict[str, None] = {}
    for label in labels:
        text = normalize_label(label)
        if text:
            seen.setdefault(text, None)
    return ".".join(seen)
