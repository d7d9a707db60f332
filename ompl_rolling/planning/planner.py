"""``RollingPlanner``: an OMPL planner that plans exact rolling motions among obstacles.

It runs an OMPL geometric planner (RRT*, PRM, ...) on the holonomic space ``M`` to get
a path γ, then follows γ with certified local-local plans (:mod:`.steering`),
replanning γ from where the steering got to when a part of it cannot be followed.
It is an ``ob.Planner``: hand it to ``og.SimpleSetup.setPlanner`` or to
``ompl.tools.Benchmark``; the full rolling plan is ``planner.result``.
"""

from __future__ import annotations

import dataclasses
import math
import signal
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from threadpoolctl import threadpool_limits

from ..errors import InvalidInputError
from ..kinematics.pose import rotation_angle, state_to_pose
from ..kinematics.rolling import RolledPath, RollingState
from ..local.planner import LocalPlan, LocalTolerance, plan_of_path
from ..kinematics.plane_paths import corner_count, plane_pieces
from ..optimize import ConnectionOptions, PlanShortener, ShortcutOptions, shortest_connection
from ..trajectory import sample_spacing
from .objective import cost_threshold as _cost_threshold
from .result import RollingPlan, assemble_plan
from .roomy_path import roomy_path
from .route import plan_along_route, route_pieces
from .space import RollingSpace, seed_ompl, wrap_angle
from .steering import SteeringOptions, steer_along

#: OMPL geometric planners this package can use for the holonomic path, by name. Not listed:
#: the informed planners (BITstar, InformedRRTstar, SORRTstar), whose samplers do not support
#: compound state spaces, the KPIECE family, which needs a projection, and FMT/BFMT, which found
#: no path on the corridor with their default sample counts.
GLOBAL_PLANNERS = ("RRTstar", "RRTConnect", "RRT", "PRM", "PRMstar")
#: Roadmap planners: their solve() grows the roadmap in rounds paced by the clock while a second
#: thread looks for a path, so neither their work nor their path would be the same twice (and a
#: Python termination condition polled from that thread hung a Ctrl-C). The package grows their
#: roadmap itself instead, in this thread, and queries it between rounds (:func:`_solve_on_roadmap`).
_ROADMAP_PLANNERS = ("PRM", "PRMstar")
#: Polls of the termination condition per round of roadmap growth (two per milestone sampled).
_ROADMAP_ROUND = 40
#: Milestones the start and the goal are tried to be connected to, nearest first (PRM's own k).
_ROADMAP_NEIGHBOURS = 10

#: The route stage tries at most this many holonomic paths, while its rolls stay below the
#: budget (a route that succeeds takes about 8 000 rolls; one that fails at once, none).
_ROUTE_ATTEMPTS = 3
_ROUTE_ROLLS = 16_000


def available_global_planners() -> list[str]:
    """The names of :data:`GLOBAL_PLANNERS` bound in this OMPL build."""
    return [name for name in GLOBAL_PLANNERS if hasattr(og, name)]


def unknown_planner_reason() -> str:
    return f"unknown planner; available: {', '.join(available_global_planners())}"


def check_global_planner(name, field: str = "planner.global") -> None:
    """An InvalidInputError naming ``field`` unless ``name`` is an available global planner."""
    if name not in available_global_planners():
        raise InvalidInputError(field, name, unknown_planner_reason())


def make_global_planner(name: str, si):
    """An OMPL geometric planner by name, on ``si``."""
    check_global_planner(name)
    return getattr(og, name)(si)


def default_global_time(time_limit: float) -> float:
    """The limit of each global planning when its time is not set: half the solve's time
    limit, at most 30 s (a limit, not a budget: the work budget, about 3 s of sampling on
    a 2-core machine, should end every planning, loaded or not, well before it)."""
    return min(30.0, 0.5 * time_limit)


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
    global_planner : OMPL geometric planner for γ (see :func:`available_global_planners`),
        used only when the straight segment from the start to the goal in M is blocked.
    global_iterations : the work budget of each global planning: polls of its termination
        condition (one per iteration of RRT-style planners), the same on any machine and
        under any load. The γ of the tasks tried took at most 500; 5 000 take about 3 s here,
        well inside the default time limit, so that the budget, not the machine's speed,
        ends a planning that finds nothing (with the full clearance margin, say). PRM and
        PRM*: two polls per milestone (the package grows their roadmap, see
        ``_ROADMAP_PLANNERS``).
    global_optimize : an anytime planner (RRT*, PRM*, ...) spends the whole budget improving
        γ; False (the default): every planner stops at its first exact γ (OMPL's objective,
        path length in M, with an infinite cost threshold).
    global_time : the time limit of each global planning (a limit, not a budget: a planning
        it stops is reported, ``stats["global_planning"]``); None: ``global_time_limit``.
    global_time_limit : the limit when ``global_time`` is None (:class:`~.setup.RollingSetup`
        sets :func:`default_global_time` of the solve's time).
    steering : the local steering's options (neighbourhood, mode, quanta, reach).
    gamma_spacing : spacing (m, OMPL's weighted distance) of the states γ is cut into.
    max_replans : how often γ may be replanned from where the steering got stuck.
    sparse_solution_path : give OMPL only the start and at most ``SPARSE_STATES`` segment ends
        (evenly chosen, the last included) as the solution path (the dense motion stays in
        ``planner.result``). For ``ompl.tools.Benchmark``, which checks every motion of a
        solution path with the holonomic validity checker and computes its clearance state by
        state: minutes on 10⁵ states, and meaningless here.
    direct : first look for a direct exact connection from the start to the goal
        (:func:`~ompl_rolling.optimize.shortest_connection`, within ``connection.max_rolls``);
        the global planner and the steering run only when none is found.
    route : before steering along γ, roll along its plane route and turn the body where
        there is room (:func:`~.route.plan_along_route`), along up to three γ while the
        stage's work budget lasts; steer along the last when that fails.
    roomy_gamma : when no route is rolled, steer along a γ through the roomiest places that
        turns the body in one place (:func:`~.roomy_path.roomy_path`) rather than the global
        planner's, when the grid has one.
    connection : options of the direct search and of the turn along a route.
    optimize : once an exact plan exists, shorten it while the work budget
        (``shortcut.max_rolls``) and the time last, or until the problem definition's
        :class:`~.objective.RolledLengthObjective` is satisfied (its cost threshold).
    shortcut : options of the shortening (:class:`~ompl_rolling.optimize.ShortcutOptions`).
    progress : called with ``{"stage": "direct"}``, ``{"stage": "global", "replans": k}`` before
        each global planning, ``{"stage": "steering", "gamma": j, "of": n, "local_plans": k,
        "rolled": m}`` after each accepted local plan and ``{"stage": "optimizing", "rolled": m}``
        when the plan gets shorter (for progress bars).
    """

    global_planner: str = "RRTstar"
    global_iterations: int = 5_000
    global_optimize: bool = False
    global_time: float | None = None
    global_time_limit: float = 10.0
    steering: SteeringOptions = field(default_factory=lambda: SteeringOptions(neighbourhood=0.1))
    gamma_spacing: float = 0.01
    max_replans: int = 3
    progress: Callable[[dict], None] | None = field(default=None, compare=False)
    sparse_solution_path: bool = False
    direct: bool = True
    route: bool = True
    roomy_gamma: bool = True
    connection: ConnectionOptions = ConnectionOptions(max_rolls=6000)
    optimize: bool = True
    shortcut: ShortcutOptions = ShortcutOptions()


class PlanResultPlanner(ob.Planner):
    """An OMPL planner on a :class:`~.space.RollingSpace` for a :class:`RollingProblem`
    whose ``solve`` leaves its plan, exact or not, in ``result`` (a :class:`RollingPlan`;
    None before a solve and after ``clear``)."""

    def __init__(self, si, name: str, rolling_space: RollingSpace, problem: RollingProblem, options):
        super().__init__(si, name)
        self.si = si  # stored, not captured in a closure: avoids a reference cycle in nanobind
        self.rolling_space = rolling_space
        self.problem = problem
        self.options = options
        self.result: RollingPlan | None = None

    def setup(self):
        super().setup()

    def clear(self):
        super().clear()
        self.result = None


class RollingPlanner(PlanResultPlanner):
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
        super().__init__(si, name, rolling_space, problem, options)
        make_global_planner(options.global_planner, si)  # fail early on a bad name

    def solve(self, ptc):
        """Plan until the goal is reached, ``ptc`` fires (the time limit) or, in the main
        thread, Ctrl-C is pressed; the plan so far is ``self.result`` in every case.

        ``ptc`` is polled between local plans, before every retry, between the maneuvers
        of a local plan, before and after its roll, and ORed into every inner OMPL solve and
        path simplification; after it fires, what remains is the end of the roll under way
        and assembling the result (see :meth:`~.setup.RollingSetup.solve`). A first SIGINT
        stops the planning the same way, reason "interrupted"; a second one aborts it with
        KeyboardInterrupt (see :class:`_Interrupts`).
        """
        # The result must not depend on how many threads BLAS uses (see pyproject.toml).
        with _Interrupts() as interrupts, threadpool_limits(limits=1, user_api="blas"):
            return self._solve(ptc, interrupts)

    def _solve(self, ptc, interrupts: "_Interrupts"):
        started = time.perf_counter()
        problem, opts = self.problem, self.options
        world = problem.world
        pdef = self.getProblemDefinition()
        # The start comes from the problem, not pdef.getStartState(): the bindings hand out
        # that state with ownership, and it is freed twice when its wrapper dies (a crash).
        start = problem.start
        tolerance = LocalTolerance(u=0.1 * problem.position_tolerance, x=0.5 * problem.position_tolerance,
                                   psi=0.5 * problem.orientation_tolerance)
        world.reset_counter()
        report = opts.progress or (lambda _event: None)
        satisfied = _cost_threshold(pdef)

        def should_stop() -> bool:
            return interrupts.poll() or ptc()

        def elapsed() -> float:
            return time.perf_counter() - started

        plans, reasons, direct = [], [], None
        self._seeds = ou.RNG().uniformInt(1, 2**30)  # from the seed OMPL was given before the solve
        self._gamma_sources = []  # what gave each γ: "straight segment" or a planner's name
        self._global_plannings = []  # each sampling planner's run: its work and what ended it
        stats = {"global_time": 0.0, "replans": 0, "rejected_local_plans": {"collision": 0, "bounds": 0, "numerical": 0},
                 "holonomic_path_exact": True}
        ompl_path = _OmplPath(self.si, self.rolling_space)  # built up as local plans are accepted
        if opts.direct:
            report({"stage": "direct"})
            direct = self._direct_connection(tolerance, should_stop, stats)
        if direct is not None:
            plans = [direct]
        else:
            plans = self._steer(ptc, interrupts, tolerance, should_stop, report, stats, reasons,
                                None if opts.sparse_solution_path else ompl_path)
        history = []  # {"time": s, "rolled_length": m} of every exact plan, in order
        if plans and problem.reached(plans[-1].final):
            history.append({"time": elapsed(), "rolled_length": float(sum(p.path.s[-1] for p in plans))})
            if opts.optimize and direct is None and satisfied(history[-1]["rolled_length"]):
                stats["optimization"] = {"stopped_by": "cost threshold", "rolls": 0, "attempts": 0, "accepted": 0}
            elif opts.optimize and direct is None:
                report({"stage": "optimizing", "rolled": history[-1]["rolled_length"]})
                shortened = self._shorten(plans, tolerance, should_stop, satisfied, report, stats, history, started)
                if shortened is not plans:
                    plans, ompl_path = shortened, None
            elif direct is not None:
                stats["optimization"] = {"stopped_by": "direct connection", "rolls": 0, "attempts": 0, "accepted": 0}
        if interrupts.poll():  # what stopped the planning was the interrupt
            reasons = ["interrupted" if r == "time limit" else r for r in reasons]
        stats.update({"global_planner": opts.global_planner,
                      "global_planner_used": ", ".join(dict.fromkeys(self._gamma_sources)) or "none",
                      "global_planning": self._global_plannings,
                      "collision_checks": int(world.checks),
                      "interrupted": interrupts.requested, "cost_history": history})
        self.result = assemble_plan(problem, start, plans, stats, reason="; ".join(r for r in reasons if r),
                                    planning_time=elapsed())
        if not plans:
            return ob.PlannerStatus(ob.PlannerStatus.TIMEOUT)
        self._add_ompl_path(pdef, ompl_path)
        exact = self.result.status == "exact"
        return ob.PlannerStatus(ob.PlannerStatus.EXACT_SOLUTION if exact else ob.PlannerStatus.APPROXIMATE_SOLUTION)

    def _direct_connection(self, tolerance, should_stop, stats) -> LocalPlan | None:
        """The shortest direct exact connection from the start to the goal, if one is found
        within the direct search's work budget."""
        problem, opts = self.problem, self.options
        t0 = time.perf_counter()
        options = dataclasses.replace(opts.connection, keep_clear=opts.steering.keep_clear,
                                      max_step=self._max_step())
        found, rolls = shortest_connection(problem.surface, problem.world, problem.start, problem.goal, options,
                                           should_stop=should_stop, reached=problem.reached)
        stopped_by = ("connection found" if found is not None else "time limit" if should_stop() else
                      "work budget" if rolls >= options.max_rolls else "candidates tried")
        stats["direct"] = {"found": found is not None, "rolls": rolls, "stopped_by": stopped_by,
                           "time": time.perf_counter() - t0}
        if found is None or not problem.reached(found.path.final_state):
            return None
        return plan_of_path(problem.surface, problem.start, problem.goal, tolerance, found.segments, found.path,
                            maneuvers=1, steps={"direct": stats["direct"]})

    def _steer(self, ptc, interrupts, tolerance, should_stop, report, stats, reasons, ompl_path) -> list:
        """Local-local plans along holonomic paths γ, replanned from where the steering got
        stuck (the paper's method); their samples are added to ``ompl_path`` as they are
        accepted (unless None), so that the conversion is done while planning, not after the
        time limit."""
        problem, opts = self.problem, self.options
        plans, replans, global_time = [], 0, 0.0
        rejected = {"collision": 0, "bounds": 0, "numerical": 0}
        current = problem.start
        gamma_exact = True
        rolled, accepted_plans = 0.0, 0

        def accepted(plan, j, n):
            nonlocal rolled, accepted_plans
            if ompl_path is not None:
                ompl_path.add_plan(plan)
            rolled += float(plan.path.s[-1])
            accepted_plans += 1
            report({"stage": "steering", "gamma": j, "of": n, "local_plans": accepted_plans, "rolled": rolled})

        while True:
            report({"stage": "global", "replans": replans})
            t0 = time.perf_counter()
            gamma, exact = self._holonomic_path(current, problem.goal, ptc, interrupts)
            global_time += time.perf_counter() - t0
            gamma_exact &= exact
            if gamma is None:
                reasons.append("time limit" if should_stop() else "no holonomic path found")
                break
            if opts.route and replans == 0:
                # Whether a route can be rolled depends on γ: while the route stage's work
                # budget lasts, a failed route is retried along a new γ (the next of the seed's
                # stream); the steering then follows the first γ.
                route_rolls, attempts, route_gamma = 0, 0, gamma
                while True:
                    routed, spent = self._along_route(route_gamma, tolerance, should_stop, stats)
                    route_rolls, attempts = route_rolls + spent, attempts + 1
                    stats["route"].update(rolls=route_rolls, attempts=attempts)
                    ended = ("route found" if routed is not None else "time limit" if should_stop() else
                             "work budget" if route_rolls >= _ROUTE_ROLLS else
                             "attempts" if attempts == _ROUTE_ATTEMPTS else None)
                    if ended is not None:
                        stats["route"]["stopped_by"] = ended
                        break
                    t0 = time.perf_counter()
                    # Another γ than the straight segment (a route along it failed): the first
                    # one RRTConnect finds.
                    retry, retry_exact = self._holonomic_path(current, problem.goal, ptc, interrupts, "RRTConnect",
                                                              try_straight=False)
                    global_time += time.perf_counter() - t0
                    if retry is None or not retry_exact:
                        stats["route"]["stopped_by"] = "no other γ"
                        break
                    route_gamma = retry
                if routed is not None:
                    plans.append(routed)
                    if ompl_path is not None:
                        ompl_path.add_plan(routed)
                    break
            if replans == 0 and opts.roomy_gamma:
                roomy = roomy_path(problem.surface, problem.world, current, problem.goal,
                                   self.si.getStateValidityChecker().clearance_margin, should_stop)
                if roomy is not None:
                    gamma = roomy
            outcome = steer_along(problem.surface, problem.world, gamma, current, problem.goal, tolerance,
                                  opts.steering, should_stop=should_stop, goal_reached=problem.reached,
                                  on_accept=accepted)
            plans.extend(outcome.plans)
            for k, v in outcome.rejected.items():
                rejected[k] += v
            current = outcome.reached
            reasons.append(outcome.reason)
            if outcome.finished or outcome.reason == "time limit":
                break
            if should_stop():
                reasons.append("time limit")
                break
            if replans >= opts.max_replans:
                break
            replans += 1
        stats.update({"global_time": global_time, "replans": replans, "rejected_local_plans": rejected,
                      "holonomic_path_exact": bool(gamma_exact)})
        return plans

    def _along_route(self, gamma, tolerance, should_stop, stats) -> tuple[LocalPlan | None, int]:
        """A plan along γ's plane route that turns the body where there is room
        (:func:`~.route.plan_along_route`), or None; and the rolls it took."""
        problem, opts = self.problem, self.options
        t0 = time.perf_counter()
        route = route_pieces(np.array([p.x for p in gamma]))
        found, rolls = plan_along_route(problem.surface, problem.world, route, problem.start, problem.goal,
                                        problem.reached, opts.connection, keep_clear=opts.steering.keep_clear,
                                        max_step=self._max_step(), should_stop=should_stop)
        stats["route"] = {"found": found is not None, "rolls": rolls, "time": time.perf_counter() - t0}
        if found is None:
            return None, rolls
        stats["route"].update(turns_at=list(found.turns_at))
        return plan_of_path(problem.surface, problem.start, problem.goal, tolerance, found.segments, found.path,
                            maneuvers=corner_count(found.segments) + 1, steps={"route": stats["route"]}), rolls

    def _shorten(self, plans, tolerance, should_stop, satisfied, report, stats, history, started) -> list:
        """Anytime shortening of an exact plan (:class:`~ompl_rolling.optimize.PlanShortener`)."""
        problem, opts = self.problem, self.options
        segments = np.concatenate([plane_pieces(p.segments) for p in plans])
        path = assemble_plan(problem, problem.start, plans, {}, "", 0.0)
        rolled = RolledPath(problem.surface, path.s, path.u, path.x, path.psi, path.segment_ends, path.chart)
        shortener = PlanShortener(problem.surface, problem.world, problem.start, problem.goal, problem.reached,
                                  dataclasses.replace(opts.shortcut, keep_clear=opts.steering.keep_clear),
                                  max_step=self._max_step())
        offset = history[-1]["time"]

        def improved(result):
            seconds, length = result.history[-1]
            history.append({"time": offset + seconds, "rolled_length": length})
            report({"stage": "optimizing", "rolled": length})

        result = shortener.shorten(segments, rolled, should_stop=should_stop, satisfied=satisfied,
                                   on_improvement=improved, skip_whole=opts.direct)
        stats["optimization"] = {"stopped_by": result.stopped_by, "rolls": result.rolls, "attempts": result.attempts,
                                 "accepted": result.accepted, "length_before": history[0]["rolled_length"],
                                 "time": time.perf_counter() - started - offset}
        if not result.accepted:
            return plans
        return [plan_of_path(problem.surface, problem.start, problem.goal, tolerance, result.segments, result.path,
                             maneuvers=corner_count(result.segments) + 1, steps={"optimized": stats["optimization"]})]

    def _max_step(self) -> float:
        return sample_spacing(self.problem.surface, self.options.steering.max_step)

    # -- the holonomic path γ ----------------------------------------------------------
    def _holonomic_path(self, start: RollingState, goal: RollingState, ptc, interrupts: "_Interrupts",
                        planner: str | None = None, try_straight: bool = True):
        """γ from start to goal as a list of states, and whether it reaches the goal (None if
        the global planner found nothing or the time is up). ``planner``: another global
        planner than the options' for this γ; ``try_straight``: the straight segment first.

        γ keeps the validity checker's clearance margin from the obstacles, a free tube for
        the steering's loops. When the global planner finds no exact path with it, the margin
        is divided by 4, twice: a passage narrower than the tube can still be rolled along
        (see :mod:`.route`). The first approximate path is returned if none is exact."""
        straight = self._straight_path(start, goal) if try_straight else None
        if straight is not None:
            self._gamma_sources.append("straight segment")
            return straight, True
        checker = self.si.getStateValidityChecker()
        margin = checker.clearance_margin
        stop = ob.plannerOrTerminationCondition(ptc, interrupts.stop)
        found = (None, False)
        try:
            for k in range(3):
                checker.clearance_margin = margin / 4 ** k
                gamma, exact = self._global_path(start, goal, ptc, interrupts, planner)
                if exact:
                    return gamma, exact
                if found[0] is None:
                    found = (gamma, exact)
                if stop():
                    break
        finally:
            checker.clearance_margin = margin
        return found

    def _ompl_states(self, *states: RollingState) -> list:
        """New OMPL states holding ``states``."""
        allocated = [self.si.allocState() for _ in states]
        for ompl_state, state in zip(allocated, states):
            self.rolling_space.write(ompl_state, state)
        return allocated

    def _straight_path(self, start: RollingState, goal: RollingState) -> list | None:
        """γ as the straight segment from start to goal in M, if OMPL's motion validator finds
        it free (with the validity checker's clearance margin); else None."""
        si = self.si
        s, g = self._ompl_states(start, goal)
        if not (si.isValid(s) and si.isValid(g) and si.checkMotion(s, g)):
            return None
        return self._gamma_of(og.PathGeometric(si, s, g), start, goal, exact=True)

    def _global_path(self, start: RollingState, goal: RollingState, ptc, interrupts: "_Interrupts",
                     planner: str | None = None):
        """One global planning of γ (see :meth:`_holonomic_path`)."""
        si, opts = self.si, self.options
        name = planner or opts.global_planner
        # Each planning a random stream of its own, from the solve's seed and its place in the
        # solve: never one that depends on how far an earlier planning that its time limit
        # stopped got (nor on the random numbers OMPL drew before the solve).
        seed_ompl(self._seeds + len(self._global_plannings))
        inner = make_global_planner(name, si)
        self._gamma_sources.append(name)
        pdef = ob.ProblemDefinition(si)
        pdef.setStartAndGoalStates(*self._ompl_states(start, goal), 1e-9)
        if not opts.global_optimize:  # any exact γ will do: anytime planners stop at their first
            objective = ob.PathLengthOptimizationObjective(si)
            objective.setCostThreshold(ob.Cost(math.inf))
            pdef.setOptimizationObjective(objective)
        inner.setProblemDefinition(pdef)
        inner.setup()
        # The solve's own limit (the remaining time) and Ctrl-C bound everything done in OMPL;
        # the work budget comes first, so that every poll is counted.
        stop = ob.plannerOrTerminationCondition(ptc, interrupts.stop)
        budget = _PollBudget(opts.global_iterations)
        time_limit = ob.timedPlannerTerminationCondition(opts.global_time or opts.global_time_limit)
        inner_ptc = ob.plannerOrTerminationCondition(ob.PlannerTerminationCondition(budget),
                                                     ob.plannerOrTerminationCondition(stop, time_limit))
        with interrupts.inside_ompl():
            if name in _ROADMAP_PLANNERS:
                _solve_on_roadmap(inner, si, pdef, inner_ptc, *self._ompl_states(start, goal),
                                  first_path=not opts.global_optimize)
            else:
                inner.solve(inner_ptc)
        exact = bool(pdef.hasExactSolution())
        stopped_by = ("iterations" if budget.spent else "time limit" if stop() or time_limit() else
                      "first exact path" if exact and not opts.global_optimize else "planner")
        self._global_plannings.append({"planner": name, "iterations": budget.polls, "stopped_by": stopped_by,
                                       "exact": exact})
        if stop() or not pdef.hasSolution():
            return None, False
        path = og.PathGeometric(pdef.getSolutionPath())  # a copy: the solution's states dangle later
        with interrupts.inside_ompl():
            og.PathSimplifier(si).simplify(path, stop)  # simplifyMax, unless time runs out
        return self._gamma_of(path, start, goal, exact), exact

    def _gamma_of(self, path, start: RollingState, goal: RollingState, exact: bool) -> list:
        """The states of an OMPL path, cut ``gamma_spacing`` apart, from start to goal."""
        n = max(2, int(math.ceil(path.length() / self.options.gamma_spacing)) + 1)
        path.interpolate(n)
        gamma = [self.rolling_space.read(state) for state in path.getStates()]
        # The path ends where the planner got to; steering always aims at the true goal last.
        gamma[0] = start
        if exact:
            gamma[-1] = goal
        else:
            gamma.append(goal)
        return gamma

    def _add_ompl_path(self, pdef, ompl_path: "_OmplPath | None" = None) -> None:
        """Add the plan to ``pdef`` as an OMPL path: ``ompl_path`` if it was built up with the
        plan, else converted now."""
        add_solution_path(pdef, self.si, self.rolling_space, self.result, self.problem.goal, self.getName(),
                          sparse=self.options.sparse_solution_path, prebuilt=ompl_path)


def _solve_on_roadmap(planner, si, pdef, ptc, start, goal, *, first_path: bool = True) -> None:
    """Grow the roadmap of ``planner`` (a PRM) in rounds of ``_ROADMAP_ROUND`` polls until
    ``ptc``, in this thread; after each round, connect ``start`` and ``goal`` to their nearest
    milestones and add the shortest roadmap path between them to ``pdef`` as an exact solution
    (at the first round that has one if ``first_path``, else after the last round)."""
    path, valid = None, {}
    while not ptc():
        this_round = ob.PlannerTerminationCondition(_PollBudget(_ROADMAP_ROUND))
        planner.growRoadmapPtc(ob.plannerOrTerminationCondition(this_round, ptc))
        path = _roadmap_path(planner, si, start, goal, valid) or path
        if path is not None and first_path:
            break
    if path is not None:
        pdef.addSolutionPath(path)


def _roadmap_path(planner, si, start, goal, valid: dict):
    """The shortest path (OMPL's distance) from ``start`` through ``planner``'s roadmap to
    ``goal``, each connected to its ``_ROADMAP_NEIGHBOURS`` nearest milestones where the motion
    is valid: an ``og.PathGeometric``, or None. ``valid`` keeps the motions checked, by (end,
    milestone index): the roadmap only grows, so its indices stay."""
    data = ob.PlannerData(si)
    planner.getPlannerData(data)
    n = data.numVertices()
    if n == 0:
        return None
    states = [data.getVertex(i).getState() for i in range(n)]
    rows, cols, weights = [], [], []
    for i in range(n):
        for j in data.getEdges(i):
            if i < j:
                rows.append(i)
                cols.append(int(j))
                weights.append(si.distance(states[i], states[j]))
    for end, state in ((n, start), (n + 1, goal)):
        distances = np.array([si.distance(state, v) for v in states])
        for i in np.argsort(distances, kind="stable")[:_ROADMAP_NEIGHBOURS]:
            if (end, int(i)) not in valid:
                valid[(end, int(i))] = si.checkMotion(state, states[i])
            if valid[(end, int(i))]:
                rows.append(end)
                cols.append(int(i))
                weights.append(float(distances[i]))
    # (+1e-300: a sparse matrix drops zero entries, and an edge of length 0 is still an edge.)
    graph = coo_matrix((np.asarray(weights) + 1e-300, (rows, cols)), shape=(n + 2, n + 2)).tocsr()
    cost, before = dijkstra(graph, directed=False, indices=n, return_predecessors=True)
    if not math.isfinite(cost[n + 1]):
        return None
    order = [n + 1]
    while order[-1] != n:
        order.append(int(before[order[-1]]))
    path = og.PathGeometric(si)
    for k in reversed(order):
        path.append(start if k == n else goal if k == n + 1 else states[k])
    return path


#: The most states a sparse solution path has (see RollingPlannerOptions.sparse_solution_path).
SPARSE_STATES = 1000


def add_solution_path(pdef, si, rolling_space: RollingSpace, plan, goal: RollingState, name: str, *,
                      sparse: bool = False, prebuilt: "_OmplPath | None" = None) -> None:
    """Add ``plan`` to ``pdef`` as a geometric path: every sample (``prebuilt`` if it holds
    them all), or only the first state and the segment ends (``sparse``; see
    :attr:`RollingPlannerOptions.sparse_solution_path`); approximate unless it is exact."""
    path = prebuilt
    if sparse:
        keep = np.concatenate([[0], plan.segment_ends]) if len(plan.segments) else np.array([0])
        if len(keep) > SPARSE_STATES:
            keep = keep[np.unique(np.linspace(0, len(keep) - 1, SPARSE_STATES).round().astype(int))]
        path = _OmplPath(si, rolling_space)
        path.add(plan.u[keep], plan.x[keep], plan.psi[keep], None if plan.chart is None else plan.chart[keep])
    elif path is None or path.samples != len(plan.s):
        path = _OmplPath(si, rolling_space)
        path.add(plan.u, plan.x, plan.psi, plan.chart)
    goal_state = si.allocState()
    rolling_space.write(goal_state, goal)
    pdef.addSolutionPath(path.path, plan.status != "exact", float(si.distance(path.state, goal_state)), name)


class _PollBudget:
    """A termination condition (for ``ob.PlannerTerminationCondition``) that counts its polls and
    is met after ``polls_allowed`` of them: a global planner's budget in work, not seconds."""

    def __init__(self, polls_allowed: int):
        self.polls_allowed = polls_allowed
        self.polls = 0

    @property
    def spent(self) -> bool:
        return self.polls > self.polls_allowed

    def __call__(self) -> bool:
        self.polls += 1
        return self.spent


class _OmplPath:
    """The plan's samples as an OMPL path, built up as local plans are accepted (steer_along's
    ``on_accept``), so that the conversion, about a microsecond a sample, is done while
    planning and not after the time limit."""

    def __init__(self, si, rolling_space: RollingSpace):
        self.rolling_space = rolling_space
        self.path = og.PathGeometric(si)
        self.state = si.allocState()  # the last sample added
        self.samples = 0

    def add_plan(self, plan) -> None:
        """Append a local plan's samples; each plan starts where the previous one ended, and
        its repeated first sample is dropped (as :func:`.result.assemble_plan` does)."""
        first = 0 if self.samples == 0 else 1
        chart = None if plan.path.chart is None else plan.path.chart[first:]
        self.add(plan.path.u[first:], plan.path.x[first:], plan.path.psi[first:], chart)

    def add(self, u, x, psi, chart=None) -> None:
        # What RollingSpace.write does, for all samples at once (ten times faster than calling
        # it per sample). Plain columns of floats zipped, not a list per row: those would set
        # off the garbage collector, which is slow in a heap the size numba leaves.
        surface = self.rolling_space.surface
        self.samples += len(u)  # (counted as given: the plan's samples)
        if chart is not None:  # the space is of one chart: samples of others (near its poles) are left out
            ours = np.asarray(chart) == surface.chart_index
            u, x, psi = np.asarray(u)[ours], np.asarray(x)[ours], np.asarray(psi)[ours]
        u = surface.domain.wrap(u)
        x = np.asarray(x)
        columns = [c.tolist() for c in (u[:, 0], u[:, 1], x[:, 0], x[:, 1], wrap_angle(psi))]
        state, path, set_values = self.state, self.path, self.rolling_space.set_values
        for values in zip(*columns):
            set_values(state, values)
            path.append(state)  # appends a copy


class _Interrupts:
    """Ctrl-C (SIGINT) during :meth:`RollingPlanner.solve`, in the main thread.

    How a KeyboardInterrupt behaves in the bindings (OMPL 2.0.1, nanobind): raised inside a
    Python callback called from C++ (the validity checker during the inner solve), it
    unwinds through single-threaded planners (RRT*, RRTConnect, RRT) and out of
    ``solve``, and the process stays usable; inside PRM's and PRM*'s own solve, which runs a
    second thread, the unwinding ends in ``std::terminate`` (the process aborts with a core
    dump; the package grows their roadmap itself now, but other callers may solve them).
    So for the duration of the solve, a handler replaces the previous one:

    - The first SIGINT raises nothing. ``requested`` turns True (polled with the time limit
      by the steering and between maneuvers by the local planner) and ``stop``, ORed into
      every inner OMPL solve and simplification, is terminated (a plain C++ condition: a
      Python-callable ``PlannerTerminationCondition`` deadlocks PRM). The solve returns the
      best plan so far, approximate, reason "interrupted", within about the same margin as
      at the time limit.
    - A second SIGINT aborts hard: the previous handler is called (by default it raises
      KeyboardInterrupt; with SIG_DFL the process dies of SIGINT), not from the signal
      handler but at the next :meth:`poll` (every ``should_stop``, the end of every inner
      OMPL call, which returns at once since ``stop`` has fired). So the KeyboardInterrupt
      never unwinds through OMPL's threads, nor surfaces from inside a numba dispatch as a
      ``SystemError`` (which a handler raising at any bytecode does).

    The previous handler is restored when the solve ends. Nothing is installed outside the
    main thread (``ompl.tools.Benchmark`` solves in a thread of its own), nor when SIGINT is
    ignored or not handled by Python.
    """

    def __init__(self):
        self.stop = ob.plannerNonTerminatingCondition()
        self.count = 0
        self._previous = None
        self._installed = False
        self._in_ompl = 0
        self._hard = False

    @property
    def requested(self) -> bool:
        return self.count > 0

    def poll(self) -> bool:
        """Whether a stop was requested; a hard abort asked for (a second SIGINT) is done here."""
        if self._hard and not self._in_ompl:
            self._hard = False
            self._abort()
        return self.count > 0

    def __enter__(self) -> "_Interrupts":
        if threading.current_thread() is threading.main_thread():
            try:
                previous = signal.getsignal(signal.SIGINT)
                if previous not in (None, signal.SIG_IGN):
                    signal.signal(signal.SIGINT, self._handle)
                    self._previous, self._installed = previous, True
            except ValueError:  # not the main interpreter
                pass
        return self

    def __exit__(self, exc_type, *exc) -> bool:
        if self._installed:
            signal.signal(signal.SIGINT, self._previous)
            self._installed = False
        if self._hard and exc_type is None:  # a second SIGINT after the last poll is not lost
            self._hard = False
            self._abort()
        return False

    @contextmanager
    def inside_ompl(self):
        """Around calls into OMPL that call back into Python: a hard abort waits until they return."""
        self._in_ompl += 1
        try:
            yield
        finally:
            self._in_ompl -= 1
        self.poll()

    def _handle(self, signum, frame) -> None:
        self.count += 1
        self.stop.terminate()
        if self.count > 1:
            self._hard = True  # done at the next poll()

    def _abort(self) -> None:
        previous = self._previous
        if callable(previous):
            previous(signal.SIGINT, None)  # default_int_handler raises KeyboardInterrupt
        elif previous == signal.SIG_DFL:
            signal.signal(signal.SIGINT, signal.SIG_DFL)
            self._installed = False
            signal.raise_signal(signal.SIGINT)
