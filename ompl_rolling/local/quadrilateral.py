"""Geodesic quadrilaterals R(θ, ρ): the loops of the local-local planner (paper §4).

Four geodesics based at ``u_base``: ``φ1`` (the first side) and ``φ1⊥`` leave the
base at a right angle, both of length ρ, reaching ``u1`` and ``u1'``; ``φ2⊥``
leaves ``u1`` perpendicular to ``φ1`` and ``φ2`` leaves ``u1'`` perpendicular to
``φ1⊥``; they meet at ``u2``. Rolling the loop ``u_base → u1 → u2 → u1' → u_base``
makes the plane contact trace four straight segments (docs/method.md §2–§3, eq. 11)

    headings  θ,  θ + π/2,  θ + 3π/2 − φ,  θ − φ;   lengths  ρ, ρ1, ρ1', ρ

which turn left (counter-clockwise seen from above; on the body, with respect to
its outward normal, the same turns are right turns). The loop's action is
``Ξ = (v, Δψ)`` with ``v = e^{iθ}(ρ + ρ1 e^{iπ/2} + ρ1' e^{i(3π/2 − φ)} + ρ e^{−iφ})``
and, by Gauss–Bonnet, ``Δψ = φ − π/2`` (eq. 12).

Conventions (docs/method.md §1–§2): body directions are Gauss-frame angles β (from
``x_o`` towards ``y_o``); a plane heading α rolled at state angle ψ moves the contact
on the body in direction ``β = −α − ψ``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError, NumericalFailure
from ..geometry.development import DevelopmentFailed, plane_heading
from ..geometry.geodesics import Geodesic, exp_map
from ..geometry.surface import Surface

__all__ = ["Quadrilateral", "QuadrilateralError", "geodesic_quadrilateral"]

_HALF_PI = 0.5 * math.pi


class QuadrilateralError(NumericalFailure):
    """The geodesic quadrilateral R(θ, ρ) cannot be built: ρ exceeds the construction's range
    (the sides φ2⊥ and φ2 do not meet as a quadrilateral), or a side left the chart domain.

    Attributes
    ----------
    rho : float
        The side length asked for, metres.
    reason : str
        What went wrong.
    """

    def __init__(self, u_base, theta: float, rho: float, reason: str):
        self.rho = float(rho)
        self.reason = reason
        super().__init__(f"no geodesic quadrilateral R(θ={theta:.6g}, ρ={rho:.6g} m) at "
                         f"u = {np.round(np.asarray(u_base, dtype=float), 6).tolist()}: {reason}")


@dataclass(frozen=True, eq=False)
class Quadrilateral:
    """A geodesic quadrilateral R(θ, ρ) and its predicted action on the contact state.

    Attributes
    ----------
    u_base : (2,) chart coordinates of the base point (the loop starts and ends there).
    psi : float
        State angle ψ (radians) at the start, for which ``theta`` and ``segments`` hold.
    theta : float
        Plane heading of the first side, radians.
    rho : float
        Length of the two sides at the base, metres.
    rho1, rho1_prime : float
        ``d(u1, u2)`` and ``d(u2, u1')``, metres.
    phi : float
        Interior angle at ``u2``, radians (π/2 on a flat surface, more where K > 0).
    corners : (4, 2)
        Chart coordinates of ``u_base, u1, u2, u1'``, in rolling order.
    segments : (4, 2)
        Plane polyline ``(heading rad, length m)`` that rolls the loop from a state
        ``(u_base, x, psi)``. Headings come from the computed geodesic directions and
        the running ψ, wrapped to (−π, π].
    v : (2,)
        Predicted translation of the plane contact (eq. 11), metres.
    dpsi : float
        Predicted change of ψ, ``φ − π/2`` (eq. 12), radians; modulo 2π (a loop around a
        chart pole adds a whole turn to the continuous ψ of the rolled path).
    miss : float
        Distance between the two ends of ``φ2⊥`` and ``φ2`` at ``u2`` left by Newton's
        method, metres (the loop closes to within this on the body).
    """

    u_base: np.ndarray
    psi: float
    theta: float
    rho: float
    rho1: float
    rho1_prime: float
    phi: float
    corners: np.ndarray
    segments: np.ndarray
    v: np.ndarray
    dpsi: float
    miss: float

    @property
    def xi(self) -> tuple[np.ndarray, float]:
        """Predicted action ``Ξ = (v (2,) metres, Δψ radians)`` when started at ``psi``."""
        return self.v.copy(), self.dpsi

    @property
    def length(self) -> float:
        """Perimeter, metres (the length rolled on the plane)."""
        return float(np.sum(self.segments[:, 1]))


def geodesic_quadrilateral(surface: Surface, u_base, psi: float, theta: float, rho: float, *,
                           tolerance: float | None = None, max_iterations: int = 30) -> Quadrilateral:
    """Build the geodesic quadrilateral R(θ, ρ) of the paper's §4 at ``u_base``.

    Parameters
    ----------
    surface : Surface
    u_base : (2,) chart coordinates of the base point.
    psi : float
        ψ of the contact state the loop will be rolled from, radians.
    theta : float
        Plane heading of the first side at that ψ, radians (the first body
        direction is ``β = −θ − ψ``).
    rho : float
        Length of the two sides at the base, metres (> 0).
    tolerance : float, optional
        Allowed distance between the ends of ``φ2⊥`` and ``φ2`` at ``u2``, metres;
        default ``1e-12 × surface.size``.
    max_iterations : int
        Newton iterations for the intersection ``u2``.

    Returns
    -------
    Quadrilateral

    Raises
    ------
    InvalidInputError : bad arguments (including ``u_base`` outside the chart domain).
    QuadrilateralError : ρ exceeds the range of the construction: ``φ2⊥`` and ``φ2``
        do not meet at positive arc lengths below 2ρ with an interior angle in (0, π),
        Newton's method did not converge, or a side left the chart domain.
    """
    u_base = np.array(u_base, dtype=float)
    surface.check_in_domain(u_base, "u_base")
    for name, value in (("psi", psi), ("theta", theta)):
        if not np.isfinite(value):
            raise InvalidInputError(name, value, "expected a finite angle")
    if not (np.isfinite(rho) and rho > 0):
        raise InvalidInputError("rho", rho, "expected a finite positive length")
    if tolerance is None:
        tolerance = 1e-12 * surface.size
    if not (np.isfinite(tolerance) and tolerance > 0):
        raise InvalidInputError("tolerance", tolerance, "expected a positive length")
    psi, theta, rho = float(psi), float(theta), float(rho)

    def fail(reason: str) -> QuadrilateralError:
        return QuadrilateralError(u_base, theta, rho, reason)

    try:
        beta1 = -theta - psi
        phi1 = exp_map(surface, u_base, beta1, rho)
        # φ1⊥ is φ1 turned right by π/2 on the body (left on the plane): the trace turns
        # counter-clockwise, docs/method.md §2–§3.
        phi1_perp = exp_map(surface, u_base, beta1 - _HALF_PI, rho)
        u1, u1_prime = phi1.end, phi1_perp.end
        # φ2⊥ from u1 continues the loop with another right turn on the body; φ2 from u1'
        # is perpendicular to φ1⊥ pointing into the quadrilateral (it is run backwards).
        beta2_perp = phi1.end_direction - _HALF_PI
        beta2 = phi1_perp.end_direction + _HALF_PI
        t, phi2_perp, phi2, miss = _intersect(surface, u1, beta2_perp, u1_prime, beta2, rho,
                                              tolerance, max_iterations, fail)
    except DevelopmentFailed as exc:
        raise fail(f"ρ exceeds the chart's range: a side left its regular domain ({exc})") from exc

    # Interior angle at u2: between the directions pointing from u2 to u1 and to u1',
    # i.e. between the arrival direction of φ2⊥ and that of φ2 (signed: > 0 for a loop
    # that turns the assumed way).
    phi = math.remainder(phi2.end_direction - phi2_perp.end_direction, 2 * math.pi)
    if not 0.0 < phi < math.pi:
        raise fail(f"ρ exceeds the range: the sides φ2⊥ and φ2 meet at a signed angle {phi:.6g} rad "
                   "outside (0, π), not as a quadrilateral")

    # (body direction at the start, length, ψ gained) of each side in rolling order; the
    # last two are φ2 and φ1⊥ run backwards (reversal negates the holonomy).
    sides = ((beta1, rho, phi1.holonomy),
             (beta2_perp, t[0], phi2_perp.holonomy),
             (phi2.end_direction + math.pi, t[1], -phi2.holonomy),
             (phi1_perp.end_direction + math.pi, rho, -phi1_perp.holonomy))
    segments = np.empty((4, 2))
    running = psi
    for k, (beta, length, holonomy) in enumerate(sides):
        segments[k] = (_wrap(plane_heading(beta, running)), length)
        running += holonomy

    rho1, rho1_prime = float(t[0]), float(t[1])
    v = np.exp(1j * theta) * (rho + 1j * rho1 + rho1_prime * np.exp(1j * (1.5 * math.pi - phi))
                              + rho * np.exp(-1j * phi))
    corners = np.stack([u_base, u1, surface.domain.wrap(phi2_perp.end), u1_prime])
    return Quadrilateral(u_base=_frozen(u_base), psi=psi, theta=theta, rho=rho, rho1=rho1,
                         rho1_prime=rho1_prime, phi=phi, corners=_frozen(corners),
                         segments=_frozen(segments), v=_frozen(np.array([v.real, v.imag])),
                         dpsi=phi - _HALF_PI, miss=miss)


def _intersect(surface: Surface, ua, beta_a: float, ub, beta_b: float, rho: float,
               tolerance: float, max_iterations: int, fail) -> tuple[np.ndarray, Geodesic, Geodesic, float]:
    """Arc lengths ``t = (ta, tb)`` where the geodesics (ua, β_a) and (ub, β_b) meet.

    Newton's method on ``exp(ua, β_a, ta) = exp(ub, β_b, tb)`` in chart coordinates, from
    ``t = (ρ, ρ)`` (the flat answer). The Jacobian is exact: the derivative of a geodesic's
    end with respect to its length is its unit tangent, ``M_o⁻¹ (cos β, sin β)`` in chart
    coordinates. Steps are halved until the miss decreases with ``t`` inside
    ``0 < t < 2ρ``: on a convex surface the far sides are shorter than ρ (the geodesics
    converge), so a crossing outside that box is not this quadrilateral's corner (on a
    sphere the crossing reaches ``t = 0`` at ``ρ = πr/2`` and lies behind ``u1'`` beyond).
    """

    def ends(t):
        ga = exp_map(surface, ua, beta_a, t[0])
        gb = exp_map(surface, ub, beta_b, t[1])
        return ga, gb, float(np.linalg.norm(surface.point(ga.end) - surface.point(gb.end)))

    t = np.array([rho, rho])
    ga, gb, miss = ends(t)
    for _ in range(max_iterations):
        if miss <= tolerance:
            return t, ga, gb, miss
        # Both ends are near u2, so the sine of their Gauss-angle difference measures how
        # transversal the crossing is (Newton degrades as the sides become tangent).
        if abs(math.sin(ga.end_direction - gb.end_direction)) < 1e-6:
            raise fail("ρ exceeds the range: the sides φ2⊥ and φ2 are tangent where they meet")
        metrics = surface.forms(np.stack([ga.end, gb.end])).metric
        tangent_a = np.linalg.solve(metrics[0], [math.cos(ga.end_direction), math.sin(ga.end_direction)])
        tangent_b = np.linalg.solve(metrics[1], [math.cos(gb.end_direction), math.sin(gb.end_direction)])
        step = -np.linalg.solve(np.column_stack([tangent_a, -tangent_b]),
                                surface.domain.difference(ga.end, gb.end))
        for _halving in range(20):
            trial = t + step
            if np.all((trial > 0) & (trial < 2 * rho)):
                trial_ends = ends(trial)
                if trial_ends[2] < miss:
                    t, (ga, gb, miss) = trial, trial_ends
                    break
            step = 0.5 * step
        else:
            raise fail(f"ρ exceeds the range: the sides φ2⊥ and φ2 do not meet at arc lengths in "
                       f"(0, 2ρ) (Newton stalled at t = {np.round(t, 9).tolist()} m, miss {miss:.3g} m)")
    if miss <= tolerance:
        return t, ga, gb, miss
    raise fail(f"ρ exceeds the range: Newton's method for the corner u2 did not converge in "
               f"{max_iterations} iterations (miss {miss:.3g} m)")


def _wrap(angle: float) -> float:
    """Angle in (−π, π]."""
    a = math.remainder(angle, 2 * math.pi)
    return math.pi if a == -math.pi else a


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a
