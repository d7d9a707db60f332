"""``RollingSetup``: an ``og.SimpleSetup``-style entry point for rolling problems.

    setup = RollingSetup(surface, world)
    setup.set_start_and_goal(start, goal)          # RollingState each
    setup.set_planner("RRTstar", neighbourhood=0.16)
    plan = setup.solve(time=30.0, seed=1)          # a RollingPlan: status, errors, samples, stats

``setup.simple_setup`` is the underlying ``og.SimpleSetup`` with a
:class:`RollingPlanner` set, for ``ompl.tools.Benchmark``.
"""

from __future__ import annotations

import dataclasses
import math

from ompl import geometric as og

import numpy as np

from ..errors import InvalidInputError
from ..kinematics.pose import contact_state, quaternion_to_matrix, state_to_pose
from ..kinematics.rolling import RollingState
from ..local.planner import default_neighbourhood
from ..task import DEFAULT_SEED, DEFAULT_TIME, MAX_SEED
from .planner import RollingPlanner, RollingPlannerOptions, RollingProblem, default_global_time
from .objective import RolledLengthObjective
from .result import RollingPlan
from .space import RollingSpace, RollingValidityChecker, quiet_ompl, seed_ompl
from .steering import SteeringOptions


class RollingSetup:
    """Build the OMPL space, validity checker and planner for one object in one world.

    Parameters
    ----------
    surface : the rolling object.
    world : the obstacles and plane bounds (:class:`ompl_rolling.world.World`).
    clearance : the clearance (m) the holonomic path keeps from obstacles, so that it runs
        in a free tube the local plans can use; default a quarter of the default
        neighbourhood (local plans swing out by about half a neighbourhood around γ).
    log_level : OMPL's console log level.
    """

    def __init__(self, surface, world, *, clearance: float | None = None, log_level: str = "LOG_WARN"):
        if world.bounds is None:
            raise InvalidInputError("workspace.bounds", None, "planning needs bounds for the plane contact")
        quiet_ompl(log_level)
        self.surface = surface
        self.world = world
        self.rolling_space = RollingSpace(surface, world.bounds)
        self.simple_setup = og.SimpleSetup(self.rolling_space.space)
        self.si = self.simple_setup.getSpaceInformation()
        self._clearance = 0.25 * default_neighbourhood(surface) if clearance is None else float(clearance)
        self.validity = RollingValidityChecker(self.si, self.rolling_space, world, self._clearance)
        self.simple_setup.setStateValidityChecker(self.validity)
        #: The problem's cost, rolled length (m); give it a threshold to stop optimizing there:
        #: ``setup.objective.setCostThreshold(ob.Cost(2.0))``.
        self.objective = RolledLengthObjective(self.si, self.rolling_space)
        self.simple_setup.setOptimizationObjective(self.objective)
        self._compile_kernels()
        self.problem: RollingProblem | None = None
        self.options = RollingPlannerOptions(steering=SteeringOptions(neighbourhood=default_neighbourhood(surface)))
        self.planner: RollingPlanner | None = None
        self._time_and_seed = (DEFAULT_TIME, DEFAULT_SEED)  # of the last RollingSetup.solve, for as_task

    @classmethod
    def from_task(cls, task, *, global_planner: str | None = None, log_level: str = "LOG_WARN") -> "RollingSetup":
        """A setup with the task's object, world, start, goal, tolerance and planner options
        (``global_planner`` overrides the task's)."""
        setup = cls(task.surface, task.world, log_level=log_level)
        setup.set_start_and_goal(task.start, task.goal, position_tolerance=task.tolerance.position,
                                 orientation_tolerance=task.tolerance.orientation)
        local, planner = task.planner.local, task.planner
        setup.set_planner(global_planner or planner.global_planner, neighbourhood=local.neighbourhood,
                          mode=local.mode, quanta=local.quanta, max_step=planner.max_step, loops=local.loops,
                          size_loops=local.size_loops, direct=planner.direct, route=planner.route,
                          optimize=planner.optimize)
        return setup

    def resting(self, orientation, contact) -> RollingState:
        """The state of the object resting on the plane with ``orientation`` (a quaternion
        ``[x, y, z, w]`` or a rotation matrix, body to world) and its lowest point at ``contact``."""
        R = np.asarray(orientation, dtype=float)
        if R.shape == (4,):
            R = quaternion_to_matrix(R, field="orientation")
        elif R.shape != (3, 3) or not np.all(np.isfinite(R)) or not np.allclose(R.T @ R, np.eye(3), atol=1e-9) \
                or np.linalg.det(R) < 0:
            raise InvalidInputError("orientation", orientation, "expected a quaternion [x, y, z, w] or a rotation matrix")
        contact = np.asarray(contact, dtype=float)
        if contact.shape != (2,) or not np.all(np.isfinite(contact)):
            raise InvalidInputError("contact", contact.tolist(), "expected a point [x, y] on the plane")
        return RollingState.of(*contact_state(self.surface, R, contact))

    def set_start_and_goal(self, start: RollingState, goal: RollingState, *, position_tolerance: float = 1e-3,
                           orientation_tolerance: float = 1e-3) -> None:
        for name, value in (("tolerance.position", position_tolerance), ("tolerance.orientation", orientation_tolerance)):
            if not (math.isfinite(value) and value > 0):
                raise InvalidInputError(name, value, "expected a positive number")
        self.problem = RollingProblem(self.surface, self.world, start, goal, position_tolerance, orientation_tolerance)
        # A start or goal nearer an obstacle than the path's clearance margin would be invalid
        # to OMPL: shrink the margin to half their clearance (they are collision-free).
        ends = min(self.validity.distance_of(start), self.validity.distance_of(goal))
        self.validity.clearance_margin = min(self._clearance, 0.5 * ends) if ends > 0 else self._clearance
        s, g = self.si.allocState(), self.si.allocState()
        self.rolling_space.write(s, start)
        self.rolling_space.write(g, goal)
        self.simple_setup.setStartAndGoalStates(s, g, 1e-9)
        self.planner = None

    def set_planner(self, global_planner: str = "RRTstar", *, global_time: float | None = None,
                    global_iterations: int | None = None, global_optimize: bool = False,
                    neighbourhood: float | None = None, mode: str = "tuned", quanta: str = "pair",
                    max_step: float | None = None, max_replans: int = 3, local_method: str = "local-local",
                    loops: str = "lobe", size_loops: bool = True, direct: bool = True, route: bool = True,
                    roomy_gamma: bool = True, optimize: bool = True) -> None:
        """Choose the global planner by name and the local steering's parameters
        (``local_method``: ``"local-local"`` or the ``"continuation"`` baseline; ``loops``:
        ``"lobe"`` or ``"quadrilateral"``, sized by the free space unless ``size_loops`` is
        False); ``direct``: look for a direct connection first; ``route``: roll along γ's
        route and turn where there is room before steering; ``roomy_gamma``: where no route
        rolls, steer along a γ through the roomiest places, turning in one; ``optimize``:
        shorten the first exact plan; ``global_iterations``, ``global_optimize``, ``global_time``: the global
        planner's work budget, whether an anytime one spends it improving γ, and its time
        limit (see :class:`~.planner.RollingPlannerOptions`)."""
        steering = SteeringOptions(neighbourhood=neighbourhood or default_neighbourhood(self.surface),
                                   mode=mode, quanta=quanta, max_step=max_step, local_method=local_method,
                                   loops=loops, size_loops=size_loops)
        self.options = RollingPlannerOptions(global_planner=global_planner,
                                             global_time=self.options.global_time if global_time is None else global_time,
                                             global_iterations=self.options.global_iterations
                                             if global_iterations is None else global_iterations,
                                             global_optimize=global_optimize,
                                             steering=steering, max_replans=max_replans, direct=direct,
                                             route=route, roomy_gamma=roomy_gamma, optimize=optimize)
        self.planner = None

    def make_planner(self) -> RollingPlanner:
        """A :class:`RollingPlanner` for the current problem (for ``SimpleSetup`` or ``Benchmark``)."""
        if self.problem is None:
            raise InvalidInputError("start", None, "set the start and goal before planning")
        return RollingPlanner(self.si, self.rolling_space, self.problem, self.options)

    def solve(self, time: float = DEFAULT_TIME, seed: int = DEFAULT_SEED, *, progress=None) -> RollingPlan:
        """Plan for at most ``time`` seconds with OMPL seeded by ``seed``; the plan, exact or not.

        The time limit holds for the whole call. Planning stops when it is reached (checked
        between local plans, before every retry, between the maneuvers of a local plan,
        before and after its roll, and inside every OMPL solve and path simplification), and
        the call returns within max(0.5 s, 5 %) after it: what remains is the end of the roll
        under way (one compiled call: about 0.05 s for a tuned local plan, up to 0.3 s for one
        in ``paper`` mode) and assembling the result (about 0.15 s per million samples; the
        OMPL solution path is built up while planning). The plan is then ``"approximate"``,
        with its final errors and a reason containing "time limit", and holds only whole,
        certified local plans (one rolled but not yet certified is dropped). The numba
        compilation is done by ``__init__`` and is not charged to ``time``.

        ``progress``, if given, is called with the planner's progress events (see
        :class:`~.planner.RollingPlannerOptions`).

        Ctrl-C (SIGINT, in the main thread) stops the planning the same way, with reason
        "interrupted"; a second Ctrl-C aborts it with KeyboardInterrupt (see
        :class:`~.planner.RollingPlanner`).
        """
        if not (math.isfinite(time) and time > 0):
            raise InvalidInputError("planner.time", time, "expected a positive number of seconds")
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed <= MAX_SEED:
            raise InvalidInputError("planner.seed", seed, "expected an integer from 0 to 2**64 - 1 (OMPL's RNG)")
        seed_ompl(seed)
        self._time_and_seed = (float(time), int(seed))
        options = self.options
        self.options = dataclasses.replace(self.options, progress=progress,
                                           global_time_limit=default_global_time(time))
        try:
            self.planner = self.make_planner()
        finally:
            self.options = options  # the limit of a global planning is half of each solve's own
        self.simple_setup.setPlanner(self.planner)
        self.simple_setup.solve(time)
        return self.planner.result


    def as_task(self):
        """The problem as a :class:`~ompl_rolling.task.Task` (object, world, start, goal,
        tolerance, planner options with the time and seed of the last :meth:`solve`), for the
        verifier and the pictures."""
        from ..task import LocalOptions, PlannerOptions, Task, Tolerance
        if self.problem is None:
            raise InvalidInputError("start", None, "set the start and goal first")
        p, steering = self.problem, self.options.steering
        pose = {}
        for name, state in (("start", p.start), ("goal", p.goal)):
            R, _ = state_to_pose(self.surface, state.u, state.x, state.psi)
            pose[name] = (R, np.array(state.x, dtype=float))
        o = self.options
        planner = PlannerOptions(o.global_planner, *self._time_and_seed,
                                 LocalOptions(steering.mode, steering.quanta, steering.neighbourhood, steering.loops,
                                              steering.size_loops), steering.max_step, o.direct, o.route, o.optimize)
        return Task(self.surface, self.world, p.start, p.goal, pose["start"], pose["goal"],
                    Tolerance(p.position_tolerance, p.orientation_tolerance), planner, "<RollingSetup>")

    def verify(self, plan: RollingPlan):
        """First-principles check of a plan (rolling without slip or spin, obstacles, start and
        goal): a :class:`~ompl_rolling.verification.VerificationReport`."""
        R, t = plan.poses()
        return self.as_task().verify(R, t, plan.x)

    def render(self, plan: RollingPlan, path, **options):
        """A picture of the plan: ``.png``/``.svg``/``.pdf`` a summary figure, ``.gif``/``.mp4``
        an animation, ``.glb`` a 3-D scene (see :func:`ompl_rolling.visualize.render`)."""
        from ..visualize import render
        return render(self.as_task(), plan, path, **options)

    def _compile_kernels(self) -> None:
        """Run every compiled kernel once, so that loading it from numba's disk cache (or
        compiling it, once per machine) is not charged to a solve's time limit."""
        from ..geometry.development import develop_ends
        from ..geometry.geodesics import exp_map, log_map
        from ..local.planner import LocalLocalPlanner
        u = np.mean([self.surface.domain.lower, self.surface.domain.upper], axis=0)  # inside any chart
        here = RollingState.of(u, [0.5 * sum(self.world.bounds.x), 0.5 * sum(self.world.bounds.y)], 0.0)
        self.validity.distance_of(here)
        log_map(self.surface, u, exp_map(self.surface, u, 0.3, 0.01 * self.surface.size).end)
        develop_ends(self.surface, u, 0.0, here.x, np.zeros((1, 1)), np.full((1, 1), 0.01 * self.surface.size),
                     np.zeros((1, 1)))
        LocalLocalPlanner(self.surface, neighbourhood=0.5 * self.surface.size).plan(
            here, RollingState.of(u, here.x + 0.01 * self.surface.size, 0.01))
        R, t = state_to_pose(self.surface, here.u, here.x, here.psi)
        self.world.certify(np.stack([R, R]), np.stack([t, t]))
        self.world.reset_counter()
