"""Sensor fault detection: a dead depth camera, a pose that jumps.

A robot's sensors fail in ways that look like valid input: a depth camera that returns all zeros
or NaN (unplugged, overexposed) makes the map see nothing, so the agent turns in place until the
step limit; an odometry reset moves the pose by metres in one step and smears the map.
:class:`SensorMonitor` watches the observation stream and names such faults; the agent records
them in :class:`~openfmnav.types.StepInfo` (``faults``) and applies the configured policy
(``agent.sensor_fault``: ``warn`` keeps going, ``stop`` calls STOP, ``raise`` raises
:class:`SensorFault`).

Units the API takes (see :class:`~openfmnav.types.Observation`): depth in metres as float32 (use
:func:`depth_from_millimetres` for a millimetre image), pose in metres and radians. Depth in the
wrong unit is not a sensor fault that a policy may let pass: :func:`check_depth_units` raises
:class:`DepthUnitsError` (fault ``depth_units``) whatever the policy, since a map built from
millimetres read as metres is wrong everywhere.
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
DEPTH_UNITS = "depth_units"

#: A depth image whose median valid reading exceeds the sensor's range by this factor is taken
#: for the wrong unit: millimetres read as metres are 1000x too large, while real readings past
#: the range are few (the simulator and most drivers return them as 0), so 100x leaves a wide
#: margin on both sides.
DEPTH_UNITS_FACTOR = 100.0
# About this many pixels are sampled for the median (a regular grid): plenty to tell 1000x
# apart, and about 0.25 ms on a 640x480 image where a full median takes about 10 ms (measured
# on the 2-core dev machine; the step budget is 15 ms).
_UNITS_SAMPLES = 4096

#: Policies for a detected fault.
FAULT_POLICIES: tuple[str, ...] = ("warn", "stop", "raise")


class SensorFault(RuntimeError):
    """Raised for a sensor fault under the ``raise`` policy."""


class DepthUnitsError(SensorFault, ValueError):
    """Depth far beyond the sensor's range: not metres (fault :data:`DEPTH_UNITS`).

    A :class:`SensorFault` for code that catches those, and a ``ValueError`` (bad input: the
    command line reports it in one line with exit status 2).
    """

    fault = DEPTH_UNITS


def depth_from_millimetres(raw: np.ndarray) -> np.ndarray:
    """A millimetre depth image as float32 metres; 0 stays 0.

    Parameters
    ----------
    raw : np.ndarray
        (H, W) depth in millimetres: uint16 as RealSense or Kinect drivers give it, or floats.

    Raises
    ------
    TypeError
        If ``raw`` is neither an integer nor a float array.
    """
    arr = np.asarray(raw)
    if arr.dtype.kind not in "iuf":
        raise TypeError(
            f"millimetre depth must be an integer or float array, got dtype {arr.dtype}"
        )
    return arr.astype(np.float32) / np.float32(1000.0)


def require_observation(observation: object, owner: str) -> Observation:
    """``observation`` if it is an :class:`~openfmnav.types.Observation`, else a TypeError.

    ``owner`` names the caller in the message (``"FBEAgent.act"``). An ``Observation`` has its
    dtypes and shapes checked when it is made; this catches a raw dict or a Gymnasium
    observation passed where the agent expects one.
    """
    if not isinstance(observation, Observation):
        raise TypeError(
            f"{owner} expects an openfmnav.types.Observation, got {type(observation).__name__} "
            "(build one with Observation(rgb=..., depth_m=..., pose=..., tilt_rad=..., "
            "intrinsics=...))"
        )
    return observation


def check_depth_units(depth_m: np.ndarray, max_depth_m: float) -> None:
    """Refuse depth whose median reading exceeds the range by :data:`DEPTH_UNITS_FACTOR`.

    The median is over a regular subsample of about 4096 pixels (cheap enough for every step);
    valid pixels are finite and > 0. An image with no valid pixel passes (that is
    ``depth_dead``'s business).

    Parameters
    ----------
    depth_m : np.ndarray
        (H, W) float depth, meant to be metres.
    max_depth_m : float
        The sensor's range (``robot.max_depth_m``), metres.

    Raises
    ------
    DepthUnitsError
        With the median seen, the range and how to convert.
    """
    stride = max(1, int(math.sqrt(depth_m.size / _UNITS_SAMPLES)))
    sample = depth_m[::stride, ::stride] if depth_m.ndim == 2 else depth_m.ravel()[::stride]
    valid = sample[np.isfinite(sample) & (sample > 0)]
    if valid.size == 0:
        return
    median = float(np.median(valid))
    if median > DEPTH_UNITS_FACTOR * max_depth_m:
        raise DepthUnitsError(
            f"Observation.depth_m: median reading {median:g} is more than "
            f"{DEPTH_UNITS_FACTOR:g}x the sensor's range (robot.max_depth_m = {max_depth_m:g} m); "
            "is this millimetres? Depth must be metres: convert with "
            "openfmnav.sensors.depth_from_millimetres"
        )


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
    max_depth_m : float or None
        The sensor's range (``robot.max_depth_m``); every frame is checked with
        :func:`check_depth_units` against it. None: no unit check.
    """

    dead_depth_steps: int = 10
    max_pose_jump_m: float = 1.0
    min_valid_fraction: float = 0.01
    max_depth_m: float | None = None

    def __post_init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        self._blind = 0
        self._last_xy: tuple[float, float] | None = None

    def check(self, observation: Observation) -> list[str]:
        """Faults seen at this observation (empty when the sensors look sane).

        Raises
        ------
        DepthUnitsError
            If the depth is not metres (see :func:`check_depth_units`), under any policy.
        """
        faults: list[str] = []
        depth = observation.depth_m
        if self.max_depth_m is not None:
            check_depth_units(depth, self.max_depth_m)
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
    def from_config(cls, config: Any, max_depth_m: float | None = None) -> FaultWatch:
        """From an :class:`~openfmnav.config.AgentConfig` (``sensor_fault`` and thresholds) and
        the sensor's range ``max_depth_m`` (``robot.max_depth_m``, metres; None: no unit check).
        """
        return cls(
            str(config.sensor_fault),
            SensorMonitor(
                dead_depth_steps=int(config.dead_depth_steps),
                max_pose_jump_m=float(config.max_pose_jump_m),
                max_depth_m=None if max_depth_m is None else float(max_depth_m),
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
