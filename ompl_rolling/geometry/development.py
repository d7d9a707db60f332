"""Development of a plane path onto a surface: the contact equations of rolling.

Rolling the surface on the plane so that the contact point on the plane follows
a path of straight segments and circular arcs makes the contact trace on the
surface the *development* of that path: straight segments become unit-speed
geodesics of the same length. This module is the one place that integrates the
contact equations (docs/method.md §2); geodesics, parallel transport and
rolled trajectories are all built on :func:`develop`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError, NumericalFailure
from . import _kernels
from .surface import Surface

#: Default relative accuracy of the integration. Chart coordinates, ψ and plane
#: positions come out within about this much times the path length over the object
#: size (measured in the tests against closed forms, 1e-10 at length ≈ size; a sphere,
#: which rolls in closed form, is measured against the integrator on a near-sphere).
DEFAULT_TOLERANCE = 1e-12

#: Upper bound on integration steps per call, so a singular chart cannot hang a caller.
MAX_STEPS = 2_000_000


def integrator_settings(surface: Surface, tolerance: float = DEFAULT_TOLERANCE) -> tuple[float, float, float]:
    """(rtol, atol, first step) of the compiled integrator for ``surface``: the relative
    tolerance, an absolute one of 1e-2 of it times the size, and a first step of 5 % of the size."""
    return tolerance, tolerance * surface.size * 1e-2, 0.05 * surface.size


def plane_heading(body_direction, psi):
    """Plane heading α that rolls the body direction β (Gauss-frame angle) at state angle ψ.

    ``R_ψ (cos α, sin α) = (cos β, sin β)`` gives ``β = -α - ψ`` (docs/method.md §2),
    so ``α = -β - ψ``: the one place this relation is written in Python.
    """
    return -body_direction - psi


class DevelopmentFailed(NumericalFailure):
    """The integration stopped early (left the chart domain, or a singularity)."""

    def __init__(self, status: int, reached: np.ndarray, s_reached: float, surface: Surface | None = None):
        self.status = status
        self.reached = reached
        self.s_reached = s_reached
        u = reached[:2] if surface is None else surface.domain.wrap(reached[:2])
        super().__init__(f"rolling stopped after {s_reached:.6g} m: {_kernels.STATUS_TEXT[status]} "
                         f"(u = {np.round(u, 6).tolist()})")


@dataclass(frozen=True)
class Development:
    """Samples of a developed path.

    Attributes
    ----------
    s : (m,) arc length along the plane path, metres.
    u : (m, 2) chart coordinates of the contact on the surface (periodic ones wrapped), in the
        chart ``chart`` of the surface's atlas: the start's chart wherever its domain has the
        contact, another one elsewhere (near the start chart's poles).
    psi : (m,) angle ψ between the Gauss frames, radians (not wrapped: continuous within a chart).
    x : (m, 2) contact point on the plane, metres.
    segment_ends : (n,) row of the end of each segment (row 0 is the start).
    chart : (m,) index in ``surface.atlas`` of the chart of each row.
    """

    s: np.ndarray
    u: np.ndarray
    psi: np.ndarray
    x: np.ndarray
    segment_ends: np.ndarray
    chart: np.ndarray

    @property
    def final_u(self) -> np.ndarray:
        return self.u[-1]

    @property
    def final_psi(self) -> float:
        return float(self.psi[-1])

    @property
    def final_x(self) -> np.ndarray:
        return self.x[-1]

    @property
    def final_chart(self) -> int:
        return int(self.chart[-1])


def wrap_rows(surface: Surface, u: np.ndarray, chart: np.ndarray) -> np.ndarray:
    """Rows u (m, 2) of the charts ``chart`` (m,) of ``surface.atlas``, periodic coordinates wrapped."""
    charts = surface.atlas
    if (chart == surface.chart_index).all():
        return surface.domain.wrap(u)
    u = np.array(u, dtype=float)
    for k in np.unique(chart):
        rows = chart == k
        u[rows] = charts[int(k)].domain.wrap(u[rows])
    return u


def develop(surface: Surface, u0, psi0: float, x0, headings, lengths, curvatures=None, *,
            tolerance: float = DEFAULT_TOLERANCE, max_step: float | None = None,
            ends_in: Surface | None = None) -> Development:
    """Roll ``surface`` from state (u0, x0, ψ0) along a plane path of arcs.

    ``surface`` is the chart of u0; the contact may cross any point of the surface: the
    development goes over to another chart of ``surface.atlas`` near the edge of a chart's domain
    and carries ψ across (docs/method.md §7). Every segment end is given in the chart
    ``ends_in`` (default ``surface``; pass another chart of the atlas, or ``"any"`` for whichever
    chart has it), and the development fails if that chart's domain does not have it: a caller
    that reads ``final_u`` as a point of ``surface`` can rely on it.

    Parameters
    ----------
    surface : Surface
    u0 : (2,) chart coordinates of the start contact (in the domain).
    psi0 : float, radians.
    x0 : (2,) start contact on the plane, metres.
    headings : (n,) heading of each segment at its start, radians (from e1 to e2).
    lengths : (n,) non-negative lengths, metres.
    curvatures : (n,) signed plane curvatures, 1/metres (positive turns left); 0 by default.
    tolerance : relative accuracy of the integrator.
    max_step : if given, samples are returned at most this far apart (metres);
        otherwise only the start and the segment ends.

    Raises
    ------
    InvalidInputError : bad arguments.
    DevelopmentFailed : the contact left the atlas's regular domains (or, at a segment end, the
        domain of the chart ``ends_in``), or a singularity.
    """
    # Validation is written for speed: this sits in the planner's innermost loop.
    u0 = np.asarray(u0, dtype=float)
    x0 = np.asarray(x0, dtype=float)
    dom = surface.domain
    if u0.shape != (2,) or not dom.contains_point(u0):
        surface.check_in_domain(u0, "u0")  # raises with the reason
    if x0.shape != (2,) or not (math.isfinite(x0[0]) and math.isfinite(x0[1])):
        raise InvalidInputError("x0", x0.tolist(), "expected a finite plane point (x, y)")
    if not math.isfinite(psi0):
        raise InvalidInputError("psi0", psi0, "expected a finite angle")
    # Contiguous: numba compiles a kernel per array layout, and columns of a table are strided.
    headings = np.ascontiguousarray(np.atleast_1d(np.asarray(headings, dtype=float)))
    lengths = np.ascontiguousarray(np.atleast_1d(np.asarray(lengths, dtype=float)))
    curvatures = (np.zeros_like(lengths) if curvatures is None
                  else np.ascontiguousarray(np.atleast_1d(np.asarray(curvatures, dtype=float))))
    if not (headings.ndim == 1 and headings.shape == lengths.shape == curvatures.shape):
        raise InvalidInputError("segments", (headings.shape, lengths.shape, curvatures.shape),
                                "headings, lengths and curvatures must be 1-D of equal length")
    if not math.isfinite(float(headings.sum() + lengths.sum() + curvatures.sum())):
        for name, values in (("heading", headings), ("length", lengths), ("curvature", curvatures)):
            if not np.all(np.isfinite(values)):
                raise InvalidInputError(f"segments.{name}", values.tolist(), "expected finite numbers")
    if lengths.size and lengths.min() < 0:
        raise InvalidInputError("segments.length", lengths.tolist(), "expected non-negative lengths")
    if not (tolerance > 0 and math.isfinite(tolerance)):
        raise InvalidInputError("tolerance", tolerance, "expected a positive number")
    record = max_step is not None
    if record and not (max_step > 0 and math.isfinite(max_step)):
        raise InvalidInputError("max_step", max_step, "expected a positive length")

    y0 = np.array([u0[0], u0[1], psi0, x0[0], x0[1]])
    home = surface if ends_in is None or ends_in == "any" else ends_in
    if home is not surface and not any(chart is home for chart in surface.atlas):
        raise InvalidInputError("ends_in", repr(ends_in), f"expected a chart of {surface!r}'s atlas, or 'any'")
    status, y_end, chart_end, samples, rows, s_reached, away = _kernels.develop(
        *surface._atlas_args, surface.chart_index, home.chart_index, y0, headings, lengths, curvatures,
        *integrator_settings(surface, tolerance), float(max_step) if record else np.inf, record, MAX_STEPS)
    if away == 0:  # every sample in home: the common case, fast
        chart, u = np.full(len(samples), home.chart_index), home.domain.wrap(samples[:, 1:3])
    else:
        chart = samples[:, 6].astype(np.int64)
        if status == _kernels.OK and ends_in != "any" and (chart[rows] != home.chart_index).any():
            first = int(np.argmax(chart[rows] != home.chart_index))
            raise DevelopmentFailed(_kernels.LEFT_DOMAIN, samples[rows[first], 1:6],
                                    float(samples[rows[first], 0]), surface.atlas[chart[rows[first]]])
        u = wrap_rows(surface, samples[:, 1:3], chart)
    if status != _kernels.OK:
        raise DevelopmentFailed(status, y_end, float(s_reached), surface.atlas[chart_end])
    return Development(s=samples[:, 0], u=u, psi=samples[:, 3], x=samples[:, 4:6], segment_ends=rows, chart=chart)


def develop_ends(surface: Surface, u0, psi0: float, x0, headings, lengths, curvatures, *,
                 tolerance: float = DEFAULT_TOLERANCE) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Roll ``surface`` from one state along m plane paths at once: the rows of the (m, n)
    arrays ``headings``, ``lengths``, ``curvatures`` (as in :func:`develop`).

    Returns ``(ok (m,), ends (m, n + 1, 5), charts (m, n + 1))``: whether each path was rolled to
    its end, its state (u1, u2, ψ, x1, x2) at the start and at every segment end (periodic chart
    coordinates not wrapped; NaN for a path that failed, or whose last end is outside the domain
    of ``surface``, the start's chart), and the index in ``surface.atlas`` of each end's chart
    (``surface``'s wherever it has the end). For callers that roll many
    variations of one path (a finite-difference Jacobian): a path with a non-finite or
    negative value fails (not ok) rather than raising, and the start is not checked.
    """
    headings, lengths, curvatures = (np.ascontiguousarray(a, dtype=float) for a in (headings, lengths, curvatures))
    if not (headings.ndim == 2 and headings.shape == lengths.shape == curvatures.shape):
        raise InvalidInputError("segments", (headings.shape, lengths.shape, curvatures.shape),
                                "headings, lengths and curvatures must be 2-D of equal shape")
    bad = ~(np.isfinite(headings) & np.isfinite(curvatures) & (lengths >= 0) & np.isfinite(lengths)).all(axis=1)
    if bad.any():
        headings, lengths, curvatures = (np.where(bad[:, None], 0.0, a) for a in (headings, lengths, curvatures))
    y0 = np.array([u0[0], u0[1], psi0, x0[0], x0[1]], dtype=float)
    status, ends, charts = _kernels.develop_ends(*surface._atlas_args, surface.chart_index, y0, headings, lengths,
                                                 curvatures, *integrator_settings(surface, tolerance), MAX_STEPS)
    ok = (status == _kernels.OK) & ~bad
    ends[bad] = np.nan
    return ok, ends, charts
