"""The agent's contract and the navigation parts it is given (protocols, :class:`NavParts`).

Also the small shared pieces of the agent package: the goal record, label helpers, the
ablation names and the distances that set frontiers and objects aside.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Generic, Protocol, TypeVar, runtime_checkable

import numpy as np

from openfmnav.tuning import tuned, tuned_int
from openfmnav.types import (
    Action,
    AreaDescription,
    Detection,
    Observation,
    Pose,
    StepInfo,
    TargetObject,
)

if TYPE_CHECKING:
    from openfmnav.foundation.roles import Discoverer, Perceiver, Proposer, Reasoner, Verifier

# Around the goal of a frontier found unreachable (or reached), new frontiers are set aside.
UNREACHABLE_RADIUS_M = tuned("contracts.unreachable_radius_m")
REACHED_RADIUS_M = tuned("contracts.reached_radius_m")
# An object the planner found unreachable is tried again after this many steps (the map
# around it will have grown).
OBJECT_RETRY_STEPS = tuned_int("contracts.object_retry_steps")

ABLATIONS: tuple[str, ...] = ("discovery", "scoring", "cot", "verification")
"""Names accepted by ``OpenFMNavAgent(ablations=...)``:

* ``discovery``: no DiscoverVLM calls (prompt = prior ∪ proposed).
* ``scoring``: the Reasoner does not rate frontiers; the nearest frontier is taken (the
  Reasoner protocol has no "choose one" call, so "w/o scoring" here means "w/o the rating
  step": frontier choice falls back to geometry, everything else unchanged).
* ``cot``: no chain-of-thought: the proposer's thought is not passed to the Reasoner (the
  factory also turns ``chain_of_thought`` off in the roles' configs).
* ``verification``: no target verification (:mod:`openfmnav.verification.verifier`): the agent stops
  at the first proposed object on the map, as in Algorithm 1.
"""


@runtime_checkable
class Agent(Protocol):
    """What the evaluation harness (and a robot) drives. FBE and Random follow it too."""

    def reset(self, instruction: str, *, target_categories: Sequence[str] | None = None) -> None:
        """Start an episode. ``target_categories`` is only used by baselines that need it."""
        ...

    def act(self, observation: Observation) -> tuple[Action, StepInfo]:
        """The next action for ``observation`` and what was decided at this step."""
        ...

    def episode_record(self) -> dict[str, Any]:
        """JSON-able account of the episode so far (proposals, decisions, usage, fallbacks)."""
        ...


# ----------------------------------------------------------------------------------------------
# The navigation parts the agent is given (structural types; the real ones are in
# openfmnav.mapping, openfmnav.exploration and openfmnav.planning, wired in openfmnav.factory).


class MapInstanceLike(Protocol):
    """One object on the map (:class:`openfmnav.mapping.vssm.MapInstance`)."""

    @property
    def label(self) -> str: ...

    @property
    def center_xy(self) -> tuple[float, float]: ...

    @property
    def cells(self) -> np.ndarray: ...


class MapLike(Protocol):
    """The part of :class:`openfmnav.mapping.VSSM` the agent uses."""

    @property
    def labels(self) -> Sequence[str]: ...

    def add_channel(self, label: str) -> object: ...

    def update(self, observation: Observation, detections: Sequence[Detection]) -> object: ...

    def instances(self, label: str, threshold: float) -> Sequence[MapInstanceLike]: ...


class FrontierLike(Protocol):
    """One frontier (:class:`openfmnav.exploration.Frontier`)."""

    @property
    def id(self) -> int: ...

    @property
    def goal_xy(self) -> tuple[float, float]: ...

    @property
    def distance_m(self) -> float: ...

    @property
    def description(self) -> str: ...

    @property
    def area(self) -> AreaDescription: ...

    @property
    def labels(self) -> tuple[str, ...]: ...

    @property
    def cells(self) -> np.ndarray: ...


class PlanResultLike(Protocol):
    """What the planner decided at one step (:class:`openfmnav.planning.PlanResult`)."""

    @property
    def action(self) -> Action: ...

    @property
    def reached(self) -> bool: ...

    @property
    def unreachable(self) -> bool: ...

    @property
    def collision(self) -> bool: ...


MapT = TypeVar("MapT", bound=MapLike)
MapT_contra = TypeVar("MapT_contra", bound=MapLike, contravariant=True)

NavGoal = Any
"""A goal as the planner expects it (``point_goal`` / ``object_goal`` make it; the agent only
passes it back to ``planner.act``). Opaque to the agent, so not narrowed here."""


class PlannerLike(Protocol[MapT_contra]):
    """The part of :class:`openfmnav.planning.Planner` the agent uses."""

    def reset(self) -> None: ...

    def act(
        self, vssm: MapT_contra, observation: Observation, goal: NavGoal | None
    ) -> PlanResultLike: ...


class RolesLike(Protocol):
    """The foundation roles the agent calls (:class:`openfmnav.foundation.Roles`)."""

    @property
    def proposer(self) -> Proposer: ...

    @property
    def discoverer(self) -> Discoverer: ...

    @property
    def perceiver(self) -> Perceiver: ...

    @property
    def reasoner(self) -> Reasoner: ...

    @property
    def verifier(self) -> Verifier | None: ...

    def reset(self, seed: int | None = None) -> None: ...

    def snapshot(self) -> Mapping[str, Any]: ...


@dataclass
class NavParts(Generic[MapT]):
    """The map, frontier and planner pieces of the agent, injected so the loop stays testable.

    Generic in the map type: the frontier finder and the planner read more of the map than the
    agent does (:class:`MapLike`), so the parts agree on one concrete map (the VSSM).

    Attributes
    ----------
    new_map : callable
        ``new_map(center_xy) -> MapT``: an empty VSSM centred on the first pose (world m).
    find_frontiers : callable
        ``find_frontiers(vssm, pose) -> list[Frontier]``; each frontier has ``goal_xy`` (world
        m), ``distance_m``, ``labels``, ``area`` (an :class:`~openfmnav.types.AreaDescription`
        of the labels, the record the Reasoner is given), ``description`` (its text) and
        ``cells`` ((N, 2) int (row, col) of the map).
    planner : PlannerLike
        ``act(vssm, observation, goal)`` returns a result with ``action``, ``reached``,
        ``unreachable`` and ``collision``.
    point_goal : callable
        ``point_goal(frontier) -> goal`` as the planner expects it.
    object_goal : callable
        ``object_goal(instance) -> goal`` for a map instance (its cells).
    frontier_open : callable or None
        ``frontier_open(vssm, frontier) -> bool``: whether the frontier still borders unexplored
        space. ``None`` means "assume it is open until the planner reports it reached".
    scan_steps : int
        Turns of a full circle (360° / turn angle), for ``AgentConfig.initial_scan``.
    unstick : callable or None
        ``unstick(vssm, pose) -> int``: forget collision evidence around the agent when the
        planner finds no path to any goal from where it stands (the marks of earlier bumps can
        close a doorway on the map); returns the number of cells cleared.
    """

    new_map: Callable[[tuple[float, float]], MapT]
    find_frontiers: Callable[[MapT, Pose], Sequence[FrontierLike]]
    planner: PlannerLike[MapT]
    point_goal: Callable[[FrontierLike], NavGoal]
    object_goal: Callable[[MapInstanceLike], NavGoal]
    frontier_open: Callable[[MapT, FrontierLike], bool] | None = None
    scan_steps: int = 12
    unstick: Callable[[MapT, Pose], int] | None = None


@dataclass
class _Goal:
    kind: str  # "object" or "frontier"
    xy: tuple[float, float]
    label: str | None
    nav: NavGoal
    source: FrontierLike | MapInstanceLike
    since_step: int
    reason: str
    area: AreaDescription | None = None  # a frontier goal's area (``label`` is its text)


def _label_text(obj: TargetObject) -> str:
    return obj.text


def reset_accepts_seed(agent: Any) -> bool:
    """Whether ``agent.reset`` takes a ``seed`` keyword (the harness passes one if so)."""
    try:
        params = inspect.signature(agent.reset).parameters
    except (TypeError, ValueError):
        return False
    return "seed" in params or any(p.kind is p.VAR_KEYWORD for p in params.values())
