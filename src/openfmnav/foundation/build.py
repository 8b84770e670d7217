"""Build the four roles from a :class:`~openfmnav.config.FoundationConfig`.

Each ``(role, backend)`` has a builder registered with :func:`builds`, next to the config class
that backend registered in :mod:`openfmnav.config_roles`; :func:`build_roles` calls the builder
of each role's section. Builders import heavy backends (openai, torch) only when called.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

from openfmnav.config import (
    ROLES,
    AgentConfig,
    ConfigError,
    EmbeddingProposeConfig,
    EmbeddingReasonConfig,
    FoundationConfig,
    GroundedSAMConfig,
    OpenAIConfig,
    OpenAIProposeConfig,
    OracleDiscoverConfig,
    OraclePerceptConfig,
    OracleVerifyConfig,
    RoleConfig,
    role_backends,
)
from openfmnav.foundation.backends.composite import (
    LiteralProposer,
    NoDiscoverer,
    NoPerceiver,
    SeeAndJudgeDiscoverer,
    UniformReasoner,
)
from openfmnav.foundation.backends.embedding import (
    EmbeddingJudge,
    EmbeddingProposer,
    EmbeddingReasoner,
    SentenceEncoder,
    TextEncoder,
)
from openfmnav.foundation.backends.embedding_store import resolve_cache_dir
from openfmnav.foundation.backends.oracle import OraclePerceiver, OracleSeer, OracleVerifier
from openfmnav.foundation.roles import Discoverer, Perceiver, Proposer, Reasoner, Verifier
from openfmnav.foundation.usage import UsageBook

log = logging.getLogger(__name__)


@dataclass
class BuildContext:
    """What every builder may need besides its own section.

    Attributes
    ----------
    foundation : FoundationConfig
        The whole ``foundation`` section (the oracle discoverer's judge reads ``propose``).
    book : UsageBook
        Per-role usage records (``book[role]``).
    encoder : TextEncoder or None
        Sentence encoder of the embedding backends (None: the shared one).
    cache : ResponseCache or None
        Response cache of the openai backend.
    store : Path or None
        Folder of the embedding backends' phrase-embedding cache.
    room_off_fit : float
        ``agent.room_off_fit``, which the embedding reasoner reads too.
    """

    foundation: FoundationConfig
    book: UsageBook
    encoder: TextEncoder | None
    cache: Any | None
    store: Path | None
    room_off_fit: float


Builder = Callable[[Any, BuildContext], Any]
B = TypeVar("B", bound=Builder)

_BUILDERS: dict[tuple[str, str], Builder] = {}


def builds(role: str, backend: str) -> Callable[[B], B]:
    """Decorator: register the builder of ``backend`` serving ``role``, a function
    ``(section, context) -> role object`` (the section is the backend's config class)."""

    def register(fn: B) -> B:
        if (role, backend) in _BUILDERS:
            raise ValueError(f"foundation.{role}: a builder for {backend!r} is registered twice")
        _BUILDERS[(role, backend)] = fn
        return fn

    return register


def role_choices() -> dict[str, tuple[str, ...]]:
    """Per role, the backends that have both a config class and a builder."""
    return {r: tuple(b for b in role_backends(r) if (r, b) in _BUILDERS) for r in ROLES}


@dataclass
class Roles:
    """The four roles the agent calls, and their usage records.

    Attributes
    ----------
    proposer, discoverer, perceiver, reasoner
        Implementations of the protocols in :mod:`openfmnav.foundation.roles`.
    verifier : Verifier or None
        The optional VerifyVLM (``foundation.verify.backend``; None for ``none``).
    usage : UsageBook
        Per-role calls, tokens, cost, cache hits, fallbacks; ``usage.snapshot()`` at the end of
        an episode, ``reset()`` before the next one.
    """

    proposer: Proposer
    discoverer: Discoverer
    perceiver: Perceiver
    reasoner: Reasoner
    usage: UsageBook = field(default_factory=UsageBook)
    closers: list[Any] = field(default_factory=list, repr=False)
    verifier: Verifier | None = None

    def reset(self, seed: int | None = None) -> None:
        """Start an episode: zero the usage records and reseed the oracle's error generators."""
        self.usage.reset()
        for role in (self.proposer, self.discoverer, self.perceiver, self.reasoner, self.verifier):
            reset = getattr(role, "reset", None)
            if callable(reset):
                reset(seed)

    def snapshot(self) -> dict[str, dict[str, Any]]:
        """JSON-able per-role usage (see :meth:`UsageBook.snapshot`)."""
        return self.usage.snapshot()

    def close(self) -> None:
        """Release caches and clients (safe to call twice)."""
        for c in self.closers:
            c.close()
        self.closers.clear()


def _check(role: str, rc: RoleConfig) -> None:
    allowed = role_choices()[role]
    if rc.backend not in allowed:
        raise ConfigError(
            f"foundation.{role}.backend: {rc.backend!r} cannot serve this role "
            f"(allowed: {', '.join(allowed)})"
        )


def build_roles(
    cfg: FoundationConfig | None = None,
    *,
    encoder: TextEncoder | None = None,
    cache: Any | None = None,
    room_off_fit: float = AgentConfig.room_off_fit,
) -> Roles:
    """The four roles for ``cfg``; nothing is loaded or connected until a role is first used.

    Parameters
    ----------
    cfg : FoundationConfig, optional
        Default: offline (embedding Propose/Reason, oracle Percept, oracle+embedding Discover).
    encoder : TextEncoder, optional
        Sentence encoder for the embedding backends (default: ``cfg.encoder_model`` if set,
        else the shared all-MiniLM-L6-v2).
    cache : ResponseCache, optional
        Response cache for the openai backend; default one at ``cfg.cache_path`` if set.
    room_off_fit : float
        ``agent.room_off_fit`` (the factory passes the config's): the share of room votes below
        which the embedding reasoner, like the agent, takes an object to be in another room.

    Raises
    ------
    ConfigError
        If a role names a backend that cannot serve it, or ``encoder_model`` is no folder.
    """
    cfg = cfg or FoundationConfig()
    for role in ROLES:
        _check(role, getattr(cfg, role))
    book = UsageBook()
    closers: list[Any] = []
    if cache is None and cfg.cache_path and any(getattr(cfg, r).backend == "openai" for r in ROLES):
        from openfmnav.foundation.cache import ResponseCache

        cache = ResponseCache(cfg.cache_path)
        closers.append(cache)
    if encoder is None and cfg.encoder_model:
        if not Path(cfg.encoder_model).expanduser().is_dir():
            raise ConfigError(
                f"foundation.encoder_model: {cfg.encoder_model!r} is not a folder (a local "
                "sentence-transformers model; models are never downloaded)"
            )
        encoder = SentenceEncoder(Path(cfg.encoder_model).expanduser())
    store = resolve_cache_dir(cfg.embedding_cache_dir)
    ctx = BuildContext(cfg, book, encoder, cache, store, room_off_fit)
    built = {r: _BUILDERS[(r, getattr(cfg, r).backend)](getattr(cfg, r), ctx) for r in ROLES}
    return Roles(
        built["propose"],
        built["discover"],
        built["percept"],
        built["reason"],
        book,
        closers,
        built["verify"],
    )


# ----------------------------------------------------------------------------------------------
# The builders, one per (role, backend); the config classes are in openfmnav.config_roles.


@builds("propose", "embedding")
def _embedding_proposer(c: EmbeddingProposeConfig, ctx: BuildContext) -> Proposer:
    return EmbeddingProposer(
        c,
        ctx.book["propose"],
        encoder=ctx.encoder,
        max_instruction_chars=ctx.foundation.max_instruction_chars,
        cache_dir=ctx.store,
    )


@builds("propose", "openai")
def _openai_proposer(c: OpenAIProposeConfig, ctx: BuildContext) -> Proposer:
    from openfmnav.foundation.backends.openai_backend import OpenAIProposer

    chars = ctx.foundation.max_instruction_chars
    return OpenAIProposer(c, ctx.book["propose"], cache=ctx.cache, max_instruction_chars=chars)


@builds("propose", "none")
def _literal_proposer(c: RoleConfig, ctx: BuildContext) -> Proposer:
    chars = ctx.foundation.max_instruction_chars
    return LiteralProposer(ctx.book["propose"], max_instruction_chars=chars)


@builds("discover", "oracle")
def _oracle_discoverer(c: OracleDiscoverConfig, ctx: BuildContext) -> Discoverer:
    # The judge keeps the proposer's band: the propose section's when it is the embedding
    # proposer, else that proposer's defaults.
    p = ctx.foundation.propose
    judge_cfg = p if isinstance(p, EmbeddingProposeConfig) else EmbeddingProposeConfig()
    return SeeAndJudgeDiscoverer(
        OracleSeer(c),
        EmbeddingJudge(judge_cfg, encoder=ctx.encoder, cache_dir=ctx.store),
        ctx.book["discover"],
        chain_of_thought=c.chain_of_thought,
    )


@builds("discover", "openai")
def _openai_discoverer(c: OpenAIConfig, ctx: BuildContext) -> Discoverer:
    from openfmnav.foundation.backends.openai_backend import OpenAIDiscoverer

    return OpenAIDiscoverer(c, ctx.book["discover"], cache=ctx.cache)


@builds("discover", "none")
def _no_discoverer(c: RoleConfig, ctx: BuildContext) -> Discoverer:
    return NoDiscoverer(ctx.book["discover"])


@builds("percept", "oracle")
def _oracle_perceiver(c: OraclePerceptConfig, ctx: BuildContext) -> Perceiver:
    return OraclePerceiver(c, ctx.book["percept"])


@builds("percept", "grounded_sam")
def _grounded_sam(c: GroundedSAMConfig, ctx: BuildContext) -> Perceiver:
    from openfmnav.foundation.backends.grounded_sam import GroundedSAMPerceiver

    return GroundedSAMPerceiver(c, ctx.book["percept"])


@builds("percept", "none")
def _no_perceiver(c: RoleConfig, ctx: BuildContext) -> Perceiver:
    return NoPerceiver(ctx.book["percept"])


@builds("reason", "embedding")
def _embedding_reasoner(c: EmbeddingReasonConfig, ctx: BuildContext) -> Reasoner:
    return EmbeddingReasoner(
        c,
        ctx.book["reason"],
        encoder=ctx.encoder,
        cache_dir=ctx.store,
        room_off_fit=ctx.room_off_fit,
    )


@builds("reason", "openai")
def _openai_reasoner(c: OpenAIConfig, ctx: BuildContext) -> Reasoner:
    from openfmnav.foundation.backends.openai_backend import OpenAIReasoner

    return OpenAIReasoner(c, ctx.book["reason"], cache=ctx.cache)


@builds("reason", "none")
def _uniform_reasoner(c: RoleConfig, ctx: BuildContext) -> Reasoner:
    return UniformReasoner(ctx.book["reason"])


@builds("verify", "oracle")
def _oracle_verifier(c: OracleVerifyConfig, ctx: BuildContext) -> Verifier:
    return OracleVerifier(c, ctx.book["verify"])


@builds("verify", "openai")
def _openai_verifier(c: OpenAIConfig, ctx: BuildContext) -> Verifier:
    from openfmnav.foundation.backends.openai_backend import OpenAIVerifier

    return OpenAIVerifier(c, ctx.book["verify"], cache=ctx.cache)


@builds("verify", "none")
def _no_verifier(c: RoleConfig, ctx: BuildContext) -> None:
    return None


#: Backends each role accepts (those with a config class and a builder).
ROLE_CHOICES: dict[str, tuple[str, ...]] = role_choices()
