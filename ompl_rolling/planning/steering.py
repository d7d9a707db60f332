"""Iterative local-local steering along a holonomic path γ (paper §2).

From the current exact state, the sub-goal is the farthest point of γ within the
reach of one local plan; the local plan is rolled and certified collision-free
(every sample free, every step covered by clearance or dense sampling). A plan that
fails (a collision, a loop that does not exist, the chart's domain) is retried with
a nearer sub-goal and, if that is not enough, with smaller loops. When no sub-goal
can be reached, the caller replans γ from where the steering got to.

Nothing here uses OMPL: γ is a list of states.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..errors import InvalidInputError, NumericalFailure
from ..geometry.surface import Surface
from ..kinematics.rolling import RollingState
from ..local.families import FAMILIES, loop_family
from ..optimize import certified_roll
from ..trajectory import sample_spacing
from ..local.planner import LocalLocalPlanner, LocalPlan, LocalTolerance
from ..local.planner import LocalPlanningAborted


#: Local planners steer_along can use: the paper's, or the continuation baseline (issue #5).
LOCAL_METHODS = ("local-local", "continuation")


@dataclass(frozen=True)
class SteeringOptions:
    """How far and how boldly to steer.

    Attributes
    ----------
    neighbourhood : radius (m) of the local planner's neighbourhood; loops have sides
        up to half of it.
    mode, quanta : the local planner's (see :class:`LocalLocalPlanner`).
    reach_x : largest plane translation (m) asked of one local plan (default: eight
        neighbourhoods with loops sized by the free space, else one; a plan that fails is
        retried with the reach halved).
    reach_psi : largest change of ψ (rad) asked of one local plan (default π with loops sized by
        the free space, else 1).
    step_shrinks : how many times a failing step is halved before the loops are made smaller.
    loop_shrinks : how many times the loops are made smaller (by ``loop_shrink_factor``)
        before giving up on this γ. Smaller loops stay closer to the path but translate
        far less per metre rolled (∝ ρ²), so they come second. Five shrinks (loops of
        0.17 × the neighbourhood at the end) let a sphere's loops fit between its goal
        contact and the chart's pole (2 of 20 free-space goals failed with two).
    keep_clear : clearance (m) every accepted local plan must keep from the obstacles, on
        top of being certified collision-free (0: none).
    max_step : sample spacing of the rolled motions (m); default dense, and at most the
        trajectory format's 1 mm.
    local_method : ``"local-local"`` (the paper's Steps 1–3) or ``"continuation"`` (the
        Newton baseline :class:`~ompl_rolling.baselines.continuation.ContinuationPlanner`).
    loops : the local-local planner's loop family (``"lobe"`` or ``"quadrilateral"``).
    size_loops : size the loops by the free space: before each local plan, the largest loop
        size (from the family's largest down, by ``loop_shrink_factor``) whose loops in the
        four directions, rolled at the sub-goal, are certified collision-free is used in
        place of ``neighbourhood / 2`` (which remains the fallback when none fits there).
    """

    neighbourhood: float
    mode: str = "tuned"
    quanta: str = "pair"
    reach_x: float | None = None
    reach_psi: float | None = None
    step_shrinks: int = 6
    loop_shrinks: int = 5
    loop_shrink_factor: float = 0.7
    keep_clear: float = 0.0
    max_step: float | None = None
    local_method: str = "local-local"
    loops: str = "lobe"
    size_loops: bool = True

    def __post_init__(self):
        if not (math.isfinite(self.neighbourhood) and self.neighbourhood > 0):
            raise InvalidInputError("planner.local.neighbourhood", self.neighbourhood, "expected a positive length")
        if self.local_method not in LOCAL_METHODS:
            raise InvalidInputError("local_method", self.local_method, f"expected one of {LOCAL_METHODS}")
        if self.loops not in FAMILIES:
            raise InvalidInputError("planner.local.loops", self.loops, f"expected one of {tuple(FAMILIES)}")


@dataclass
class SteeringOutcome:
    """What the steering did: the local plans rolled, where it got to, and why it stopped."""

    plans: list[LocalPlan] = field(default_factory=list)
    reached: RollingState | None = None
    gamma_index: int = 0
    finished: bool = False
    reason: str = ""
    rejected: dict = field(default_factory=lambda: {"collision": 0, "bounds": 0, "numerical": 0})


def steer_along(surface: Surface, world, gamma: list[RollingState], start: RollingState, goal: RollingState,
                tolerance: LocalTolerance, options: SteeringOptions,
                should_stop: Callable[[], bool] = lambda: False,
                goal_reached: Callable[[RollingState], bool] | None = None,
                on_accept: Callable[[LocalPlan, int, int], None] | None = None) -> SteeringOutcome:
    """Follow ``gamma`` (states from near ``start`` to ``goal``) with certified local plans.

    The last sub-goal is ``goal`` itself, planned with ``tolerance``. Stops when the
    goal is reached (``goal_reached``, by default within ``tolerance`` in (u, x, ψ)),
    when ``should_stop()`` says so (the time limit), or when no sub-goal can be
    reached even with the smallest steps and loops (``finished`` False, ``reason`` says
    why; the caller may replan γ from ``reached``).

    ``should_stop`` is polled before every local plan and every retry, inside the local
    planner between maneuvers, and before a rolled plan is certified; when it fires the
    plan under way is dropped (a local plan is only ever accepted whole and certified)
    and ``reason`` is ``"time limit"``. Numerical failures of a local plan (a geodesic or a
    root find that does not converge, a quadrilateral past its range, a singular system)
    reject that plan, are counted in ``rejected["numerical"]`` and are retried like
    collisions, with a nearer sub-goal or smaller loops.

    ``on_accept(plan, j, n)`` is called with every local plan accepted, as it is accepted
    (it reached ``gamma[j]`` of ``n``).
    """
    outcome = SteeringOutcome(reached=start)
    max_step = sample_spacing(surface, options.max_step)
    reach_x = options.reach_x
    if reach_x is None:  # loops sized by the free space carry a plan far; fixed ones a neighbourhood
        reach_x = (8.0 if options.size_loops else 1.0) * options.neighbourhood
    reach_psi = options.reach_psi if options.reach_psi is not None else (math.pi if options.size_loops else 1.0)
    scale = 1.0
    neighbourhood = options.neighbourhood
    fitted: dict = {}  # (γ index, turns) → the loop size that fits at that sub-goal (None: none)
    shrinks = loop_shrinks = turns = trims = 0
    i = 0
    if goal_reached is None:
        def goal_reached(p):
            return _within(surface, p, goal, tolerance)
    while True:
        p = outcome.reached
        if goal_reached(p):
            outcome.finished, outcome.reason = True, "goal reached"
            return outcome
        if should_stop():
            outcome.reason = "time limit"
            return outcome
        j = _farthest_within(surface, gamma, i, p, scale * reach_x, scale * reach_psi)
        target = goal if j == len(gamma) - 1 else gamma[j]
        sized = False  # loops sized by the free space (the local-local steering's, when asked)
        if options.local_method == "continuation":  # the baseline of issue #5
            from ..baselines.continuation import ContinuationPlanner
            planner = ContinuationPlanner(surface, neighbourhood=neighbourhood, max_step=max_step,
                                          orientation=turns * math.pi / 2)
        else:
            size = neighbourhood
            if options.size_loops:
                if (j, turns) not in fitted:
                    fitted[(j, turns)] = fitting_loop_size(surface, world, target, options.loops, turns * math.pi / 2,
                                                           options.keep_clear, max_step, options.loop_shrink_factor)
                rho = fitted[(j, turns)]
                if rho is not None:
                    # Small loops translate little (∝ ρ³): a sub-goal far beyond them would take
                    # thousands of loops; one nearer, where larger loops may fit, is asked first.
                    far = float(np.linalg.norm(target.x - p.x))
                    if far > _REACH_PER_LOOP_SIZE * rho and j > i + 1:
                        scale = min(scale, _REACH_PER_LOOP_SIZE * rho / reach_x)
                        continue
                    sized = True
                    size = 2.0 * rho * options.loop_shrink_factor ** loop_shrinks * _TRIM ** trims
            planner = LocalLocalPlanner(surface, neighbourhood=size, mode=options.mode, quanta=options.quanta,
                                        max_step=max_step, orientation=turns * math.pi / 2, loops=options.loops)
        failure = None
        try:
            plan = planner.plan(p, target, tolerance, should_stop=should_stop)
        except LocalPlanningAborted:  # stopped between maneuvers: nothing of it is kept
            outcome.reason = "time limit"
            return outcome
        except (NumericalFailure, ArithmeticError, np.linalg.LinAlgError) as exc:
            failure, kind = str(exc) or type(exc).__name__, "numerical"
        else:
            if should_stop():  # rolled but not certified: dropped rather than certified late
                outcome.reason = "time limit"
                return outcome
            failure, kind = _certify(world, plan, options.keep_clear)
        if failure is None:
            outcome.plans.append(plan)
            outcome.reached = plan.final
            outcome.gamma_index = i = j
            if on_accept is not None:
                on_accept(plan, j, len(gamma))
            scale = min(1.0, 1.5 * scale)
            shrinks = turns = trims = 0
            continue
        outcome.rejected[kind] += 1
        # Loops sized by the free space are trimmed first (the size that fits at the sub-goal
        # is only an estimate for the whole plan, and the largest loops are the cheapest);
        # then the loops are turned another way (they may swing out away from the obstacle),
        # then nearer sub-goals, then smaller loops.
        if kind == "collision" and sized and trims < _TRIMS:
            trims += 1
        elif kind == "collision" and turns < 3:
            turns += 1
            trims = 0
        elif shrinks < options.step_shrinks and j > i + 1:
            turns = trims = 0
            scale *= 0.5
            shrinks += 1
        elif loop_shrinks < options.loop_shrinks:
            turns = trims = 0
            neighbourhood *= options.loop_shrink_factor
            loop_shrinks += 1
            shrinks = 0
            scale = 1.0
        else:
            outcome.reason = f"stuck at γ[{i}] of {len(gamma)}: {failure}"
            return outcome


def _certify(world, plan: LocalPlan, keep_clear: float) -> tuple[str | None, str]:
    """(reason, kind) if the rolled plan leaves the bounds, may collide or comes closer than
    ``keep_clear`` to an obstacle, else (None, "")."""
    x = plan.path.x
    outside = world.first_contact_outside(x)
    if outside is not None:
        return f"the contact leaves the workspace bounds at {np.round(x[outside], 4).tolist()}", "bounds"
    R, t = plan.path.poses()
    cert = world.certify(R, t, clearance=keep_clear)
    if not cert.ok:
        return f"the motion is not certified collision-free ({cert.reason})", "collision"
    return None, ""


#: A local plan with loops sized by the free space reaches at most this many loop sizes away.
_REACH_PER_LOOP_SIZE = 16.0

#: How often, and by what factor, loops sized by the free space are trimmed when their plan
#: is not certified, before anything else is tried.
_TRIMS, _TRIM = 3, 0.92

#: Clearance (× the object's size) the loops tried by :func:`fitting_loop_size` must keep.
_SIZING_MARGIN = 0.02


def fitting_loop_size(surface: Surface, world, state: RollingState, loops: str, orientation: float,
                      keep_clear: float, max_step: float, shrink: float, tries: int = 12) -> float | None:
    """The largest loop size ρ (m) of the family ``loops``, from its largest at ``state.u``
    down by the factor ``shrink``, whose loops based at ``state.u`` with first headings
    ``orientation + k π/2`` (k = 0..3), each rolled from ``state``, are all certified
    collision-free with ``keep_clear`` plus a margin, and inside the bounds; None if none of
    ``tries`` sizes fits. (Those are the headings of the translation quanta and their
    opposites.) Between the first size that fits and the last that did not, four
    bisections."""
    family = loop_family(loops)
    # A margin: the plan's loops are these turned, resized for the last maneuvers and rolled
    # from other plane points, so the size found must not be the very edge of the free space.
    margin = keep_clear + _SIZING_MARGIN * surface.size

    def fits(rho):
        return all(_loop_fits(surface, world, state, family, orientation + k * 0.5 * math.pi, rho, margin,
                              max_step) for k in range(4))
    try:
        too_large = rho = 0.95 * family.largest(surface, state.u)
    except NumericalFailure:
        return None
    for k in range(tries):
        if fits(rho):
            if k == 0:
                return rho
            for _ in range(4):  # between the first size that fits and the last that did not
                middle = math.sqrt(rho * too_large)
                if fits(middle):
                    rho = middle
                else:
                    too_large = middle
            return rho
        too_large, rho = rho, rho * shrink
    return None


def _loop_fits(surface, world, state, family, theta, rho, keep_clear, max_step) -> bool:
    try:
        loop = family.loop(surface, state.u, state.psi, theta, rho)
    except NumericalFailure:
        return False
    return certified_roll(surface, world, state, loop.segments, clearance=keep_clear, max_step=max_step) is not None


def _within(surface: Surface, p: RollingState, q: RollingState, tolerance: LocalTolerance) -> bool:
    return (float(np.linalg.norm(surface.point(p.u) - surface.point(q.u))) <= tolerance.u
            and float(np.linalg.norm(p.x - q.x)) <= tolerance.x
            and abs(math.remainder(p.psi - q.psi, 2 * math.pi)) <= tolerance.psi)


def _farthest_within(surface: Surface, gamma: list[RollingState], i: int, p: RollingState,
                     reach_x: float, reach_psi: float) -> int:
    """The largest index j > i (at least i + 1) whose state is within reach of p: the plane
    translation and the change of ψ of the local plan stay below the limits, and so does
    the body distance (half the reach: loops add their own excursion on the body)."""
    j_best = min(i + 1, len(gamma) - 1)
    here = surface.point(p.u)
    for j in range(i + 1, len(gamma)):
        q = gamma[j]
        if (np.linalg.norm(q.x - p.x) > reach_x or abs(math.remainder(q.psi - p.psi, 2 * math.pi)) > reach_psi
                or np.linalg.norm(surface.point(q.u) - here) > 0.5 * reach_x):
            break
        j_best = j
    return j_best
