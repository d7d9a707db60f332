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

from ..errors import ChartDomainError, GeodesicNotFound, InvalidInputError, NumericalFailure
from . import _kernels
from .development import DEFAULT_TOLERANCE, DevelopmentFailed, develop, integrator_settings, plane_heading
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
    end_chart : the chart (a Surface of the start's atlas) of ``end``, ``end_direction`` and
        ``holonomy``: the start's unless the geodesic was asked to end ``anywhere``.
    charts : (m,) index in the atlas of each sample's chart.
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
    end_chart: Surface
    charts: np.ndarray

    @property
    def initial_vector(self) -> np.ndarray:
        """Gauss-frame components of the initial velocity times the length."""
        return self.length * np.array([math.cos(self.direction), math.sin(self.direction)])


def exp_map(surface: Surface, u, direction: float, length: float, *,
            tolerance: float = DEFAULT_TOLERANCE, max_step: float | None = None, ends_in=None) -> Geodesic:
    """Follow the geodesic from ``u`` with Gauss-frame angle ``direction`` for ``length`` metres.

    ``max_step`` (metres) asks for dense samples at most that far apart. The geodesic may
    cross any point of the surface (through the charts of ``surface.atlas``); its end is given
    in chart ``ends_in`` (default ``surface``; ``"any"``: in whichever chart has it, see
    ``Geodesic.end_chart``).
    Raises :class:`~ompl_rolling.geometry.development.DevelopmentFailed` if the end is outside
    the domain of ``ends_in``.
    """
    if not np.isfinite(direction):
        raise InvalidInputError("direction", direction, "expected a finite angle")
    if not (np.isfinite(length) and length >= 0):
        raise InvalidInputError("length", length, "expected a finite non-negative length")
    dev = develop(surface, u, 0.0, (0.0, 0.0), [plane_heading(direction, 0.0)], [length],
                  tolerance=tolerance, max_step=max_step, ends_in=ends_in)
    directions = direction - dev.psi
    return Geodesic(start=surface.domain.wrap(u), direction=float(direction), length=float(length),
                    end=dev.final_u, end_direction=float(directions[-1]), holonomy=dev.final_psi,
                    s=dev.s, u=dev.u, directions=directions, end_chart=surface.atlas[dev.final_chart],
                    charts=dev.chart)


def log_map(surface: Surface, u_from, u_to, *, tolerance: float | None = None,
            max_iterations: int = 30, max_step: float | None = None, to_chart: Surface | None = None) -> Geodesic:
    """The shortest geodesic from ``u_from`` to ``u_to``, by Newton shooting.

    ``u_to`` is a point of chart ``to_chart`` (default ``surface``, the chart of ``u_from``;
    another chart of ``surface.atlas`` for points that no one chart has). The geodesic is shot in
    the chart of the atlas that has both points deepest inside its domain, and may cross any
    point of the surface; it is returned from ``u_from`` in ``surface``, its end in ``to_chart``.

    ``tolerance`` is the allowed miss distance in metres (default 1e-11 × size).
    Newton's method starts from the first-order guess ``M_o Δu``. A geodesic shorter
    than ``π / κ_max`` is the shortest one (Klingenberg: the injectivity radius of a
    closed convex surface with Gaussian curvature at most κ_max² is at least that);
    a longer one is also shot from the other end, the shorter is kept, and it is
    rejected if it is longer than the chart's straight path between the points (a
    curve joining them, so an upper bound on the distance).

    Raises
    ------
    GeodesicNotFound : no convergence from either end, or the geodesic found is
        provably not the shortest (or left the chart domain).
    """
    to_chart = surface if to_chart is None else to_chart
    if not any(chart is to_chart for chart in surface.atlas):
        raise InvalidInputError("to_chart", repr(to_chart), f"expected a chart of {surface!r}'s atlas")
    u_from = np.asarray(u_from, dtype=float)
    u_to = np.asarray(u_to, dtype=float)
    surface.check_in_domain(u_from, "u_from")
    to_chart.check_in_domain(u_to, "u_to")
    if tolerance is None:
        tolerance = 1e-11 * surface.size
    chart, a, b, turn = _common_chart(surface, u_from, to_chart, u_to)
    if chart is not surface or to_chart is not surface:
        # Solved in the common chart, then rolled again from u_from in its own (β_S = β_C + δ).
        found = log_map(chart, a, b, tolerance=tolerance, max_iterations=max_iterations)
        try:
            return exp_map(surface, u_from, found.direction + turn, found.length, max_step=max_step, ends_in=to_chart)
        except DevelopmentFailed as exc:  # its end is outside to_chart's domain by the integrator's error
            raise GeodesicNotFound(f"the geodesic from u = {np.round(u_from, 6).tolist()} to u = "
                                   f"{np.round(u_to, 6).tolist()} ({to_chart!r}): {exc}") from None
    where = f"from u = {np.round(u_from, 6).tolist()} to u = {np.round(u_to, 6).tolist()}"
    candidates = []
    forward = _shoot(surface, u_from, u_to, tolerance, max_iterations)
    if forward[0] == _kernels.OK:
        candidates.append((float(np.hypot(*forward[1])), math.atan2(forward[1][1], forward[1][0])))
        if candidates[0][0] < math.pi / surface.max_curvature:
            return exp_map(surface, u_from, candidates[0][1], candidates[0][0], max_step=max_step)
    backward = _shoot(surface, u_to, u_from, tolerance, max_iterations)
    if backward[0] == _kernels.OK:
        # Run the geodesic found from the far end backwards: its arrival direction, reversed.
        length = float(np.hypot(*backward[1]))
        arrival = exp_map(surface, u_to, math.atan2(backward[1][1], backward[1][0]), length).end_direction
        candidates.append((length, arrival + math.pi))
    if not candidates:
        status, _, miss, iterations = forward
        raise GeodesicNotFound(f"no geodesic {where}: {_kernels.STATUS_TEXT[status]} "
                               f"after {iterations} iterations (miss {miss:.3g} m)")
    length, direction = min(candidates)
    bound = chart_path_length(surface, u_from, u_to)
    if length > bound * (1 + 1e-9) + tolerance:
        raise GeodesicNotFound(f"the geodesic found {where} is {length:.6g} m long, longer than the chart's "
                               f"straight path ({bound:.6g} m): not the shortest one")
    return exp_map(surface, u_from, direction, length, max_step=max_step)


def _common_chart(surface: Surface, u_from, to_chart: Surface, u_to):
    """(chart, u_from there, u_to there, δ at u_from from ``surface``'s x_o to that chart's): the
    chart of the atlas with both points deepest inside its domain, preferring ``surface`` while it
    has both away from its domain's edge (:func:`~.atlas.deepest_chart`)."""
    from .atlas import deepest_chart, transition

    dom = surface.domain
    if to_chart is surface and min(dom.depth_of_point(u_from), dom.depth_of_point(u_to)) >= _kernels.SWITCH_DEPTH:
        return surface, u_from, u_to, 0.0
    try:
        chart = deepest_chart(surface, [surface.frame(u_from)[:, 2], to_chart.frame(u_to)[:, 2]])
        a, delta = transition(surface, chart, u_from, 0.0)
        b, _ = transition(to_chart, chart, u_to, 0.0)
    except (ChartDomainError, NumericalFailure):
        raise GeodesicNotFound(f"no chart of {surface!r} has both u = {np.round(u_from, 6).tolist()} and "
                               f"u = {np.round(u_to, 6).tolist()} (of {to_chart!r})") from None
    return chart, a, b, float(delta)


def _shoot(surface: Surface, u_from, u_to, tolerance: float, max_iterations: int):
    """(status, Gauss-frame initial vector, miss, iterations) of Newton shooting."""
    v_init = surface.forms(u_from).metric @ surface.domain.difference(u_to, u_from)
    return _kernels.shoot(*surface._atlas_args, surface.chart_index, u_from, surface.chart_index, u_to,
                          v_init, *integrator_settings(surface), tolerance, max_iterations)


def chart_path_length(surface: Surface, u_from, u_to) -> float:
    """Length (metres) of the straight chart path from u_from to u_to (the shorter way
    round periodic coordinates), by 24-point Gauss–Legendre quadrature."""
    du = surface.domain.difference(u_to, u_from)
    nodes, weights = np.polynomial.legendre.leggauss(24)
    t = 0.5 * (nodes + 1.0)
    D = surface.derivatives(np.asarray(u_from) + t[:, None] * du)
    speed = np.linalg.norm(D[:, 1, :] * du[0] + D[:, 2, :] * du[1], axis=-1)
    return float(0.5 * weights @ speed)


def parallel_transport(surface: Surface, u, direction: float, length: float, vector_angle: float, *,
                       tolerance: float = DEFAULT_TOLERANCE) -> float:
    """Gauss-frame angle, at the end of the geodesic (u, direction, length), of the
    parallel transport of the unit tangent vector of angle ``vector_angle`` at u."""
    geodesic = exp_map(surface, u, direction, length, tolerance=tolerance)
    return float(vector_angle - geodesic.holonomy)
