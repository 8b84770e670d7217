"""openfmnav: open-set zero-shot object navigation with foundation models (OpenFMNav)."""

from openfmnav.types import (
    Action,
    AreaDescription,
    AreaObject,
    CameraIntrinsics,
    Detection,
    ObjectLabel,
    Observation,
    Pose,
    SemanticFrame,
    TargetObject,
)

__version__ = "0.1.0"

__all__ = [
    "Action",
    "AreaDescription",
    "AreaObject",
    "CameraIntrinsics",
    "Detection",
    "ObjectLabel",
    "Observation",
    "Pose",
    "SemanticFrame",
    "TargetObject",
    "__version__",
]
