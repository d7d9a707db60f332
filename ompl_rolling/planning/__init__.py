"""Planning among obstacles with OMPL: the state space, the RollingPlanner, the steering along γ."""

from .planner import (GLOBAL_PLANNERS, RollingPlanner, RollingPlannerOptions, RollingProblem,
                      available_global_planners, make_global_planner)
from .result import RollingPlan
from .setup import RollingSetup
from .space import RollingSpace, RollingValidityChecker
from .steering import SteeringOptions, steer_along

__all__ = ["GLOBAL_PLANNERS", "RollingPlan", "RollingPlanner", "RollingPlannerOptions", "RollingProblem",
           "RollingSetup", "RollingSpace", "RollingValidityChecker", "SteeringOptions",
           "available_global_planners", "make_global_planner", "steer_along"]
