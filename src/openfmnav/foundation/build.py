"""Build the four roles from a :class:`~openfmnav.config.FoundationConfig`."""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from openfmnav.config import ConfigError, FoundationConfig, RoleConfig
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

#: Backends each role accepts.
ROLE_CHOICES: dict[str, tuple[str, ...]] = {
    "propose": ("embedding", "openai", "none"),
    "discover": ("oracle", "openai", "none"),
    "percept": ("oracle", "grounded_sam", "none"),
    "reason": ("embedding", "openai", "none"),
    "verify": ("none", "oracle", "openai"),
}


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
    if rc.backend not in ROLE_CHOICES[role]:
        raise ConfigError(
            f"foundation.{role}.backend: {rc.backend!r} cannot serve this role "
            f"(allowed: {', '.join(ROLE_CHOICES[role])})"
        )


def build_roles(
    cfg: FoundationConfig | None = None,
    *,
    encoder: TextEncoder | None = None,
    cache: Any | None = None,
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

    Raises
    ------
    ConfigError
        If a role names a backend that cannot serve it, or ``encoder_model`` is no folder.
    """
    cfg = cfg or FoundationConfig()
    for role in ROLE_CHOICES:
        _check(role, getattr(cfg, role))
    book = UsageBook()
    closers: list[Any] = []
    if (
        cache is None
        and cfg.cache_path
        and any(getattr(cfg, r).backend == "openai" for r in ROLE_CHOICES)
    ):
        from openfmnav.foundation.cache import ResponseCache

        cache = ResponseCache(cfg.cache_path)
        closers.append(cache)
    max_chars = cfg.max_instruction_chars
    store = resolve_cache_dir(cfg.embedding_cache_dir)
    if encoder is None and cfg.encoder_model:
        if not Path(cfg.encoder_model).expanduser().is_dir():
            raise ConfigError(
                f"foundation.encoder_model: {cfg.encoder_model!r} is not a folder (a local "
                "sentence-transformers model; models are never downloaded)"
            )
        encoder = SentenceEncoder(Path(cfg.encoder_model).expanduser())

    p = cfg.propose
    proposer: Proposer
    if p.backend == "embedding":
        proposer = EmbeddingProposer(
            p,
            book["propose"],
            encoder=encoder,
            max_instruction_chars=max_chars,
            cache_dir=store,
        )
    elif p.backend == "openai":
        from openfmnav.foundation.backends.openai_backend import OpenAIProposer

        proposer = OpenAIProposer(p, book["propose"], cache=cache, max_instruction_chars=max_chars)
    else:
        proposer = LiteralProposer(book["propose"], max_instruction_chars=max_chars)

    d = cfg.discover
    discoverer: Discoverer
    if d.backend == "oracle":
        judge_cfg = cfg.propose if cfg.propose.backend == "embedding" else RoleConfig()
        discoverer = SeeAndJudgeDiscoverer(
            OracleSeer(d),
            EmbeddingJudge(judge_cfg, encoder=encoder, cache_dir=store),
            book["discover"],
            chain_of_thought=d.chain_of_thought,
        )
    elif d.backend == "openai":
        from openfmnav.foundation.backends.openai_backend import OpenAIDiscoverer

        discoverer = OpenAIDiscoverer(d, book["discover"], cache=cache)
    else:
        discoverer = NoDiscoverer(book["discover"])

    c = cfg.percept
    perceiver: Perceiver
    if c.backend == "oracle":
        perceiver = OraclePerceiver(c, book["percept"])
    elif c.backend == "grounded_sam":
        from openfmnav.foundation.backends.grounded_sam import GroundedSAMPerceiver

        perceiver = GroundedSAMPerceiver(c, book["percept"])
    else:
        perceiver = NoPerceiver(book["percept"])

    r = cfg.reason
    reasoner: Reasoner
    if r.backend == "embedding":
        reasoner = EmbeddingReasoner(r, book["reason"], encoder=encoder, cache_dir=store)
    elif r.backend == "openai":
        from openfmnav.foundation.backends.openai_backend import OpenAIReasoner

        reasoner = OpenAIReasoner(r, book["reason"], cache=cache)
    else:
        reasoner = UniformReasoner(book["reason"])

    v = cfg.verify
    verifier: Verifier | None = None
    if v.backend == "oracle":
        verifier = OracleVerifier(v, book["verify"])
    elif v.backend == "openai":
        from openfmnav.foundation.backends.openai_backend import OpenAIVerifier

        verifier = OpenAIVerifier(v, book["verify"], cache=cache)

    return Roles(proposer, discoverer, perceiver, reasoner, book, closers, verifier)
