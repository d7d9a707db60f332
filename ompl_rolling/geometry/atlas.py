"""Several charts of one surface, and a contact state carried from one to another.

A surface's charts are its :attr:`~ompl_rolling.geometry.surface.Surface.atlas`; the compiled
development goes over from one to another by the same transition (``_kernels._transition``).
A state ``(u, x, ψ)`` is a chart point and
the angle ψ of that chart's Gauss frame in the plane (``R x_o = (cos ψ, −sin ψ, 0)``, see
:mod:`ompl_rolling.kinematics.pose`). In another chart of the same surface the contact is the
same body point, so ``u'`` is its coordinates there; both Gauss frames have the same outward
normal, so the new ``x_o'`` is the old one turned in the tangent plane by
``δ = atan2(y_o · x_o', x_o · x_o')``, and

    R x_o' = cos δ R x_o + sin δ R y_o = (cos(ψ + δ), −sin(ψ + δ), 0):   ψ' = ψ + δ.

The pose, and so every physical quantity, is unchanged (tested: the poses of both states
agree, and rolling a path before or after the transition ends in the same pose).
"""

from __future__ import annotations

import numpy as np

from ..errors import ChartDomainError, InvalidInputError, NumericalFailure
from .surface import Surface, bind_atlas

#: Largest distance (m, relative to the size) allowed between a user's charts of one surface
#: where they overlap: their finite-difference forms agree to about 1e-10 relative.
CHART_AGREEMENT = 1e-7


def join_charts(charts, samples: int = 24) -> Surface:
    """One surface of several charts (an atlas): ``charts[0]`` with every chart in its
    :attr:`~Surface.atlas`, after checking that each pair agrees where they overlap
    (:func:`chart_disagreement` within :data:`CHART_AGREEMENT` × size). The domains should
    cover the surface with overlap: a development stops only where it leaves them all."""
    charts = list(charts)
    if not charts or not all(isinstance(c, Surface) for c in charts):
        raise InvalidInputError("charts", charts, "expected one or more surfaces (charts)")
    for chart in charts:
        if len(chart.atlas) > 1:
            raise InvalidInputError("charts", repr(chart), "already a chart of an atlas (of several charts)")
    size = max(c.size for c in charts)
    for i, a in enumerate(charts):
        for b in charts[i + 1:]:
            gap = max(chart_disagreement(a, b, samples), chart_disagreement(b, a, samples))
            if not gap <= CHART_AGREEMENT * size:
                raise InvalidInputError("charts", [repr(a), repr(b)],
                                        f"not charts of one surface: {gap:.3g} m apart where they overlap")
    # One surface, one size and one bound on its curvature: the largest of the charts' (each
    # measured on its own domain only).
    curvature = max(c.max_curvature for c in charts)
    for chart in charts:
        chart.size, chart.max_curvature = size, curvature
    bind_atlas(charts)
    return charts[0]


def deepest_chart(surface: Surface, normals) -> Surface:
    """The chart of ``surface.atlas`` for the contacts whose outward normals are ``normals`` (body
    frame): ``surface`` while it has them all away from its domain's edge (at least
    :data:`~ompl_rolling.geometry._kernels.SWITCH_DEPTH` deep, where a development would not
    leave it), else the chart that has them all deepest inside its domain."""
    from ._kernels import SWITCH_DEPTH

    best = None
    for chart in surface.atlas:
        depth = normal_depth(chart, normals)
        if depth == -np.inf:
            continue
        if chart is surface and depth >= SWITCH_DEPTH:
            return surface
        if best is None or depth > best[0]:
            best = (depth, chart)
    return surface if best is None else best[1]


def normal_depth(chart: Surface, normals) -> float:
    """How deep ``chart`` has the points whose outward normals are ``normals`` (k, 3) (body frame):
    the least :meth:`~ompl_rolling.geometry.surface.ChartDomain.depth` of their support points, or
    −inf if it does not have one of them (or a normal is not finite)."""
    if not np.all(np.isfinite(normals)):
        return -np.inf
    try:
        return min(float(chart.domain.depth(chart.support_chart(n))) for n in normals)
    except (ChartDomainError, NumericalFailure):
        return -np.inf


def transition(source: Surface, target: Surface, u, psi) -> tuple[np.ndarray, np.ndarray]:
    """The state(s) ``(u, ψ)`` of chart ``source`` in chart ``target`` of the same surface:
    ``(u', ψ')``, u (..., 2), ψ (...). On a strictly convex surface the point is the one
    with the same outward normal, so ``u'`` is the target's support point of it (closed form
    on an ellipsoid, Newton's method on a parametric chart); raises
    :class:`~ompl_rolling.errors.ChartDomainError` where it is outside the target's domain."""
    u = np.asarray(u, dtype=float)
    frame = source._frame_unchecked(u)  # (also on the edge of the source's domain)
    u_target = target.support_chart(frame[..., :, 2])
    frame_target = target.frame(u_target)
    x_new = frame_target[..., :, 0]
    delta = np.arctan2(np.sum(frame[..., :, 1] * x_new, axis=-1), np.sum(frame[..., :, 0] * x_new, axis=-1))
    return u_target, np.asarray(psi, dtype=float) + delta


def chart_disagreement(source: Surface, target: Surface, samples: int = 24) -> float:
    """How far (m) two charts meant for one surface are apart where they overlap: the largest
    distance, over a ``samples`` × ``samples`` grid of ``source``'s domain, between a point of
    ``source`` and the point of ``target`` with the same outward normal (those whose normal
    ``target`` has inside its domain). Zero, to the charts' accuracy, for charts of one surface."""
    lo, hi = np.array(source.domain.lower), np.array(source.domain.upper)
    margin = np.where(source.domain.periodic, 0.0, 0.5 / samples) * (hi - lo)
    axes = [np.linspace(lo[c] + margin[c], hi[c] - margin[c], samples, endpoint=not source.domain.periodic[c])
            for c in range(2)]
    u = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 2)
    forms = source.forms(u)
    worst = 0.0
    for point, normal in zip(forms.point, forms.frame[:, :, 2]):
        try:
            other = target.point(target.support_chart(normal))
        except (ChartDomainError, NumericalFailure):
            continue  # no overlap there: the point with that normal is outside the target's domain
        worst = max(worst, float(np.linalg.norm(other - point)))
    return worst
