"""One configuration tree: nested frozen dataclasses, YAML in and out, validated at load.

Defaults are the paper's hyperparameters and Habitat ObjectNav's settings. Load with
:func:`load_config` (a YAML path or a mapping); any unknown key, wrong type or value outside the
allowed set raises :class:`ConfigError` naming the key, e.g. ``agent.reason_intervall: unknown
key (allowed: ...)``.

Each section belongs to one part of the package; add fields to your own section only.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import types
import typing
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from openfmnav.config_roles import (
    PERCEPTION_PROFILES,
    ROLES,
    EmbeddingProposeConfig,
    EmbeddingReasonConfig,
    FoundationConfig,
    GroundedSAMConfig,
    NoneConfig,
    OpenAIConfig,
    OpenAIProposeConfig,
    OracleDiscoverConfig,
    OraclePerceptConfig,
    OracleVerifyConfig,
    RoleConfig,
    role_backend,
    role_backends,
    role_config_class,
    unknown_key_message,
)
from openfmnav.config_sections import (
    _ENV_VAR_NAME,
    DETECTION_THRESHOLD,
    PRIOR_OBJECTS,
    AgentConfig,
    ConfigError,
    EvalConfig,
    ExplorationConfig,
    MapConfig,
    PlannerConfig,
    RobotConfig,
    SimConfig,
    T,
    _robot_copies,
    bounds,
    choices,
    env_var_name,
    robot_copy,
)

__all__ = [
    "ConfigError",
    "choices",
    "env_var_name",
    "robot_copy",
    "bounds",
    "RobotConfig",
    "SimConfig",
    "MapConfig",
    "ExplorationConfig",
    "PlannerConfig",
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
    "ROLES",
    "role_backend",
    "role_backends",
    "role_config_class",
    "replace_role",
    "REMOVED_KEYS",
    "DETECTION_THRESHOLD",
    "AgentConfig",
    "EvalConfig",
    "PRIOR_OBJECTS",
    "PERCEPTION_PROFILES",
    "Config",
    "ROBOT_SECTIONS",
    "config_from_dict",
    "load_config",
    "config_to_dict",
    "dump_config",
    "with_overrides",
]


@dataclass(frozen=True)
class Config:
    """The whole configuration."""

    robot: RobotConfig = field(default_factory=RobotConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    map: MapConfig = field(default_factory=MapConfig)
    exploration: ExplorationConfig = field(default_factory=ExplorationConfig)
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    foundation: FoundationConfig = field(default_factory=FoundationConfig)
    agent: AgentConfig = field(default_factory=AgentConfig)
    eval: EvalConfig = field(default_factory=EvalConfig)

    def __post_init__(self) -> None:
        # The sections' copies of the robot's quantities always equal robot.* (RobotConfig).
        for name in ROBOT_SECTIONS:
            section = getattr(self, name)
            copies = {k: getattr(self.robot, k) for k in _robot_copies(type(section))}
            if any(getattr(section, k) != v for k, v in copies.items()):
                object.__setattr__(self, name, dataclasses.replace(section, **copies))


#: Sections that carry copies of ``robot.*`` (filled by :class:`Config`).
ROBOT_SECTIONS: tuple[str, ...] = ("sim", "map", "planner")

#: Keys that were removed, and why: a config that names one is refused with the reason, rather
#: than accepted with a warning, because each did nothing (or duplicated another key), so
#: deleting it changes no result, while a value silently ignored hides that a tuning had no
#: effect. (``foundation.<role>.embedding_model``: config_roles.REMOVED_ROLE_KEYS.)
REMOVED_KEYS: dict[str, str] = {
    "planner.waypoint_radius_m": (
        "never read: the waypoint is the end of the cheapest heading's forward step "
        "(planning/controller.py)"
    ),
    "exploration.score_threshold": (
        "a second copy of the detection threshold; agent.detection_threshold is the one key"
    ),
}


# ----------------------------------------------------------------------------------------------
# Loading and validation


def _type_name(tp: Any) -> str:
    return getattr(tp, "__name__", str(tp))


def _convert(value: Any, tp: Any, key: str, meta: Mapping[str, Any]) -> Any:
    origin = typing.get_origin(tp)
    if tp is RoleConfig:  # foundation.<role>: the class its backend registered
        if not isinstance(value, Mapping):
            raise ConfigError(f"{key}: expected a mapping, got {type(value).__name__} {value!r}")
        return _build_role(key.rsplit(".", 1)[-1], value)
    if dataclasses.is_dataclass(tp) and isinstance(tp, type):
        if not isinstance(value, Mapping):
            raise ConfigError(f"{key}: expected a mapping, got {type(value).__name__} {value!r}")
        return _build(tp, value, key)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if value is None:
            return None
        return _convert(value, args[0], key, meta)
    if origin is tuple:
        if isinstance(value, str) or not isinstance(value, (list, tuple)):
            raise ConfigError(f"{key}: expected a list, got {value!r}")
        (item_tp, *_) = typing.get_args(tp)
        return tuple(_convert(v, item_tp, f"{key}[{i}]", {}) for i, v in enumerate(value))
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{key}: expected true or false, got {value!r}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{key}: expected an integer, got {value!r}")
        out: Any = value
    elif tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{key}: expected a number, got {value!r}")
        out = float(value)
        if not math.isfinite(out):
            raise ConfigError(f"{key}: expected a finite number, got {value!r}")
    elif tp is str:
        if not isinstance(value, str):
            raise ConfigError(f"{key}: expected a string, got {value!r}")
        out = value
    else:  # pragma: no cover - only the types above are used in the tree
        raise ConfigError(f"{key}: unsupported type {_type_name(tp)}")
    if meta.get("env_var_name") and out and not _ENV_VAR_NAME.fullmatch(out):
        # Never echo the value: it is most likely the key itself.
        raise ConfigError(
            f"{key}: must be the name of an environment variable (letters, digits and _, "
            f"e.g. OPENAI_API_KEY), not the key itself; got a {len(out)}-character value"
        )
    allowed = meta.get("choices")
    if allowed is not None and out not in allowed:
        raise ConfigError(f"{key}: {out!r} is not one of {', '.join(map(repr, allowed))}")
    lo_hi = meta.get("bounds")
    if lo_hi is not None:
        lo, hi = lo_hi
        if (lo is not None and out < lo) or (hi is not None and out > hi):
            raise ConfigError(f"{key}: {out!r} is outside [{lo}, {hi}]")
    return out


def _build(cls: type[T], data: Mapping[str, Any], prefix: str = "") -> T:
    fields = {f.name: f for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    hints = typing.get_type_hints(cls)
    kwargs: dict[str, Any] = {}
    for raw_key, value in data.items():
        key = str(raw_key)
        path = f"{prefix}.{key}" if prefix else key
        if key in fields and fields[key].metadata.get("robot_copy"):
            raise ConfigError(
                f"{path}: moved to robot.{key} (one key per physical quantity: the simulator, "
                f"the map and the planner all read robot.{key})"
            )
        if path in REMOVED_KEYS:
            raise ConfigError(f"{path}: removed ({REMOVED_KEYS[path]}); delete it from the config")
        if key not in fields:
            close = difflib.get_close_matches(key, list(fields), n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise ConfigError(f"{path}: unknown key{hint}; allowed: {', '.join(sorted(fields))}")
        kwargs[key] = _convert(value, hints[key], path, fields[key].metadata)
    obj = cls(**kwargs)
    _check_cross(obj, prefix)
    return obj


def _role_default_backend(role: str) -> str:
    return typing.cast(RoleConfig, getattr(FoundationConfig(), role)).backend


def _build_role(role: str, data: Mapping[str, Any]) -> RoleConfig:
    """``foundation.<role>`` from a mapping: the class of its ``backend`` (default: the role's
    default backend), every other key checked against that class."""
    prefix = f"foundation.{role}"
    backend = data.get("backend", _role_default_backend(role))
    if not isinstance(backend, str):
        raise ConfigError(f"{prefix}.backend: expected a string, got {backend!r}")
    cls = role_config_class(role, backend)
    have = {f.name for f in dataclasses.fields(cls)}
    for raw_key in data:
        key = str(raw_key)
        if key not in have:
            close = difflib.get_close_matches(key, sorted(have), n=1)
            raise ConfigError(unknown_key_message(role, backend, key, close[0] if close else ""))
    return _build(cls, data, prefix)


def _check_cross(obj: Any, prefix: str) -> None:
    if isinstance(obj, RobotConfig) and obj.min_depth_m >= obj.max_depth_m:
        raise ConfigError(
            f"{prefix}.min_depth_m: {obj.min_depth_m} must be below max_depth_m {obj.max_depth_m}"
        )
    if isinstance(obj, Config) and isinstance(obj.foundation.propose, EmbeddingProposeConfig):
        # The embedding proposer defers some proposals by scoring them below the agent's commit
        # fraction (EmbeddingProposeConfig.DEFERRED_SCORES); a fraction at or below them would
        # have the agent go to a storage place or an acted-on thing as if it served the need.
        deferred = EmbeddingProposeConfig.DEFERRED_SCORES
        name, top = max(deferred.items(), key=lambda kv: kv[1])
        if obj.agent.proposal_commit_fraction <= top:
            raise ConfigError(
                f"agent.proposal_commit_fraction: {obj.agent.proposal_commit_fraction} must be "
                f"above {top}, the embedding proposer's {name} (its deferred proposals score "
                "below the commit fraction so that they are gone to only once nothing else is "
                "left to explore)"
            )
    if isinstance(obj, Config):  # checks that read the robot's copies, after they are filled
        p = obj.planner
        if p.squeeze_inflation_m >= p.agent_radius_m:
            raise ConfigError(
                f"planner.squeeze_inflation_m: {p.squeeze_inflation_m} must be below "
                f"robot.agent_radius_m {p.agent_radius_m}"
            )
        if p.squeeze_margin_m >= p.agent_radius_m - p.squeeze_inflation_m:
            raise ConfigError(
                f"planner.squeeze_margin_m: {p.squeeze_margin_m} must be below "
                f"robot.agent_radius_m - planner.squeeze_inflation_m "
                f"{p.agent_radius_m - p.squeeze_inflation_m:g}"
            )
    if isinstance(obj, PlannerConfig) and obj.stuck_min_steps > obj.stuck_window_steps:
        raise ConfigError(
            f"{prefix}.stuck_min_steps: {obj.stuck_min_steps} exceeds "
            f"stuck_window_steps {obj.stuck_window_steps}"
        )
    if isinstance(obj, MapConfig) and obj.local_size_m > obj.map_size_m:
        raise ConfigError(
            f"{prefix}.local_size_m: {obj.local_size_m} exceeds map_size_m {obj.map_size_m}"
        )


def config_from_dict(data: Mapping[str, Any] | None) -> Config:
    """Build and validate a :class:`Config` from a nested mapping (missing keys take defaults)."""
    if data is None:
        return Config()
    if not isinstance(data, Mapping):
        raise ConfigError(f"config must be a mapping at the top level, got {type(data).__name__}")
    return _build(Config, data)


def load_config(source: str | Path | Mapping[str, Any] | None = None) -> Config:
    """Load a config from a YAML file path or a mapping; ``None`` gives the defaults."""
    if source is None or isinstance(source, Mapping):
        return config_from_dict(source)
    path = Path(source)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"cannot read config file {str(path)!r}: {exc.strerror}") from exc
    try:
        from openfmnav.yaml_io import load_yaml  # refuses a key or section written twice

        data = load_yaml(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML: {exc}") from exc
    return config_from_dict(data or {})


def config_to_dict(cfg: Any) -> dict[str, Any]:
    """Plain nested dict of a config (tuples become lists), ready for YAML or JSON."""

    def plain(v: Any) -> Any:
        if dataclasses.is_dataclass(v) and not isinstance(v, type):
            return {
                f.name: plain(getattr(v, f.name))
                for f in dataclasses.fields(v)
                if not f.metadata.get("robot_copy")  # written once, under robot
            }
        if isinstance(v, tuple):
            return [plain(x) for x in v]
        return v

    return typing.cast(dict[str, Any], plain(cfg))


def dump_config(cfg: Config) -> str:
    """YAML text of ``cfg`` that :func:`load_config` reads back to an equal config."""
    return yaml.safe_dump(config_to_dict(cfg), sort_keys=False)


def replace_role(section: RoleConfig, role: str, **changes: Any) -> RoleConfig:
    """``section`` (of ``foundation.<role>``) with ``changes``, validated.

    A new ``backend`` starts from that backend's defaults and keeps the keys both backends
    have (``chain_of_thought``, ``top_k``); any other key must belong to the new backend.

    Raises
    ------
    ConfigError
        A backend that cannot serve ``role``, or a key it does not have.
    """
    data = _switch_backend(config_to_dict(section), role, changes.get("backend"))
    data.update(changes)
    return _build_role(role, data)


def _switch_backend(data: dict[str, Any], role: str, backend: Any) -> dict[str, Any]:
    # The old backend's own keys do not carry over to a new one; the shared ones do.
    if backend is None or backend == data.get("backend") or not isinstance(backend, str):
        return data
    cls = role_config_class(role, backend)
    have = {f.name for f in dataclasses.fields(cls)}
    return {k: v for k, v in data.items() if k in have}


def with_overrides(cfg: Config, overrides: Mapping[str, Any]) -> Config:
    """A copy of ``cfg`` with dotted-key overrides (``{"agent.seed": 3}``), validated.

    ``foundation.<role>.backend`` changes the section as :func:`replace_role` does, whatever
    the order of the overrides, so ``--set foundation.propose.backend=openai --set
    foundation.propose.model=gpt-4o`` works on any config.
    """
    data = config_to_dict(cfg)
    for role in ROLES:
        backend = overrides.get(f"foundation.{role}.backend")
        data["foundation"][role] = _switch_backend(data["foundation"][role], role, backend)
    for dotted, value in overrides.items():
        node = data
        *parents, leaf = dotted.split(".")
        for p in parents:
            if p not in node or not isinstance(node[p], dict):
                raise ConfigError(f"{dotted}: unknown section {p!r}")
            node = node[p]
        node[leaf] = value
    return config_from_dict(data)
