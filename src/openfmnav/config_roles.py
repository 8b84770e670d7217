"""The ``foundation`` section: one config class per model role and backend, and their registry.

Each ``foundation.<role>`` section is the config class that its backend declares: a small
frozen dataclass (a subclass of :class:`RoleConfig`) registered for the roles it serves with
:func:`role_backend`. The loader (:mod:`openfmnav.config`) picks the class by the section's
``backend`` key and refuses any other key with the backend's name and the keys it has, so
``foundation.percept.top_k`` (a key of the proposers) is an error, not a silently unused value.
:mod:`openfmnav.foundation.build` registers a builder for each ``(role, backend)`` here.

The classes live here rather than in the backend modules: the loader needs them to check a
config, and the backend modules import numpy, the vocabulary and (lazily) torch or openai.
Heavy dependencies stay in the backends; this module imports only the standard library.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar, TypeVar

from openfmnav.config_sections import ConfigError, bounds, choices, env_var_name

#: The model roles, in the order the agent's step calls them (``verify`` is optional).
ROLES: tuple[str, ...] = ("propose", "discover", "percept", "reason", "verify")
#: Detector error profiles of the oracle perceiver (openfmnav.foundation.profiles).
PERCEPTION_PROFILES = ("perfect", "realistic", "hard")
#: Keys that every role section once had and that nothing read: refused with this reason.
REMOVED_ROLE_KEYS: dict[str, str] = {
    "embedding_model": "never read; the embedding backends' model is foundation.encoder_model",
}

C = TypeVar("C", bound="type[RoleConfig]")

_REGISTRY: dict[tuple[str, str], type[RoleConfig]] = {}


def role_backend(*roles: str) -> Callable[[C], C]:
    """Class decorator: register a :class:`RoleConfig` subclass as the section of ``roles``
    when their ``backend`` is the class's ``BACKEND``.

    Raises
    ------
    ValueError
        For an unknown role, or a ``(role, backend)`` already registered.
    """

    def register(cls: C) -> C:
        for role in roles:
            if role not in ROLES:
                raise ValueError(f"unknown role {role!r} (allowed: {', '.join(ROLES)})")
            if (role, cls.BACKEND) in _REGISTRY:
                raise ValueError(f"foundation.{role}: backend {cls.BACKEND!r} registered twice")
            _REGISTRY[(role, cls.BACKEND)] = cls
        return cls

    return register


def role_backends(role: str) -> tuple[str, ...]:
    """The backend names that can serve ``role``, in registration order."""
    return tuple(b for (r, b) in _REGISTRY if r == role)


def role_config_class(role: str, backend: str) -> type[RoleConfig]:
    """The config class of ``backend`` serving ``role``.

    Raises
    ------
    ConfigError
        ``foundation.<role>.backend: '<backend>' is not one of ...`` when it cannot serve it.
    """
    cls = _REGISTRY.get((role, backend))
    if cls is None:
        raise ConfigError(
            f"foundation.{role}.backend: {backend!r} is not one of "
            f"{', '.join(map(repr, role_backends(role)))} (the backends that serve {role})"
        )
    return cls


def key_names(cls: type) -> tuple[str, ...]:
    """The keys of a config class (its dataclass fields), sorted."""
    return tuple(sorted(f.name for f in dataclasses.fields(cls)))


def _pick_class(backend: str, keys: Mapping[str, Any]) -> type[RoleConfig]:
    # RoleConfig(backend=..., **keys) outside a loaded config: the role is not known, so take
    # the backend's class that has every key given, the one with most keys when several do
    # (the oracle's percept section holds every key its verify and discover sections read).
    classes = list(dict.fromkeys(c for (_r, b), c in _REGISTRY.items() if b == backend))
    if not classes:
        every = ", ".join(map(repr, dict.fromkeys(b for _r, b in _REGISTRY)))
        raise ConfigError(f"backend: {backend!r} is not one of {every}")
    fit = [c for c in classes if set(keys) <= set(key_names(c))]
    if not fit:
        wrong = sorted(set(keys) - set().union(*(key_names(c) for c in classes)))
        raise ConfigError(f"{', '.join(wrong)}: not a key of the {backend} backend")
    return max(fit, key=lambda c: len(key_names(c)))


@dataclass(frozen=True)
class RoleConfig:
    """Base of the role sections; ``backend`` names the implementation.

    ``RoleConfig(backend="openai", model="m")`` builds that backend's class (as ``Path()``
    builds a ``PosixPath``): the one with every key given, for scripts and tests that make a
    section by hand. A loaded config always holds the class registered for its role, and
    :class:`FoundationConfig` converts a hand-made section to it.
    """

    BACKEND: ClassVar[str] = ""
    backend: str = ""

    def __new__(cls, *args: Any, **kwargs: Any) -> RoleConfig:
        if cls is RoleConfig:
            # The old single RoleConfig defaulted to the embedding backend; so does this.
            cls = _pick_class(str(kwargs.get("backend", "embedding")), kwargs)
        return object.__new__(cls)

    def __post_init__(self) -> None:
        if not self.backend:
            object.__setattr__(self, "backend", self.BACKEND)
        elif self.backend != self.BACKEND:
            raise ConfigError(
                f"backend: {self.backend!r} given to {type(self).__name__}, the config of "
                f"the {self.BACKEND!r} backend (openfmnav.config.replace_role changes backend)"
            )


@role_backend("propose")
@dataclass(frozen=True)
class EmbeddingProposeConfig(RoleConfig):
    """``propose: embedding``: sentence-embedding proposer over the household vocabulary."""

    BACKEND: ClassVar[str] = "embedding"
    #: Fixed scores (fractions of the best proposal's) of what the proposer means to be gone to
    #: only once nothing else is left to explore: a named thing read as the patient of the
    #: activity ("warm up my leftovers"), the lead of a patient's or accessory's storage places,
    #: and a thing's third usual place. They do so only because they sit below
    #: agent.proposal_commit_fraction (0.6), which the loader checks (openfmnav.config). Not
    #: keys: set by hand on the dev5 tune instructions with the 0.6 in mind, not swept
    #: (patient_score 7577363, patient_place_lead 86c9e11, third_place_step 9728e6c).
    #: They are the proposer's internal scores. With the fitted acceptance model on (not the
    #: default yet: docs/calibration.md) the score a proposal carries is its P(accept), which
    #: reads them as a feature with the role flags.
    DEFERRED_SCORES: ClassVar[dict[str, float]] = {
        "patient_score": 0.5,
        "patient_place_lead": 0.55,
        "third_place_step": 0.55,
    }
    chain_of_thought: bool = True
    # At most top_k objects, best first (the paper's prompt asks for a few objects; hand-set).
    # Source: hand-set (37515fb; the paper's prompt asks for a few objects), not swept.
    top_k: int = field(default=5, metadata=bounds(1, 50))
    # Objects within proposal_margin of the best need similarity are proposed too; the
    # DiscoverVLM's judge uses the same band (hand-set on the dev instructions, not swept).
    # Source: hand-set (37515fb, on the dev instructions), not swept.
    proposal_margin: float = field(default=0.04, metadata=bounds(0.0, 1.0))
    # An instruction read with a confidence below this (non-English, emoji, gibberish) gets no
    # proposal rather than a confident unrelated one (hand-set on the reliability inputs).
    # Source: hand-set (b7ce547, on the reliability inputs), not swept.
    min_confidence: float = field(default=0.3, metadata=bounds(0.0, 1.0))


@role_backend("reason")
@dataclass(frozen=True)
class EmbeddingReasonConfig(RoleConfig):
    """``reason: embedding``: frontier areas scored by object-sentence similarity and rooms."""

    BACKEND: ClassVar[str] = "embedding"
    chain_of_thought: bool = True
    # Score of an area with no known object ("This area contains nothing."; hand-set between
    # related and unrelated areas).
    # Source: hand-set (37515fb; between related and unrelated areas), not swept.
    unknown_area_score: float = field(default=0.4, metadata=bounds(0.0, 1.0))
    # No area scores below this: a frontier leads into unexplored space whatever the objects
    # on this side of it are (chosen on sim-val v2, one value tried; README). 0: no floor.
    # Source: one value tried, 0.2 against 0, on sim-val v2 (a932dcf; docs/results-history.md).
    area_score_floor: float = field(default=0.2, metadata=bounds(0.0, 1.0))


@role_backend("discover")
@dataclass(frozen=True)
class OracleDiscoverConfig(RoleConfig):
    """``discover: oracle``: sees the categories of ``observation.semantic``; the embedding
    judge (with the ``propose`` section's margin) says which serve the instruction."""

    BACKEND: ClassVar[str] = "oracle"
    chain_of_thought: bool = True
    # Instances smaller than min_pixels are not seen; each seen one is missed with miss_rate
    # (None: never); draws are seeded by seed + 1.
    miss_rate: float | None = field(default=None, metadata=bounds(0.0, 1.0))
    seed: int = field(default=0, metadata=bounds(0, 2**32 - 1))
    min_pixels: int = field(default=50, metadata=bounds(1, 10**8))


@role_backend("percept")
@dataclass(frozen=True)
class OraclePerceptConfig(RoleConfig):
    """``percept: oracle``: simulator instance masks with seeded detector errors.

    ``profile`` picks an error model (docs/perception.md: "perfect" is the exact oracle,
    "realistic" and "hard" add distance- and size-dependent misses, look-alike confusions,
    overlapping scores, colour misreads, mask bleed and, through ``sim.*``, depth noise and pose
    drift). The knobs override the profile when set (None: the profile's value): each visible
    matching instance is missed with ``miss_rate``; each requested label gets a false detection
    with ``false_positive_rate``; scores get Gaussian noise of sd ``score_noise``.
    """

    BACKEND: ClassVar[str] = "oracle"
    profile: str = field(default="perfect", metadata=choices(*PERCEPTION_PROFILES))
    miss_rate: float | None = field(default=None, metadata=bounds(0.0, 1.0))
    false_positive_rate: float | None = field(default=None, metadata=bounds(0.0, 1.0))
    score_noise: float | None = field(default=None, metadata=bounds(0.0, 1.0))
    seed: int = field(default=0, metadata=bounds(0, 2**32 - 1))
    # Smallest visible instance in pixels (50 of a 640x480 frame; chosen, docs/perception.md).
    min_pixels: int = field(default=50, metadata=bounds(1, 10**8))


@role_backend("verify")
@dataclass(frozen=True)
class OracleVerifyConfig(RoleConfig):
    """``verify: oracle``: a noisy yes/no from the simulator's truth, wrong on a non-target with
    probability max(0.3, false_positive_rate) and on a target with max(0.1, miss_rate), so it
    cannot stand in for ground truth."""

    BACKEND: ClassVar[str] = "oracle"
    miss_rate: float | None = field(default=None, metadata=bounds(0.0, 1.0))
    false_positive_rate: float | None = field(default=None, metadata=bounds(0.0, 1.0))
    seed: int = field(default=0, metadata=bounds(0, 2**32 - 1))


@role_backend("percept")
@dataclass(frozen=True)
class GroundedSAMConfig(RoleConfig):
    """``percept: grounded_sam``: Grounding DINO boxes + SAM masks (transformers, local weights).

    Model folders or Hugging Face ids already in the local cache (never downloaded); box and
    text thresholds as in the Grounding DINO demo (box 0.35 there, lowered to 0.3 by hand).
    """

    BACKEND: ClassVar[str] = "grounded_sam"
    grounding_dino_path: str = "IDEA-Research/grounding-dino-tiny"
    sam_path: str = "facebook/sam-vit-base"
    # Source: paper/demo: Grounding DINO demo's 0.35, lowered to 0.3 by hand (37515fb).
    box_threshold: float = field(default=0.3, metadata=bounds(0.0, 1.0))
    # Source: paper/demo: the Grounding DINO demo's 0.25 (37515fb), not swept.
    text_threshold: float = field(default=0.25, metadata=bounds(0.0, 1.0))
    device: str = "cpu"


@dataclass(frozen=True)
class OpenAIConfig(RoleConfig):
    """``openai``: any OpenAI-compatible chat server (discover, reason, verify)."""

    BACKEND: ClassVar[str] = "openai"
    model: str = ""
    base_url: str = ""
    # The NAME of the environment variable that holds the key (never the key itself).
    api_key_env: str = field(default="OPENAI_API_KEY", metadata=env_var_name())
    # 0: deterministic replies, which the response cache requires.
    temperature: float = field(default=0.0, metadata=bounds(0.0, 2.0))
    timeout_s: float = field(default=60.0, metadata=bounds(0.1, 3600.0))
    max_retries: int = field(default=3, metadata=bounds(0, 20))
    chain_of_thought: bool = True
    # The first retry waits backoff_s, then doubles; replies are capped at max_tokens.
    backoff_s: float = field(default=1.0, metadata=bounds(0.0, 600.0))
    max_tokens: int = field(default=512, metadata=bounds(1, 100000))
    # Estimated cost in USD per 1000 prompt / completion tokens (0: not priced).
    prompt_cost_per_1k_usd: float = field(default=0.0, metadata=bounds(0.0, 1000.0))
    completion_cost_per_1k_usd: float = field(default=0.0, metadata=bounds(0.0, 1000.0))


# Registered apart from its class body: the propose class below adds top_k.
role_backend("discover", "reason", "verify")(OpenAIConfig)


@role_backend("propose")
@dataclass(frozen=True)
class OpenAIProposeConfig(OpenAIConfig):
    """``propose: openai``: the chat backend, keeping at most ``top_k`` proposed objects."""

    top_k: int = field(default=5, metadata=bounds(1, 50))


@dataclass(frozen=True)
class NoneConfig(RoleConfig):
    """``none``: the ablations' stand-ins (the instruction is the object, no discovery, no
    detections, equal area scores, no verification). No keys besides ``backend``."""

    BACKEND: ClassVar[str] = "none"


# Registered last: "none" comes last among each role's backends in messages.
role_backend(*ROLES)(NoneConfig)


@dataclass(frozen=True)
class FoundationConfig:
    """The four model roles. Offline defaults: embedding for text, the oracle for vision.

    A section given as another backend's class, or as another role's class of the same backend
    (``RoleConfig(backend="oracle")`` as ``verify``), is converted to the class registered for
    its role; a key it sets away from the default that the role's class lacks is refused.
    """

    propose: RoleConfig = field(default_factory=EmbeddingProposeConfig)
    discover: RoleConfig = field(default_factory=OracleDiscoverConfig)
    percept: RoleConfig = field(default_factory=OraclePerceptConfig)
    reason: RoleConfig = field(default_factory=EmbeddingReasonConfig)
    # Optional VerifyVLM (yes/no on a candidate's crop before STOP): none | openai | oracle.
    verify: RoleConfig = field(default_factory=NoneConfig)
    # SQLite response cache for model replies ("" = no cache).
    cache_path: str = ""
    # Folder where the embedding backends keep the vocabulary's phrase embeddings between runs
    # (an .npz keyed by model and vocabulary text): "auto" = $XDG_CACHE_HOME/openfmnav or
    # ~/.cache/openfmnav, "" = no disk cache, else a path. Unwritable = no caching.
    embedding_cache_dir: str = "auto"
    # Folder of a sentence-transformers model for the embedding backends ("" = the
    # all-MiniLM-L6-v2 the offline extra ships). Loaded from disk only, never downloaded; the
    # thresholds were tuned with MiniLM.
    encoder_model: str = ""
    # Longer instructions are truncated to this many characters (with a warning).
    max_instruction_chars: int = field(default=2000, metadata=bounds(16, 10**7))

    def __post_init__(self) -> None:
        for role in ROLES:
            section = getattr(self, role)
            if not isinstance(section, RoleConfig):
                raise ConfigError(
                    f"foundation.{role}: expected a RoleConfig, got {type(section).__name__}"
                )
            cls = role_config_class(role, section.backend)
            if type(section) is not cls:
                object.__setattr__(self, role, convert_section(section, role, cls))


def convert_section(section: RoleConfig, role: str, cls: type[RoleConfig]) -> RoleConfig:
    """``section`` as an instance of ``cls`` (same backend): shared keys carried over; a key
    ``cls`` lacks that ``section`` sets away from its default raises :class:`ConfigError`."""
    have = set(key_names(cls))
    keep: dict[str, Any] = {}
    for f in dataclasses.fields(section):
        value = getattr(section, f.name)
        if f.name in have:
            keep[f.name] = value
        elif value != _default(f):
            raise ConfigError(unknown_key_message(role, section.backend, f.name))
    return cls(**keep)


def _default(f: dataclasses.Field[Any]) -> Any:
    if f.default is not dataclasses.MISSING:
        return f.default
    return f.default_factory() if f.default_factory is not dataclasses.MISSING else None


def unknown_key_message(role: str, backend: str, key: str, suggest: str = "") -> str:
    """The one-line refusal of ``foundation.<role>.<key>`` under ``backend``: a close key
    (``suggest``), the backends that do have the key, and the keys this backend has."""
    path = f"foundation.{role}.{key}"
    if key in REMOVED_ROLE_KEYS:
        return f"{path}: removed ({REMOVED_ROLE_KEYS[key]}); delete it from the config"
    cls = role_config_class(role, backend)
    hint = f" (did you mean {suggest!r}?)" if suggest else ""
    elsewhere = [f"{r}: {b}" for (r, b), c in _REGISTRY.items() if key in key_names(c)]
    where = f"; a key of {', '.join(elsewhere)}" if elsewhere else ""
    return (
        f"{path}: not a key of the {role} role's {backend!r} backend{hint}{where}; "
        f"allowed: {', '.join(key_names(cls))}"
    )


__all__ = [
    "ROLES",
    "PERCEPTION_PROFILES",
    "REMOVED_ROLE_KEYS",
    "RoleConfig",
    "NoneConfig",
    "EmbeddingProposeConfig",
    "EmbeddingReasonConfig",
    "OpenAIConfig",
    "OpenAIProposeConfig",
    "OracleDiscoverConfig",
    "OraclePerceptConfig",
    "OracleVerifyConfig",
    "GroundedSAMConfig",
    "FoundationConfig",
    "role_backend",
    "role_backends",
    "role_config_class",
    "convert_section",
    "key_names",
    "unknown_key_message",
]
