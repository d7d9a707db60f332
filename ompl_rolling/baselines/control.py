"""OMPL control planners on the exact rolling kinematics: a baseline for the local-local
planner (issue #5).

The control is the plane velocity ``w = (vx, vy)`` of the contact point (docs/method.md §2:
any plane curve can be rolled along). Held for a propagation step, it rolls the object
without slip or spin along the straight plane segment of heading ``atan2(vy, vx)`` and
length ``|w|·dt``, integrated by :func:`~ompl_rolling.geometry.development.develop` as
everywhere else in the package. OMPL's control planners search the same
:class:`~ompl_rolling.planning.space.RollingSpace` as the geometric pipeline with that
propagator; :class:`ControlBaselinePlanner` wraps one as a geometric ``ob.Planner`` with
:class:`~ompl_rolling.planning.planner.RollingPlanner`'s constructor and ``.result``, so
that both run under the same ``og.SimpleSetup`` and ``ompl.tools.Benchmark``.

Control planners check validity only at the end of each propagation step: the motion they
return is rolled again densely from the start and certified with :meth:`World.certify`
(:func:`certified_prefix`). What cannot be certified, even sampled more densely, is cut off
(whole segments), and the status comes from the physical errors of what is kept. Control
planners rarely reach a tight goal: expect approximate results.
"""

from __future__ import annotations

import math
import numbers
import time
from dataclasses import dataclass

import numpy as np
from ompl import base as ob
from ompl import control as oc

from ..errors import InvalidInputError, NumericalFailure
from ..geometry import _kernels
from ..geometry.development import MAX_STEPS, develop, integrator_settings
from ..kinematics.rolling import RolledPath, RollingState, dense_sample_spacing, roll_polyline
from ..planning.planner import PlanResultPlanner, add_solution_path
from ..planning.result import RollingPlan
from ..planning.space import RollingSpace, RollingValidityChecker, seed_ompl, wrap_angle
from ..task import DEFAULT_SEED, DEFAULT_TIME
from ..trajectory import MAX_CONTACT_STEP

#: OMPL control planners that work from Python here, by name. Left out (OMPL 2.0.1):
#: ``SST`` and ``PDST``, which have no bound constructor, and ``SyclopRRT`` / ``SyclopEST``
#: (both construct; SyclopRRT was run). They take an ``oc.GridDecomposition`` subclass, whose
#: ``project(state, coord)`` cannot hand coordinates back: the bindings pass a copy of the
#: ``std::vector<double>&`` as a Python list (writes to it are lost, a return value is
#: ignored; a Python ``locateRegion`` is never called), so every state falls in the grid
#: cell of (0, 0) and the lead never leaves it. Syclop's setup also estimates the cells' free
#: volumes from 100 000 validity checks (10 s and more in Python) without polling the
#: termination condition, and neither ``setNumFreeVolumeSamples`` nor ``params()`` is
#: callable to lower that; and its ``solve`` returned EXACT_SOLUTION for the approximate
#: solution it added.
CONTROL_PLANNERS = ("RRT", "KPIECE1", "EST")


def make_control_planner(name: str, si):
    """An OMPL control planner by name (see :data:`CONTROL_PLANNERS`), on the control ``si``."""
    if name not in CONTROL_PLANNERS:
        raise InvalidInputError("planner", name, f"unknown control planner; available: {', '.join(CONTROL_PLANNERS)}")
    return getattr(oc, name)(si)


@dataclass(frozen=True)
class ControlPlannerOptions:
    """Parameters of :class:`ControlBaselinePlanner`.

    Attributes
    ----------
    planner : OMPL control planner, one of :data:`CONTROL_PLANNERS`.
    max_speed : largest contact speed (m/s); None: twice the object's size per second
        (0.2 m/s for a 0.1 m ball). Controls range over the square ±max_speed; faster
        ones (its corners) are clamped to max_speed.
    propagation_step : seconds per propagation step. Validity is checked after every
        step, so ``max_speed × propagation_step`` (by default a tenth of the object's
        size) is the spacing of the checked states along a motion.
    min_control_duration, max_control_duration : how many steps a control is held.
    clearance : clearance (m) the checked states keep from the obstacles.
    goal_threshold : radius of OMPL's goal region, in the space's weighted distance
        (metres); None: the problem's position tolerance.
    max_propagations : stop the control planner after this many propagations (None: at
        the time limit only). With a seed, runs then repeat exactly whatever the load of
        the machine; a time limit alone stops them after a varying amount of work.
    """

    planner: str = "RRT"
    max_speed: float | None = None
    propagation_step: float = 0.05
    min_control_duration: int = 1
    max_control_duration: int = 10
    clearance: float = 0.0
    goal_threshold: float | None = None
    max_propagations: int | None = None
    sparse_solution_path: bool = False  # as RollingPlannerOptions.sparse_solution_path

    def __post_init__(self):
        if self.planner not in CONTROL_PLANNERS:
            raise InvalidInputError("planner", self.planner,
                                    f"unknown control planner; available: {', '.join(CONTROL_PLANNERS)}")
        for name in ("max_speed", "propagation_step", "clearance", "goal_threshold"):
            value = getattr(self, name)
            if value is None and name in ("max_speed", "goal_threshold"):
                continue
            ok = isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)
            if not ok or value < 0 or (value == 0 and name != "clearance"):
                raise InvalidInputError(name, value, "expected a finite number " +
                                        ("≥ 0" if name == "clearance" else "> 0"))
        for name in ("min_control_duration", "max_control_duration", "max_propagations"):
            value = getattr(self, name)
            if value is None and name == "max_propagations":
                continue
            if not (isinstance(value, numbers.Integral) and not isinstance(value, bool) and value >= 1):
                raise InvalidInputError(name, value, "expected an integer ≥ 1")
        if self.max_control_duration < self.min_control_duration:
            raise InvalidInputError("max_control_duration", self.max_control_duration,
                                    f"expected at least min_control_duration ({self.min_control_duration})")

    def speed(self, surface) -> float:
        """The contact speed bound (m/s) for this object."""
        return 2.0 * surface.size if self.max_speed is None else float(self.max_speed)


class RollingPropagator:
    """The rolling kinematics as an OMPL state propagator: a plain callable, since
    ``oc.StatePropagator`` cannot be subclassed from Python.

    ``propagator(start, control, duration, result)`` rolls from ``start`` along the plane
    segment :meth:`segment` of the control, with the compiled integrator of
    :func:`~ompl_rolling.geometry.development.develop` called as ``develop`` calls it
    (same tolerances, so the same numbers) but without its argument checks and result
    arrays, which cost twice the integration of one short segment. Where the contact would
    leave the chart's domain (or the integration fails), ``result`` is the start moved
    beyond the plane bounds: an invalid state, so the planners drop the motion instead of
    crashing.
    """

    def __init__(self, rolling_space: RollingSpace, control_space, max_speed: float):
        surface = rolling_space.surface
        self.rolling_space = rolling_space
        self._control = control_space.getValueAddressAtIndex  # by index, as RollingSpace reads states
        self.surface = surface
        self.max_speed = float(max_speed)
        self.outside = float(rolling_space.bounds.x[1]) + 1.0 + surface.size  # an x beyond the bounds
        self.propagations = 0
        self.failures = 0
        dom = surface.domain
        self._wrap = [(float(lo), float(hi - lo)) if periodic else None
                      for lo, hi, periodic in zip(dom.lower, dom.upper, dom.periodic)]
        self._heading, self._length, self._curvature = np.zeros(1), np.zeros(1), np.zeros(1)
        self._kernel = _kernels.develop
        self._chart = surface.chart_index
        self._before = (*surface._atlas_args, self._chart, self._chart)
        self._after = (*integrator_settings(surface), np.inf, False, MAX_STEPS)

    def segment(self, vx: float, vy: float, duration: float) -> tuple[float, float]:
        """(heading rad, length m) rolled with contact velocity (vx, vy) for ``duration`` s
        (backwards for a negative duration); the speed is clamped to ``max_speed``."""
        heading = math.atan2(vy, vx) + (math.pi if duration < 0 else 0.0)
        return heading, min(math.hypot(vx, vy), self.max_speed) * abs(duration)

    def __call__(self, start, control, duration, result) -> None:
        self.propagations += 1
        self._heading[0], self._length[0] = self.segment(self._control(control, 0), self._control(control, 1),
                                                         duration)
        # Read the start first: OMPL propagates in place (result may be start).
        u1, u2, x1, x2, psi = self.rolling_space.values(start)
        y0 = np.array((u1, u2, psi, x1, x2))
        status, y, chart = self._kernel(*self._before, y0, self._heading, self._length, self._curvature,
                                        *self._after)[:3]
        if status != _kernels.OK or chart != self._chart:
            self.failures += 1
            y = y0.copy()
            y[3] = self.outside
        u = [float(y[c]) if wrap is None else wrap[0] + (float(y[c]) - wrap[0]) % wrap[1]
             for c, wrap in enumerate(self._wrap)]
        self.rolling_space.set_values(result, (u[0], u[1], float(y[3]), float(y[4]), wrap_angle(float(y[2]))))


class ControlValidityChecker(RollingValidityChecker):
    """:class:`RollingValidityChecker` with the pose computed from the compiled chart kernel
    directly: the numbers of ``state_to_pose`` at about a third of its cost, which matters
    here because validity is checked after every propagation step."""

    def distance_of(self, p: RollingState) -> float:
        surface = self.rolling_space.surface
        if not surface.domain.contains_point(p.u) or not self.world.contains_contact(p.x):
            return -math.inf
        return float(self.world.distance(*fast_pose(surface, p)))


def fast_pose(surface, p: RollingState) -> tuple[np.ndarray, np.ndarray]:
    """``state_to_pose`` of one state (R = W(ψ) Fᵀ, t = x − R f(u)) from the compiled forms
    kernel, without the array checks that dominate its cost for a single state."""
    point, frame = _kernels.forms_batch(*surface._kernel_args, np.reshape(p.u, (1, 2)))[:2]
    c, s = math.cos(p.psi), math.sin(p.psi)
    R = np.array([[c, -s, 0.0], [-s, -c, 0.0], [0.0, 0.0, -1.0]]) @ frame[0].T
    return R, np.array([p.x[0], p.x[1], 0.0]) - R @ point[0]


class ControlSetup:
    """An ``oc.SimpleSetup`` of the rolling kinematics on ``rolling_space``: velocity controls
    (``oc.RealVectorControlSpace(space, 2)`` bounded by ±max_speed), the
    :class:`RollingPropagator`, validity by :class:`ControlValidityChecker`.

    Holds the Python objects OMPL does not keep alive. Registers the plane contact as the
    space's default projection (KPIECE1 and EST need one) unless it has one already.
    """

    def __init__(self, rolling_space: RollingSpace, world, options: ControlPlannerOptions):
        speed = options.speed(rolling_space.surface)
        self.control_space = oc.RealVectorControlSpace(rolling_space.space, 2)
        self._bounds = ob.RealVectorBounds(2)
        self._bounds.setLow(-speed)
        self._bounds.setHigh(speed)
        self.control_space.setBounds(self._bounds)
        self.simple_setup = oc.SimpleSetup(self.control_space)
        self.si = self.simple_setup.getSpaceInformation()
        self.propagator = RollingPropagator(rolling_space, self.control_space, speed)
        self.validity = ControlValidityChecker(self.si, rolling_space, world, options.clearance)
        self.simple_setup.setStatePropagator(self.propagator)
        self.simple_setup.setStateValidityChecker(self.validity)
        self.si.setPropagationStepSize(float(options.propagation_step))
        self.si.setMinMaxControlDuration(int(options.min_control_duration), int(options.max_control_duration))
        space = rolling_space.space
        if not space.hasDefaultProjection():
            space.registerDefaultProjection(ob.SubspaceProjectionEvaluator(space, 1))  # the plane contact x


def certified_prefix(surface, world, start: RollingState, segments, max_step: float,
                     refinements: int = 6) -> tuple[RolledPath, int, int]:
    """The longest prefix of whole ``segments`` (heading, length) whose rolling from
    ``start`` :meth:`World.certify` proves collision free.

    Each segment is rolled from where the previous one ended, sampled at most ``max_step``
    apart. Where a step cannot be certified although no sample is in collision (a clearance
    below the step's motion bound: a motion grazing an obstacle), the segment is sampled
    again up to ``2**refinements`` times more densely before it is given up.

    Returns (the rolled path, how many segments it keeps, how many of those were densified).
    """
    pieces, state, densified = [], start, 0
    for heading, length in np.asarray(segments, dtype=float).reshape(-1, 2):
        piece, step = None, float(max_step)
        for _ in range(refinements + 1):
            try:
                piece = roll_polyline(surface, state, [[heading, length]], max_step=step)
            except NumericalFailure:  # the chart's domain (met by the dense roll only): keep what came before
                piece = None
                break
            certificate = world.certify(*piece.poses())
            if certificate.ok or certificate.min_distance <= 0.0:  # certified, or a sample in collision
                break
            piece, step = None, 0.5 * step
        if piece is None or not certificate.ok:
            break
        densified += step < max_step
        pieces.append(piece)
        state = piece.final_state
    if not pieces:
        return RolledPath(surface, np.zeros(1), start.u[None, :].copy(), start.x[None, :].copy(),
                          np.array([start.psi]), np.zeros(0, dtype=int)), 0, 0
    offsets = np.concatenate([[0.0], np.cumsum([p.s[-1] for p in pieces])[:-1]])

    def joined(values):  # each piece starts at the previous one's last sample: drop the repeat
        return np.concatenate([v if k == 0 else v[1:] for k, v in enumerate(values)])

    ends = np.cumsum([len(p.s) - 1 for p in pieces])
    return RolledPath(surface, joined([p.s + o for p, o in zip(pieces, offsets)]), joined([p.u for p in pieces]),
                      joined([p.x for p in pieces]), joined([p.psi for p in pieces]), ends,
                      joined([p.charts for p in pieces])), len(pieces), int(densified)


class ControlBaselinePlanner(PlanResultPlanner):
    """An OMPL control planner on the rolling kinematics, as a geometric ``ob.Planner``.

    Same constructor and ``.result`` (a :class:`RollingPlan`) as
    :class:`~ompl_rolling.planning.planner.RollingPlanner`. Each ``solve(ptc)`` builds a
    :class:`ControlSetup` on ``rolling_space``, runs the control planner until ``ptc``
    (or ``options.max_propagations``), keeps the certified prefix of its motion and adds it,
    densely sampled, to the problem definition as an exact or approximate solution by the
    physical errors. Seed OMPL (:func:`~ompl_rolling.planning.space.seed_ompl`) before
    solving for repeatable runs.

    Parameters
    ----------
    si : the geometric SpaceInformation of ``rolling_space`` (as for RollingPlanner).
    rolling_space : the :class:`~ompl_rolling.planning.space.RollingSpace`.
    problem : the :class:`~ompl_rolling.planning.planner.RollingProblem`; its start and goal
        are what is planned.
    options : :class:`ControlPlannerOptions`.
    """

    def __init__(self, si, rolling_space: RollingSpace, problem,
                 options: ControlPlannerOptions = ControlPlannerOptions(), name: str | None = None):
        super().__init__(si, name or f"Control{options.planner}", rolling_space, problem, options)
        self._warm_up()

    def solve(self, ptc):
        started = time.perf_counter()
        problem, opts = self.problem, self.options
        surface, world = problem.surface, problem.world
        world.reset_counter()
        inner = ControlSetup(self.rolling_space, world, opts)
        propagator = inner.propagator
        s, g = inner.si.allocState(), inner.si.allocState()
        # The start comes from the problem: pdef.getStartState() hands out a state that is freed twice.
        self.rolling_space.write(s, problem.start)
        self.rolling_space.write(g, problem.goal)
        threshold = problem.position_tolerance if opts.goal_threshold is None else opts.goal_threshold
        inner.simple_setup.setStartAndGoalStates(s, g, float(threshold))
        inner.simple_setup.setPlanner(make_control_planner(opts.planner, inner.si))
        stop = ptc
        if opts.max_propagations is not None:
            limit = int(opts.max_propagations)
            stop = ob.plannerOrTerminationCondition(
                ptc, ob.PlannerTerminationCondition(lambda: propagator.propagations >= limit))
        t0 = time.perf_counter()
        inner.simple_setup.solve(stop)
        control_time = time.perf_counter() - t0
        found = np.empty((0, 2))
        control_exact = False
        if inner.simple_setup.haveSolutionPath():
            control_exact = bool(inner.simple_setup.haveExactSolutionPath())
            path = inner.simple_setup.getSolutionPath()  # read at once: its states and controls dangle later
            control = inner.control_space.getValueAddressAtIndex
            found = np.array([propagator.segment(control(c, 0), control(c, 1), d)
                              for c, d in zip(path.getControls(), path.getControlDurations())]).reshape(-1, 2)
        rolled, kept, densified = certified_prefix(surface, world, problem.start, found,
                                                   min(dense_sample_spacing(surface), MAX_CONTACT_STEP))
        segments = found[:kept]

        errors = problem.errors(rolled.final_state)
        exact = problem.reached(rolled.final_state)
        dropped = len(found) - kept
        if exact:
            reason = ""
        elif not len(found):
            reason = f"control planner {opts.planner} found no motion"
        else:
            reason = (f"control planner {opts.planner} returned an {'exact' if control_exact else 'approximate'} "
                      f"solution of {len(found)} controls")
            if dropped:
                reason += f"; the last {dropped} could not be certified collision free and were dropped"
        stats = {"planning_time": time.perf_counter() - started, "rolled_length": float(rolled.s[-1]),
                 "maneuvers": int(kept), "predicted_maneuvers": 0, "local_plans": 0, "replans": 0,
                 "global_planner": f"control:{opts.planner}", "global_time": control_time,
                 "collision_checks": int(world.checks), "propagations": propagator.propagations,
                 "propagations_per_second": propagator.propagations / control_time if control_time > 0 else 0.0,
                 "propagation_failures": propagator.failures, "control_exact": control_exact,
                 "control_segments": len(found), "uncertified_segments_dropped": dropped,
                 "densified_segments": densified}
        self.result = RollingPlan(surface=surface, start=problem.start, goal=problem.goal,
                                  status="exact" if exact else "approximate", final_error=errors,
                                  segments=segments, s=rolled.s, u=rolled.u, x=rolled.x, psi=rolled.psi,
                                  stats=stats, reason=reason, chart=rolled.chart)
        if not kept:
            return ob.PlannerStatus(ob.PlannerStatus.TIMEOUT)
        self._add_ompl_path(self.getProblemDefinition())
        return ob.PlannerStatus(ob.PlannerStatus.EXACT_SOLUTION if exact else ob.PlannerStatus.APPROXIMATE_SOLUTION)

    def _add_ompl_path(self, pdef) -> None:
        add_solution_path(pdef, self.si, self.rolling_space, self.result, self.problem.goal, self.getName(),
                          sparse=self.options.sparse_solution_path)

    def _warm_up(self) -> None:
        """Run the compiled kernels once, so that loading them from numba's disk cache (or
        compiling them, once per machine) is not charged to a solve."""
        p, surface, world = self.problem.start, self.problem.surface, self.problem.world
        develop(surface, p.u, p.psi, p.x, (0.0,), (1e-3 * surface.size,))
        R, t = fast_pose(surface, p)
        world.distance(R, t)
        world.certify(np.stack([R, R]), np.stack([t, t]))


def solve_with_control_planner(setup, options: ControlPlannerOptions = ControlPlannerOptions(),
                               time_limit: float = DEFAULT_TIME, seed: int = DEFAULT_SEED) -> RollingPlan:
    """Plan a :class:`~ompl_rolling.planning.setup.RollingSetup`'s problem (or that of any
    object with its ``simple_setup``, ``si``, ``rolling_space`` and ``problem``) with a control
    planner for at most ``time_limit`` seconds, OMPL seeded by ``seed``: the counterpart of
    ``RollingSetup.solve``. Earlier solutions are cleared from ``setup.simple_setup``, and
    the planner is left set in it."""
    if setup.problem is None:
        raise InvalidInputError("start", None, "set the start and goal before planning")
    if not (isinstance(time_limit, numbers.Real) and math.isfinite(time_limit) and time_limit > 0):
        raise InvalidInputError("time", time_limit, "expected a positive number of seconds")
    seed_ompl(seed)
    planner = ControlBaselinePlanner(setup.si, setup.rolling_space, setup.problem, options)
    setup.simple_setup.clear()
    setup.simple_setup.setPlanner(planner)
    setup.simple_setup.solve(float(time_limit))
    return planner.result
