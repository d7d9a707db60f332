"""Geodesics: exponential map, logarithm map (shooting) and parallel transport.

Directions are angles in the Gauss frame, measured from ``x_o`` towards ``y_o``
(radians). A geodesic is the development of a straight plane segment, so these
are thin layers over :func:`ompl_rolling.geometry.development.develop`: a unit
vector of body angle β at the start rolls along the plane heading ``α = -β``
(with ψ0 = 0), and a parallel vector keeps its angle relative to the plane, so
along any developed path body angles change by ``-Δψ``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import GeodesicNotFound, InvalidInputError
from . import _kernels
from .development import DEFAULT_TOLERANCE, develop
from .surface import Surface


@dataclass(frozen=True)
class Geodesic:
    """A unit-speed geodesic segment.

    Attributes
    ----------
    start, end : (2,) chart coordinates (wrapped).
    direction, end_direction : Gauss-frame angles of the tangent at start and end.
    length : metres.
    holonomy : ψ at the end of rolling it from ψ = 0 (= direction - end_direction).
    s, u, directions : dense samples (arc length, chart point, tangent angle) when
        asked for, else only the two ends.
    """

    start: np.ndarray
    direction: float
    length: float
    end: np.ndarray
    end_direction: float
    holonomy: float
    s: np.ndarray
    u: np.ndarray
    directions: np.ndarray

    @property
    def initial_vector(self) -> np.ndarray:
        """Gauss-frame components of the initial velocity times the length."""
        return self.length * np.array([math.cos(self.direction), math.sin(self.direction)])


def exp_map(surface: Surface, u, direction: float, length: float, *,
            tolerance: float = DEFAULT_TOLERANCE, max_step: float | None = None) -> Geodesic:
    """Follow the geodesic from ``u`` with Gauss-frame angle ``direction`` for ``length`` metres.

    ``max_step`` (metres) asks for dense samples at most that far apart.
    Raises :class:`~ompl_rolling.geometry.development.DevelopmentFailed` if the
    geodesic leaves the chart's regular domain.
    """
    if not np.isfinite(direction):
        raise InvalidInputError("direction", direction, "expected a finite angle")
    if not (np.isfinite(length) and length >= 0):
        raise InvalidInputError("length", length, "expected a finite non-negative length")
    dev = develop(surface, u, 0.0, (0.0, 0.0), [-direction], [length],
                  tolerance=tolerance, max_step=max_step)
    directions = direction - dev.psi
    return Geodesic(start=dev.u[0], direction=float(direction), length=float(length),
                    end=dev.final_u, end_direction=float(directions[-1]), holonomy=dev.final_psi,
                    s=dev.s, u=dev.u, directions=directions)


def log_map(surface: Surface, u_from, u_to, *, tolerance: float | None = None,
            max_iterations: int = 30, max_step: float | None = None) -> Geodesic:
    """The geodesic from ``u_from`` to ``u_to`` found by Newton shooting.

    ``tolerance`` is the allowed miss distance in metres (default 1e-11 × size).
    The Newton iteration starts from the first-order guess ``M_o Δu``; the result
    is accepted only if it converged and is not much longer than the straight
    chord between the points (a longer geodesic would go round the object and
    is not the one wanted).

    Raises
    ------
    GeodesicNotFound : no convergence, or the geodesic left the chart domain.
    """
    u_from = np.asarray(u_from, dtype=float)
    u_to = np.asarray(u_to, dtype=float)
    surface.check_in_domain(u_from, "u_from")
    surface.check_in_domain(u_to, "u_to")
    if tolerance is None:
        tolerance = 1e-11 * surface.size
    dom = surface.domain
    du = dom.difference(u_to, u_from)
    metric = surface.forms(u_from).metric
    v_init = metric @ du
    status, v, miss, iterations = _kernels.shoot(
        surface._derivs, surface._params, np.array(dom.lower), np.array(dom.upper),
        np.array(dom.periodic), u_from, u_to, v_init, DEFAULT_TOLERANCE,
        DEFAULT_TOLERANCE * surface.size * 1e-2, 0.05 * surface.size, tolerance, max_iterations)
    where = f"from u = {np.round(u_from, 6).tolist()} to u = {np.round(u_to, 6).tolist()}"
    if status != _kernels.OK:
        raise GeodesicNotFound(f"no geodesic {where}: {_kernels.STATUS_TEXT[status]} "
                               f"after {iterations} iterations (miss {miss:.3g} m)")
    length = float(np.hypot(*v))
    chord = float(np.linalg.norm(surface.point(u_to) - surface.point(u_from)))
    if length > _MAX_LENGTH_OVER_CHORD * chord + tolerance:
        raise GeodesicNotFound(f"the geodesic found {where} is {length:.4g} m long for a chord of "
                               f"{chord:.4g} m: not the shortest one")
    return exp_map(surface, u_from, math.atan2(v[1], v[0]), length, max_step=max_step)


#: A shortest geodesic on a convex surface of moderate eccentricity is at most a
#: few times its chord (π/2 on a sphere, between antipodes).
_MAX_LENGTH_OVER_CHORD = 2.5


def parallel_transport(surface: Surface, u, direction: float, length: float, vector_angle: float, *,
                       tolerance: float = DEFAULT_TOLERANCE) -> float:
    """Gauss-frame angle, at the end of the geodesic (u, direction, length), of the
    parallel transport of the unit tangent vector of angle ``vector_angle`` at u."""
    geodesic = exp_map(surface, u, direction, length, tolerance=tolerance)
    return float(vector_angle - geodesic.holonomy)
