"""The configuration's sections: one frozen dataclass per part of the package, and the field
metadata helpers (``bounds``, ``choices``, ``env_var_name``, ``robot_copy``) their validation reads.
The ``foundation`` section and its per-backend role sections are in :mod:`openfmnav.config_roles`.

:mod:`openfmnav.config` assembles them into :class:`openfmnav.config.Config` and loads, checks
and writes the tree; import from there. Each section belongs to one part of the package; add
fields to your own section only.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, TypeVar

T = TypeVar("T")

PRIOR_OBJECTS: tuple[str, ...] = (
    "chair",
    "bed",
    "plant",
    "toilet",
    "tv",
    "couch",
    "desk",
    "refrigerator",
    "sink",
    "bathtub",
    "shower",
    "towel",
    "painting",
    "trashcan",
    "stairs",
)


class ConfigError(ValueError):
    """A configuration value that is missing, misspelt, mistyped or out of range."""


def choices(*allowed: str) -> dict[str, Any]:
    """Field metadata restricting a string field to ``allowed``."""
    return {"choices": tuple(allowed)}


def env_var_name() -> dict[str, Any]:
    """Field metadata: the string must be empty or an environment variable's name."""
    return {"env_var_name": True}


class _EnvVarName:
    """``fullmatch(text)``: whether ``text`` is a variable's name and not a pasted key.

    Kept in the shape of the regex it replaced (``config.py`` calls ``fullmatch``); the check
    itself is :func:`openfmnav.redact.is_env_var_name`, which also refuses key-shaped names
    (``hf_...``, ``AIza...``, long mixed tokens) that a plain identifier pattern lets through.
    """

    @staticmethod
    def fullmatch(text: str) -> bool:
        from openfmnav.redact import is_env_var_name

        return is_env_var_name(text)


_ENV_VAR_NAME = _EnvVarName()


def robot_copy() -> dict[str, Any]:
    """Field metadata: a copy of the ``robot`` key of the same name (not a key of its own)."""
    return {"robot_copy": True}


def _robot_copies(cls: type) -> tuple[str, ...]:
    return tuple(f.name for f in dataclasses.fields(cls) if f.metadata.get("robot_copy"))


def bounds(lo: float | None = None, hi: float | None = None) -> dict[str, Any]:
    """Field metadata bounding a numeric field to ``[lo, hi]``."""
    return {"bounds": (lo, hi)}


@dataclass(frozen=True)
class RobotConfig:
    """The robot's body, actions and camera: one key per physical quantity.

    The simulator, the map and the planner all read these. Their sections hold copies filled
    from here at load (the fields marked ``robot_copy``): ``sim.turn_deg`` and the like are not
    keys of their own, and a config that sets one is refused with the name of the ``robot``
    key, so a robot that turns 45° can never be planned for as one that turns 30°.
    """

    # Habitat ObjectNav / OpenFMNav defaults.
    agent_radius_m: float = field(default=0.18, metadata=bounds(0.01, 2.0))
    # Obstacles are inflated by agent_radius_m + this for planning, and a forward step is only
    # taken if no obstacle cell centre is closer than that to the body centre.
    inflation_margin_m: float = field(default=0.02, metadata=bounds(0.0, 1.0))
    forward_step_m: float = field(default=0.25, metadata=bounds(0.01, 5.0))
    turn_deg: float = field(default=30.0, metadata=bounds(1.0, 180.0))
    tilt_deg: float = field(default=30.0, metadata=bounds(1.0, 90.0))
    max_tilt_deg: float = field(default=60.0, metadata=bounds(0.0, 90.0))
    camera_height_m: float = field(default=0.88, metadata=bounds(0.1, 3.0))
    hfov_deg: float = field(default=79.0, metadata=bounds(1.0, 179.0))
    # Depth readings outside [min_depth_m, max_depth_m] are "no reading".
    min_depth_m: float = field(default=0.5, metadata=bounds(0.0, 100.0))
    max_depth_m: float = field(default=5.0, metadata=bounds(0.1, 100.0))


@dataclass(frozen=True)
class SimConfig:
    """Embedded simulator and sensor settings (Habitat ObjectNav defaults)."""

    width_px: int = field(default=640, metadata=bounds(16, 4096))
    height_px: int = field(default=480, metadata=bounds(16, 4096))
    # Copies of robot.* (filled at load; not keys of this section, see RobotConfig).
    hfov_deg: float = field(default=79.0, metadata=robot_copy())
    camera_height_m: float = field(default=0.88, metadata=robot_copy())
    min_depth_m: float = field(default=0.5, metadata=robot_copy())
    max_depth_m: float = field(default=5.0, metadata=robot_copy())
    agent_radius_m: float = field(default=0.18, metadata=robot_copy())
    inflation_margin_m: float = field(default=0.02, metadata=robot_copy())
    forward_step_m: float = field(default=0.25, metadata=robot_copy())
    turn_deg: float = field(default=30.0, metadata=robot_copy())
    tilt_deg: float = field(default=30.0, metadata=robot_copy())
    max_tilt_deg: float = field(default=60.0, metadata=robot_copy())
    max_steps: int = field(default=500, metadata=bounds(1, 100000))
    success_distance_m: float = field(default=0.1, metadata=bounds(0.0, 10.0))
    view_point_radius_m: float = field(default=1.0, metadata=bounds(0.0, 10.0))
    # Sensor errors of the observation (never of the true pose used for metrics). Depth gets
    # Gaussian noise of sd depth_noise_m * (depth / 1 m)^2; the observed position drifts by
    # about pose_drift_m_per_m per metre travelled. None: from foundation.percept.profile
    # (resolved by openfmnav.foundation.profiles.resolve_sim when the env is made; 0 under
    # "perfect"); a SimEnv given None directly treats it as 0.
    depth_noise_m: float | None = field(default=None, metadata=bounds(0.0, 1.0))
    pose_drift_m_per_m: float | None = field(default=None, metadata=bounds(0.0, 1.0))


@dataclass(frozen=True)
class MapConfig:
    """VSSM geometry, depth projection and score fusion."""

    # Source: scaffold default (ce75ea1), not swept.
    cell_m: float = field(default=0.05, metadata=bounds(0.005, 1.0))
    # Source: scaffold default (ce75ea1), not swept.
    map_size_m: float = field(default=48.0, metadata=bounds(1.0, 1000.0))
    # Source: scaffold default (ce75ea1), not swept.
    local_size_m: float = field(default=24.0, metadata=bounds(1.0, 1000.0))
    # Source: scaffold default (ce75ea1), not swept.
    obstacle_min_height_m: float = field(default=0.25, metadata=bounds(0.0, 3.0))
    # Source: scaffold default (ce75ea1), not swept.
    obstacle_above_camera_m: float = field(default=0.5, metadata=bounds(0.0, 3.0))
    # Copies of robot.min_depth_m / max_depth_m: readings outside are "no reading".
    min_depth_m: float = field(default=0.5, metadata=robot_copy())
    max_depth_m: float = field(default=5.0, metadata=robot_copy())
    # Copy of robot.agent_radius_m: the agent's footprint is marked explored at every frame.
    agent_radius_m: float = field(default=0.18, metadata=robot_copy())
    # Every depth_stride-th pixel (rows and columns) is projected for geometry.
    # Source: hand-set (559a294), not swept.
    depth_stride: int = field(default=4, metadata=bounds(1, 64))
    # Rays with depth beyond max_depth_m (or +inf) carve free space out to max range.
    # Source: hand-set (559a294), not swept.
    carve_beyond_range: bool = True
    # Cells carved free again this many times lose a stale obstacle mark (0 disables clearing).
    # Source: hand-set (559a294), not swept.
    obstacle_clear_views: int = field(default=3, metadata=bounds(0, 1000))
    # Score fusion: re-observed cells without a detection are multiplied by score_decay; a
    # repeated detection s on a cell with score S gives max(s, S + (1 - S) * s * reinforce).
    # Source: hand-set (559a294), not swept.
    score_decay: float = field(default=0.6, metadata=bounds(0.0, 1.0))
    # Source: hand-set (559a294), not swept.
    score_reinforce: float = field(default=0.3, metadata=bounds(0.0, 1.0))
    # Obstacle points at least this high mark a cell "tall" (walls, wardrobes): tall cells block
    # the line of sight on the map, lower furniture (a TV stand, a bed) does not.
    # Source: hand-set (a624e9f), not swept.
    tall_height_m: float = field(default=1.1, metadata=bounds(0.0, 5.0))
    # Detection masks are eroded by this many pixels before projection (edge bleeding).
    # Source: hand-set (559a294), not swept.
    mask_erode_px: int = field(default=1, metadata=bounds(0, 50))
    # Relocalization (openfmnav.mapping.relocalize): each frame's tall obstacle points are
    # matched to those mapped before, at whole-cell shifts up to relocalize_window_cells; the
    # best shift corrects the odometry position if it scores relocalize_margin better than none.
    # Off by default: measured on a few realistic sequences only, and in the box world of the
    # tests (exact depth, no drift) it still shifts the pose along walls (docs/architecture.md).
    # Source: hand-set (this version): window 2 cells (10 cm) is 5 m of driving at the
    # realistic profile's 2% drift; margin 0.2 chosen over 0.1 and 0.3 in the simulator box
    # room (drift 0, 2, 5, 10%) and the analytic box world of the tests (no drift).
    relocalize: bool = False
    relocalize_window_cells: int = field(default=2, metadata=bounds(0, 20))
    relocalize_margin: float = field(default=0.2, metadata=bounds(0.0, 10.0))


@dataclass(frozen=True)
class ExplorationConfig:
    """Frontier extraction and description."""

    # Source: scaffold default (ce75ea1), not swept.
    description_radius_m: float = field(default=1.0, metadata=bounds(0.0, 10.0))
    # Source: hand-set (559a294), not swept.
    min_frontier_cells: int = field(default=8, metadata=bounds(1, 100000))
    # Frontier clusters longer than this are split into pieces of about this size.
    # Source: hand-set (559a294), not swept.
    max_frontier_m: float = field(default=3.0, metadata=bounds(0.1, 100.0))
    # Geodesic distances to frontiers are computed on cells this many times coarser.
    # Source: hand-set (559a294), not swept.
    distance_downsample: int = field(default=4, metadata=bounds(1, 16))
    # Unexplored pockets enclosed by explored space and obstacles, up to this area (m²), make
    # no frontier: the floor hidden behind a bed or a couch from every view so far (explored
    # space ends at the nearest obstacle of each bearing). The agent saw over the furniture
    # (any object there would have been detected) and nothing leads on from the pocket, yet
    # such frontiers took a large share of the step budget (sim-val-v2-0019: most decisions
    # from step 250 on were "This area contains bed."). 0 keeps every frontier.
    # Source: hand-set from sim-val-v2-0019's bed pockets (c1aad47), not swept.
    max_pocket_m2: float = field(default=1.0, metadata=bounds(0.0, 100.0))


@dataclass(frozen=True)
class PlannerConfig:
    """Fast-marching planner and discrete controller."""

    # STOP when the agent centre is within stop_distance_m (euclidean) of the nearest cell of
    # an object goal, with a free line of sight and the object in view (Habitat success: within
    # 0.1 m of a navigable view point less than 1.0 m from the object, in the object's room, so
    # aim well inside). When no traversible cell is that close (an object on a desk, behind
    # furniture) or the agent makes no progress, the distance is relaxed in steps up to
    # max_stop_distance_m.
    # Source: scaffold default (ce75ea1), inside Habitat's 1 m view points; not swept.
    stop_distance_m: float = field(default=0.5, metadata=bounds(0.0, 10.0))
    # Source: hand-set (9431cf9; relaxed in steps from stop_distance_m), not swept.
    max_stop_distance_m: float = field(default=0.9, metadata=bounds(0.0, 10.0))
    # When the path to the nearest stop is longer than detour_check_m, the farther stops are
    # tried too and the nearest one whose path is within detour_slack_m of the shortest wins
    # (a TV on its stand: the 0.5 m stop may be reachable only round the stand).
    # Source: hand-set (6849f62, the TV on its stand), not swept.
    detour_check_m: float = field(default=2.0, metadata=bounds(0.0, 1000.0))
    # Source: hand-set (6849f62), not swept.
    detour_slack_m: float = field(default=1.0, metadata=bounds(0.0, 1000.0))
    # A point goal (frontier) counts as reached within this distance.
    # Source: hand-set (559a294), not swept.
    point_reach_m: float = field(default=0.5, metadata=bounds(0.0, 10.0))
    # Copies of robot.* (filled at load; not keys of this section, see RobotConfig).
    agent_radius_m: float = field(default=0.18, metadata=robot_copy())
    inflation_margin_m: float = field(default=0.02, metadata=robot_copy())
    forward_step_m: float = field(default=0.25, metadata=robot_copy())
    turn_deg: float = field(default=30.0, metadata=robot_copy())
    tilt_deg: float = field(default=30.0, metadata=robot_copy())
    # Fast marching runs on cells this many times coarser than the map (2: 10 cm).
    # Source: hand-set (559a294), not swept.
    plan_downsample: int = field(default=2, metadata=bounds(1, 16))
    # A MOVE_FORWARD whose pose moved less than this was a collision.
    # Source: hand-set (559a294), not swept.
    collision_move_m: float = field(default=0.05, metadata=bounds(0.0, 1.0))
    # Give up on a goal (report unreachable) after this many steps without progress (an object
    # goal first relaxes its stop distance, any goal then its clearance to agent_radius_m,
    # each after this many steps again).
    # Source: hand-set (559a294), not swept.
    stuck_steps: int = field(default=25, metadata=bounds(1, 100000))
    # Pacing: a goal pursued for pace_steps steps in a row (away from an object goal) while the
    # agent stayed within pace_extent_m (bounding box side) is reported unreachable. A map
    # that changes with the view can make the plan lead back and forth between two spots, the
    # goal distance jumping at each (read as a wall found, then as progress), so stuck_steps
    # never counts up (dev5-0044: 300 steps over 1 m). 0 turns the check off.
    # Source: hand-set (6ab8ac1, from dev5-0044's 300 steps over 1 m), not swept.
    pace_steps: int = field(default=48, metadata=bounds(0, 100000))
    # Source: hand-set (6ab8ac1), not swept.
    pace_extent_m: float = field(default=1.25, metadata=bounds(0.0, 100.0))
    # LOOK_DOWN when the floor ahead is unexplored, at most once per this many steps.
    # Source: hand-set (559a294), not swept.
    look_cooldown_steps: int = field(default=15, metadata=bounds(0, 100000))
    # Turn to face an object goal before STOP so that it is in sight: the object must lie
    # within hfov / 2 - face_margin_deg of the heading.
    # Source: hand-set (559a294), not swept.
    face_object_on_stop: bool = True
    # Source: hand-set (a key since the planner split d4002ba), not swept.
    face_margin_deg: float = field(default=10.0, metadata=bounds(0.0, 90.0))
    # Distance field: the crop holds the agent, the goal and the explored box plus
    # crop_margin_m; the field is recomputed when the agent comes within replan_edge_m of the
    # crop's edge.
    # Source: hand-set (a key since d4002ba), not swept.
    crop_margin_m: float = field(default=2.0, metadata=bounds(0.0, 100.0))
    # Source: hand-set (a key since d4002ba), not swept.
    replan_edge_m: float = field(default=0.5, metadata=bounds(0.0, 100.0))
    # No path at full inflation: plan at agent_radius_m, then at agent_radius_m minus
    # squeeze_inflation_m (the map's obstacle cells are up to a cell larger than the objects).
    # Source: hand-set (a key since d4002ba), not swept.
    squeeze_inflation_m: float = field(default=0.04, metadata=bounds(0.0, 1.0))
    # No free heading at full clearance: accept squeeze_margin_m less body clearance rather
    # than freeze (a collision, if any, marks the real obstacle).
    # Source: hand-set (a key since d4002ba), not swept.
    squeeze_margin_m: float = field(default=0.06, metadata=bounds(0.0, 1.0))
    # Boxed in (no free heading even then) after this many collisions in a row: unreachable.
    # Source: hand-set (a key since d4002ba), not swept.
    boxed_in_collisions: int = field(default=3, metadata=bounds(1, 100000))
    # Inside an object's goal region without sight of it: that part of the region (within
    # bad_source_radius_m) is left out and the field recomputed.
    # Source: hand-set (a key since d4002ba), not swept.
    bad_source_radius_m: float = field(default=0.6, metadata=bounds(0.0, 10.0))
    # Progress: the goal distance dropped by progress_m below the best so far; a recomputed
    # field putting the goal wall_found_m farther than the best is new knowledge (a wall was
    # found) and restarts the count from there.
    # Source: hand-set (a key since d4002ba), not swept.
    progress_m: float = field(default=0.2, metadata=bounds(0.0, 10.0))
    # Source: hand-set (a key since d4002ba), not swept.
    wall_found_m: float = field(default=0.5, metadata=bounds(0.0, 100.0))
    # A heading costs the field value at the end of its step plus turn_cost_steps of a
    # forward step per turn needed (a turn costs a step: price it at a fraction of one).
    # Source: hand-set (a key since d4002ba), not swept.
    turn_cost_steps: float = field(default=0.15, metadata=bounds(0.0, 10.0))
    # Right after a turn, the other direction is taken only for angles beyond this (no
    # oscillation).
    # Source: hand-set (a key since d4002ba), not swept.
    turn_hysteresis_deg: float = field(default=45.0, metadata=bounds(0.0, 180.0))
    # Backtracking: stuck means at least stuck_collisions collisions in the last
    # stuck_window_steps steps (of at least stuck_min_steps) without leaving a disc of
    # stuck_spread_m; the agent then retraces up to backtrack_steps forward steps of its
    # trail (the newest trail_length breadcrumbs) and avoids a disc of avoid_radius_m round
    # the spot while the goal lasts.
    # Source: hand-set (a key since d4002ba), not swept.
    stuck_window_steps: int = field(default=16, metadata=bounds(1, 100000))
    # Source: hand-set (a key since d4002ba), not swept.
    stuck_min_steps: int = field(default=8, metadata=bounds(1, 100000))
    # Source: hand-set (70b81e7), not swept.
    stuck_collisions: int = field(default=2, metadata=bounds(1, 100000))
    # Source: hand-set (a key since d4002ba), not swept.
    stuck_spread_m: float = field(default=0.4, metadata=bounds(0.0, 100.0))
    # Source: hand-set (a key since d4002ba), not swept.
    backtrack_steps: int = field(default=4, metadata=bounds(1, 1000))
    # Source: hand-set (a key since d4002ba), not swept.
    trail_length: int = field(default=30, metadata=bounds(1, 100000))
    # Source: hand-set (a key since d4002ba), not swept.
    avoid_radius_m: float = field(default=0.3, metadata=bounds(0.0, 10.0))


#: Score at which a detection's map cells count as the object being on the map: the agent's
#: goal test, the frontier descriptions and the VSSM's queries all read this one number
#: (agent.detection_threshold; set with the paper's hyperparameters at the scaffold, not swept).
DETECTION_THRESHOLD = 0.55


@dataclass(frozen=True)
class AgentConfig:
    """The OpenFMNav loop (the paper's Algorithm 1 and Table 4)."""

    # Source: paper's hyperparameters at the scaffold (ce75ea1), not swept.
    prior_objects: tuple[str, ...] = PRIOR_OBJECTS
    # Source: paper's hyperparameters at the scaffold (ce75ea1, Table 4), not swept.
    discover_frequency: float = field(default=0.01, metadata=bounds(0.0, 1.0))
    # Source: paper's hyperparameters at the scaffold (ce75ea1, Table 4), not swept.
    reason_interval: int = field(default=20, metadata=bounds(1, 100000))
    # Source: paper's hyperparameters at the scaffold (ce75ea1), not swept.
    detection_threshold: float = field(default=DETECTION_THRESHOLD, metadata=bounds(0.0, 1.0))
    seed: int = field(default=0, metadata=bounds(0, 2**32 - 1))
    # Turn a full circle (360° / turn) before the first frontier choice, as the FBE baseline
    # does, so the first Reasoner call sees the whole surroundings (not in Algorithm 1).
    # Source: hand-set as the FBE baseline does (8af8815), not swept.
    initial_scan: bool = True
    # Frontier choice maximises score - frontier_distance_weight * distance_m (per metre).
    # 0 is the paper's argmax of the Reasoner scores (ties go to the nearest frontier); the
    # default 0.03 lets a frontier 10 m farther win only if it scores 0.3 higher, which keeps
    # the agent from crossing the house for a slightly better score (measured on houses outside
    # the benchmark splits: 84% -> 92% success on 25 large-house episodes; README).
    # Source: swept 0, 0.03 on 25 large-house episodes (2582426); 0.06 tried on 40 dev5/dev4 tune
    # episodes: -2.
    frontier_distance_weight: float = field(default=0.03, metadata=bounds(0.0, 10.0))
    # Ranked proposals: among proposed objects on the map the agent goes to the one with the best
    # score - proposal_distance_weight * distance_m; a proposal scoring below
    # proposal_commit_fraction of the best proposal is neither gone to nor explored for while
    # frontiers remain (a better one may still be found).
    # Source: hand-set (f345261), not swept.
    proposal_distance_weight: float = field(default=0.02, metadata=bounds(0.0, 10.0))
    # Source: hand-set (f345261); an offline probe of higher ones over 78 dev instructions found no
    # gain.
    proposal_commit_fraction: float = field(default=0.6, metadata=bounds(0.0, 1.0))
    # Rank patience: for the first rank_patience_steps steps of an episode a proposal must also
    # score rank_patience_fraction of the best proposal that stays put (furniture, fixtures,
    # appliances: not a small, textile or device thing, which may not be found at all), so a
    # weak second proposal seen near the start does not end the search for the first; 0 = off.
    # 350 of the 500 steps leaves 150 to reach the second choice once the window has passed.
    # Source: swept 150, 250, 300, 350 on dev tune episodes (738fc78; 350 since eb8a955).
    rank_patience_steps: int = field(default=350, metadata=bounds(0, 100000))
    # Source: swept 0.8, 0.9, 0.95 on the 48 dev5/dev4 tune demand/where episodes (eb8a955).
    rank_patience_fraction: float = field(default=0.9, metadata=bounds(0.0, 1.0))
    # Settling: once no frontier is left (or from step settle_after_steps on, if not 0) every
    # proposal counts, whatever its score, and while no proposal is on the map the DiscoverVLM is
    # asked every settle_every_steps which object already on the map serves the instruction best
    # (the best the house has, when nothing proposed was found). settle_after_steps = 0 (the
    # default): only when the house is explored; 350 lost 5 of 27 long dev episodes (README).
    # Source: swept 0, 350 on 27 long dev episodes (94fc32d; 350 lost 5).
    settle_after_steps: int = field(default=0, metadata=bounds(0, 100000))
    # Endgame: with a step budget (OpenFMNavAgent(step_budget=...); the factory passes
    # sim.max_steps), the agent settles as soon as the steps left are no more than the steps
    # to the nearest proposed object on the map (straight line x 1.4 / forward step, plus a
    # half turn) plus endgame_margin_steps, or endgame_margin_steps x 3 when none is mapped: a
    # search that runs out of steps fails anyway, and a lower-ranked object can still serve.
    # 0 = off.
    # Source: swept 10, 20, 40 on the 62 tune episodes (7644f69; 10 = 20, 40 lost one).
    endgame_margin_steps: int = field(default=20, metadata=bounds(0, 100000))
    # Rooms: when the proposal points to rooms ("where do you keep the brush for the pans?":
    # the kitchen), an instance whose surroundings on the map (labels within room_radius_m in
    # sight of it) vote less than room_off_fit for those rooms (a sink beside a toilet and a
    # shower) is passed over for the first room_patience_steps steps while frontiers remain,
    # and comes after every other instance later; the room-telling objects
    # (openfmnav.language.rooms.ROOM_MARKERS) join the detector prompt. 0 = off.
    # Source: hand-set (7c149b5), not swept.
    room_patience_steps: int = field(default=300, metadata=bounds(0, 100000))
    # Source: hand-set (7c149b5), not swept.
    room_radius_m: float = field(default=2.5, metadata=bounds(0.1, 20.0))
    # The one home of this number: the embedding reasoner reads it too (an area's objects vote
    # for another room than the goal's), through build_roles(room_off_fit=...). Below 0.3 of
    # its surroundings' votes an object stands in another room than the one asked for (a sink
    # beside a toilet and a towel, for the pans: 0.25); an open-plan kitchen with a couch and a
    # TV in sight still fits a kitchen (1/3). Set by hand from these cases, not swept.
    # Source: hand-set (7c149b5, from the cases above), not swept.
    room_off_fit: float = field(default=0.3, metadata=bounds(0.0, 1.0))
    # Which episodes get the room-telling objects in the detector prompt: "rooms" (those whose
    # proposals name rooms), "always" (every episode: frontier descriptions say which room an
    # area is), "never".
    # Source: swept rooms, always on 120 dev episodes (9f4774d; always: 104 against 106 successes).
    room_markers: str = field(default="rooms", metadata=choices("rooms", "always", "never"))
    # Source: hand-set (94fc32d), not swept.
    settle_every_steps: int = field(default=25, metadata=bounds(1, 100000))
    # With no frontier and no object goal the agent turns in place; it calls STOP after this
    # many such steps.
    # Source: hand-set (2582426; two full turns at 30 degrees), not swept.
    no_frontier_stop_steps: int = field(default=24, metadata=bounds(1, 100000))
    # Sensor faults (openfmnav.sensors): a depth frame with under 1% valid pixels
    # dead_depth_steps times in a row is a dead depth camera (facing a wall closer than the
    # minimum range lasts a few turns, not 20); a pose moving more than max_pose_jump_m in one
    # step is an odometry jump. sensor_fault: warn (log and go on), stop (call STOP), raise.
    # Source: hand-set (49760f2), not swept.
    sensor_fault: str = field(default="stop", metadata=choices("warn", "stop", "raise"))
    # Source: hand-set (49760f2), not swept.
    dead_depth_steps: int = field(default=20, metadata=bounds(1, 100000))
    # Source: hand-set (266bf72), not swept.
    max_pose_jump_m: float = field(default=1.0, metadata=bounds(0.01, 1000.0))
    # Target verification (openfmnav.verification.verifier): evidence per candidate fused over
    # views, a STOP only at a confirmed candidate seen again at close range, rejected ones
    # remembered.
    # None: on for openfmnav, off for fbe; true/false force it for either.
    # Source: hand-set (c3fed88): on for openfmnav, off for fbe (the paper's agents).
    verification: bool | None = None
    # Which evidence model: "fitted" reads the detector model fitted on dev houses
    # (openfmnav/tuning/detector.json, python -m openfmnav.tuning.fit_detector) and keeps a
    # belief P(candidate is its label) with thresholds verify_accept_p / verify_reject_p;
    # "hand" is the hand-set sequential test below (verify_target_rate ... verify_rival_margin).
    # Source: issue #27; "fitted" beat "hand" on the dev set tuning/detector_dev.json (SR 15
    # vs 12 of 24) and on the first 30 of sim-val-v2 (24 vs 22), both at the realistic
    # profile; "hand" stays the default until the lead flips it (every headline number moves).
    verify_model: str = field(default="hand", metadata=choices("hand", "fitted"))
    # "fitted": confirm (and stop at) a candidate believed to be its label with at least
    # this probability; reject it at verify_reject_p or below.
    # Source: swept 0.8, 0.9, 0.97 on the dev set tuning/detector_dev.json (24 episodes in
    # dev houses 1100-1119, realistic profile): SR 15, 14, 13 of 24, SPL 0.319, 0.280, 0.217.
    verify_accept_p: float = field(default=0.8, metadata=bounds(0.5, 0.9999))
    # Source: hand-set with the belief test (the mirror of 0.9), not swept.
    verify_reject_p: float = field(default=0.1, metadata=bounds(0.0001, 0.5))
    # Sequential test per candidate: a view in which a true target is in sight is a detection
    # with probability verify_target_rate, one of a look-alike with verify_lookalike_rate; the
    # log-likelihood ratio of the views accepts at verify_accept_llr, rejects at
    # verify_reject_llr (log 9 = 2.2: about 9:1 odds).
    # Real detectors miss a target in sight often (a third of the frames at a few metres), so a
    # miss costs little more than a hit gains.
    # Source: hand-set (c3fed88; 0.7 since 8e2b7e3), not swept.
    verify_target_rate: float = field(default=0.7, metadata=bounds(0.01, 0.99))
    # Source: hand-set (c3fed88; 0.35 since 8e2b7e3), not swept.
    verify_lookalike_rate: float = field(default=0.35, metadata=bounds(0.01, 0.99))
    # Source: hand-set (c3fed88): log 9, about 9:1 odds; not swept.
    verify_accept_llr: float = field(default=2.2, metadata=bounds(0.0, 50.0))
    # Source: hand-set (c3fed88): -log 9; not swept.
    verify_reject_llr: float = field(default=-2.2, metadata=bounds(-50.0, 0.0))
    # Views closer than verify_close_m count verify_close_weight times; a STOP needs a
    # detection in the stopping view itself (the close-range re-check).
    # Source: hand-set (c3fed88), not swept.
    verify_close_m: float = field(default=1.5, metadata=bounds(0.0, 10.0))
    # Source: hand-set (c3fed88), not swept.
    verify_close_weight: float = field(default=1.5, metadata=bounds(0.0, 10.0))
    # A missed view is negative evidence only within this distance (farther the detector may
    # just not see it).
    # Source: hand-set (c3fed88), not swept.
    verify_view_m: float = field(default=3.5, metadata=bounds(0.1, 20.0))
    # A miss counts fully up to verify_miss_full_m; beyond, its weight falls linearly to
    # verify_miss_far_weight at verify_view_m; closer than verify_close_m (the object fills or
    # leaves the frame) it counts verify_miss_close_weight.
    # Source: hand-set (8e2b7e3), not swept.
    verify_miss_full_m: float = field(default=2.5, metadata=bounds(0.0, 20.0))
    # Source: hand-set (8e2b7e3), not swept.
    verify_miss_far_weight: float = field(default=0.4, metadata=bounds(0.0, 1.0))
    # Source: hand-set (8e2b7e3), not swept.
    verify_miss_close_weight: float = field(default=0.5, metadata=bounds(0.0, 10.0))
    # Extra log-likelihood a candidate needs for confirmation once a look-alike category was
    # detected at its very place in more views than the goal label was; also subtracted per
    # view that saw only the look-alike there.
    # Source: hand-set (c3fed88), not swept.
    verify_lookalike_weight: float = field(default=0.8, metadata=bounds(0.0, 50.0))
    # Accumulated positive evidence dominates: a candidate detected in at least
    # verify_confirm_hits views, verify_dominance times more often than it was missed in view
    # (weighted by distance) or seen only as a look-alike, is confirmed (and never rejected)
    # whatever its LLR.
    # Source: hand-set (8e2b7e3), not swept.
    verify_confirm_hits: int = field(default=6, metadata=bounds(1, 100000))
    # Source: hand-set (8e2b7e3), not swept.
    verify_dominance: float = field(default=1.5, metadata=bounds(0.0, 100.0))
    # A look-alike label detected at a candidate's place in at least verify_rival_ratio times
    # as many views as the goal label is a rival: the object may be that look-alike (a
    # confusing look-alike is seen under the goal label almost as often as under its own).
    # Source: hand-set (d59710e), not swept.
    verify_rival_ratio: float = field(default=0.75, metadata=bounds(0.0, 10.0))
    # A rivalled candidate detected under the goal label in verify_rival_margin more views than
    # under its most frequent look-alike may still be stopped at after the re-checks: views
    # with both labels cancel, so the difference counts the views only one label explains (a
    # true target is detected as itself more often than as a look-alike; a confusing look-alike
    # the other way round).
    # Source: hand-set (66f99b2), not swept.
    verify_rival_margin: int = field(default=4, metadata=bounds(1, 100000))
    # The agent goes to an object only once its candidate was detected in verify_go_hits views
    # (a single random false positive is not worth the drive) while frontiers remain.
    # Source: hand-set (8e2b7e3), not swept.
    verify_go_hits: int = field(default=2, metadata=bounds(1, 100000))
    # At most this many extra looks at a STOP before deciding on the evidence so far.
    # Source: hand-set (c3fed88), not swept.
    verify_max_rechecks: int = field(default=4, metadata=bounds(0, 100))
    # Memory across goals (new_task): the verification evidence (LLR) of an object not
    # detected since an earlier goal counts 0.5 ** (steps since it was last detected /
    # memory_half_life_steps), steps counted across goals; a confirmed object whose evidence
    # falls below the accept bound waits for a fresh view (openfmnav.verification.remembered).
    # Never used within one episode. 0 = no decay.
    # Source: hand-set: two full goals (2 x 500 steps) halve a belief (furniture seldom moves
    # within a session, small things do); not swept (no sequence metric yet).
    memory_half_life_steps: int = field(default=1000, metadata=bounds(0, 10**9))


@dataclass(frozen=True)
class EvalConfig:
    """Evaluation harness."""

    workers: int = field(default=1, metadata=bounds(1, 256))
    executor: str = field(default="process", metadata=choices("process", "ray"))
