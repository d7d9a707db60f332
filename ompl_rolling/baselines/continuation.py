"""A continuation (Newton) local steering: the baseline of issue #5 for Steps 1–3.

In the spirit of Sussmann's continuation method and of Alouges, Chitour and Long,
"A motion-planning algorithm for the rolling-body problem" (IEEE TRO 2010): a plane
path is deformed until its *endpoint map* hits the goal.

Control
    The plane velocity of the contact ``w(t)``, ``t ∈ [0, 1]``, in a small basis that
    is orthonormal in L²: a constant and ``modes`` Fourier pairs per axis,
    ``w = a₀ + Σ_k √2 (a_k cos 2πkt + b_k sin 2πkt)`` with ``a_k, b_k ∈ R²``, so
    ``P = 2 + 4·modes`` coefficients ``c`` and ``‖c‖ = ‖w‖_L² ≥`` the rolled length.
    It is discretized into ``segments`` straight plane segments: segment j is the exact
    integral of ``w`` over ``[j/N, (j+1)/N]``. The rolled motion *is* that polyline (its
    endpoint map is evaluated by rolling it exactly), so the discretization costs
    nothing in exactness; it only restricts the shapes available. The Fourier terms
    integrate to zero, so the plane displacement is ``a₀`` exactly.

Endpoint map
    ``F(c)`` = the final state ``(u, x, ψ)`` after rolling the polyline from the start
    (5 numbers), computed with :func:`~ompl_rolling.geometry.development.develop`
    at segment ends only (no dense samples; about 0.3 ms for 16 segments on the
    development machine). Differences use :meth:`ChartDomain.difference` for ``u``
    (periodic coordinate) and ``math.remainder`` for ψ. Its Jacobian is a forward
    difference (P + 1 rolls), refreshed only when Broyden's rank-one updates stop
    working (see below).

Initial path
    ``a₀ = x_goal − x_start`` (rolling straight there), plus a circular loop (Fourier
    mode ``loop_mode``, turning that many times) turning the way ψ still has to go
    after the straight roll, enclosing the area ``|Δψ| / K`` that Gauss–Bonnet asks
    for (K the Gaussian curvature at the start), but at least ``K r² = min_loop``: the
    loop gives the Jacobian rank 5 (a straight path alone cannot change ψ or move x
    independently of u to first order), and its translation directions have singular
    values of order ``K r²``. Its radius is at most half the neighbourhood.
    ``orientation`` turns the direction in which the loop starts, so the steering's
    retries with ``turns · π/2`` try other initial paths; so do the ``attempts``.

Continuation
    The target follows the straight line ``T(τ) = F(c₀) + τ (goal ⊖ F(c₀))`` in
    (chart u, x, ψ) coordinates. Each step ``τ → τ + h`` is an Euler–Newton step: the
    Gauss–Newton correction ``Δc = J⁺ (T(τ + h) ⊖ F(c))`` (minimum-norm in L², so the
    path changes as little as it can, with a tiny Levenberg–Marquardt damping), then
    more corrections until the residual is below a tenth of the step. After each
    accepted correction J gets Broyden's update; a correction that does not halve the
    residual is retried once with a fresh finite-difference J. A step that still does
    not contract, leaves the chart's domain or makes the path longer than the length
    bound is rejected and ``h`` halved (down to ``min_step``); accepted steps double it
    (``h`` starts at ``initial_step``; with 1 the first try is a plain Newton method,
    which the continuation falls back from). At ``τ = 1`` Newton is polished until
    ``u, x`` are within ``1e-9 × size`` and ψ within ``1e-9`` rad of the goal (or, if it
    stagnates, accepted within a tenth of the tolerance).

Locality
    The plan must keep its rolled length within ``max_length`` (default
    ``length_factor × neighbourhood``), its plane path within ``neighbourhood +
    |x_goal − x_start|`` of the start, and the contact on the body within
    ``body_fraction × neighbourhood`` plus the start–goal chord of where it started
    (defaults; the local-local planner's loops reach about 0.7 neighbourhood on the
    body). A converged path that swings further is *repaired* on the solution set:
    iteratively reweighted Gauss–Newton SQP steps on the vertices' distances from the
    start (plane and body, each over its bound), each followed by Newton back onto the
    goal. A plan that still breaks a bound, does not converge, leaves the chart domain
    or uses up ``max_iterations`` Jacobians fails this attempt; when every attempt has
    failed :class:`LocalPlanningFailed` is raised. A plan is returned only when the
    *densely rolled* polyline ends within the tolerance and keeps the bounds.

Maneuvers
    A plan is one maneuver (one deformed path; ``segments`` straight pieces): its
    ``maneuvers`` and ``predicted_maneuvers`` are 1 (0 if start = goal).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..errors import InvalidInputError, NumericalFailure
from ..geometry.development import develop
from ..geometry.surface import Surface
from ..kinematics.rolling import RollingState
# LocalPlanningAborted: what steer_along catches when its time limit stops a plan.
from ..local.planner import LocalPlan, LocalPlanningAborted, LocalPlanningFailed, LocalTolerance, rolled_plan

__all__ = ["ContinuationPlanner", "fourier_basis"]

#: How attempt k turns the initial loop: to the other side first, then across.
_TURNS = (0.0, math.pi, 0.5 * math.pi, -0.5 * math.pi)

#: What the final Newton polish aims at: u and x to 1e-9 × size, ψ to 1e-9 rad.
_EXACT = 1e-9


def fourier_basis(segments: int, modes: int) -> np.ndarray:
    """Matrix B (2N, P) from the coefficients c of ``w(t)`` to the N segment displacements
    (rows ``(dx_0, dy_0, dx_1, ...)``): ``D = (B c).reshape(N, 2)``.

    Layout of c: ``[a₀x, a₀y, then per mode k: a_kx, a_ky (√2 cos), b_kx, b_ky (√2 sin)]``."""
    t = np.linspace(0.0, 1.0, segments + 1)
    columns = [np.full(segments, 1.0 / segments)]
    for k in range(1, modes + 1):
        w = 2 * math.pi * k
        columns.append(math.sqrt(2) * (np.sin(w * t[1:]) - np.sin(w * t[:-1])) / w)
        columns.append(math.sqrt(2) * (np.cos(w * t[:-1]) - np.cos(w * t[1:])) / w)
    scalar = np.stack(columns, axis=1)  # (N, 1 + 2 modes): per-axis integrals
    B = np.zeros((2 * segments, 2 * scalar.shape[1]))
    for axis in range(2):
        B[axis::2, axis::2] = scalar
    return B


class _Exhausted(Exception):
    """The Jacobian budget of an attempt is used up."""


@dataclass
class _Point:
    """Coefficients c, their endpoint F(c), a Jacobian there (or None), and whether it is a
    fresh finite difference (rather than Broyden-updated)."""

    c: np.ndarray
    f: np.ndarray
    J: np.ndarray | None = None
    fresh: bool = False

    def with_jacobian(self, J) -> "_Point":
        return _Point(self.c, self.f, J, True)


@dataclass
class _Counters:
    evaluations: int = 0
    jacobians: int = 0
    should_stop: Callable[[], bool] | None = None

    def check_stop(self, where: str) -> None:
        if self.should_stop is not None and self.should_stop():
            raise LocalPlanningAborted(f"continuation stopped {where}")


@dataclass(frozen=True)
class ContinuationPlanner:
    """Steer between nearby states by deforming one plane path (see the module docstring).

    Parameters
    ----------
    surface : the rolling object.
    neighbourhood : radius (m) of the allowed neighbourhood: bounds the length and the
        plane and body excursions of the path, and caps the initial loop's radius at half
        of it.
    segments : number N of straight plane segments of the path.
    modes : Fourier modes per axis of the plane velocity (P = 2 + 4·modes coefficients).
    max_step : sample spacing of the rolled trajectory (default: dense_sample_spacing).
    orientation : plane heading (rad), relative to the straight displacement, in which
        the initial loop starts.
    attempts : initial paths tried before giving up (at most 4); attempts 1, 2, 3 turn the
        initial loop by a further π, π/2, −π/2.
    max_iterations : bound on the Jacobians computed (Newton corrections) per attempt.
    max_length : bound on the rolled length (m); default ``length_factor × neighbourhood``.
    max_excursion : bound on the distance of the plane path from the start (m); default
        ``neighbourhood + |x_goal − x_start|``.
    max_body_excursion : bound on the distance (chord) of the contact on the body from
        where it started (m); default ``body_fraction × neighbourhood`` plus the chord to
        the goal's contact. (The local-local planner's loops, with sides up to half the
        neighbourhood, reach about 0.7 of it.)
    initial_step, min_step : first and smallest continuation step in τ ∈ (0, 1].
    damping : Levenberg–Marquardt damping, relative to the trace of the scaled J Jᵀ.
    min_loop : the initial loop is at least large enough that ``K r² ≥ min_loop``.
    loop_mode : the Fourier mode of the initial loop (it turns that many times).
    repair_iterations : SQP steps allowed to pull in a path that swings too far.
    """

    surface: Surface
    neighbourhood: float = 0.1
    segments: int = 16
    modes: int = 3
    max_step: float | None = None
    orientation: float = 0.0
    attempts: int = 4
    max_iterations: int = 60
    max_length: float | None = None
    max_excursion: float | None = None
    max_body_excursion: float | None = None
    body_fraction: float = 0.75
    length_factor: float = 8.0
    initial_step: float = 1.0
    min_step: float = 1.0 / 64
    damping: float = 1e-10
    min_loop: float = 0.05
    loop_mode: int = 2
    repair_iterations: int = 8
    _basis: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        def positive(name, value):
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise InvalidInputError(name, value, "expected a positive number")
        positive("neighbourhood", self.neighbourhood)
        if not (isinstance(self.attempts, int) and 1 <= self.attempts <= len(_TURNS)):
            raise InvalidInputError("attempts", self.attempts, f"expected an integer in [1, {len(_TURNS)}]")
        for name in ("modes", "max_iterations"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= 1):
                raise InvalidInputError(name, value, "expected a positive integer")
        if not (isinstance(self.segments, int) and self.segments > 2 * self.modes):
            raise InvalidInputError("segments", self.segments, f"expected an integer > 2·modes = {2 * self.modes}")
        if not (isinstance(self.loop_mode, int) and 1 <= self.loop_mode <= self.modes):
            raise InvalidInputError("loop_mode", self.loop_mode, f"expected an integer in [1, modes = {self.modes}]")
        for name in ("max_length", "max_excursion", "max_body_excursion"):
            if getattr(self, name) is not None:
                positive(name, getattr(self, name))
        for name in ("length_factor", "min_loop", "body_fraction"):
            positive(name, getattr(self, name))
        if not 0 < self.min_step <= self.initial_step <= 1:
            raise InvalidInputError("initial_step", (self.min_step, self.initial_step),
                                    "expected 0 < min_step <= initial_step <= 1")
        if not math.isfinite(self.orientation):
            raise InvalidInputError("orientation", self.orientation, "expected a finite angle")
        object.__setattr__(self, "_basis", fourier_basis(self.segments, self.modes))

    @property
    def length_bound(self) -> float:
        return self.length_factor * self.neighbourhood if self.max_length is None else float(self.max_length)

    def excursion_bounds(self, start: RollingState, goal: RollingState) -> tuple[float, float]:
        """(plane, body) bounds (m) on the distance of the path from the start: of the plane
        contact, and of the body's contact point (a chord on the body)."""
        plane = self.max_excursion
        if plane is None:
            plane = self.neighbourhood + float(np.linalg.norm(np.asarray(goal.x, float) - np.asarray(start.x, float)))
        body = self.max_body_excursion
        if body is None:
            chord = float(np.linalg.norm(self.surface.point(goal.u) - self.surface.point(start.u)))
            body = self.body_fraction * self.neighbourhood + chord
        return float(plane), float(body)

    # -- the control and the endpoint map -------------------------------------------------
    def polyline(self, c) -> np.ndarray:
        """Segments (N, 2) rows (heading, length) of the coefficients c."""
        D = (self._basis @ c).reshape(self.segments, 2)
        return np.stack([np.arctan2(D[:, 1], D[:, 0]), np.hypot(D[:, 0], D[:, 1])], axis=1)

    def endpoint(self, start: RollingState, c, counters: _Counters | None = None) -> np.ndarray:
        """F(c): the final (u1, u2, x1, x2, ψ) of the polyline of c rolled from ``start``
        (segment ends only, no dense samples).

        Raises :class:`NumericalFailure` (DevelopmentFailed) if the contact leaves the domain."""
        return self._roll_vertices(start, c, counters)[0]

    def _roll_vertices(self, start: RollingState, c, counters: _Counters | None = None):
        """(F(c), the chart points (N, 2) of the contact at the path's vertices)."""
        seg = self.polyline(c)
        dev = develop(self.surface, start.u, start.psi, start.x, seg[:, 0], seg[:, 1])
        if counters is not None:
            counters.evaluations += 1
        f = np.array([dev.u[-1, 0], dev.u[-1, 1], dev.x[-1, 0], dev.x[-1, 1], dev.psi[-1]])
        return f, dev.u[1:]

    def _minus(self, a, b) -> np.ndarray:
        """a ⊖ b for endpoint vectors: u the shorter way round, ψ in (-π, π]."""
        d = a - b
        d[:2] = self.surface.domain.difference(a[:2], b[:2])
        d[4] = math.remainder(d[4], 2 * math.pi)
        return d

    def _jacobian(self, start, c, f, counters, vertices=None):
        """Forward-difference Jacobian (5, P) of F at c (F(c) = f), chart coordinates; with
        the contact's chart points at the vertices (N, 2) also their Jacobian (N, 2, P),
        which the same rolls give for free."""
        counters.check_stop("before a Newton step")
        if counters.jacobians >= self.max_iterations:
            raise _Exhausted(f"{self.max_iterations} Jacobians without converging")
        h = 1e-6 * max(self.neighbourhood, float(np.linalg.norm(c)))
        J = np.empty((5, c.size))
        dU = None if vertices is None else np.empty(vertices.shape + (c.size,))
        for i in range(c.size):
            e = c.copy()
            e[i] += h
            fi, Ui = self._roll_vertices(start, e, counters)
            J[:, i] = self._minus(fi, f) / h
            if dU is not None:
                dU[..., i] = self.surface.domain.difference(Ui, vertices) / h
        counters.jacobians += 1
        return J if dU is None else (J, dU)

    # -- planning ---------------------------------------------------------------------------
    def initial_coefficients(self, start: RollingState, goal: RollingState, turn: float = 0.0,
                             counters=None) -> np.ndarray:
        """c₀: straight to x_goal, plus a circular loop (mode ``loop_mode``) turning the way
        ψ has to go, started at ``orientation + turn`` from the displacement's heading."""
        c = np.zeros(2 + 4 * self.modes)
        dx = np.asarray(goal.x, float) - np.asarray(start.x, float)
        c[:2] = dx
        psi_straight = self.endpoint(start, c, counters)[4]
        need = math.remainder(goal.psi - psi_straight, 2 * math.pi)
        curvature = max(float(self.surface.gaussian_curvature(np.array(start.u, float))), 1e-12)
        # Area |Δψ|/K for ψ (Gauss–Bonnet), and at least the size at which the loop's
        # translation directions are well conditioned (their singular values grow like K r²).
        radius = max(math.sqrt(abs(need) / (math.pi * curvature)), math.sqrt(self.min_loop / curvature))
        radius = min(radius, 0.5 * self.neighbourhood)
        sense = 1.0 if need >= 0 else -1.0  # counter-clockwise loops raise ψ
        phi = self.orientation + turn + (math.atan2(dx[1], dx[0]) if np.linalg.norm(dx) > 0 else 0.0)
        d = np.array([math.cos(phi), math.sin(phi)])
        n = sense * np.array([-d[1], d[0]])
        # w = A√2 (d cos 2πkt + n sin 2πkt): k turns of a circle of radius A / (√2 πk), started
        # along d; A = √2 π √k r makes them enclose k π (r/√k)² = π r².
        k = self.loop_mode
        amplitude = math.sqrt(2 * k) * math.pi * radius
        c[4 * k - 2:4 * k] = amplitude * d
        c[4 * k:4 * k + 2] = amplitude * n
        return c

    def plan(self, start: RollingState, goal: RollingState, tolerance: LocalTolerance = LocalTolerance(), *,
             should_stop: Callable[[], bool] | None = None) -> LocalPlan:
        """Plan from ``start`` to ``goal``; raises :class:`LocalPlanningFailed` if no plan is found.

        ``should_stop`` (a time limit) is polled before every Jacobian and before rolling;
        once it says so, ``LocalPlanningAborted`` is raised and no plan is returned."""
        started = time.perf_counter()
        surface = self.surface
        surface.check_in_domain(start.u, "start.u")
        surface.check_in_domain(goal.u, "goal.u")
        goal_vec = _vector(goal)
        dx_goal = float(np.linalg.norm(goal_vec[2:4] - np.asarray(start.x, float)))
        if dx_goal > self.length_bound:
            raise LocalPlanningFailed(f"continuation: the goal is {dx_goal:.3g} m away on the plane, beyond the "
                                      f"length bound {self.length_bound:.3g} m")
        scale, gram = self._scale(goal.u)
        exact = np.array([_EXACT * surface.size, _EXACT * surface.size, _EXACT])
        if _converged(self._minus(goal_vec, _vector(start)), gram, exact):
            steps = {"attempts": 0, "iterations": 0, "evaluations": 0}
            return self._roll(start, goal, tolerance, np.zeros((0, 2)), start, 0, steps, started)
        acceptable = 0.1 * np.array([tolerance.u, tolerance.x, tolerance.psi])
        failures = []
        totals = _Counters()
        for attempt in range(self.attempts):
            counters = _Counters(should_stop=should_stop)
            steps = {"attempt": attempt, "segments": self.segments, "modes": self.modes,
                     "continuation_steps": 0, "rejected_steps": 0, "tau": [], "residuals": []}
            try:
                c, f = self._continue(start, goal, goal_vec, scale, gram, exact, acceptable, _TURNS[attempt],
                                      counters, steps)
                segments = self.polyline(c)
                segments = segments[segments[:, 1] > 0]
                counters.check_stop("before rolling")
                predicted = RollingState(surface.domain.wrap(f[:2]), f[2:4].copy(), float(f[4]))
                steps.update(attempts=attempt + 1, iterations=totals.jacobians + counters.jacobians,
                             evaluations=totals.evaluations + counters.evaluations, failures=failures)
                return self._roll(start, goal, tolerance, segments, predicted, 1, steps, started)
            except (LocalPlanningFailed, _Exhausted) as exc:
                failures.append(str(exc))
                totals.evaluations += counters.evaluations
                totals.jacobians += counters.jacobians
        raise LocalPlanningFailed("continuation: " + "; ".join(f"attempt {k}: {msg}" for k, msg in enumerate(failures)))

    def _continue(self, start, goal, goal_vec, scale, gram, exact, acceptable, turn, counters, steps):
        """One attempt: continuation from the initial path of ``turn``; (c, F(c)) at the goal."""
        try:
            c = self.initial_coefficients(start, goal, turn, counters)
            f = self.endpoint(start, c, counters)
        except NumericalFailure as exc:
            raise LocalPlanningFailed(f"initial path: {exc}") from exc
        steps["initial_length"] = float(np.sum(self.polyline(c)[:, 1]))
        f0 = f.copy()
        E = self._minus(goal_vec, f0)
        size_E = float(np.linalg.norm(scale * E))

        def at_goal(r):
            return _converged(r / scale, gram, exact)

        def near_goal(r):
            return _converged(r / scale, gram, acceptable)
        point = _Point(c, f)
        tau, h = 0.0, self.initial_step
        while tau < 1.0:
            tau1 = min(1.0, tau + h)
            if tau1 == 1.0:
                target, done, fallback, iterations = goal_vec, at_goal, near_goal, 30
            else:
                loose = 0.1 * h * size_E
                target, iterations = f0 + tau1 * E, 6

                def done(r, loose=loose):
                    return float(np.linalg.norm(r)) <= loose
                fallback = done
            result = self._correct(start, point, target, scale, done, fallback, iterations, counters)
            if result is None:
                steps["rejected_steps"] += 1
                h *= 0.5
                if h < self.min_step:
                    raise LocalPlanningFailed(f"stalled at τ = {tau:.4g} (step below {self.min_step:.3g}; "
                                              f"{counters.jacobians} Jacobians, {counters.evaluations} rolls)")
                continue
            point, residual = result
            tau = tau1
            steps["continuation_steps"] += 1
            steps["tau"].append(tau)
            steps["residuals"].append(residual)
            h = min(1.0, 2.0 * h)
        bounds = np.array(self.excursion_bounds(start, goal))
        excursions = self._excursions(start, point.c, counters)
        steps["excursion_before_repair"] = excursions.tolist()
        steps["repair_steps"] = 0
        if self.repair_iterations and np.any(excursions > bounds):
            point = self._repair(start, point, goal_vec, scale, at_goal, counters, steps, 0.9 * bounds)
        return point.c, point.f

    # -- Newton ------------------------------------------------------------------------
    def _correct(self, start, base: "_Point", target, scale, done, fallback, iterations, counters):
        """Newton corrections from ``base`` towards ``target`` until ``done(residual)``.

        The Jacobian is a forward difference where it is computed and Broyden-updated after
        every accepted correction; a correction that does not halve the residual is retried
        once with a fresh Jacobian. Returns (point, ‖residual‖), or None when a correction
        with a fresh Jacobian does not halve the residual (unless ``fallback`` accepts where
        it got to), leaves the chart's domain or breaks the length bound. A Jacobian
        computed at ``base`` is stored in it, for the caller's next try."""
        point = base
        r = scale * self._minus(target, point.f)
        norm = float(np.linalg.norm(r))
        for _ in range(iterations):
            if done(r):
                return point, norm
            if point.J is None:
                point = point.with_jacobian(self._jacobian(start, point.c, point.f, counters))
                if point.c is base.c:
                    base.J, base.fresh = point.J, True
            Js = scale[:, None] * point.J
            # Minimum-norm Gauss–Newton correction (a tiny Levenberg–Marquardt damping).
            A = Js @ Js.T
            A[np.diag_indices(5)] += self.damping * float(np.trace(A))
            try:
                dc = Js.T @ np.linalg.solve(A, r)
            except np.linalg.LinAlgError:
                return None
            c_new = point.c + dc
            f_new = None
            if float(np.sum(self.polyline(c_new)[:, 1])) <= self.length_bound:
                try:
                    f_new = self.endpoint(start, c_new, counters)
                except NumericalFailure:
                    pass
            if f_new is not None:
                r_new = scale * self._minus(target, f_new)
                norm_new = float(np.linalg.norm(r_new))
            if f_new is None or not norm_new < 0.5 * norm:
                if f_new is not None and done(r_new):
                    return _Point(c_new, f_new), norm_new
                if not point.fresh:
                    point = _Point(point.c, point.f)  # retry with a fresh Jacobian
                    continue
                break
            # Broyden's update of the Jacobian along the accepted correction.
            df = self._minus(f_new, point.f)
            step2 = float(dc @ dc)
            J = point.J + np.outer(df - point.J @ dc, dc) / step2 if step2 > 0 else point.J
            point, r, norm = _Point(c_new, f_new, J, False), r_new, norm_new
        return (point, norm) if done(r) or fallback(r) else None

    def _vertices(self) -> np.ndarray:
        """V (N, 2, P): the k-th vertex of the plane path, relative to the start, is V[k] @ c."""
        return np.cumsum(self._basis.reshape(self.segments, 2, -1), axis=0)

    def _excursions(self, start, c, counters) -> np.ndarray:
        """(plane, body) excursions of the path's vertices from the start (m)."""
        _, U = self._roll_vertices(start, c, counters)
        here = self.surface.point(np.asarray(start.u, float))
        return np.array([float(np.max(np.linalg.norm(self._vertices() @ c, axis=1))),
                         float(np.max(np.linalg.norm(self.surface.point(U) - here, axis=1)))])

    def _repair(self, start, point: "_Point", goal_vec, scale, done, counters, steps, targets):
        """Pull in a path that swings too far, on the solution set {F(c) = goal}.

        Gauss–Newton SQP steps on a weighted second moment about the start of the path's
        vertices on the plane and of the contact's points on the body (each distance over
        its bound ``targets``), weights ``(ratio / largest ratio)^8``, iteratively reweighted
        so that the cost approaches the largest ratio; minimized on the linearized goal
        constraint, then Newton back onto the goal (exactly); a step is kept when the
        largest ratio shrinks. Stops when both excursions are within ``targets``."""
        V = self._vertices()
        P = V.shape[-1]
        surface = self.surface
        here = surface.point(np.asarray(start.u, float))
        alpha, accepted = 1.0, 0

        def measure(c):
            _, U = self._roll_vertices(start, c, counters)
            return U, float(max(np.max(np.linalg.norm(V @ c, axis=1)) / targets[0],
                                np.max(np.linalg.norm(surface.point(U) - here, axis=1)) / targets[1]))
        try:
            U, current = measure(point.c)
            for _ in range(self.repair_iterations):
                if current <= 1.0:
                    break
                # Residuals and their Jacobians: plane vertices (linear in c) and body points.
                J, dU = self._jacobian(start, point.c, point.f, counters, vertices=U)
                point = _Point(point.c, point.f, J, True)
                D = surface.derivatives(U)  # (N, 6, 3): f, f_u, f_v, ...
                body_r = surface.point(U) - here
                body_A = np.einsum("kcj,kcp->kjp", D[:, 1:3], dU)  # d(point)/dc, (N, 3, P)
                plane_r = V @ point.c
                ratios = np.concatenate([np.linalg.norm(plane_r, axis=1) / targets[0],
                                         np.linalg.norm(body_r, axis=1) / targets[1]])
                weights = (ratios / ratios.max()) ** 8
                n = len(plane_r)
                H = (np.einsum("k,kip,kiq->pq", weights[:n], V, V) / targets[0] ** 2
                     + np.einsum("k,kip,kiq->pq", weights[n:], body_A, body_A) / targets[1] ** 2)
                g = (np.einsum("k,kip,ki->p", weights[:n], V, plane_r) / targets[0] ** 2
                     + np.einsum("k,kip,ki->p", weights[n:], body_A, body_r) / targets[1] ** 2)
                H[np.diag_indices(P)] += 1e-3 * float(np.trace(H)) / P  # a little energy: H > 0
                Js = scale[:, None] * J
                # Minimizer of ½ dcᵀ H dc + gᵀ dc on {Js dc = 0}.
                Hi_g = np.linalg.solve(H, g)
                HiJt = np.linalg.solve(H, Js.T)
                dc = -(Hi_g - HiJt @ np.linalg.solve(Js @ HiJt, Js @ Hi_g))
                while alpha >= 1.0 / 16:
                    c_try = point.c + alpha * dc
                    try:
                        f_try = self.endpoint(start, c_try, counters)
                    except NumericalFailure:
                        alpha *= 0.5
                        continue
                    # Repaired paths must hit the goal as exactly as the continuation did.
                    result = self._correct(start, _Point(c_try, f_try, point.J), goal_vec, scale, done, done,
                                           8, counters)
                    if result is not None:
                        try:
                            U_new, ratio = measure(result[0].c)
                        except NumericalFailure:
                            ratio = math.inf
                        if ratio < current * (1 - 1e-3):
                            point, U, current = result[0], U_new, ratio
                            accepted += 1
                            alpha = min(1.0, 2 * alpha)
                            break
                    alpha *= 0.5
                else:
                    break
        except _Exhausted:
            pass  # keep the best path so far (it is at the goal)
        steps["repair_steps"] = accepted
        return point

    # -- helpers -----------------------------------------------------------------------
    def _scale(self, u) -> tuple[np.ndarray, np.ndarray]:
        """Row weights turning (du, dx, dψ) into metres (|f_u|, |f_v|, 1, 1, size) and the
        chart's Gram matrix at u."""
        D = self.surface.derivatives(np.asarray(u, float))
        gram = D[1:3] @ D[1:3].T
        return np.array([np.linalg.norm(D[1]), np.linalg.norm(D[2]), 1.0, 1.0, self.surface.size]), gram

    def _roll(self, start, goal, tolerance, segments, predicted, maneuvers, steps, started) -> LocalPlan:
        plan = rolled_plan(self.surface, start, goal, tolerance, segments, predicted, maneuvers, maneuvers, steps,
                           self.max_step)
        if not plan.within_tolerance:
            raise LocalPlanningFailed(f"continuation: the rolled path misses the goal by {plan.errors} "
                                      f"(Newton's model: {steps.get('residuals', [])[-1:]})")
        length = float(np.sum(segments[:, 1])) if len(segments) else 0.0
        plane, body = self.excursion_bounds(start, goal)
        for what, value, bound in (("length", length, self.length_bound),
                                   ("plane excursion", plan.excursion["x"], plane),
                                   ("body excursion", plan.excursion["u"], body)):
            if value > bound:
                raise LocalPlanningFailed(f"the path's {what} is {value:.3g} m, beyond the bound {bound:.3g} m")
        steps.update(length=length, time=time.perf_counter() - started)
        return plan


def _vector(p: RollingState) -> np.ndarray:
    return np.array([p.u[0], p.u[1], p.x[0], p.x[1], p.psi], dtype=float)


def _converged(d, gram, eps) -> bool:
    """Whether a chart difference d (u, x, ψ) is within eps = (body m, plane m, rad), the
    body distance to first order (``sqrt(duᵀ G du)``, G the chart's Gram matrix at the goal)."""
    body = math.sqrt(max(0.0, float(d[:2] @ gram @ d[:2])))
    return body <= eps[0] and math.hypot(d[2], d[3]) <= eps[1] and abs(d[4]) <= eps[2]
