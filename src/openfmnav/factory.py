"""One factory: a :class:`~openfmnav.config.Config` in, an agent (by name, with ablations) or the
embedded simulator out.

* :func:`make_agent` ``(name, config, ablations=())``: ``openfmnav`` (the paper's method),
  ``fbe`` (frontier-based exploration, Yamauchi 1997) or ``random``.
* :func:`make_env` ``(config)``: the embedded MuJoCo simulator.
* :func:`build_env_and_agent` ``(spec)``: what evaluation workers call (see
  :class:`openfmnav.eval.runner.RunSpec`).

Ablations (the paper's Table 2): ``discovery`` (no DiscoverVLM), ``scoring`` (no frontier
rating: nearest frontier), ``cot`` (no chain-of-thought in any role); also ``verification`` (no
target verification before STOP) and ``memory`` (runs of goal sequences only: the runner resets
the agent at every goal; the agent itself is built as without it).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from openfmnav.agent import (
    ABLATIONS,
    RUN_ABLATIONS,
    Agent,
    FrontierLike,
    NavParts,
    OpenFMNavAgent,
    RolesLike,
)
from openfmnav.config import Config, FoundationConfig, config_from_dict

if TYPE_CHECKING:
    from openfmnav.envs.base import NavEnv
    from openfmnav.exploration import Frontier
    from openfmnav.foundation.build import Roles
    from openfmnav.mapping import VSSM
    from openfmnav.types import Pose

AGENTS: tuple[str, ...] = ("openfmnav", "fbe", "random")


def check_agent(
    name: str, ablations: Sequence[str] = (), *, sequences: bool | None = False
) -> None:
    """Raise ValueError for an unknown agent or ablation, or ablations of a baseline.

    ``sequences``: whether the run is of goal sequences; ``memory`` is refused when it is not
    (False, the default: ``run`` runs one episode). None leaves that to the runner
    (:func:`openfmnav.eval.sequence_run.check_units`, once the episodes are loaded).
    """
    if name not in AGENTS:
        raise ValueError(f"unknown agent {name!r} (allowed: {', '.join(AGENTS)})")
    for a in ablations:
        if a not in ABLATIONS:
            raise ValueError(f"unknown ablation {a!r} (allowed: {', '.join(ABLATIONS)})")
    if ablations and name != "openfmnav":
        raise ValueError(f"ablations apply to the openfmnav agent only, not {name!r}")
    if sequences is False and "memory" in ablations:
        raise ValueError(
            "--ablate memory (reset the map at every goal) needs a run of goal sequences "
            "(eval --episodes sim-seq, or a sequence file), not a single episode"
        )


def foundation_config(config: Config, ablations: Sequence[str] = ()) -> FoundationConfig:
    """The foundation config with the ablations applied (``cot``: no chain-of-thought)."""
    fc = config.foundation
    if "cot" in ablations:
        # Only the backends that think aloud have the key (the ``none`` stand-ins do not).
        sections = {role: getattr(fc, role) for role in ("propose", "discover", "reason")}
        fc = dataclasses.replace(
            fc,
            **{
                role: dataclasses.replace(s, chain_of_thought=False)
                for role, s in sections.items()
                if hasattr(s, "chain_of_thought")
            },
        )
    return fc


def make_roles(config: Config, ablations: Sequence[str] = ()) -> Roles:
    """The four foundation roles for ``config`` (lazy: nothing loads before first use)."""
    from openfmnav.foundation import build_roles

    fc = foundation_config(config, ablations)
    return build_roles(fc, room_off_fit=config.agent.room_off_fit)


def clear_blocked_near(vssm: VSSM, pose: Pose, radius_m: float = 0.6) -> int:
    """``NavParts.unstick``: :meth:`openfmnav.mapping.VSSM.clear_collisions_near` at the pose;
    if nothing there was left to clear, every collision mark on the map. Returns the number of
    cells cleared.

    The marks of a bump in a doorway the agent has since left can seal the room it is in
    (dev5-0037: marks 4 m away closed a 0.55 m opening, and the agent turned in place for 400
    steps); when there is no path to any goal and nothing near the agent to forget, the marks
    elsewhere are the likeliest cause.
    """
    cleared = vssm.clear_collisions_near(pose.xy, radius_m)
    if cleared:
        return cleared
    grid = vssm.grid
    whole = (grid.rows + grid.cols) * grid.cell_m
    return vssm.clear_collisions_near(pose.xy, whole, body_radius_m=0.0)


def make_nav_parts(config: Config) -> NavParts[VSSM]:
    """VSSM, frontiers and the FMM planner of :mod:`openfmnav.mapping`,
    :mod:`openfmnav.exploration` and :mod:`openfmnav.planning`."""
    from openfmnav.exploration import Frontier, find_frontiers, frontier_is_open
    from openfmnav.mapping import VSSM
    from openfmnav.planning import ObjectGoal, Planner, PointGoal

    planner = Planner(config.planner, hfov_deg=config.sim.hfov_deg)
    radius = config.planner.agent_radius_m

    def frontiers(vssm: VSSM, pose: Pose) -> list[Frontier]:
        return find_frontiers(
            vssm,
            pose,
            config.exploration,
            agent_radius_m=radius,
            threshold=config.agent.detection_threshold,
        )

    def frontier_open(vssm: VSSM, frontier: FrontierLike) -> bool:
        # The frontiers the agent holds are those ``frontiers`` above returned.
        assert isinstance(frontier, Frontier)
        return frontier_is_open(vssm, frontier)

    return NavParts(
        new_map=lambda center: VSSM(config.map, center_xy=center),
        find_frontiers=frontiers,
        planner=planner,
        point_goal=lambda f: PointGoal((f.goal_xy[0], f.goal_xy[1])),
        object_goal=lambda inst: ObjectGoal(inst.label, inst.cells),
        frontier_open=frontier_open,
        scan_steps=max(1, round(360.0 / config.sim.turn_deg)),
        unstick=clear_blocked_near,
    )


def make_agent(
    name: str,
    config: Config | None = None,
    *,
    ablations: Sequence[str] = (),
    roles: RolesLike | None = None,
) -> Agent:
    """An agent following :class:`openfmnav.agent.Agent`.

    Parameters
    ----------
    name : {"openfmnav", "fbe", "random"}
    config : Config, optional
        Default :class:`Config()` (offline defaults).
    ablations : sequence of str
        For ``openfmnav`` only; see :data:`openfmnav.agent.ABLATIONS`.
    roles : Roles, optional
        Prebuilt foundation roles (default: :func:`make_roles`).

    Raises
    ------
    ValueError
        Unknown agent or ablation name.
    """
    config = config or Config()
    check_agent(name, ablations, sequences=None)
    # ``memory`` is the runner's (it resets the agent at every goal), not the agent's.
    ablations = tuple(a for a in ablations if a not in RUN_ABLATIONS)
    if name == "openfmnav":
        roles = roles if roles is not None else make_roles(config, ablations)
        return OpenFMNavAgent(
            roles,
            config.agent,
            nav=make_nav_parts(config),
            ablations=ablations,
            step_budget=config.sim.max_steps,
        )
    from openfmnav.agent import baselines

    if name == "fbe":
        roles = roles if roles is not None else make_roles(config)
        return baselines.FBEAgent(roles.perceiver, config, vlm=roles.verifier)
    return baselines.RandomAgent(seed=config.agent.seed, max_steps=config.sim.max_steps)


def make_env(config: Config | None = None) -> NavEnv:
    """The embedded simulator (:class:`openfmnav.envs.sim.SimEnv`), with the sensor errors of
    ``foundation.percept.profile`` where ``sim.depth_noise_m`` / ``sim.pose_drift_m_per_m``
    are not set (:func:`openfmnav.foundation.profiles.resolve_sim`)."""
    try:
        from openfmnav.envs.sim import SimEnv
    except ImportError:  # the package may not re-export it
        from openfmnav.envs.sim.env import SimEnv
    from openfmnav.foundation.profiles import resolve_sim

    return SimEnv(resolve_sim(config or Config()))


def build_env_and_agent(spec: Any) -> tuple[Any, Any]:
    """Runner builder: the simulator and the agent named by ``spec`` (a ``RunSpec``)."""
    config = config_from_dict(dict(spec.config))
    return make_env(config), make_agent(spec.agent, config, ablations=tuple(spec.ablations))


__all__ = [
    "AGENTS",
    "build_env_and_agent",
    "check_agent",
    "foundation_config",
    "make_agent",
    "make_env",
    "make_nav_parts",
    "make_roles",
]
