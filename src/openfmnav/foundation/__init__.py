"""openfmnav.foundation: the four foundation-model roles of OpenFMNav and their backends.

Start with :func:`build_roles`, which reads a :class:`~openfmnav.config.FoundationConfig` and
returns a :class:`Roles` (proposer, discoverer, perceiver, reasoner, usage).

Backends (``foundation.<role>.backend``):

========  ==========================================  ==========================================
role      offline default                             others
========  ==========================================  ==========================================
propose   ``embedding`` (all-MiniLM-L6-v2 + household  ``openai`` (any OpenAI-compatible server),
          vocabulary)                                 ``none`` (the instruction is the object)
discover  ``oracle`` (sees ``observation.semantic``)  ``openai`` (image as base64 PNG),
          + embedding judge                           ``none`` (the "w/o Discovery" ablation)
percept   ``oracle`` (instance masks, seeded misses,  ``grounded_sam`` (Grounding DINO + SAM via
          false positives, score noise)               transformers, local weights), ``none``
reason    ``embedding`` (object sentences + room      ``openai``, ``none`` (equal scores)
          co-occurrence)
========  ==========================================  ==========================================

Prompts are package files in ``prompts/`` (chain-of-thought and direct variants in one file);
replies are parsed defensively (:mod:`.parsing`), repaired once, then replaced by a recorded
fallback; responses are cached in SQLite (:mod:`.cache`) and every call is counted
(:mod:`.usage`).
"""

from openfmnav.foundation.build import ROLE_CHOICES, Roles, build_roles
from openfmnav.foundation.errors import FoundationError
from openfmnav.foundation.roles import (
    Discoverer,
    Discovery,
    Perceiver,
    Proposal,
    Proposer,
    Reasoner,
    Scores,
    Settler,
    Usage,
    object_prompt,
)
from openfmnav.foundation.usage import UsageBook

__all__ = [
    "ROLE_CHOICES",
    "Discoverer",
    "Discovery",
    "FoundationError",
    "Perceiver",
    "Proposal",
    "Proposer",
    "Reasoner",
    "Roles",
    "Scores",
    "Settler",
    "Usage",
    "UsageBook",
    "build_roles",
    "object_prompt",
]
