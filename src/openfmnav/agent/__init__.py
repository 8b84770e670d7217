"""The OpenFMNav agent: the paper's Algorithm 1, composed from injected parts.

The agent never imports a simulator. A robot (or the evaluation harness) drives it with::

    agent.reset("I'm exhausted, I need to lie down")
    while True:
        action, info = agent.act(observation)   # observation: openfmnav.types.Observation
        ...

One step of :meth:`OpenFMNavAgent.act` (Algorithm 1 of Kuang et al. 2024):

1. with probability ``discover_frequency`` (σ, seeded generator) ask the Discoverer for new
   objects and new proposals;
2. prompt = prior ∪ proposed ∪ discovered objects; the Perceiver detects them and the VSSM is
   updated with the detections;
3. if a proposed object is on the map with score ≥ ``detection_threshold`` the goal is that
   object and the planner stops in front of it;
4. otherwise every ``reason_interval`` (δ) steps the frontiers are described and scored by the
   Reasoner and the best one becomes the goal; in between the goal is kept. The goal is replaced
   early when it is reached, explored, vanished or unreachable (recorded as the decision's
   ``reason``).

Everything the agent does that is not the plain method (a reply that did not parse, no frontier,
an unreachable goal, ...) is named in :attr:`StepInfo.fallbacks` and counted in
:meth:`OpenFMNavAgent.episode_record`.

Memory across goals in one house: :meth:`OpenFMNavAgent.new_task` begins the next goal keeping
the map and the verification evidence; :meth:`OpenFMNavAgent.save_map` and
:meth:`OpenFMNavAgent.load_map` keep them in a file between sessions (:mod:`.memory`).

Model-call economy: the Reasoner is not called when the set of frontier descriptions is the same
as at its last call, or a part of it (a frontier was set aside); the scores of that call are
reused (``reason_skipped`` in the record). Replies are also cached on disk by the roles.
"""

from openfmnav.agent.contracts import (
    ABLATIONS as AGENT_ABLATIONS,
)
from openfmnav.agent.contracts import (
    OBJECT_RETRY_STEPS,
    REACHED_RADIUS_M,
    UNREACHABLE_RADIUS_M,
    Agent,
    FrontierLike,
    MapInstanceLike,
    MapLike,
    NavParts,
    PlannerLike,
    PlanResultLike,
    RolesLike,
    reset_accepts_seed,
)
from openfmnav.agent.core import OpenFMNavAgent
from openfmnav.agent.memory import ContinuingAgent

#: Ablations a run may name. The agent's own (:data:`AGENT_ABLATIONS`) and ``memory``, which
#: the runner applies, not the agent: at every goal of a sequence the agent is reset (empty
#: map) instead of continuing with :meth:`OpenFMNavAgent.new_task`
#: (:mod:`openfmnav.eval.sequence_run`; sequence runs only).
RUN_ABLATIONS: tuple[str, ...] = ("memory",)
ABLATIONS: tuple[str, ...] = (*AGENT_ABLATIONS, *RUN_ABLATIONS)

__all__ = [
    "ABLATIONS",
    "AGENT_ABLATIONS",
    "RUN_ABLATIONS",
    "OBJECT_RETRY_STEPS",
    "REACHED_RADIUS_M",
    "UNREACHABLE_RADIUS_M",
    "Agent",
    "ContinuingAgent",
    "FrontierLike",
    "MapInstanceLike",
    "MapLike",
    "NavParts",
    "PlanResultLike",
    "RolesLike",
    "OpenFMNavAgent",
    "PlannerLike",
    "reset_accepts_seed",
]
