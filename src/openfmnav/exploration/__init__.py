"""Frontier extraction, clustering and descriptions on the VSSM."""

from openfmnav.exploration.frontiers import (
    Frontier,
    describe,
    find_frontiers,
    frontier_is_open,
    frontier_mask,
)

__all__ = ["Frontier", "describe", "find_frontiers", "frontier_is_open", "frontier_mask"]
