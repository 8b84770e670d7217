"""Shared data types: what flows between the simulator, the models, the map and the planner.

Conventions (see ``docs/architecture.md``):

* World frame: x right, y forward on the floor plane, z up; yaw counter-clockwise from +x.
  Metres and radians everywhere.
* Camera frame: the camera sits at ``camera_height_m`` above the floor at the agent's (x, y),
  looks along the agent's yaw, pitched by ``tilt_rad`` (positive looks up).
* Depth: metres along the optical axis (z-depth, not ray length); 0 or NaN means "no reading".
* Scores: floats in [0, 1].
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from enum import IntEnum
from typing import Any

import numpy as np


class Action(IntEnum):
    """Discrete actions of Habitat ObjectNav."""

    STOP = 0
    MOVE_FORWARD = 1
    TURN_LEFT = 2
    TURN_RIGHT = 3
    LOOK_UP = 4
    LOOK_DOWN = 5

    @classmethod
    def parse(cls, value: object) -> Action:
        """Return ``value`` as an :class:`Action`, accepting the enum, its int or its name.

        Raises
        ------
        ValueError
            If ``value`` names no action; the message lists the valid ones.
        """
        if isinstance(value, cls):
            return value
        if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
            try:
                return cls(int(value))
            except ValueError:
                pass
        if isinstance(value, str):
            key = value.strip().upper()
            if key in cls.__members__:
                return cls[key]
        valid = ", ".join(f"{a.name}={a.value}" for a in cls)
        raise ValueError(f"not an Action: {value!r} (valid: {valid})")


def _check_finite(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return value


@dataclass(frozen=True)
class Pose:
    """Agent pose on the floor plane, world frame.

    Attributes
    ----------
    x_m, y_m : float
        Position in metres.
    yaw_rad : float
        Heading in radians, counter-clockwise from +x.
    """

    x_m: float
    y_m: float
    yaw_rad: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "x_m", _check_finite("Pose.x_m", self.x_m))
        object.__setattr__(self, "y_m", _check_finite("Pose.y_m", self.y_m))
        object.__setattr__(self, "yaw_rad", _check_finite("Pose.yaw_rad", self.yaw_rad))

    @property
    def xy(self) -> tuple[float, float]:
        return (self.x_m, self.y_m)


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics of an image ``height_px`` × ``width_px`` with horizontal FOV ``hfov_deg``.

    Square pixels: ``fx == fy``; principal point at the image centre.
    """

    width_px: int
    height_px: int
    hfov_deg: float

    def __post_init__(self) -> None:
        if int(self.width_px) <= 0 or int(self.height_px) <= 0:
            raise ValueError(
                f"image size must be positive, got {self.width_px}x{self.height_px} px"
            )
        if not 0.0 < float(self.hfov_deg) < 180.0:
            raise ValueError(f"hfov_deg must be in (0, 180), got {self.hfov_deg!r}")

    @property
    def fx(self) -> float:
        """Focal length in pixels."""
        return (self.width_px / 2.0) / math.tan(math.radians(self.hfov_deg) / 2.0)

    @property
    def fy(self) -> float:
        return self.fx

    @property
    def cx(self) -> float:
        return (self.width_px - 1) / 2.0

    @property
    def cy(self) -> float:
        return (self.height_px - 1) / 2.0

    @property
    def vfov_deg(self) -> float:
        return math.degrees(2.0 * math.atan((self.height_px / 2.0) / self.fy))


@dataclass(frozen=True)
class ObjectLabel:
    """What an object is: a category (``"chair"``) and attributes (``{"color": "red"}``)."""

    category: str
    attributes: Mapping[str, str] = field(default_factory=dict)

    @property
    def text(self) -> str:
        """Human-readable phrase, attributes first: ``"red chair"``."""
        parts = [str(v) for _, v in sorted(self.attributes.items())]
        return " ".join([*parts, self.category])


@dataclass(frozen=True)
class TargetObject(ObjectLabel):
    """An object the agent is looking for (a proposal), with an optional reason.

    ``score`` in [0, 1] ranks the proposals of one instruction (1: named in it or the best
    match); it is not compared for equality, so a target is the same object whatever its rank.
    ``rooms`` are the rooms where this object serves the instruction, most likely first (the
    kitchen sink for "where do you keep the brush for the pans?"); empty: any room. Not
    compared either.
    """

    reason: str = ""
    score: float = field(default=1.0, compare=False)
    rooms: tuple[str, ...] = field(default=(), compare=False)


#: The reason the offline backends give an object the instruction itself names; the judge reads
#: it to tell a need that asks for a named object ("I want the white toilet") from one that
#: does not.
NAMED_REASON = "named in the instruction"


#: Joins an area object's name and the goal attributes it lacks: ``"toilet that is not beige"``.
NOT_PHRASE = " that is not "
#: The text every frontier description starts with.
AREA_PREFIX = "This area contains "


def _one_line(text: object) -> str:
    return " ".join(str(text).split())


@dataclass(frozen=True)
class AreaObject:
    """One object named in a frontier area.

    Attributes
    ----------
    name : str
        The map label (a detector prompt, e.g. ``"toilet"``), whitespace made single spaces.
    not_values : tuple of str
        Goal attribute values this object was seen without (``("beige",)`` for a toilet mapped
        without a "beige toilet" detection, see :mod:`openfmnav.exploration.attributes`);
        empty for a plain object.
    """

    name: str
    not_values: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "name", _one_line(self.name))
        values = tuple(v for v in (_one_line(v) for v in self.not_values) if v)
        object.__setattr__(self, "not_values", values)

    def __str__(self) -> str:
        """``"toilet"`` or ``"toilet that is not beige or white"``."""
        if not self.not_values:
            return self.name
        return f"{self.name}{NOT_PHRASE}{' or '.join(self.not_values)}"


@dataclass(frozen=True)
class AreaDescription:
    """What is known to lie near one frontier: a structured record, rendered where it is read.

    The Reasoner receives these records; a language-model backend reads :attr:`text`
    (``"This area contains A, B and C."``), the offline embedding backend reads
    :attr:`objects`, a person reads :meth:`phrase`. Frozen and hashable: the agent reuses
    Reasoner scores keyed by these records.

    Attributes
    ----------
    objects : tuple of AreaObject
        The objects in order, without repeats (same rendered text) or empty names; build from
        labels with :meth:`of`.
    """

    objects: tuple[AreaObject, ...] = ()

    @classmethod
    def of(cls, items: Iterable[str | AreaObject]) -> AreaDescription:
        """The description of ``items`` (labels or objects), order kept, repeats dropped.

        >>> AreaDescription.of(["chair", "bed", "chair"]).text
        'This area contains chair and bed.'
        """
        seen: dict[str, AreaObject] = {}
        for item in items:
            obj = item if isinstance(item, AreaObject) else AreaObject(str(item))
            if obj.name:
                seen.setdefault(str(obj), obj)
        return cls(tuple(seen.values()))

    @property
    def names(self) -> tuple[str, ...]:
        """Each object as text, e.g. ``("toilet that is not beige", "bathtub")``."""
        return tuple(str(o) for o in self.objects)

    def _listed(self) -> str:
        items = self.names
        if len(items) <= 1:
            return "".join(items)
        return f"{', '.join(items[:-1])} and {items[-1]}"

    @property
    def text(self) -> str:
        """``"This area contains A, B and C."`` or ``"This area contains nothing."``.

        >>> AreaDescription.of(["chair", "bed", "tv"]).text
        'This area contains chair, bed and tv.'
        """
        return f"{AREA_PREFIX}{self._listed() or 'nothing'}."

    def __str__(self) -> str:
        return self.text

    def phrase(self) -> str:
        """The area as a reader wants it: ``"area with bed and lamp"``.

        >>> AreaDescription.of(["bed", "lamp"]).phrase()
        'area with bed and lamp'
        >>> AreaDescription().phrase()
        'area: no objects seen yet'
        """
        listed = self._listed()
        return f"area with {listed}" if listed else "area: no objects seen yet"


@dataclass(frozen=True, eq=False)
class SemanticFrame:
    """Ground-truth instance segmentation a simulator may attach to an observation.

    Attributes
    ----------
    instance_ids : np.ndarray
        (H, W) int32, the instance id seen at each pixel, -1 for background (walls, floor).
    objects : Mapping[int, ObjectLabel]
        Label of every instance id that may appear.
    """

    instance_ids: np.ndarray
    objects: Mapping[int, ObjectLabel]


def _dtype_hint(dtype: np.dtype[Any]) -> str:
    if dtype.kind == "O":
        return " (an array of Python objects: build it with np.asarray(x, dtype=np.float32))"
    return ""


def _rgb_hint(rgb: np.ndarray) -> str:
    """What the wrong RGB array holds, to say how to convert it (only on the error path)."""
    if rgb.dtype.kind == "O":
        return " (an array of Python objects: build it with np.asarray(x, dtype=np.uint8))"
    if rgb.dtype.kind not in "fiu" or rgb.size == 0:
        return ""
    lo, hi = float(np.nanmin(rgb)), float(np.nanmax(rgb))
    if rgb.dtype.kind == "f" and lo >= 0.0 and hi <= 1.0:
        return (
            f" with values in [{lo:g}, {hi:g}] (floats in [0, 1]? convert with "
            "(rgb * 255).round().astype(np.uint8))"
        )
    return f" with values in [{lo:g}, {hi:g}] (convert with rgb.clip(0, 255).astype(np.uint8))"


@dataclass(frozen=True, eq=False)
class Observation:
    """One egocentric RGB-D frame with odometry.

    Attributes
    ----------
    rgb : np.ndarray
        (H, W, 3) uint8.
    depth_m : np.ndarray
        (H, W) float32, metres along the optical axis; 0 or NaN where there is no reading.
    pose : Pose
        Agent pose, world frame.
    tilt_rad : float
        Camera pitch in radians, positive looks up, 0 is level.
    intrinsics : CameraIntrinsics
        Of ``rgb`` and ``depth_m`` (same size).
    camera_height_m : float
        Height of the optical centre above the floor.
    semantic : SemanticFrame or None
        Ground-truth instances, only from simulators (used by the oracle perceiver).

    Raises
    ------
    TypeError
        If ``rgb`` is not a uint8 array or ``depth_m`` not a float array (an integer depth image
        is taken for millimetres); the message names the field, the dtype seen and the one
        expected. Depth in the wrong unit but the right dtype is caught by the agent
        (:func:`openfmnav.sensors.check_depth_units`), which knows the sensor's range.
    ValueError
        If a shape does not match ``intrinsics`` or ``tilt_rad``/``camera_height_m`` is not
        finite.
    """

    rgb: np.ndarray
    depth_m: np.ndarray
    pose: Pose
    tilt_rad: float
    intrinsics: CameraIntrinsics
    camera_height_m: float = 0.88
    semantic: SemanticFrame | None = None

    def __post_init__(self) -> None:
        for name in ("rgb", "depth_m"):
            value = getattr(self, name)
            if not isinstance(value, np.ndarray):
                raise TypeError(
                    f"Observation.{name} must be a numpy array, got {type(value).__name__}"
                )
        if np.issubdtype(self.depth_m.dtype, np.integer):
            raise TypeError(
                f"Observation.depth_m must be float metres, got {self.depth_m.dtype} (a "
                "millimetre depth image? use openfmnav.sensors.depth_from_millimetres)"
            )
        if self.depth_m.dtype.kind != "f":
            raise TypeError(
                f"Observation.depth_m must be float metres (float32), got dtype "
                f"{self.depth_m.dtype}{_dtype_hint(self.depth_m.dtype)}"
            )
        if self.rgb.dtype != np.uint8:
            raise TypeError(
                f"Observation.rgb must be uint8 (0 to 255), got dtype {self.rgb.dtype}"
                f"{_rgb_hint(self.rgb)}"
            )
        h, w = self.intrinsics.height_px, self.intrinsics.width_px
        if self.rgb.shape != (h, w, 3):
            raise ValueError(f"rgb must have shape {(h, w, 3)}, got {self.rgb.shape}")
        if self.depth_m.shape != (h, w):
            raise ValueError(f"depth_m must have shape {(h, w)}, got {self.depth_m.shape}")
        _check_finite("Observation.tilt_rad", self.tilt_rad)
        _check_finite("Observation.camera_height_m", self.camera_height_m)


@dataclass(frozen=True, eq=False)
class Detection:
    """One detected object in an image.

    Attributes
    ----------
    label : str
        The requested label it answers (``"chair"`` or ``"red chair"``).
    score : float
        Confidence in [0, 1].
    mask : np.ndarray
        (H, W) bool, the object's pixels.
    box_xyxy : tuple of float or None
        Bounding box in pixels (x0, y0, x1, y1), if the detector gives one.
    """

    label: str
    score: float
    mask: np.ndarray
    box_xyxy: tuple[float, float, float, float] | None = None

    def __post_init__(self) -> None:
        s = float(self.score)
        if not math.isfinite(s):
            raise ValueError(f"Detection.score must be finite, got {self.score!r}")
        object.__setattr__(self, "score", min(1.0, max(0.0, s)))
        if self.mask.ndim != 2:
            raise ValueError(f"Detection.mask must be (H, W), got shape {self.mask.shape}")


@dataclass
class StepExtra:
    """What else happened at one step, beyond the action (a field is empty when it did not).

    Attributes
    ----------
    detections : list of str or None
        Labels of the detections mapped at this step (sorted).
    discovery : dict or None
        The DiscoverVLM call of this step (``new_objects``, ``new_proposals``, ``thought``,
        ``fallback``).
    decision : dict or None
        A frontier choice (``reason``, ``how``, ``frontiers`` with scores, ``chosen``).
    goal_change : dict or None
        The goal was replaced (``kind``, ``label``, ``xy``, ``reason``, ``previous``).
    scan : bool
        The step belongs to the initial 360° scan.
    collision : bool
        The planner saw the last MOVE_FORWARD blocked.
    planner : dict or None
        The planner's step (the agent: ``reached``, ``unreachable``; FBE: ``reason``,
        ``distance_m``, ``replanned``).
    verify_stop : dict or None
        The close-range re-check before a STOP (:mod:`openfmnav.verification.verifier`).
    verification : list of dict or None
        Verification events of this frame.
    stopped_for : list of str or None
        Sensor faults that made the agent stop.
    """

    detections: list[str] | None = None
    discovery: dict[str, Any] | None = None
    decision: dict[str, Any] | None = None
    goal_change: dict[str, Any] | None = None
    scan: bool = False
    collision: bool = False
    planner: dict[str, Any] | None = None
    verify_stop: dict[str, Any] | None = None
    verification: list[dict[str, Any]] | None = None
    stopped_for: list[str] | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form: only what happened (the keys the step's dict used to have)."""
        out: dict[str, Any] = {}
        for name in self.__dataclass_fields__:
            value = getattr(self, name)
            if value is not None and value is not False:
                out[name] = value
        return out


@dataclass
class StepInfo:
    """What the agent did at one step and why; kept in the episode record.

    ``fallbacks`` names every fallback taken at this step (a reply that did not parse, a model
    that timed out, no frontier left, ...), so none is silent.
    """

    step: int
    action: Action
    mode: str = ""
    goal_xy: tuple[float, float] | None = None
    goal_label: str | None = None
    # A frontier goal's area record (``goal_label`` is its text); None for other goals.
    goal_area: AreaDescription | None = None
    collision: bool = False
    fallbacks: list[str] = field(default_factory=list)
    extra: StepExtra = field(default_factory=StepExtra)
    # Sensor faults seen at this step (``openfmnav.sensors``: "depth_dead", "pose_jump").
    faults: list[str] = field(default_factory=list)
