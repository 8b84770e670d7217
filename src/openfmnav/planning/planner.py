"""The planner facade: one :meth:`Planner.act` per step over the planning units.

Each call to :meth:`Planner.act` does:

1. **Collision check** (:mod:`~openfmnav.planning.collision`): if the last action was
   MOVE_FORWARD and the pose moved less than ``collision_move_m``, the cells just ahead of the
   agent are marked blocked in the VSSM (they stay obstacles for every later plan).
2. **Recovery** (:mod:`~openfmnav.planning.recovery`): stuck in one spot with repeated
   collisions, the agent retraces its own last successful steps (a loop-erased trail) and
   avoids that spot for the current goal.
3. **Goal test** (:mod:`~openfmnav.planning.sight`): a point goal is reached within
   ``point_reach_m``; an object goal is reached (STOP) within the current stop distance of the
   object's nearest cell, with a line of sight over the map's tall obstacles and the object in
   the field of view (the planner turns to face it first). Where no cell of the goal region
   sees the object over the map (a printer on a tall cabinet), a detection of it in the
   current frame stands in for the sight line, and the agent turns to look (once per goal).
4. **Distance field** (:mod:`~openfmnav.planning.field`): fast marching from the goal region,
   reused while it stays exact where it matters; the stop distance and then the inflation are
   relaxed when nothing is reachable (a stop region with no cell in sight of the object is a
   last resort). A goal with no path, or with no progress for
   ``stuck_steps`` steps, is reported unreachable (an object goal first relaxes its stop; any
   goal then plans with the body's radius as clearance, the second of
   :func:`~openfmnav.planning.field.clearance_radii`:
   the coarse field may lead through a passage that the body check at full clearance never
   lets the agent enter, and the agent then circles in front of it).
5. **Action** (:mod:`~openfmnav.planning.controller`): the best of the forward steps at the
   12 headings, turned to or taken; camera tilt back to level, LOOK_DOWN before unseen floor.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from openfmnav.config import PlannerConfig
from openfmnav.mapping.vssm import VSSM
from openfmnav.planning import collision as body
from openfmnav.planning import sight
from openfmnav.planning.controller import Controller
from openfmnav.planning.field import (
    DistanceField,
    agent_distance,
    clearance_radii,
    compute_field,
    crop_box,
    field_at,
    full_inflation_m,
    needs_replan,
)
from openfmnav.planning.goals import (
    Goal,
    ObjectGoal,
    PlanResult,
    PointGoal,
    field_key,
    goal_cells,
    goal_identity,
)
from openfmnav.planning.recovery import Recovery
from openfmnav.tuning import tuned
from openfmnav.types import Action, Observation, Pose

__all__ = ["Goal", "ObjectGoal", "PlanResult", "Planner", "PointGoal"]

# Distances at or below this (metres) mean "inside the goal region" (the field is 0 there).
IN_REGION_M = 1e-9
# A step that lowers the distance to the goal region by less than this gets no closer.
CLOSER_M = tuned("planner.closer_m")


class Planner:
    """FMM planner and discrete controller; one instance per episode (call :meth:`reset`).

    Parameters
    ----------
    config : PlannerConfig, optional
    hfov_deg : float
        Camera field of view, used to check an object is in sight before STOP (the
        observation's intrinsics override it when given).

    Attributes
    ----------
    n_replans : int
        Fast-marching runs this episode.
    n_backtracks : int
        Times backtracking started this episode.
    n_clearance_relaxed : int
        Times no progress made the planner plan with less clearance this episode.
    """

    def __init__(self, config: PlannerConfig | None = None, hfov_deg: float = 79.0):
        self.config = config or PlannerConfig()
        self.hfov_deg = float(hfov_deg)
        self.controller = Controller(self.config)
        self.recovery = Recovery(self.config)
        self.reset()

    def reset(self) -> None:
        """Forget everything about the previous episode."""
        self.controller.reset()
        self.recovery.reset()
        self._field: DistanceField | None = None
        self._last_pose: Pose | None = None
        self._current: object = None
        self._level = 0  # index into the goal's stop levels
        self._best_dist = math.inf
        self._since_progress = 0
        self._bad_sources: list[tuple[float, float]] = []
        self._clearance = 0  # index into clearance_radii: relaxed on no progress
        # The camera, facing the object of the current goal, did not see it.
        self._camera_declined = False
        # Turns made to look at the current goal's object (bounded: see _decide).
        self._look_turns = 0
        # Positions of the steps with a goal, away from an object goal (pacing check).
        self._paced: deque[tuple[float, float]] = deque(maxlen=max(1, self.config.pace_steps))
        self._near = False
        self.n_replans = 0
        self.n_clearance_relaxed = 0
        self.n_paced = 0

    @property
    def n_backtracks(self) -> int:
        return self.recovery.n_backtracks

    # ------------------------------------------------------------------ helpers
    def _clearance_m(self) -> float:
        """Body clearance for the forward check: that of the current field (it may have been
        computed with less), never more than the full inflation."""
        full = full_inflation_m(self.config)
        clearance = full if self._field is None else self._field.inflation_m
        return min(clearance, full)

    def _moves_blocked(
        self, vssm: VSSM, pose: Pose, yaws: np.ndarray, margin_m: float = 0.0
    ) -> np.ndarray:
        return body.moves_blocked(
            vssm, pose, yaws, self.config.forward_step_m, self._clearance_m(), margin_m
        )

    def _detect_collision(self, vssm: VSSM, pose: Pose) -> bool:
        lp = self._last_pose
        if not body.collided(pose, lp, self.controller.last_action, self.config.collision_move_m):
            return False
        assert lp is not None
        cell = vssm.grid.cell_m
        known = bool(self._moves_blocked(vssm, lp, np.array([lp.yaw_rad]), margin_m=cell)[0])
        body.mark_collision(vssm, pose, self.config.agent_radius_m, known)
        return True

    def _new_goal(self, ident: object) -> None:
        self._current = ident
        self._level = 0
        self.recovery.new_goal()
        self._best_dist = math.inf
        self._since_progress = 0
        self._bad_sources = []
        self._clearance = 0
        self._camera_declined = False
        self._look_turns = 0
        self._field = None

    def _pacing(self, pose: Pose) -> bool:
        """Whether the last ``pace_steps`` steps with a goal, none of them by an object goal,
        all stayed within a box of side ``pace_extent_m`` (the window then starts again)."""
        cfg = self.config
        if cfg.pace_steps <= 0 or self._near:
            self._paced.clear()
            return False
        self._paced.append((pose.x_m, pose.y_m))
        if len(self._paced) < cfg.pace_steps:
            return False
        xs, ys = zip(*self._paced, strict=True)
        if max(max(xs) - min(xs), max(ys) - min(ys)) >= cfg.pace_extent_m:
            return False
        self._paced.clear()
        self.n_paced += 1
        return True

    # ------------------------------------------------------------------ main
    def act(self, vssm: VSSM, observation: Observation, goal: Goal | None) -> PlanResult:
        """Choose the next action towards ``goal``.

        Parameters
        ----------
        vssm : VSSM
            The map, already updated with ``observation``; collision evidence is written to it.
        observation : Observation
            The current frame (pose, tilt, intrinsics).
        goal : PointGoal, ObjectGoal or None
            None: no goal (the planner turns in place).

        Returns
        -------
        PlanResult
        """
        pose = observation.pose
        for name in ("x_m", "y_m", "yaw_rad"):
            v = getattr(pose, name)
            if not math.isfinite(float(v)):
                raise ValueError(f"pose.{name} must be finite, got {v!r}")
        hfov = observation.intrinsics.hfov_deg if observation.intrinsics else self.hfov_deg
        collision = self._detect_collision(vssm, pose)
        self.recovery.record(pose, collision, self._last_pose, self.controller.last_action)
        res = None
        near = isinstance(goal, ObjectGoal) and sight.near_object(
            vssm, pose, goal, self.config.max_stop_distance_m
        )
        self._near = near
        if near:
            # By the object the goal test and the plan decide, and a retrace left half done
            # is dropped: resumed at every step away from here, it led straight back, and the
            # agent went to and fro by a sink behind a wall for 200 steps (dev4-0009).
            self.recovery.stop_retracing()
        elif goal is not None:
            res, started = self.recovery.maybe_backtrack(pose)
            if started:
                self._field = None  # the avoided spot changes the traversible map
        if res is None:
            res = self._decide(vssm, observation, goal, hfov)
        res.collision = collision
        self.controller.taken(res.action)
        self._last_pose = pose
        return res

    def _decide(
        self, vssm: VSSM, obs: Observation, goal: Goal | None, hfov_deg: float
    ) -> PlanResult:
        cfg = self.config
        pose = obs.pose
        if goal is None:
            return PlanResult(Action.TURN_LEFT, reason="no goal")
        ident = goal_identity(goal)
        if ident != self._current:
            self._new_goal(ident)
        key = field_key(goal)
        cells = goal_cells(vssm.grid, goal)

        if isinstance(goal, ObjectGoal):
            stop_m = sight.stop_levels(goal, cfg)[self._level]
            # The camera's word stands in for the map's sight line only where the map offers
            # no stop place in sight of the object (the current field's region has none):
            # elsewhere the agent is on its way to such a place, and a detection through a
            # doorway would stop it outside the object's room.
            f = self._field
            trust = f is not None and f.key == key and not f.sighted
            # One look per goal: once the camera, facing the object, has not seen it, the
            # agent goes on with its plan (turning back to look at every step undid it:
            # hundreds of steps turning in place) and stops only if a later frame sees it.
            may_look = not self._camera_declined
            done = sight.stop_action(
                vssm,
                obs,
                goal,
                stop_m,
                hfov_deg,
                cfg,
                self.controller.turn_towards,
                trust_camera=trust,
                may_look=may_look,
            )
            if done is not None and done.reason == "look at object":
                # Looking turns the agent away from its plan and the plan turns it back: a
                # look whose answer never settles (the object at the edge of the picture, the
                # sight line changing with the heading) would repeat to the end of the
                # episode (dev5-0052: 240 steps turning in place by a floor lamp). After a
                # full turn's worth of looks the camera counts as having answered no.
                self._look_turns += 1
                if self._look_turns > round(360.0 / cfg.turn_deg):
                    self._camera_declined = True
                    done = None
            if done is not None:
                return done
            if trust and may_look and sight.camera_declined(vssm, obs, goal, stop_m, hfov_deg, cfg):
                self._camera_declined = True
        else:
            d = math.hypot(goal.xy[0] - pose.x_m, goal.xy[1] - pose.y_m)
            if d <= (goal.reach_m or cfg.point_reach_m):
                return PlanResult(Action.TURN_LEFT, reached=True, distance_m=d, reason="at point")

        tilt_act = self.controller.tilt_action(obs)
        if tilt_act is not None:
            return PlanResult(tilt_act, reason="level camera")

        replanned = False
        avoid = self.recovery.avoid
        radii = clearance_radii(cfg)
        if needs_replan(self._field, vssm, pose, key, cfg, avoid, radii[self._clearance]):
            box = crop_box(vssm, pose, cells, cfg.crop_margin_m, cfg.plan_downsample)
            levels = sight.stop_levels(goal, cfg) if isinstance(goal, ObjectGoal) else [0.0]
            self._field, self._level, runs = compute_field(
                vssm,
                pose,
                goal,
                key,
                box,
                cfg,
                levels,
                self._level,
                avoid,
                self._bad_sources,
                self._clearance,
            )
            self.n_replans += runs
            replanned = True
        f = self._field
        assert f is not None
        d_agent, _, _ = agent_distance(f, vssm.grid, pose)
        if not math.isfinite(d_agent):
            return PlanResult(
                Action.TURN_LEFT, unreachable=True, replanned=replanned, reason="no path"
            )
        # Progress bookkeeping: give up on goals we do not get closer to. A recomputed field
        # that puts the goal much farther away is new knowledge (a wall found), not a lack of
        # progress: measure from there.
        found_wall = replanned and d_agent > self._best_dist + cfg.wall_found_m
        if found_wall or d_agent < self._best_dist - cfg.progress_m:
            self._best_dist = d_agent
            self._since_progress = 0
        else:
            self._since_progress += 1
        if self._pacing(pose):
            return PlanResult(
                Action.TURN_LEFT,
                unreachable=True,
                distance_m=d_agent,
                replanned=replanned,
                reason="pacing",
            )
        if (
            self._since_progress > cfg.stuck_steps
            and isinstance(goal, ObjectGoal)
            and self._level + 1 < len(sight.stop_levels(goal, cfg))
        ):
            self._level += 1  # cannot get that close: accept a farther stop
            self._since_progress = 0
            self._field = None
            return PlanResult(
                Action.TURN_LEFT, distance_m=d_agent, replanned=replanned, reason="relax stop"
            )
        if self._since_progress > cfg.stuck_steps:
            used = next(
                (i for i, r in enumerate(radii) if f.inflation_m >= r - 1e-9), len(radii) - 1
            )
            if (
                used + 1 < len(radii)
                and cfg.agent_radius_m - 1e-9 <= radii[used + 1] < f.inflation_m - 1e-9
            ):
                # Circling in front of a passage the field leads through but the body check
                # at this clearance never lets the agent enter: plan with less clearance, but
                # not less than the body's radius (squeezed in closer, the agent collides and
                # can end up where no plan leads out: FBE on sim-val-v2-0037).
                self._clearance = used + 1
                self.n_clearance_relaxed += 1
                self._since_progress = 0
                self._best_dist = math.inf
                self._field = None
                return PlanResult(
                    Action.TURN_LEFT,
                    distance_m=d_agent,
                    replanned=replanned,
                    reason="relax clearance",
                )
            return PlanResult(
                Action.TURN_LEFT,
                unreachable=True,
                distance_m=d_agent,
                replanned=replanned,
                reason="no progress",
            )
        if d_agent <= IN_REGION_M:
            # Inside the goal region but the goal test above did not pass (object behind a
            # wall or out of the stop radius): exclude this part of the region and replan.
            if isinstance(goal, ObjectGoal):
                self._bad_sources.append((pose.x_m, pose.y_m))
                self._field = None
                return PlanResult(
                    Action.TURN_LEFT,
                    distance_m=d_agent,
                    replanned=replanned,
                    reason="goal region without sight",
                )
            return PlanResult(
                Action.TURN_LEFT, reached=True, distance_m=d_agent, reason="in goal region"
            )
        grid = vssm.grid
        res = self.controller.choose_motion(
            vssm,
            pose,
            lambda x, y: field_at(f, grid, x, y),
            lambda yaws, margin_m: self._moves_blocked(vssm, pose, yaws, margin_m),
            d_agent,
            replanned,
            self.recovery.consecutive_collisions,
        )
        if isinstance(goal, ObjectGoal):
            near = self._closest_stop(vssm, obs, goal, f, d_agent, res, hfov_deg)
            if near is not None:
                return near
        return res

    def _closest_stop(
        self,
        vssm: VSSM,
        obs: Observation,
        goal: ObjectGoal,
        f: DistanceField,
        d_agent: float,
        res: PlanResult,
        hfov_deg: float,
    ) -> PlanResult | None:
        """Stop here when no step gets closer and the object is in sight just beyond the stop.

        Within a step of the stop region, where the step the controller chose (the best of the
        12 headings, turns priced in) does not lower the distance to it (the region lies between
        the headings, or past furniture the body cannot pass: a painting above a bed), the agent
        is as close as its moves allow; that move leads away and back again. A clear sight
        line within ``stop_m + forward_step_m / 2`` then counts as the stop (dev5-0007 went to
        and fro on a view point 0.93 m from the painting for 50 steps, then gave it up).
        """
        cfg = self.config
        if res.waypoint_xy is None or res.unreachable or d_agent > cfg.forward_step_m:
            return None
        wx, wy = res.waypoint_xy
        after = float(field_at(f, vssm.grid, np.array([wx]), np.array([wy]))[0])
        if after < d_agent - CLOSER_M:
            return None
        stop_m = sight.stop_levels(goal, cfg)[self._level] + cfg.forward_step_m / 2
        done = sight.stop_action(
            vssm, obs, goal, stop_m, hfov_deg, cfg, self.controller.turn_towards, may_look=False
        )
        if done is not None:
            done.reason = f"{done.reason} (closest reachable)"
        return done
