"""openfmnav.foundation: the four foundation-model roles of OpenFMNav and their backends.

Start with :func:`build_roles`, which reads a :class:`~openfmnav.config.FoundationConfig` and
returns a :class:`Roles` (proposer, discoverer, perceiver, reasoner, usage).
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
    "Usage",
    "UsageBook",
    "build_roles",
    "object_prompt",
]
