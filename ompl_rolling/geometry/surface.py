"""Smooth strictly convex surfaces given by a chart ``f: U ⊂ R² → R³`` (body frame).

A surface *is* its chart: the Gauss frame, the Montana forms (metric ``M_o``,
curvature ``K_o``, torsion ``T_o``), the Gaussian curvature and the Christoffel
symbols all follow from the chart derivatives in one place
(:func:`ompl_rolling.geometry._kernels.forms_at`). Built-in surfaces supply
analytic derivatives; :class:`ParametricSurface` takes the chart alone and
differentiates it with fourth-order finite differences.

All point-wise methods are batched on leading axes: ``u`` has shape (..., 2).
"""

from __future__ import annotations

import copy
import math
import numbers
from dataclasses import dataclass
from functools import cached_property

import numba
import numpy as np
from numba import njit

from ..errors import ChartDomainError, InvalidInputError, NumericalFailure
from . import _kernels


@dataclass(frozen=True)
class ChartDomain:
    """Box ``lower < u < upper`` where the chart is regular.

    A periodic coordinate (an angle) may leave the box during a motion; states
    are reported wrapped into ``[lower, upper)``.
    """

    lower: tuple[float, float]
    upper: tuple[float, float]
    periodic: tuple[bool, bool] = (False, False)

    @property
    def period(self) -> np.ndarray:
        return np.subtract(self.upper, self.lower)

    @cached_property
    def kernel_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(lower, upper, periodic) as the arrays the compiled kernels take."""
        return np.array(self.lower, dtype=float), np.array(self.upper, dtype=float), np.array(self.periodic)

    def contains_point(self, u) -> bool:
        """Fast scalar version of :meth:`contains` for one point u (2,)."""
        for c in range(2):
            value = float(u[c])
            if not math.isfinite(value):
                return False
            if not self.periodic[c] and not (self.lower[c] < value < self.upper[c]):
                return False
        return True

    def depth_of_point(self, u) -> float:
        """Fast scalar version of :meth:`depth` for one point u (2,)."""
        depth = 1.0
        for c in range(2):
            value = float(u[c])
            if not math.isfinite(value):
                return -1.0
            if not self.periodic[c]:
                lo, hi = self.lower[c], self.upper[c]
                depth = min(depth, (value - lo) / (hi - lo), (hi - value) / (hi - lo))
        return depth

    def depth(self, u) -> np.ndarray:
        """How deep points u (..., 2) are inside: their distance to the nearest edge of a bounded
        coordinate as a fraction of that coordinate's range (≤ 0 outside, and for non-finite
        points; 1 if none is bounded). The development leaves a chart below
        :data:`~ompl_rolling.geometry._kernels.SWITCH_DEPTH`."""
        u = np.asarray(u, dtype=float)
        depth = np.ones(u.shape[:-1])
        for c in range(2):
            if not self.periodic[c]:
                lo, hi = self.lower[c], self.upper[c]
                depth = np.minimum(depth, np.minimum(u[..., c] - lo, hi - u[..., c]) / (hi - lo))
        return np.where(np.all(np.isfinite(u), axis=-1), depth, -1.0)

    def contains(self, u) -> np.ndarray:
        """Whether each point of u (..., 2) is inside (periodic coordinates always are)."""
        u = np.asarray(u, dtype=float)
        inside = np.ones(u.shape[:-1], dtype=bool)
        for c in range(2):
            if not self.periodic[c]:
                inside &= (u[..., c] > self.lower[c]) & (u[..., c] < self.upper[c])
        return inside & np.all(np.isfinite(u), axis=-1)

    def wrap(self, u) -> np.ndarray:
        """u (..., 2) with periodic coordinates wrapped into [lower, upper)."""
        u = np.array(u, dtype=float)
        for c in range(2):
            if self.periodic[c]:
                u[..., c] = self.lower[c] + np.mod(u[..., c] - self.lower[c], self.period[c])
        return u

    def difference(self, u_to, u_from) -> np.ndarray:
        """Coordinate difference u_to - u_from, the shorter way round for periodic ones."""
        d = np.asarray(u_to, dtype=float) - np.asarray(u_from, dtype=float)
        for c in range(2):
            if self.periodic[c]:
                p = self.period[c]
                d[..., c] = d[..., c] - p * np.round(d[..., c] / p)
        return d


@dataclass(frozen=True)
class SurfaceForms:
    """Point-wise geometry of a surface, arrays with the leading shape of ``u``.

    Attributes
    ----------
    point : (..., 3) ``f(u)``, body frame, metres.
    frame : (..., 3, 3) Gauss frame as columns ``[x_o, y_o, z_o]`` (z_o outward).
    metric : (..., 2, 2) metric form ``M_o`` (upper triangular), metres.
    curvature : (..., 2, 2) curvature form ``K_o`` (symmetric), 1/metres.
    torsion : (..., 2) torsion form ``T_o`` (a row), 1/metres.
    gaussian_curvature : (...,) 1/metres².
    christoffel : (..., 2, 2, 2) ``Γ^k_ij`` at ``[..., k, i, j]``.
    """

    point: np.ndarray
    frame: np.ndarray
    metric: np.ndarray
    curvature: np.ndarray
    torsion: np.ndarray
    gaussian_curvature: np.ndarray
    christoffel: np.ndarray


class Surface:
    """Base class: a chart, as the compiled kernels know it.

    Subclasses set ``domain`` (:class:`ChartDomain`), ``size`` (a characteristic
    length: the largest distance of a surface point from the body origin, metres),
    ``max_curvature`` (the largest principal curvature, 1/metres) and ``_kernel_args``,
    the surface as every kernel of :mod:`._kernels` takes it: ``(kind, chart address,
    params)``. The body origin must be inside the surface.
    """

    domain: ChartDomain
    size: float
    max_curvature: float  # largest principal curvature, 1/metres
    _kernel_args: tuple[int, int, np.ndarray]

    # -- the atlas: every chart of the same surface -----------------------------
    @property
    def atlas(self) -> tuple["Surface", ...]:
        """Every chart of this surface, this one included, in the order the kernels number them
        (one chart unless the surface has several: :func:`bind_atlas`)."""
        return self.__dict__.get("_atlas", (self,))

    @property
    def chart_index(self) -> int:
        """This chart's place in :attr:`atlas`."""
        return self.__dict__.get("_chart_index", 0)

    @property
    def _atlas_args(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The atlas as the development kernels take it: (kinds, chart addresses, table)."""
        args = self.__dict__.get("_atlas_arrays")
        if args is None:
            args = self.__dict__["_atlas_arrays"] = _atlas_arrays(self.atlas)
        return args

    # -- point-wise geometry -------------------------------------------------
    def derivatives(self, u) -> np.ndarray:
        """Chart derivatives (..., 6, 3): rows f, f_u, f_v, f_uu, f_uv, f_vv.

        Not checked against the domain (finite differences step a little outside it);
        :meth:`forms` is."""
        u, shape = _flatten_points(u)
        return _kernels.derivatives_batch(*self._kernel_args, u).reshape(shape + (6, 3))

    def forms(self, u) -> SurfaceForms:
        """Frame, forms, curvature and Christoffel symbols at u (..., 2).

        Raises :class:`ChartDomainError` for points outside the chart's domain.
        """
        u, shape = _flatten_points(u)
        if not np.all(self.domain.contains(u)):
            self.check_in_domain(u)
        P, F, M, K, T, KG, G = _kernels.forms_batch(*self._kernel_args, u)
        if not np.all(np.isfinite(KG)):
            bad = u[~np.isfinite(KG)][:3]
            raise NumericalFailure(f"{self!r}: singular or non-finite chart derivatives at u = "
                                   f"{np.round(bad, 6).tolist()}")
        return SurfaceForms(P.reshape(shape + (3,)), F.reshape(shape + (3, 3)),
                            M.reshape(shape + (2, 2)), K.reshape(shape + (2, 2)),
                            T.reshape(shape + (2,)), KG.reshape(shape),
                            G.reshape(shape + (2, 2, 2)))

    def point(self, u) -> np.ndarray:
        """Surface point f(u) (..., 3), body frame."""
        return self.derivatives(u)[..., 0, :]

    def frame(self, u) -> np.ndarray:
        """Gauss frame (..., 3, 3), columns x_o, y_o, z_o."""
        return self.forms(u).frame

    def _frame_unchecked(self, u) -> np.ndarray:
        """:meth:`frame` without the domain check, for points on its edge (where an integration
        event stops; the chart's formula is regular a little beyond its domain)."""
        u, shape = _flatten_points(u)
        return _kernels.forms_batch(*self._kernel_args, u)[1].reshape(shape + (3, 3))

    def gaussian_curvature(self, u) -> np.ndarray:
        return self.forms(u).gaussian_curvature

    # -- the chart's domain --------------------------------------------------
    def check_in_domain(self, u, field: str = "u") -> None:
        """Raise :class:`ChartDomainError` unless every point of u is in the domain."""
        u = np.asarray(u, dtype=float)
        if u.shape[-1:] != (2,):
            raise InvalidInputError(field, u.tolist(), "expected chart coordinates of shape (..., 2)")
        if not np.all(self.domain.contains(u)):
            raise ChartDomainError(field, np.round(u, 12).tolist(),
                                   f"outside the chart domain {self.domain.lower} < u < {self.domain.upper}")

    # -- the inverse of the Gauss map ------------------------------------------
    def support_chart(self, normal, u_guess=None) -> np.ndarray:
        """Chart point whose outward normal is ``normal`` (..., 3) (body frame).

        On a strictly convex surface this is the support point in that direction:
        the point that touches a plane with that outward normal, i.e. the contact of
        a body resting with ``normal`` pointing down. Newton's method on
        ``x_o·n = y_o·n = 0``, with ``d z_o = [x_o y_o] K_o M_o du``.
        """
        n = _unit_normals(normal)
        flat = n.reshape(-1, 3)
        if u_guess is None:
            grid, points = self._guess_points()
            u = grid[np.argmax(flat @ points.T, axis=1)]
        else:
            u = np.array(np.broadcast_to(u_guess, flat.shape[:-1] + (2,)), dtype=float)
        du = np.full_like(u, np.inf)
        for _ in range(50):
            f = self.forms(u)
            r = np.einsum("nji,nj->ni", f.frame[:, :, :2], flat)
            # Converged: at round-off, or (finite-difference charts, whose frames are noisy at
            # ~1e-13) where Newton's steps have stalled at a tiny residual.
            if np.all(np.abs(r) < 1e-15) or (np.all(np.abs(r) < 1e-10) and np.all(np.abs(du) < 1e-12)):
                break
            du = np.linalg.solve(f.metric, np.linalg.solve(f.curvature, r[..., None]))[..., 0]
            u = self.domain.wrap(u + du)
        else:
            raise NumericalFailure(f"support point of normal(s) {np.round(flat[:3], 6).tolist()}: Newton's "
                                   f"method did not converge (residual {np.abs(r).max():.2e})")
        return self.domain.wrap(u).reshape(n.shape[:-1] + (2,))

    def _guess_points(self) -> tuple[np.ndarray, np.ndarray]:
        """The start grid of :meth:`support_chart` and its points, computed once per surface (on
        a user's chart, 2304 chart points: 1 ms, more than the Newton iterations)."""
        guess = self.__dict__.get("_guess")
        if guess is None:
            grid = self._guess_grid()
            guess = self.__dict__["_guess"] = (grid, self.point(grid))
        return guess

    def _guess_grid(self, n: int = 48) -> np.ndarray:
        lo, hi = np.array(self.domain.lower), np.array(self.domain.upper)
        margin = np.where(self.domain.periodic, 0.0, 0.5 / n) * (hi - lo)
        a = np.linspace(lo[0] + margin[0], hi[0] - margin[0], n)
        b = np.linspace(lo[1] + margin[1], hi[1] - margin[1], n)
        return np.stack(np.meshgrid(a, b, indexing="ij"), axis=-1).reshape(-1, 2)


def bind_atlas(charts) -> None:
    """Make ``charts`` (Surfaces of one surface) each other's atlas: every one's :attr:`~Surface.atlas`
    is the tuple of them all, so that a development from any of them may go over to the others."""
    charts = tuple(charts)
    arrays = _atlas_arrays(charts)
    for k, chart in enumerate(charts):
        chart.__dict__.update(_atlas=charts, _chart_index=k, _atlas_arrays=arrays)


def _atlas_arrays(charts) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    kinds = np.array([c._kernel_args[0] for c in charts], dtype=np.int64)
    addresses = np.array([c._kernel_args[1] for c in charts], dtype=np.int64)
    table = np.zeros((len(charts), _kernels.ATLAS_COLUMNS))
    for row, chart in zip(table, charts):
        params = chart._kernel_args[2]
        row[_kernels.PARAMS:_kernels.PARAMS + len(params)] = params
        row[_kernels.LOWER:_kernels.LOWER + 2] = chart.domain.lower
        row[_kernels.UPPER:_kernels.UPPER + 2] = chart.domain.upper
        row[_kernels.PERIODIC:_kernels.PERIODIC + 2] = chart.domain.periodic
    return kinds, addresses, table


def _unit_normals(normal) -> np.ndarray:
    n = np.asarray(normal, dtype=float)
    norm = np.linalg.norm(n, axis=-1, keepdims=True) if n.shape[-1:] == (3,) else None
    if norm is None or not np.all(np.isfinite(n)) or np.any(norm < 1e-12):
        raise InvalidInputError("normal", np.asarray(normal).tolist(), "expected finite non-zero 3-D directions")
    return n / norm


def _flatten_points(u):
    u = np.asarray(u, dtype=float)
    if u.shape[-1:] != (2,):
        raise InvalidInputError("u", u.shape, "expected chart coordinates of shape (..., 2)")
    shape = u.shape[:-1]
    return np.ascontiguousarray(u.reshape(-1, 2)), shape


# ---------------------------------------------------------------------------
# Ellipsoid and sphere
# ---------------------------------------------------------------------------

class Ellipsoid(Surface):
    """Ellipsoid ``x²/a² + y²/b² + z²/c² = 1`` (a general triaxial one).

    Chart: latitude/longitude with the poles at the ends of the *longest* axis
    (axis i, the first of the largest): with (j, k) the next axes in cyclic order,
    ``f(u1, u2)`` has components ``a_i cos u1``, ``a_j sin u1 cos u2``,
    ``a_k sin u1 sin u2`` on axes (i, j, k). It is regular, with the outward normal
    ``z_o = x_o × y_o``, everywhere but those two ends, so in particular around
    both ends of the shortest axis, where an object usually rests. For the paper's
    spheroid (0.15, 0.15, 0.10) the poles are on x and the resting points (0, 0, ∓c)
    are ``u = (π/2, ∓π/2)``.

    Domain: ``pole_margin < u1 < π - pole_margin``; ``u2`` is an angle, periodic
    in [-π, π).

    Its :attr:`atlas` has the two charts of the same kind with the poles on the other axes
    (:meth:`with_poles_on`): together regular everywhere, and a motion goes through the poles of
    one in the others.
    """

    def __init__(self, semi_axes, pole_margin: float = 0.02):
        axes = np.asarray(semi_axes, dtype=float)
        if axes.shape != (3,) or not np.all(np.isfinite(axes)) or np.any(axes <= 0):
            raise InvalidInputError("semi_axes", np.asarray(semi_axes).tolist(),
                                    "expected three finite positive lengths")
        if not 0 < pole_margin < 0.5:
            raise InvalidInputError("pole_margin", pole_margin, "expected 0 < pole_margin < 0.5 rad")
        self.semi_axes = tuple(float(a) for a in axes)
        self._set_polar_axis(int(np.argmax(axes)))
        self.size = float(axes.max())
        self.max_curvature = float(axes.max() / axes.min() ** 2)  # at the ends of the longest axis
        self.domain = ChartDomain((pole_margin, -math.pi), (math.pi - pole_margin, math.pi), (False, True))
        charts = [self]
        for axis in ((self.polar_axis + 1) % 3, (self.polar_axis + 2) % 3):
            chart = copy.copy(self)
            chart._set_polar_axis(axis)
            charts.append(chart)
        bind_atlas(charts)

    def _set_polar_axis(self, i: int) -> None:
        self.polar_axis = i
        j, k = (i + 1) % 3, (i + 2) % 3
        a = self.semi_axes
        self._kernel_args = (_kernels.ELLIPSOID, 0, np.array([a[i], a[j], a[k], float(i)]))

    def with_poles_on(self, axis: int) -> "Ellipsoid":
        """The chart of this ellipsoid's atlas whose poles are the ends of body axis ``axis``
        (0, 1 or 2): the latitude/longitude chart about that axis, regular at this one's poles
        (:func:`ompl_rolling.geometry.atlas.transition` carries a state across)."""
        if axis not in (0, 1, 2):
            raise InvalidInputError("axis", axis, "expected a body axis: 0, 1 or 2")
        return next(chart for chart in self.atlas if chart.polar_axis == axis)

    def __repr__(self) -> str:
        poles = "" if self.chart_index == 0 else f", poles on axis {self.polar_axis}"
        return f"Ellipsoid(semi_axes={self.semi_axes}{poles})"

    def support_chart(self, normal, u_guess=None) -> np.ndarray:
        # Closed form: the support point is D n / sqrt(nᵀ D n), D = diag(a², b², c²).
        n = _unit_normals(normal)
        q = n * np.square(self.semi_axes)
        q = q / np.sqrt(np.sum(q * n, axis=-1, keepdims=True))
        u = self._chart_of_points(q)
        if not np.all(self.domain.contains(u)):
            raise ChartDomainError("normal", np.round(n, 9).tolist(),
                                   f"its support point is at a pole of the chart (an end of body axis {self.polar_axis}), "
                                   f"outside the domain {self.domain.lower} < u < {self.domain.upper}")
        return u

    def chart_coordinates(self, q) -> np.ndarray:
        """Inverse chart: u (..., 2) of surface points q (..., 3), body frame."""
        q = np.asarray(q, dtype=float)
        u = self._chart_of_points(q)
        if not np.all(self.domain.contains(u)):
            raise ChartDomainError("surface point", np.round(q, 9).tolist(),
                                   f"at a pole of the chart (an end of body axis {self.polar_axis})")
        return u

    def _chart_of_points(self, q) -> np.ndarray:
        i = self.polar_axis
        j, k = (i + 1) % 3, (i + 2) % 3
        e = q / np.asarray(self.semi_axes)
        u = np.stack([np.arctan2(np.hypot(e[..., j], e[..., k]), e[..., i]),
                      np.arctan2(e[..., k], e[..., j])], axis=-1)
        return self.domain.wrap(u)


class Sphere(Ellipsoid):
    """Sphere of the given radius (the ellipsoid chart with equal axes, poles on x)."""

    def __init__(self, radius: float, pole_margin: float = 0.02):
        if not (isinstance(radius, numbers.Real) and math.isfinite(radius) and radius > 0):
            raise InvalidInputError("radius", radius, "expected a finite positive length")
        self.radius = float(radius)  # before the atlas's charts are copied from this one
        super().__init__((radius, radius, radius), pole_margin)

    def __repr__(self) -> str:
        poles = "" if self.chart_index == 0 else f", poles on axis {self.polar_axis}"
        return f"Sphere(radius={self.radius}{poles})"


# ---------------------------------------------------------------------------
# A surface given by its chart alone
# ---------------------------------------------------------------------------

class ParametricSurface(Surface):
    """A user-defined surface given by its chart alone.

    Parameters
    ----------
    chart : callable ``chart(u1, u2) -> (x, y, z)``
        Body-frame point of the surface, written with plain arithmetic and
        ``math``/``numpy`` functions so that numba can compile it. Orient it so that
        ``f_u1 × f_u2`` points outward (swap the coordinates if not).
    domain : ChartDomain
        Where the chart is regular; periodic coordinates must have the chart's period.
    name : str
        For messages.
    fd_steps : (float, float), optional
        Finite-difference steps per coordinate; default 1e-3 × the domain width, which
        gave the smallest errors (about 1e-10 relative in K_o and T_o) on an ellipsoid.
    """

    def __init__(self, chart, domain: ChartDomain, name: str = "parametric", fd_steps=None):
        if not isinstance(domain, ChartDomain):
            raise InvalidInputError("domain", domain, "expected a ChartDomain")
        width = np.subtract(domain.upper, domain.lower)
        if not np.all(np.isfinite(width)) or np.any(width <= 0):
            raise InvalidInputError("domain", (domain.lower, domain.upper), "expected lower < upper")
        compiled = chart if isinstance(chart, numba.core.registry.CPUDispatcher) else njit(chart)
        if fd_steps is None:
            fd_steps = 1e-3 * width
        h1, h2 = (float(h) for h in fd_steps)
        self.name = name
        self.domain = domain
        try:
            self._point_function = _kernels.chart_point_function(compiled)  # kept: the kernels call its address
            self._kernel_args = (_kernels.CHART, self._point_function.address, np.array([h1, h2]))
            grid = self._guess_grid(24)
            points = self.point(grid)
        except numba.core.errors.TypingError as exc:
            first = str(exc).strip().splitlines()[0]
            raise InvalidInputError("chart", getattr(chart, "__name__", chart),
                                    f"numba cannot compile it ({first})") from None
        if not np.all(np.isfinite(points)):
            raise InvalidInputError("chart", name, "returns non-finite points inside its domain")
        self.size = float(np.max(np.linalg.norm(points, axis=-1)))
        try:
            forms = self.forms(grid)
        except NumericalFailure as exc:
            raise InvalidInputError("chart", name, f"not regular inside its domain ({exc})") from None
        # Sampled, with a margin for peaks between grid points (the log map relies on it
        # being an upper bound).
        self.max_curvature = 1.5 * float(np.max(np.linalg.eigvalsh(0.5 * (forms.curvature + forms.curvature.swapaxes(-1, -2)))))
        normals = forms.frame[..., 2]
        if np.mean(np.sum(normals * points, axis=-1) > 0) < 0.5:
            raise InvalidInputError("chart", name, "f_u1 × f_u2 points inward; swap u1 and u2")

    def __repr__(self) -> str:
        return f"ParametricSurface({self.name!r})"
