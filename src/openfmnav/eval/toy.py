"""A toy corridor world and agent for exercising the evaluation harness without a simulator.

``build(spec)`` is a runner builder (``RunSpec(builder="openfmnav.eval.toy:build")``): it
returns a :class:`ToyEnv` and a :class:`ToyAgent`. Episodes come from :func:`toy_episodes`.

The world is a straight corridor along +x. An episode's target marker stands at ``goal_x_m``;
the toy agent reads ``"walk N"`` from the instruction, moves forward N times and stops. So the
outcome of every episode is known in advance (success iff N steps of 0.25 m end at the marker),
which is what harness tests need. ``"crash"`` makes the agent raise at its third step;
``"die"`` kills the worker process (for crash-isolation tests, never run in-process).
"""

from __future__ import annotations

import math
import os
import time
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
    StepInfo,
)

STEP_M = 0.25


@dataclass(frozen=True)
class ToyEpisode:
    """A toy episode; field names follow the simulator's ``Episode``."""

    episode_id: str
    instruction: str
    goal_x_m: float
    wall_x_m: float = 100.0
    object_category: str | None = None
    target_categories: tuple[str, ...] = ("marker",)
    targets: tuple[int, ...] = (1,)
    info: dict[str, Any] = field(default_factory=dict)


def toy_episodes(n: int) -> list[ToyEpisode]:
    """``n`` toy episodes with known outcomes: every third one fails, one in five bumps a wall."""
    out = []
    for i in range(n):
        goal_steps = 3 + i % 5
        walk = goal_steps if i % 3 else goal_steps + 2
        wall = (goal_steps + 1) * STEP_M + 0.1 if i % 5 == 4 else 100.0
        out.append(
            ToyEpisode(
                episode_id=f"toy-{i:03d}",
                instruction=f"walk {walk}",
                goal_x_m=goal_steps * STEP_M,
                wall_x_m=wall,
                info={"geodesic_distance": goal_steps * STEP_M},
            )
        )
    return out


class ToyEnv:
    """Corridor environment following :class:`openfmnav.envs.base.NavEnv`."""

    def __init__(self, *, max_steps: int = 30, step_sleep_s: float = 0.0) -> None:
        self.max_steps = int(max_steps)
        self.step_sleep_s = float(step_sleep_s)
        self.k = CameraIntrinsics(8, 6, 79.0)
        self.episode: ToyEpisode | None = None
        self.x = 0.0
        self.t = 0
        self.path_m = 0.0

    def _obs(self) -> Observation:
        assert self.episode is not None
        ids = np.full((6, 8), -1, np.int32)
        if abs(self.episode.goal_x_m - self.x) < 1.0:
            ids[:, 3:5] = 1
        return Observation(
            rgb=np.zeros((6, 8, 3), np.uint8),
            depth_m=np.ones((6, 8), np.float32),
            pose=Pose(self.x, 0.0, 0.0),
            tilt_rad=0.0,
            intrinsics=self.k,
            semantic=SemanticFrame(ids, {1: ObjectLabel("marker")}),
        )

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Observation, dict[str, Any]]:
        ep = (options or {}).get("episode")
        if not isinstance(ep, ToyEpisode):
            raise ValueError(f"ToyEnv needs options['episode'] = ToyEpisode, got {ep!r}")
        self.episode = ep
        self.x, self.t, self.path_m = 0.0, 0, 0.0
        return self._obs(), {"distance_to_goal_m": ep.goal_x_m}

    def step(self, action: Action | int) -> tuple[Observation, float, bool, bool, dict[str, Any]]:
        assert self.episode is not None
        action = Action.parse(action)
        if self.step_sleep_s:
            time.sleep(self.step_sleep_s)
        self.t += 1
        collision = False
        if action == Action.MOVE_FORWARD:
            if self.x + STEP_M >= self.episode.wall_x_m:
                collision = True
            else:
                self.x += STEP_M
                self.path_m += STEP_M
        d = abs(self.episode.goal_x_m - self.x)
        info: dict[str, Any] = {"collision": collision, "distance_to_goal_m": d}
        terminated = action == Action.STOP
        truncated = not terminated and self.t >= self.max_steps
        if terminated or truncated:
            success = float(terminated and d < 0.1)
            d0 = self.episode.goal_x_m
            info["metrics"] = {
                "success": success,
                "success_1m": float(terminated and d < 1.0),
                "spl": success * d0 / max(d0, self.path_m),
                "soft_spl": max(0.0, 1 - d / d0) * d0 / max(d0, self.path_m),
                "distance_to_goal_m": d,
                "path_length_m": self.path_m,
                "steps": self.t,
                "collisions": 0,
            }
        return self._obs(), 0.0, terminated, truncated, info

    def close(self) -> None:
        pass


class ToyAgent:
    """Walks ``N`` steps (from ``"walk N"``) and stops; follows the Agent protocol."""

    def __init__(self) -> None:
        self.n = 0
        self.t = 0
        self.instruction = ""
        self.seed: int | None = None

    def reset(
        self,
        instruction: str,
        *,
        target_categories: Any = None,
        seed: int | None = None,
    ) -> None:
        self.instruction = instruction
        self.seed = seed
        self.t = 0
        words = instruction.split()
        self.n = int(words[1]) if len(words) == 2 and words[0] == "walk" else 2

    def act(self, observation: Observation) -> tuple[Action, StepInfo]:
        if self.instruction == "crash" and self.t == 2:
            raise RuntimeError("toy agent crashed on purpose")
        if self.instruction == "die" and self.t == 2:
            os._exit(3)
        action = Action.MOVE_FORWARD if self.t < self.n else Action.STOP
        self.t += 1
        return action, StepInfo(step=self.t - 1, action=action, mode="walk")

    def episode_record(self) -> dict[str, Any]:
        return {
            "agent": "toy",
            "steps": self.t,
            "seed": self.seed,
            "calls": {"reason": math.ceil(self.t / 5), "reason_schedule": math.ceil(self.t / 4)},
            "usage": {"reason": {"calls": math.ceil(self.t / 5), "prompt_tokens": 10 * self.t}},
            "fallbacks": {},
        }


def build(spec: Any) -> tuple[ToyEnv, ToyAgent]:
    """Runner builder: ``spec.options`` may set ``max_steps`` and ``step_sleep_s``."""
    opts = dict(getattr(spec, "options", {}) or {})
    env = ToyEnv(
        max_steps=int(opts.get("max_steps", 30)),
        step_sleep_s=float(opts.get("step_sleep_s", 0.0)),
    )
    return env, ToyAgent()
