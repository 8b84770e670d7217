"""A tiny analytic world of axis-aligned boxes, for tests and the step benchmark.

:class:`BoxWorld` ray-casts exact depth (metres along the optical axis) and instance ids for a
rectangular room with box obstacles, so map projections can be checked against known geometry
without a simulator. :class:`BoxWorldEnv` wraps it in the Gymnasium-style ``NavEnv`` contract
(discrete actions, no sliding on collision) for closed-loop tests of planners and agents.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from openfmnav.types import (
    Action,
    CameraIntrinsics,
    ObjectLabel,
    Observation,
    Pose,
    SemanticFrame,
)


@dataclass(frozen=True)
class Box:
    """An axis-aligned box ``[x0, x1] × [y0, y1] × [z0, z1]`` (metres, world frame)."""

    x0: float
    x1: float
    y0: float
    y1: float
    z0: float = 0.0
    z1: float = 2.6
    label: str | None = None

    def contains_disk(self, x: float, y: float, r: float) -> bool:
        """Does a disk of radius ``r`` at ``(x, y)`` overlap the box footprint?"""
        dx = max(self.x0 - x, 0.0, x - self.x1)
        dy = max(self.y0 - y, 0.0, y - self.y1)
        return dx * dx + dy * dy < r * r


@dataclass
class BoxWorld:
    """A room ``[x0, x1] × [y0, y1]`` of height ``height_m`` holding ``boxes``."""

    x0: float = 0.0
    x1: float = 8.0
    y0: float = 0.0
    y1: float = 6.0
    height_m: float = 2.6
    boxes: list[Box] = field(default_factory=list)

    def render(
        self,
        pose: Pose,
        tilt_rad: float,
        intrinsics: CameraIntrinsics,
        camera_height_m: float = 0.88,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Exact z-depth (H, W) float32 metres and instance ids (H, W) int32 (-1: room).

        Instance ``i`` is ``boxes[i]``.
        """
        h, w = intrinsics.height_px, intrinsics.width_px
        u = np.arange(w, dtype=np.float32)
        v = np.arange(h, dtype=np.float32)
        xr = ((u - intrinsics.cx) / intrinsics.fx)[None, :]
        yr = ((v - intrinsics.cy) / intrinsics.fy)[:, None]
        ct, st = math.cos(tilt_rad), math.sin(tilt_rad)
        f = np.broadcast_to(ct + yr * st, (h, w))
        lft = np.broadcast_to(-xr, (h, w))
        cy, sy = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
        dx = (f * cy - lft * sy).astype(np.float32)
        dy = (f * sy + lft * cy).astype(np.float32)
        dz = np.broadcast_to(st - yr * ct, (h, w)).astype(np.float32)
        o = (pose.x_m, pose.y_m, camera_height_m)
        dirs = (dx, dy, dz)
        lo = (self.x0, self.y0, 0.0)
        hi = (self.x1, self.y1, self.height_m)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = [np.where(np.abs(d) > 1e-9, 1.0 / d, np.inf).astype(np.float32) for d in dirs]
            # Exit from the room (the inside of a box).
            t = np.full((h, w), np.inf, np.float32)
            for a in range(3):
                t_hi = (hi[a] - o[a]) * inv[a]
                t_lo = (lo[a] - o[a]) * inv[a]
                t = np.minimum(t, np.where(dirs[a] > 0, t_hi, np.where(dirs[a] < 0, t_lo, np.inf)))
            ids = np.full((h, w), -1, np.int32)
            for i, b in enumerate(self.boxes):
                bl = (b.x0, b.y0, b.z0)
                bh = (b.x1, b.y1, b.z1)
                t_near = np.full((h, w), -np.inf, np.float32)
                t_far = np.full((h, w), np.inf, np.float32)
                for a in range(3):
                    t1 = (bl[a] - o[a]) * inv[a]
                    t2 = (bh[a] - o[a]) * inv[a]
                    par = ~np.isfinite(inv[a])
                    if par.any():
                        inside = (o[a] >= bl[a]) & (o[a] <= bh[a])
                        t1 = np.where(par, -np.inf if inside else np.inf, t1)
                        t2 = np.where(par, np.inf if inside else -np.inf, t2)
                    t_near = np.maximum(t_near, np.minimum(t1, t2))
                    t_far = np.minimum(t_far, np.maximum(t1, t2))
                hit = (t_near <= t_far) & (t_near > 0) & (t_near < t)
                t = np.where(hit, t_near, t)
                ids[hit] = i
        return t.astype(np.float32), ids

    def free(self, x: float, y: float, radius_m: float) -> bool:
        """Can a disk of ``radius_m`` stand at ``(x, y)``?"""
        if not (
            self.x0 + radius_m <= x <= self.x1 - radius_m
            and self.y0 + radius_m <= y <= self.y1 - radius_m
        ):
            return False
        return not any(b.contains_disk(x, y, radius_m) for b in self.boxes)


class BoxWorldEnv:
    """``NavEnv`` over a :class:`BoxWorld`: discrete moves, no sliding, exact depth.

    Parameters
    ----------
    world : BoxWorld
    start : Pose
    intrinsics : CameraIntrinsics
    max_depth_m : float
        Depth beyond this is returned as 0 ("no reading"), like a clipped sensor; ``inf``
        keeps exact depth.
    """

    def __init__(
        self,
        world: BoxWorld,
        start: Pose,
        intrinsics: CameraIntrinsics | None = None,
        *,
        camera_height_m: float = 0.88,
        agent_radius_m: float = 0.18,
        forward_step_m: float = 0.25,
        turn_deg: float = 30.0,
        tilt_deg: float = 30.0,
        max_depth_m: float = 5.0,
        far_value: float = 0.0,
        max_steps: int = 500,
    ) -> None:
        self.world = world
        self.start = start
        self.intrinsics = intrinsics or CameraIntrinsics(160, 120, 79.0)
        self.camera_height_m = camera_height_m
        self.agent_radius_m = agent_radius_m
        self.forward_step_m = forward_step_m
        self.turn_rad = math.radians(turn_deg)
        self.tilt_step = math.radians(tilt_deg)
        self.max_depth_m = max_depth_m
        self.far_value = far_value
        self.max_steps = max_steps
        self.pose = start
        self.tilt = 0.0
        self.steps = 0
        self.collisions = 0
        self.path_m = 0.0

    def _obs(self) -> Observation:
        depth, ids = self.world.render(self.pose, self.tilt, self.intrinsics, self.camera_height_m)
        depth = np.where(depth > self.max_depth_m, self.far_value, depth).astype(np.float32)
        objects = {
            i: ObjectLabel(b.label) for i, b in enumerate(self.world.boxes) if b.label is not None
        }
        ids = np.where(np.isin(ids, list(objects)), ids, -1).astype(np.int32)
        k = self.intrinsics
        return Observation(
            rgb=np.zeros((k.height_px, k.width_px, 3), np.uint8),
            depth_m=depth,
            pose=self.pose,
            tilt_rad=self.tilt,
            intrinsics=k,
            camera_height_m=self.camera_height_m,
            semantic=SemanticFrame(ids, objects),
        )

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Observation, dict[str, Any]]:
        self.pose = self.start
        self.tilt = 0.0
        self.steps = 0
        self.collisions = 0
        self.path_m = 0.0
        return self._obs(), {}

    def step(self, action: Action | int) -> tuple[Observation, float, bool, bool, dict[str, Any]]:
        a = Action.parse(action)
        p = self.pose
        collision = False
        if a is Action.MOVE_FORWARD:
            nx = p.x_m + self.forward_step_m * math.cos(p.yaw_rad)
            ny = p.y_m + self.forward_step_m * math.sin(p.yaw_rad)
            if self.world.free(nx, ny, self.agent_radius_m):
                self.pose = Pose(nx, ny, p.yaw_rad)
                self.path_m += self.forward_step_m
            else:
                collision = True
                self.collisions += 1
        elif a is Action.TURN_LEFT:
            self.pose = Pose(p.x_m, p.y_m, p.yaw_rad + self.turn_rad)
        elif a is Action.TURN_RIGHT:
            self.pose = Pose(p.x_m, p.y_m, p.yaw_rad - self.turn_rad)
        elif a is Action.LOOK_UP:
            self.tilt = min(self.tilt + self.tilt_step, math.radians(60))
        elif a is Action.LOOK_DOWN:
            self.tilt = max(self.tilt - self.tilt_step, -math.radians(60))
        self.steps += 1
        terminated = a is Action.STOP
        truncated = self.steps >= self.max_steps and not terminated
        info = {"collision": collision}
        return self._obs(), 0.0, terminated, truncated, info

    def close(self) -> None:
        pass

    def distance_to_box(self, index: int) -> float:
        """Euclidean distance from the agent centre to the footprint of ``boxes[index]``."""
        b = self.world.boxes[index]
        x, y = self.pose.x_m, self.pose.y_m
        dx = max(b.x0 - x, 0.0, x - b.x1)
        dy = max(b.y0 - y, 0.0, y - b.y1)
        return math.hypot(dx, dy)
