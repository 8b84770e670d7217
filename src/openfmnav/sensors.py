"""Sensor fault detection: a dead depth camera, a pose that jumps.

A robot's sensors fail in ways that look like valid input: a depth camera that returns all zeros
or NaN (unplugged, overexposed) makes the map see nothing, so the agent turns in place until the
step limit; an odometry reset moves the pose by metres in one step and smears the map.
:class:`SensorMonitor` watches the observation stream and names such faults; the agent records
them in :class:`~openfmnav.types.StepInfo` (``faults``) and applies the configured policy
(``agent.sensor_fault``: ``warn`` keeps going, ``stop`` calls STOP, ``raise`` raises
:class:`SensorFault`).

Units the API takes (see :class:`~openfmnav.types.Observation`): depth in metres as float32 (use
:func:`depth_from_millimetres` for a uint16 millimetre image), pose in metres and radians.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from openfmnav.types import Observation

log = logging.getLogger(__name__)

#: Fault names, as recorded in ``StepInfo.faults`` and the episode record.
DEPTH_DEAD = "depth_dead"
POSE_JUMP = "pose_jump"

#: Policies for a detected fault.
FAULT_POLICIES: tuple[str, ...] = ("warn", "stop", "raise")


class SensorFault(RuntimeError):
    """Raised for a sensor fault under the ``raise`` policy."""


def depth_from_millimetres(raw: np.ndarray) -> np.ndarray:
    """A uint16 millimetre depth image (RealSense, Kinect, ...) as float32 metres; 0 stays 0.

    Raises
    ------
    TypeError
        If ``raw`` is not an integer array.
    """
    arr = np.asarray(raw)
    if not np.issubdtype(arr.dtype, np.integer):
        raise TypeError(f"millimetre depth must be an integer array, got dtype {arr.dtype}")
    return arr.astype(np.float32) / np.float32(1000.0)


@dataclass
class SensorMonitor:
    """Names sensor faults in a stream of observations.

    Parameters
    ----------
    dead_depth_steps : int
        A frame with fewer than ``min_valid_fraction`` valid depth pixels (finite, > 0) this many
        times in a row is a dead depth sensor.
    max_pose_jump_m : float
        A pose that moves farther than this between two consecutive observations is a jump (the
        agent moves at most one forward step, 0.25 m by default, per action).
    min_valid_fraction : float
        Share of valid depth pixels below which a frame counts as blind.
    """

    dead_depth_steps: int = 10
    max_pose_jump_m: float = 1.0
    min_valid_fraction: float = 0.01

    def __post_init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        self._blind = 0
        self._last_xy: tuple[float, float] | None = None

    def check(self, observation: Observation) -> list[str]:
        """Faults seen at this observation (empty when the sensors look sane)."""
        faults: list[str] = []
        depth = observation.depth_m
        valid = np.isfinite(depth) & (depth > 0)
        if float(valid.mean()) < self.min_valid_fraction:
            self._blind += 1
        else:
            self._blind = 0
        if self._blind >= self.dead_depth_steps:
            faults.append(DEPTH_DEAD)
        xy = (float(observation.pose.x_m), float(observation.pose.y_m))
        if self._last_xy is not None:
            moved = math.hypot(xy[0] - self._last_xy[0], xy[1] - self._last_xy[1])
            if moved > self.max_pose_jump_m:
                faults.append(POSE_JUMP)
        self._last_xy = xy
        return faults


class FaultWatch:
    """A :class:`SensorMonitor` with the agent's fault policy and an account for the record.

    Parameters
    ----------
    policy : {"warn", "stop", "raise"}
        What a fault does: ``warn`` logs it once per kind and goes on, ``stop`` makes the agent
        call STOP at that step, ``raise`` raises :class:`SensorFault`.
    monitor : SensorMonitor
    """

    def __init__(self, policy: str = "stop", monitor: SensorMonitor | None = None) -> None:
        if policy not in FAULT_POLICIES:
            raise ValueError(
                f"sensor fault policy {policy!r} is not one of {', '.join(FAULT_POLICIES)}"
            )
        self.policy = policy
        self.monitor = monitor if monitor is not None else SensorMonitor()
        self.reset()

    @classmethod
    def from_config(cls, config: Any) -> FaultWatch:
        """From an :class:`~openfmnav.config.AgentConfig` (``sensor_fault`` and thresholds)."""
        return cls(
            str(config.sensor_fault),
            SensorMonitor(
                dead_depth_steps=int(config.dead_depth_steps),
                max_pose_jump_m=float(config.max_pose_jump_m),
            ),
        )

    def reset(self) -> None:
        self.monitor.reset()
        self.first_step: dict[str, int] = {}
        self.counts: dict[str, int] = {}

    def check(self, observation: Observation, step: int) -> list[str]:
        """Faults at this step (recorded; logged the first time; raised under ``raise``)."""
        faults = self.monitor.check(observation)
        for fault in faults:
            self.counts[fault] = self.counts.get(fault, 0) + 1
            if fault not in self.first_step:
                self.first_step[fault] = step
                log.warning("sensor fault at step %d: %s (policy %s)", step, fault, self.policy)
        if faults and self.policy == "raise":
            raise SensorFault(f"sensor fault at step {step}: {', '.join(faults)}")
        return faults

    def stops(self, faults: list[str]) -> bool:
        """Whether these faults end the episode (policy ``stop``)."""
        return bool(faults) and self.policy == "stop"

    def record(self) -> dict[str, Any]:
        """JSON-able account: policy, first step and number of steps of each fault."""
        return {"policy": self.policy, "first_step": dict(self.first_step), "steps": self.counts}
