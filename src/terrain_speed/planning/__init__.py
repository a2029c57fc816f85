"""The adaptive planner (sections V-B-2, V-C-3) as small named parts; see `planner`."""

from terrain_speed.planning.planner import AdaptivePlanner
from terrain_speed.planning.settings import PlannerParams, params_with
from terrain_speed.planning.trace import TickDecision

__all__ = ["AdaptivePlanner", "PlannerParams", "TickDecision", "params_with"]
