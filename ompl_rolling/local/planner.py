"""The local-local planner (paper §3, §5): steer from p0 to a nearby p_goal in three steps.

Step 1 rolls the geodesic from ``u0`` to ``u_goal``. Step 2 repeats a geodesic
quadrilateral at ``u_goal`` to bring ψ to ``ψ_goal``. Step 3 applies a lattice
of pure-translation loops to bring the plane contact to ``x_goal``. Every
maneuver is a closed loop at ``u_goal`` (or the one geodesic of Step 1), so
``u`` ends exactly on ``u_goal``, and the number of maneuvers is computed
from the loops' predicted actions ``Ξ = (v, Δψ)`` *before* anything is rolled.

Two modes:

- ``"paper"``: one loop size for every repetition, chosen so that a single
  maneuver's effect is below the tolerance (Step 2: ``Δψ ≤ ε_ψ/2``; Step 3: the
  lattice's covering radius below ε_x). The count grows like 1/ε_ψ and ε_x^(-1/3)
  (pairs) or ε_x^(-1/5) (commutators) per unit of correction.
- ``"tuned"``: loops as large as the neighbourhood allows; only the *last*
  maneuver of Step 2 and of Step 3 is sized by a small root find (on ρ, and on
  (θ, ρ)) to land on the target. The count does not grow as ε shrinks.

Two kinds of pure-translation quanta for Step 3:

- ``"commutator"`` (the paper's): ``[R(θ, ρ), R(θ + π/2, ρ)]``, rotation-free by the
  group law, translating ``O(ρ⁵)``;
- ``"pair"``: ``R(θ, ρ) ∘ R(θ + π, ρ')⁻¹`` with ρ' tuned so both Δψ are equal,
  translating ``O(ρ³)`` (docs/method.md §2–§3): far less rolling per unit of translation.
"""

from __future__ import annotations

import math
from contextvars import ContextVar
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..errors import InvalidInputError, NumericalFailure, OmplRollingError
from ..geometry.surface import Surface
from ..kinematics.plane_paths import plane_pieces
from ..kinematics.rolling import RolledPath, RollingState, roll_path
from ..geometry.development import plane_heading
from ..geometry.geodesics import log_map
from .lattice import closest_lattice_vector, covering_radius, interleaved_order
from .loops import Loop, commutator, compose
from .families import FAMILIES, LoopConstructionError, loop_family

MODES = ("tuned", "paper")

#: What the tuned mode aims at: ψ to 1e-12 rad and x to 1e-9 × size. The integration
#: itself is accurate to about 1e-12 relative, so this is "exact" for any tolerance.
_EXACT_PSI = 1e-12
_EXACT_X = 1e-9
QUANTA = ("pair", "commutator")


def default_neighbourhood(surface) -> float:
    """Default radius (m) of the local planner's neighbourhood: 1.5 × the smallest semi-axis
    of an ellipsoid (the object's size for other surfaces). Loops then have sides up to
    0.75 of it: large enough to be cheap (translation per metre rolled grows like ρ²),
    small enough to stay near the contact's resting pole."""
    axes = getattr(surface, "semi_axes", None)
    return 1.5 * (min(axes) if axes is not None else surface.size)


class LocalPlanningFailed(NumericalFailure):
    """No local plan: a loop could not be built, a root find failed, or the work bound was hit."""


class LocalPlanningAborted(OmplRollingError):
    """:meth:`LocalLocalPlanner.plan` stopped because its ``should_stop()`` said so (a time
    limit, an interrupt): there is no plan, not even a partial one. Not a
    :class:`~ompl_rolling.errors.NumericalFailure`: nothing failed, so nothing is to be retried."""


#: The ``should_stop`` of the :meth:`LocalLocalPlanner.plan` running in this thread (None: never).
_SHOULD_STOP: ContextVar[Callable[[], bool] | None] = ContextVar("local_plan_should_stop", default=None)


def _check_stop(where: str) -> None:
    should_stop = _SHOULD_STOP.get()
    if should_stop is not None and should_stop():
        raise LocalPlanningAborted(f"local planning stopped {where}")


@dataclass(frozen=True)
class LocalTolerance:
    """Allowed final errors: ``u`` and ``x`` in metres (distance on the body, resp. the
    plane), ``psi`` in radians."""

    u: float = 1e-6
    x: float = 1e-3
    psi: float = 1e-3

    def __post_init__(self):
        for name in ("u", "x", "psi"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise InvalidInputError(f"tolerance.{name}", value, "expected a positive number")


@dataclass(frozen=True)
class LocalPlan:
    """A local plan from ``start`` to (within tolerance of) ``goal``.

    Attributes
    ----------
    segments : (n, 2) plane polyline (heading rad, length m) from ``start``, or (n, 3) plane
        pieces with a curvature (1/m) for paths with arcs.
    predicted : the final state predicted from the loops' actions, before rolling.
    final : the final state of the rolled plan.
    errors : final errors ``{"u": m, "x": m, "psi": rad}`` of the rolled plan.
    excursion : ``{"u": m, "x": m, "psi": rad}``, the largest distance of the rolled
        trajectory from ``start`` (body chord, plane, angle): the local-local property.
    maneuvers : maneuvers rolled (one geodesic, quadrilaterals; a pair counts two,
        a commutator four).
    predicted_maneuvers : the count computed before rolling.
    steps : per-step details (loop sizes, repetition counts, lattice coefficients).
    path : the rolled trajectory, dense samples.
    """

    start: RollingState
    goal: RollingState
    tolerance: LocalTolerance
    segments: np.ndarray
    predicted: RollingState
    final: RollingState
    errors: dict
    excursion: dict
    maneuvers: int
    predicted_maneuvers: int
    steps: dict
    path: RolledPath = field(repr=False)

    @property
    def within_tolerance(self) -> bool:
        return (self.errors["u"] <= self.tolerance.u and self.errors["x"] <= self.tolerance.x
                and self.errors["psi"] <= self.tolerance.psi)

    @property
    def rolled_length(self) -> float:
        return float(np.sum(self.segments[:, 1]))


def rolled_plan(surface, start: RollingState, goal: RollingState, tolerance: LocalTolerance, segments,
                predicted: RollingState, maneuvers: int, predicted_maneuvers: int, steps: dict,
                max_step: float | None) -> LocalPlan:
    """Roll the plane path ``segments`` from ``start`` (samples at most ``max_step`` apart)
    into a :class:`LocalPlan`: its final state, errors to ``goal`` and excursion."""
    path = roll_path(surface, start, segments if len(segments) else np.zeros((1, 2)), max_step=max_step)
    return plan_of_path(surface, start, goal, tolerance, segments, path, maneuvers=maneuvers,
                        predicted_maneuvers=predicted_maneuvers, steps=steps, predicted=predicted)


def plan_of_path(surface, start: RollingState, goal: RollingState, tolerance: LocalTolerance, segments,
                 path: RolledPath, *, maneuvers: int, steps: dict, predicted_maneuvers: int | None = None,
                 predicted: RollingState | None = None) -> LocalPlan:
    """A :class:`LocalPlan` of the plane path ``segments`` already rolled from ``start`` into
    ``path``: its final state, errors to ``goal`` and excursion (``predicted`` defaults to the
    final state, ``predicted_maneuvers`` to ``maneuvers``)."""
    final = path.final_state
    errors = {"u": float(np.linalg.norm(surface.point(final.u) - surface.point(goal.u))),
              "x": float(np.linalg.norm(final.x - goal.x)),
              "psi": abs(math.remainder(final.psi - goal.psi, 2 * math.pi))}
    ours = path.charts == surface.chart_index  # ψ of other charts (near this one's poles) is another angle
    excursion = {"u": float(np.max(np.linalg.norm(path.contact_points() - surface.point(start.u), axis=1))),
                 "x": float(np.max(np.linalg.norm(path.x - start.x, axis=1))),
                 "psi": float(np.max(np.abs(path.psi[ours] - start.psi)))}
    return LocalPlan(start=start, goal=goal, tolerance=tolerance, segments=segments,
                     predicted=final if predicted is None else predicted, final=final, errors=errors,
                     excursion=excursion, maneuvers=maneuvers,
                     predicted_maneuvers=maneuvers if predicted_maneuvers is None else predicted_maneuvers,
                     steps=steps, path=path)


@dataclass(frozen=True)
class LocalLocalPlanner:
    """Steer a rolling surface between nearby states (see the module docstring).

    Parameters
    ----------
    surface : the rolling object.
    neighbourhood : radius (metres) of the allowed neighbourhood U(p0): loop sides are at
        most half of it (larger loops are far cheaper: Δψ grows like ρ², translations
        like ρ³).
    mode : ``"tuned"`` (default) or ``"paper"``.
    quanta : ``"pair"`` (default) or ``"commutator"``.
    max_maneuvers : bound on the predicted count; planning stops before rolling beyond it.
    max_step : sample spacing of the rolled trajectory (default: dense_sample_spacing).
    orientation : plane heading (rad) of the first translation quantum: turning it turns
        where the Step 3 loops swing out (the steering tries several near obstacles).
    loops : the loop family of Steps 2 and 3 (:mod:`.families`): ``"quadrilateral"`` (the
        paper's geodesic quadrilaterals) or ``"lobe"`` (sector-shaped loops with an arc: at the
        same tilt of the normal, about 1.7× the translation of a rotation-free pair per metre
        rolled, 9 % against 5 % on the paper's spheroid at a 42° tilt).
    """

    surface: Surface
    neighbourhood: float = 0.1
    mode: str = "tuned"
    quanta: str = "pair"
    max_maneuvers: int = 20_000
    max_step: float | None = None
    orientation: float = 0.0
    loops: str = "quadrilateral"

    def __post_init__(self):
        if not (isinstance(self.neighbourhood, (int, float)) and math.isfinite(self.neighbourhood)
                and self.neighbourhood > 0):
            raise InvalidInputError("neighbourhood", self.neighbourhood, "expected a positive length")
        if self.mode not in MODES:
            raise InvalidInputError("mode", self.mode, f"expected one of {MODES}")
        if self.quanta not in QUANTA:
            raise InvalidInputError("quanta", self.quanta, f"expected one of {QUANTA}")
        if self.loops not in FAMILIES:
            raise InvalidInputError("loops", self.loops, f"expected one of {tuple(FAMILIES)}")
        if not (isinstance(self.max_maneuvers, int) and self.max_maneuvers > 0):
            raise InvalidInputError("max_maneuvers", self.max_maneuvers, "expected a positive integer")

    # -- the three steps ---------------------------------------------------------
    def plan(self, start: RollingState, goal: RollingState, tolerance: LocalTolerance = LocalTolerance(), *,
             should_stop: Callable[[], bool] | None = None) -> LocalPlan:
        """Plan from ``start`` to ``goal``; raises :class:`LocalPlanningFailed` if no plan is found.

        ``should_stop`` (e.g. a time limit) is polled before every loop is built, before the
        plan is rolled and after; once it returns True, :class:`LocalPlanningAborted` is raised
        and no plan is returned. (The roll itself, one compiled call, is not interrupted.)
        """
        token = _SHOULD_STOP.set(should_stop)
        try:
            return self._plan(start, goal, tolerance)
        finally:
            _SHOULD_STOP.reset(token)

    def _plan(self, start: RollingState, goal: RollingState, tolerance: LocalTolerance) -> LocalPlan:
        _check_stop("before step 1")
        surface = self.surface
        surface.check_in_domain(start.u, "start.u")
        surface.check_in_domain(goal.u, "goal.u")
        rho_max = 0.5 * self.neighbourhood
        steps: dict = {}

        # Step 1: the geodesic u0 → u_goal, a straight plane segment.
        segments = []
        psi, x = start.psi, np.array(start.x, dtype=float)
        maneuvers = 0
        if float(np.linalg.norm(surface.point(goal.u) - surface.point(start.u))) > 1e-3 * tolerance.u:
            try:
                g = log_map(surface, start.u, goal.u)
            except NumericalFailure as exc:
                raise LocalPlanningFailed(f"step 1: {exc}") from exc
            heading = plane_heading(g.direction, psi)
            segments.append(np.array([[heading, g.length]]))
            x = x + g.length * np.array([math.cos(heading), math.sin(heading)])
            psi += g.holonomy
            maneuvers += 1
            steps["step1"] = {"length": g.length}
        base = np.array(goal.u, dtype=float)

        # Step 2: quadrilaterals at u_goal until ψ is on target.
        dpsi = math.remainder(goal.psi - psi, 2 * math.pi)
        loops2, info2 = self._holonomy_loops(base, psi, dpsi, goal.x - x, tolerance, rho_max)
        steps["step2"] = info2
        for loop in loops2:
            segments.append(loop.segments_at(psi))
            v, d = loop.xi_at(psi)
            x, psi = x + v, psi + d
            maneuvers += 1

        # Step 3: pure translations at ψ ≈ ψ_goal.
        loops3, info3, per_quantum = self._translation_loops(base, psi, goal.x - x, tolerance, rho_max)
        steps["step3"] = info3
        for loop in loops3:
            segments.append(loop.segments_at(psi))
            v, d = loop.xi_at(psi)
            x, psi = x + v, psi + d
            maneuvers += per_quantum
        predicted = RollingState(base.copy(), x, psi)

        if any(piece.shape[1] == 3 for piece in segments):  # arcs (lobes): every row gets a curvature
            segments = [plane_pieces(piece) for piece in segments]
        all_segments = np.concatenate(segments) if segments else np.empty((0, 2))
        _check_stop("before rolling")
        return self._roll(start, goal, tolerance, all_segments, predicted, maneuvers, steps)

    def predicted_count(self, steps: dict) -> int:
        return int(steps.get("step1") is not None) + steps["step2"]["count"] + steps["step3"]["count"]

    # -- Step 2 ----------------------------------------------------------------------
    def _holonomy_loops(self, base, psi, dpsi, wanted_x, tolerance, rho_max):
        """Quadrilaterals whose Δψ add up to ``dpsi`` (within ε_ψ, or exactly when tuned)."""
        info = {"dpsi": dpsi, "count": 0}
        if abs(dpsi) <= _EXACT_PSI:
            return [], info
        sign = 1.0 if dpsi > 0 else -1.0
        theta = self._step2_orientation(base, psi, wanted_x, rho_max, dpsi)
        big = self._loop(base, psi, theta, rho_max)
        if self.mode == "paper":
            # One size for all: Δψ of one loop at most ε_ψ/2, then ⌊|Δψ_needed| / Δψ⌋ of them.
            limit = 0.5 * tolerance.psi
            loop = big if big.dpsi <= limit else self._loop_with_dpsi(base, psi, theta, limit, big)[1]
            count = int(abs(dpsi) // loop.dpsi)
            info.update(rho=self._rho_of(loop), count=count, dpsi_per_loop=loop.dpsi)
            self._check_count(count, "step 2")
            one = loop if sign > 0 else loop.inverse()
            return [one] * count, info
        # Tuned: the largest loops, and a last one sized by a root find on ρ for the remainder.
        count_big = int(math.ceil(abs(dpsi) / big.dpsi)) - 1
        remainder = abs(dpsi) - count_big * big.dpsi
        self._check_count(count_big + 1, "step 2")
        loops = [big if sign > 0 else big.inverse()] * count_big
        if remainder > _EXACT_PSI:
            rho_last, last = self._loop_with_dpsi(base, psi, theta, remainder, big)
            loops.append(last if sign > 0 else last.inverse())
            info["rho_last"] = rho_last
        info.update(rho=rho_max, count=len(loops), dpsi_per_loop=big.dpsi)
        return loops, info

    def _step2_orientation(self, base, psi, wanted_x, rho_max, dpsi) -> float:
        """θ that points the net translation of Step 2's loops (as many as ``dpsi`` needs, run
        backwards when it is negative) along the translation still wanted (its direction
        turns with θ), so that Step 2 helps Step 3 instead of drifting away."""
        if float(np.linalg.norm(wanted_x)) == 0.0:
            return 0.0
        probe = self._loop(base, psi, 0.0, rho_max)
        one = probe if dpsi > 0 else probe.inverse()
        v = one.power(max(1, int(math.ceil(abs(dpsi) / probe.dpsi)))).xi_at(psi)[0]
        return math.atan2(wanted_x[1], wanted_x[0]) - math.atan2(v[1], v[0])

    # -- Step 3 ----------------------------------------------------------------------
    def _translation_loops(self, base, psi, wanted, tolerance, rho_max):
        """Pure-translation loops adding up to ``wanted`` (within ε_x, or exactly when tuned)."""
        per_quantum = 2 if self.quanta == "pair" else 4
        info = {"wanted": np.asarray(wanted).tolist(), "count": 0, "quanta": self.quanta}
        error_goal = _EXACT_X * self.surface.size if self.mode == "tuned" else 0.9 * tolerance.x
        if float(np.linalg.norm(wanted)) <= error_goal:
            return [], info, per_quantum
        if self.mode == "paper":
            rho = self._rho_for_covering(base, psi, 0.9 * tolerance.x, rho_max)
        else:
            rho = rho_max
        # The first quantum translates along what is wanted (its direction turns with θ), so that
        # the lattice needs few of the second: fewer quanta, and a path that stays near the line.
        first = self._quantum(base, psi, self.orientation, rho)
        v = first.xi_at(psi)[0]
        turn = math.atan2(wanted[1], wanted[0]) - math.atan2(v[1], v[0])
        basis_loops = [self._quantum(base, psi, self.orientation + turn + theta, rho) for theta in (0.0, math.pi / 2)]
        basis = np.array([loop.xi_at(psi)[0] for loop in basis_loops])
        solution = closest_lattice_vector(basis, wanted)
        self._check_count(solution.count * per_quantum, "step 3")
        loops = []
        for index, sign in interleaved_order(solution.coefficients):
            loops.append(basis_loops[index] if sign > 0 else basis_loops[index].inverse())
        info.update(rho=rho, lattice=solution.coefficients.tolist(), covering_radius=covering_radius(basis))
        residual = np.asarray(wanted) - solution.point
        if self.mode == "tuned" and float(np.linalg.norm(residual)) > error_goal:
            loops.append(self._quantum_with_translation(base, psi, residual, basis_loops[0], self.orientation + turn,
                                                        rho_max, error_goal))
        info["count"] = len(loops) * per_quantum
        return loops, info, per_quantum

    def _quantum(self, base, psi, theta, rho) -> Loop:
        """A rotation-free loop of size ρ whose translation direction turns with θ."""
        if self.quanta == "commutator":
            return commutator(self._loop(base, psi, theta, rho),
                              self._loop(base, psi, theta + math.pi / 2, rho))
        first = self._loop(base, psi, theta, rho)
        opposite = self._loop(base, psi, theta + math.pi, rho)
        # Shrink the loop with the larger Δψ until both are equal, so the pair does not
        # rotate (Δψ → 0 with ρ, so this is always possible).
        if first.dpsi > opposite.dpsi:
            _, first = self._loop_with_dpsi(base, psi, theta, opposite.dpsi, first)
        else:
            _, opposite = self._loop_with_dpsi(base, psi, theta + math.pi, first.dpsi, opposite)
        return compose(first, opposite.inverse())

    def _rho_for_covering(self, base, psi, radius, rho_max) -> float:
        """Paper mode: the loop size whose lattice covers the plane to ``radius``."""
        def cover(rho):
            loops = [self._quantum(base, psi, self.orientation + theta, rho) for theta in (0.0, math.pi / 2)]
            return covering_radius(np.array([loop.xi_at(psi)[0] for loop in loops]))
        if cover(rho_max) <= radius:
            return rho_max
        exponent = 3.0 if self.quanta == "pair" else 5.0
        return _solve_power_law(cover, radius, rho_max, rho_max, exponent, atol=0.05 * radius)

    def _quantum_with_translation(self, base, psi, wanted, reference: Loop, theta_ref: float, rho_max,
                                  error_goal) -> Loop:
        """Tuned mode: the quantum Q(θ, ρ) translating exactly ``wanted``, by a Broyden
        iteration on (θ, log ρ) from the model v ≈ A ρ^k e^{iθ} (k = 3 or 5) fitted to the
        ``reference`` quantum Q(theta_ref, ρ_max)."""
        k = 3.0 if self.quanta == "pair" else 5.0
        v_ref = complex(*reference.xi_at(psi)[0])
        target = complex(*wanted)
        if abs(target) > 0.95 * abs(v_ref):
            raise LocalPlanningFailed(f"step 3: translation {abs(target):.3g} m exceeds one quantum "
                                      f"({abs(v_ref):.3g} m at ρ = {rho_max:.3g} m)")
        # The reference is Q(theta_ref, ρ_max): turn θ from there towards the target.
        params = np.array([theta_ref + math.atan2(target.imag, target.real) - math.atan2(v_ref.imag, v_ref.real),
                           math.log(rho_max) + math.log(abs(target) / abs(v_ref)) / k])
        loop = self._quantum(base, psi, params[0], math.exp(params[1]))
        v = complex(*loop.xi_at(psi)[0])
        # Model Jacobian of (Re v, Im v) in (θ, log ρ): dv = i v dθ + k v d(log ρ).
        J = np.array([[(1j * v).real, (k * v).real], [(1j * v).imag, (k * v).imag]])
        for _ in range(30):
            r = np.array([(target - v).real, (target - v).imag])
            if np.linalg.norm(r) <= error_goal:
                return loop
            step = np.linalg.solve(J, r)
            params = params + step
            if params[1] > math.log(rho_max):
                params[1] = math.log(rho_max)
            loop = self._quantum(base, psi, params[0], math.exp(params[1]))
            v_new = complex(*loop.xi_at(psi)[0])
            dv = np.array([(v_new - v).real, (v_new - v).imag])
            J = J + np.outer(dv - J @ step, step) / (step @ step)  # Broyden's update
            v = v_new
        raise LocalPlanningFailed(f"step 3: the last quantum did not converge (miss {abs(target - v):.3g} m)")

    # -- loops -----------------------------------------------------------------------------
    def _loop(self, base, psi, theta, rho) -> Loop:
        _check_stop("between maneuvers")  # every loop of Steps 2 and 3 and every root-find trial is built here
        if not rho > 1e-9 * self.surface.size:  # a root find asked for a vanishing loop
            raise LocalPlanningFailed(f"a loop of size {rho:.3g} m is too small to build")
        try:
            return loop_family(self.loops).loop(self.surface, base, psi, theta, rho)
        except LoopConstructionError as exc:
            raise LocalPlanningFailed(f"{self.loops} loop at u = {np.round(base, 6).tolist()}: {exc}") from exc

    def _loop_with_dpsi(self, base, psi, theta, dpsi, known: Loop) -> tuple[float, Loop]:
        """The quadrilateral R(θ, ρ) with ``Δψ = dpsi`` (Δψ grows like ρ²) and its ρ, from a
        ``known`` larger loop of the same orientation (ρ stays at most the known one's)."""
        cache = {self._rho_of(known): known}

        def holonomy(rho):
            if rho not in cache:
                cache[rho] = self._loop(base, psi, theta, rho)
            return cache[rho].dpsi
        rho = _solve_power_law(holonomy, dpsi, self._rho_of(known), self._rho_of(known), 2.0, atol=_EXACT_PSI)
        return rho, cache[rho]

    @staticmethod
    def _rho_of(loop: Loop) -> float:
        return float(loop.segments[0, 1])

    def _check_count(self, count: int, where: str) -> None:
        if count > self.max_maneuvers:
            raise LocalPlanningFailed(f"{where} needs {count} maneuvers, more than max_maneuvers = "
                                      f"{self.max_maneuvers} (use mode='tuned' or a larger tolerance)")

    # -- rolling the plan ----------------------------------------------------------
    def _roll(self, start, goal, tolerance, segments, predicted, maneuvers, steps) -> LocalPlan:
        plan = rolled_plan(self.surface, start, goal, tolerance, segments, predicted, maneuvers,
                           self.predicted_count(steps), steps, self.max_step)
        _check_stop("after rolling")  # the caller would drop the plan uncertified anyway
        return plan


def _solve_power_law(fn, target: float, x_init: float, x_max: float, exponent: float, *,
                     atol: float, max_iterations: int = 40) -> float:
    """Solve ``fn(x) = target`` within ``atol`` for x in (0, x_max], fn increasing and close
    to ``c x^exponent``: secant iterations in log–log coordinates from ``x_init``."""
    if not target > 0:
        raise LocalPlanningFailed(f"root find for a non-positive target {target!r}")
    x0, f0 = x_init, fn(x_init)
    slope = exponent
    for _ in range(max_iterations):
        if abs(f0 - target) <= atol:
            return x0
        x1 = min(x0 * (target / f0) ** (1 / slope), x_max)
        if x1 == x0:  # pinned at x_max below the target
            raise LocalPlanningFailed(f"the largest loop (ρ = {x_max:.4g} m) reaches only {f0:.4g}, "
                                      f"not {target:.4g}")
        f1 = fn(x1)
        if f1 > 0 and f0 > 0 and f1 != f0:
            slope = math.log(f1 / f0) / math.log(x1 / x0)
            if not 0.5 * exponent < slope < 2 * exponent:
                slope = exponent
        x0, f0 = x1, f1
    raise LocalPlanningFailed(f"root find for {target:.4g} did not converge (last {f0:.6g} at {x0:.6g})")
