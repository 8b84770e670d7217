"""Fast-marching planning and the discrete controller."""

from openfmnav.planning.fmm import geodesic_distance, inflate
from openfmnav.planning.planner import Goal, ObjectGoal, Planner, PlanResult, PointGoal

__all__ = [
    "Goal",
    "ObjectGoal",
    "PlanResult",
    "Planner",
    "PointGoal",
    "geodesic_distance",
    "inflate",
]
