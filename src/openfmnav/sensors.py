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

import math
from dataclasses import dataclass

import numpy as np

from openfmnav.types import Observation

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
