"""Observation → top-down map: grid geometry, depth projection and the VSSM."""

from openfmnav.mapping.grid import Grid
from openfmnav.mapping.projection import FrameCells, ProjectedFrame, project_depth, rasterize
from openfmnav.mapping.vssm import VSSM, MapInstance

__all__ = [
    "VSSM",
    "FrameCells",
    "Grid",
    "MapInstance",
    "ProjectedFrame",
    "project_depth",
    "rasterize",
]
