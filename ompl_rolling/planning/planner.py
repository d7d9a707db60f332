"""``RollingPlanner``: an OMPL planner that plans exact rolling motions among obstacles.

It runs an OMPL geometric planner (RRT*, PRM, ...) on the holonomic space ``M`` to get
a path γ, then follows γ with certified local-local plans (:mod:`.steering`),
replanning γ from where the steering got to when a part of it cannot be followed.
It is an ``ob.Planner``: hand it to ``og.SimpleSetup.setPlanner`` or to
``ompl.tools.Benchmark``; the full rolling plan is ``planner.result``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from ompl import base as ob
from ompl import geometric as og

from ..errors import InvalidInputError
from ..kinematics.pose import rotation_angle, state_to_pose
from ..kinematics.rolling import RollingState
from ..local.planner import LocalTolerance
from .result import RollingPlan, assemble_plan
from .space import RollingSpace
from .steering import SteeringOptions, steer_along

#: OMPL geometric planners this package can use for the holonomic path, by name. Not listed:
#: the informed planners (BITstar, InformedRRTstar, SORRTstar), whose samplers do not support
#: compound state spaces, the KPIECE family, which needs a projection, and FMT/BFMT, which found
#: no path on the corridor with their default sample counts.
GLOBAL_PLANNERS = ("RRTstar", "RRTConnect", "RRT", "PRM", "PRMstar")


def available_global_planners() -> list[str]:
    """The names of :data:`GLOBAL_PLANNERS` bound in this OMPL build."""
    return [name for name in GLOBAL_PLANNERS if hasattr(og, name)]


def make_global_planner(name: str, si):
    """An OMPL geometric planner by name, on ``si``."""
    if name not in available_global_planners():
        raise InvalidInputError("planner.global", name, f"unknown planner; available: {', '.join(available_global_planners())}")
    return getattr(og, name)(si)


@dataclass(frozen=True)
class RollingProblem:
    """What to plan: the object, the world, start and goal (states and orientations), and
    the physical goal tolerance (contact position in metres, orientation in radians)."""

    surface: object
    world: object
    start: RollingState
    goal: RollingState
    position_tolerance: float = 1e-3
    orientation_tolerance: float = 1e-3

    @property
    def goal_orientation(self) -> np.ndarray:
        return state_to_pose(self.surface, self.goal.u, self.goal.x, self.goal.psi)[0]

    def errors(self, p: RollingState) -> dict:
        """Physical errors of state p: contact distance (m) and rotation angle to the goal (rad)."""
        R = state_to_pose(self.surface, p.u, p.x, p.psi)[0]
        return {"position": float(np.linalg.norm(p.x - self.goal.x)),
                "orientation": float(rotation_angle(R, self.goal_orientation))}

    def reached(self, p: RollingState) -> bool:
        e = self.errors(p)
        return e["position"] <= self.position_tolerance and e["orientation"] <= self.orientation_tolerance


@dataclass(frozen=True)
class RollingPlannerOptions:
    """Parameters of :class:`RollingPlanner`.

    Attributes
    ----------
    global_planner : OMPL geometric planner for γ (see :func:`available_global_planners`).
    global_time : seconds given to each global planning (anytime planners use all of it);
        None: a fifth of the time of the solve, at most 10 s.
    steering : the local steering's options (neighbourhood, mode, quanta, reach).
    gamma_spacing : spacing (m, OMPL's weighted distance) of the states γ is cut into.
    max_replans : how often γ may be replanned from where the steering got stuck.
    """

    global_planner: str = "RRTstar"
    global_time: float | None = None
    steering: SteeringOptions = field(default_factory=lambda: SteeringOptions(neighbourhood=0.1))
    gamma_spacing: float = 0.01
    max_replans: int = 3


class RollingPlanner(ob.Planner):
    """OMPL planner of exact rolling motions (see the module docstring).

    Parameters
    ----------
    si : the SpaceInformation of a :class:`~.space.RollingSpace` with a
        :class:`~.space.RollingValidityChecker`.
    rolling_space : that space's wrapper (reads and writes states).
    problem : the rolling problem; its start and goal are what is planned (set the same ones
        in the problem definition, as :class:`~.setup.RollingSetup` does).
    options : :class:`RollingPlannerOptions`.
    """

    def __init__(self, si, rolling_space: RollingSpace, problem: RollingProblem,
                 options: RollingPlannerOptions = RollingPlannerOptions(), name: str = "RollingLocalLocal"):
        super().__init__(si, name)
        self.si = si
        self.rolling_space = rolling_space
        self.problem = problem
        self.options = options
        make_global_planner(options.global_planner, si)  # fail early on a bad name
        self.result: RollingPlan | None = None

    def setup(self):
        super().setup()

    def clear(self):
        super().clear()
        self.result = None

    def solve(self, ptc):
        started = time.perf_counter()
        problem, opts = self.problem, self.options
        surface, world = problem.surface, problem.world
        pdef = self.getProblemDefinition()
        # The start comes from the problem, not pdef.getStartState(): the bindings hand out
        # that state with ownership, and it is freed twice when its wrapper dies (a crash).
        start = problem.start
        tolerance = LocalTolerance(u=0.1 * problem.position_tolerance, x=0.5 * problem.position_tolerance,
                                   psi=0.5 * problem.orientation_tolerance)
        world.reset_counter()
        plans, replans, global_time, reasons = [], 0, 0.0, []
        rejected = {"collision": 0, "bounds": 0, "numerical": 0}
        current = start
        gamma_exact = True
        while True:
            t0 = time.perf_counter()
            gamma, exact = self._holonomic_path(current, problem.goal, ptc)
            global_time += time.perf_counter() - t0
            gamma_exact &= exact
            if gamma is None:
                reasons.append("no holonomic path found")
                break
            outcome = steer_along(surface, world, gamma, current, problem.goal, tolerance, opts.steering,
                                  should_stop=ptc, goal_reached=problem.reached)
            plans.extend(outcome.plans)
            for k, v in outcome.rejected.items():
                rejected[k] += v
            current = outcome.reached
            if outcome.finished or outcome.reason == "time limit" or replans >= opts.max_replans or ptc():
                reasons.append(outcome.reason)
                break
            reasons.append(outcome.reason)
            replans += 1

        stats = {"global_planner": opts.global_planner, "global_time": global_time,
                 "replans": replans, "rejected_local_plans": rejected,
                 "collision_checks": int(world.checks), "holonomic_path_exact": bool(gamma_exact)}
        self.result = assemble_plan(problem, start, plans, stats, reason="; ".join(r for r in reasons if r),
                                    planning_time=time.perf_counter() - started)
        if not plans:
            return ob.PlannerStatus(ob.PlannerStatus.TIMEOUT)
        self._add_ompl_path(pdef)
        exact = self.result.status == "exact"
        return ob.PlannerStatus(ob.PlannerStatus.EXACT_SOLUTION if exact else ob.PlannerStatus.APPROXIMATE_SOLUTION)

    # -- the holonomic path γ ----------------------------------------------------------
    def _holonomic_path(self, start: RollingState, goal: RollingState, ptc):
        """γ from start to goal as a list of states (None if the global planner found nothing)."""
        si = self.si
        inner = make_global_planner(self.options.global_planner, si)
        pdef = ob.ProblemDefinition(si)
        s, g = si.allocState(), si.allocState()
        self.rolling_space.write(s, start)
        self.rolling_space.write(g, goal)
        pdef.setStartAndGoalStates(s, g, 1e-9)
        inner.setProblemDefinition(pdef)
        inner.setup()
        inner_ptc = ob.plannerOrTerminationCondition(
            ptc, ob.timedPlannerTerminationCondition(self.options.global_time or 1.0))
        inner.solve(inner_ptc)
        if not pdef.hasSolution():
            return None, False
        exact = bool(pdef.hasExactSolution())
        path = og.PathGeometric(pdef.getSolutionPath())  # a copy: the solution's states dangle later
        og.PathSimplifier(si).simplifyMax(path)
        n = max(2, int(math.ceil(path.length() / self.options.gamma_spacing)) + 1)
        path.interpolate(n)
        gamma = [RollingSpace.read(state) for state in path.getStates()]
        # The path ends where the planner got to; steering always aims at the true goal last.
        gamma[0] = start
        if exact:
            gamma[-1] = goal
        else:
            gamma.append(goal)
        return gamma, exact

    def _add_ompl_path(self, pdef) -> None:
        si = self.si
        path = og.PathGeometric(si)
        state = si.allocState()
        plan = self.result
        for u, x, psi in zip(plan.u, plan.x, plan.psi):
            self.rolling_space.write(state, RollingState(u, x, psi))
            path.append(state)  # appends a copy
        goal = si.allocState()
        self.rolling_space.write(goal, self.problem.goal)
        pdef.addSolutionPath(path, plan.status != "exact", float(si.distance(state, goal)), self.getName())
