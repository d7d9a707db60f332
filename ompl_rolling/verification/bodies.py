"""Convex bodies described by their support function only.

The verifier and the reference simulator in this package deliberately know
nothing about surface charts, Gauss frames or the contact equations: a body is
its support function ``h(n) = max_{q in body} q . n`` (body frame) and the
derivatives of ``h``. For a strictly convex body with a smooth boundary,

- the gradient ``grad h(n)`` is the body point with outward normal ``n`` (the
  *support point*), and
- the Hessian ``hess h(n)`` at a unit ``n`` is zero along ``n`` and, restricted
  to the plane orthogonal to ``n``, is the matrix of principal radii of
  curvature at that point (the inverse of the shape operator).

All arrays are batched on leading axes. Units are metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol, Sequence, runtime_checkable

import numpy as np

from ..errors import ChartDomainError, NumericalFailure

__all__ = ["AtlasBody", "ChartBody", "ConvexBody", "EllipsoidBody", "SphereBody", "body_of"]


@runtime_checkable
class ConvexBody(Protocol):
    """What the verifier and the rigid-body roller need to know about a body.

    The body frame origin must be inside the body; ``bounding_radius`` bounds
    the distance of every body point from that origin.
    """

    @property
    def bounding_radius(self) -> float:
        """Maximum distance of a body point from the body-frame origin (m)."""
        ...

    @property
    def size(self) -> float:
        """Characteristic length used to scale tolerances (m)."""
        ...

    def support(self, n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Support point and value in body direction(s) ``n``.

        Parameters
        ----------
        n : array_like, shape (..., 3)
            Body-frame directions, not necessarily unit, non-zero.

        Returns
        -------
        point : ndarray, shape (..., 3)
            Body point maximising ``q . n̂`` (m).
        value : ndarray, shape (...,)
            ``h(n̂) = max q . n̂`` (m).
        """
        ...

    def support_hessian(self, n: np.ndarray) -> np.ndarray:
        """Hessian (..., 3, 3) of the support function at the unit direction(s) ``n / |n|``."""
        ...

    # Optional: ``support_and_hessian(n) -> (point, hessian)``, the support point and the Hessian
    # at once, for bodies where both come from one solve (the reference roller asks for both at
    # every step, one direction at a time).


def _unit_directions(n: np.ndarray) -> np.ndarray:
    n = np.asarray(n, dtype=float)
    if n.shape[-1:] != (3,):
        raise ValueError(f"n: expected shape (..., 3), got {n.shape}")
    norm = np.linalg.norm(n, axis=-1, keepdims=True)
    if not np.all(np.isfinite(norm)) or np.any(norm == 0.0):
        raise ValueError("n: directions must be finite and non-zero")
    return n / norm


@dataclass(frozen=True)
class EllipsoidBody:
    """Solid ellipsoid centred at the body origin with axes along the body axes.

    Parameters
    ----------
    semi_axes : tuple of 3 float
        Semi-axes ``(a, b, c)`` along body x, y, z (m), all positive. Equal
        semi-axes give a sphere.

    Notes
    -----
    With ``D = diag(a², b², c²)`` the support function is
    ``h(n) = sqrt(nᵀ D n)``, the support point ``D n / h(n)`` and the Hessian
    ``D / h − (D n)(D n)ᵀ / h³`` (for unit ``n``).
    """

    semi_axes: tuple[float, float, float]

    def __post_init__(self) -> None:
        axes = tuple(float(x) for x in self.semi_axes)
        if len(axes) != 3 or not all(np.isfinite(x) and x > 0.0 for x in axes):
            raise ValueError(
                f"semi_axes: expected three positive finite lengths, got {self.semi_axes!r}"
            )
        object.__setattr__(self, "semi_axes", axes)

    @classmethod
    def sphere(cls, radius: float) -> EllipsoidBody:
        """A sphere of the given radius (m)."""
        return cls((radius, radius, radius))

    @property
    def _d(self) -> np.ndarray:
        return np.square(np.asarray(self.semi_axes))

    @property
    def _d_floats(self) -> tuple[float, float, float]:
        a, b, c = self.semi_axes
        return a * a, b * b, c * c

    @property
    def bounding_radius(self) -> float:
        """Largest semi-axis (m): every body point is within it of the centre."""
        return max(self.semi_axes)

    @property
    def size(self) -> float:
        """Largest semi-axis (m), the length tolerances are scaled by."""
        return max(self.semi_axes)

    def support(self, n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """As :meth:`ConvexBody.support`."""
        u = _unit_directions(n)
        dn = self._d * u
        h = np.sqrt(np.einsum("...i,...i->...", u, dn))
        return dn / h[..., None], h

    def support_hessian(self, n: np.ndarray) -> np.ndarray:
        """Hessian of the support function at unit direction(s) ``n̂ = n / |n|``.

        Parameters
        ----------
        n : array_like, shape (..., 3)
            Body-frame directions, not necessarily unit (they are normalised:
            the result is the Hessian at ``n̂``, in metres).

        Returns
        -------
        ndarray, shape (..., 3, 3)
            Symmetric, ``H n̂ = 0``; on the plane orthogonal to ``n̂`` it is
            the matrix of principal radii of curvature at the support point (m).
        """
        return self.support_and_hessian(n)[1]

    def support_and_hessian(self, n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The support point and :meth:`support_hessian` in direction(s) ``n``: with
        ``q = D n̂ / h``, the Hessian is ``(D − q qᵀ) / h``."""
        n = np.asarray(n, dtype=float)
        if n.shape == (3,):  # one direction (the reference roller's every step): in floats, 5× faster
            x, y, z = float(n[0]), float(n[1]), float(n[2])
            norm = math.sqrt(x * x + y * y + z * z)
            if not (math.isfinite(norm) and norm > 0.0):
                _unit_directions(n)  # raises its error
            a, b, c = self._d_floats
            x, y, z = x / norm, y / norm, z / norm
            h = math.sqrt(a * x * x + b * y * y + c * z * z)
            q = np.array([a * x / h, b * y / h, c * z / h])
            return q, (np.diag(self._d) - np.outer(q, q)) / h
        q, h = self.support(n)
        return q, (np.eye(3) * self._d - q[..., :, None] * q[..., None, :]) / h[..., None, None]


def SphereBody(radius: float) -> EllipsoidBody:  # noqa: N802 - reads as a type
    """A sphere of the given radius (m) as an :class:`EllipsoidBody`."""
    return EllipsoidBody.sphere(radius)


def body_of(surface) -> ConvexBody:
    """The verifier's body for a package surface, built from its shape parameters or its chart only.

    Ellipsoids and spheres (anything with ``semi_axes``) get their exact support function
    (:class:`EllipsoidBody`); other surfaces with a point map ``point(u)`` and a chart
    ``domain`` (a :class:`~ompl_rolling.geometry.surface.ParametricSurface`) get a
    :class:`ChartBody`, which uses the chart's points and nothing else of the surface, or, for
    an atlas of several such charts, an :class:`AtlasBody` of one per chart.
    """
    axes = getattr(surface, "semi_axes", None)
    if axes is not None:
        return EllipsoidBody(tuple(axes))
    charts = getattr(surface, "atlas", None) or (surface,)
    if all(callable(getattr(c, "point", None)) and getattr(c, "domain", None) is not None for c in charts):
        if len(charts) > 1:
            return AtlasBody([ChartBody(c.point, c.domain, name=repr(c)) for c in charts], name=repr(surface))
        return ChartBody(surface.point, surface.domain, name=repr(surface))
    raise NotImplementedError(f"no first-principles body for {surface!r}: it has neither semi_axes "
                              "nor a point map point(u) with a chart domain")


# --------------------------------------------------------------------------- a body given by its chart

# Stencil offsets (in steps h per coordinate) of the chart's finite differences. The first 13
# give fourth-order first derivatives and pure second derivatives and a second-order mixed
# one (enough for Newton's method: the Hessian only sets the convergence rate, the gradient
# sets the root); the last 4 make the mixed derivative fourth order (Richardson), for the
# support function's Hessian.
_STENCIL = np.array([(0, 0), (1, 0), (-1, 0), (0, 1), (0, -1), (2, 0), (-2, 0), (0, 2), (0, -2),
                     (1, 1), (1, -1), (-1, 1), (-1, -1), (2, 2), (2, -2), (-2, 2), (-2, -2)], dtype=float)
_NEWTON_POINTS = 13


def _chart_derivatives(v: np.ndarray, h: np.ndarray, fourth_order_mixed: bool) -> tuple[np.ndarray, np.ndarray]:
    """First and second derivatives from values at the stencil points.

    Parameters
    ----------
    v : ndarray, shape (m, S, ...)
        Values at the first S stencil points (S = 13, or 17 with ``fourth_order_mixed``).
    h : ndarray, shape (2,)
        Steps per coordinate.

    Returns
    -------
    grad : ndarray, shape (m, 2, ...)
    hess : ndarray, shape (m, 2, 2, ...)
    """
    h1, h2 = float(h[0]), float(h[1])
    g1 = (8.0 * (v[:, 1] - v[:, 2]) - (v[:, 5] - v[:, 6])) / (12.0 * h1)
    g2 = (8.0 * (v[:, 3] - v[:, 4]) - (v[:, 7] - v[:, 8])) / (12.0 * h2)
    a11 = (16.0 * (v[:, 1] + v[:, 2]) - (v[:, 5] + v[:, 6]) - 30.0 * v[:, 0]) / (12.0 * h1 * h1)
    a22 = (16.0 * (v[:, 3] + v[:, 4]) - (v[:, 7] + v[:, 8]) - 30.0 * v[:, 0]) / (12.0 * h2 * h2)
    a12 = (v[:, 9] - v[:, 10] - v[:, 11] + v[:, 12]) / (4.0 * h1 * h2)
    if fourth_order_mixed:
        wide = (v[:, 13] - v[:, 14] - v[:, 15] + v[:, 16]) / (16.0 * h1 * h2)
        a12 = (4.0 * a12 - wide) / 3.0
    grad = np.stack([g1, g2], axis=1)
    hess = np.stack([np.stack([a11, a12], axis=1), np.stack([a12, a22], axis=1)], axis=1)
    return grad, hess


class ChartBody:
    """A smooth strictly convex body given by a chart of its boundary, ``q = f(u)``.

    Only the point map is used: the support point in a direction ``n̂`` is found by
    maximising ``f(u) · n̂`` over the chart (a dense sample for the start, then Newton's
    method on the gradient ``f_u · n̂`` with the chart's derivatives by this class's own
    finite differences). Nothing of the package's frames, forms or contact equations is
    involved, so that the verifier stays independent of them.

    Parameters
    ----------
    point_fn : callable
        ``point_fn(u)``: body points (k, 3) of chart points ``u`` (k, 2), vectorised; for a
        package surface its ``point`` method.
    domain : ChartDomain-like
        ``lower``, ``upper`` (2 floats each) and ``periodic`` (2 bools): the box where the
        chart is regular. Periodic coordinates must have the chart's period. Points of the
        body outside the box (the chart's poles) are not represented: a direction whose
        support point lies outside it raises :class:`~ompl_rolling.errors.ChartDomainError`.
    size : float, optional
        Length that scales the verifier's tolerances (m); default the largest distance of a
        sampled body point from the origin.
    name : str
        For messages.
    check_convex : bool
        Check on the dense sample that the chart describes a convex surface around the
        origin (every normal curvature towards the inside), raising ``ValueError`` if not:
        on a non-convex surface a local maximum need not be the support point.

    Notes
    -----
    Accuracy: the gradient is differentiated to fourth order with steps ``3e-4`` of the
    coordinate ranges, so the support point is found to about ``1e-13`` of the size on an
    ellipsoid (round-off and truncation in ``f_u`` divided by the curvature); the support
    value, stationary at the solution, is correct to round-off. The Hessian of the support
    function is ``−J A⁻¹ Jᵀ`` at the solution, ``J = [f_u1 f_u2]`` and
    ``A = [f_ij · n̂]`` (implicit differentiation of ``Jᵀ n = 0``), with fourth-order
    differences: about ``1e-9`` relative (used by the reference roller,
    :func:`~ompl_rolling.verification.rigid_body.rolling_angular_velocity`; the verifier
    itself needs only ``support``).

    Speed: a 24 × 24 start grid, then three or four Newton iterations, each 13 chart
    points per direction, vectorised over the directions in numpy: about 2 s for 10⁵
    directions on a ParametricSurface (its ``point`` is a compiled kernel).

    Limitations: the chart's poles (outside its domain) are not represented, so a
    direction whose support point is there is an error, not an approximation (an atlas of
    several charts, :class:`AtlasBody`, has them in another chart). The
    convexity check and ``bounding_radius`` see the dense sample only (257 × 256 points
    of the closed domain).
    """

    #: Newton stops once a step moves the point less than this times the size.
    STEP_TOLERANCE = 1e-7
    MAX_ITERATIONS = 50

    def __init__(self, point_fn, domain, size: float | None = None, *, name: str = "chart",
                 check_convex: bool = True, start_samples: tuple[int, int] = (24, 24),
                 dense_samples: tuple[int, int] = (257, 256)):
        if not callable(point_fn):
            raise TypeError(f"point_fn: expected a callable point map, got {type(point_fn).__name__}")
        self._point_fn = point_fn
        self.name = str(name)
        lower = np.array(domain.lower, dtype=float)
        upper = np.array(domain.upper, dtype=float)
        periodic = np.array(domain.periodic, dtype=bool)
        if lower.shape != (2,) or upper.shape != (2,) or periodic.shape != (2,) \
                or not np.all(np.isfinite(lower) & np.isfinite(upper)) or np.any(upper <= lower):
            raise ValueError(f"domain: expected a finite box lower < upper in 2 coordinates, got {domain!r}")
        self._lower, self._upper, self._periodic = lower, upper, periodic
        self._width = upper - lower
        self._h = 3e-4 * self._width

        # Dense sample: the closed box (periodic coordinates without their end).
        axes = [np.linspace(lower[c], upper[c], dense_samples[c], endpoint=not periodic[c]) for c in range(2)]
        grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
        points = self._points(grid.reshape(-1, 2)).reshape(grid.shape[:2] + (3,))
        if not np.all(np.isfinite(points)):
            raise ValueError(f"{self.name}: the chart has non-finite points in its domain")
        radius = np.linalg.norm(points, axis=-1)
        sampled = float(radius.max())
        if not sampled > 0.0:
            raise ValueError(f"{self.name}: the chart's points are all at the origin")
        self.size = sampled if size is None else float(size)
        if not (np.isfinite(self.size) and self.size > 0.0):
            raise ValueError(f"size: expected a positive length, got {size!r}")
        curvature, spread = self._sampled_curvature(points, check_convex)
        # Every surface point is within d/2 of a sample (d ≤ |Δ1| + |Δ2|, the cell's diameter),
        # and the farthest point, whose normal is radial, rises above that sample by at most
        # about κ (d/2)² / 2 (κ the largest normal curvature there): doubled for safety, κ d² / 4.
        self._bounding_radius = sampled + float(np.max(curvature * spread ** 2)) / 4.0 + 1e-9 * self.size

        # Start grid: open in the non-periodic coordinates, so that starts are in the domain.
        n1, n2 = start_samples
        margin = np.where(periodic, 0.0, 0.5) * self._width / np.array([n1, n2])
        start_axes = [np.linspace(lower[c] + margin[c], upper[c] - margin[c], (n1, n2)[c],
                                  endpoint=not periodic[c]) for c in range(2)]
        self._start_u = np.stack(np.meshgrid(*start_axes, indexing="ij"), axis=-1).reshape(-1, 2)
        self._start_q = self._points(self._start_u)
        self._spacing = self._width / np.array([n1, n2], dtype=float)

    def __repr__(self) -> str:
        return f"ChartBody({self.name!r})"

    # -- the ConvexBody protocol ---------------------------------------------------
    @property
    def bounding_radius(self) -> float:
        """Largest distance of a body point from the origin (m): the dense sample's maximum
        plus a curvature bound on the rise between samples (only the chart's domain counts)."""
        return self._bounding_radius

    def support(self, n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """As :meth:`ConvexBody.support`.

        Raises
        ------
        ChartDomainError
            A support point lies outside the chart's domain (near a pole of the chart).
        NumericalFailure
            Newton's method did not converge (it never returns an unconverged point).
        """
        nhat = _unit_directions(n)
        flat = nhat.reshape(-1, 3)
        _, q, value = self._solve(flat)
        return q.reshape(nhat.shape), value.reshape(nhat.shape[:-1])

    def support_chart(self, n: np.ndarray) -> np.ndarray:
        """Chart point(s) (..., 2) of the support point(s) in direction(s) ``n`` (..., 3)."""
        nhat = _unit_directions(n)
        u, _, _ = self._solve(nhat.reshape(-1, 3))
        return u.reshape(nhat.shape[:-1] + (2,))

    def support_hessian(self, n: np.ndarray) -> np.ndarray:
        """Hessian of the support function at unit direction(s) ``n̂ = n / |n|``.

        ``−J A⁻¹ Jᵀ`` at the support point, ``J = [f_u1 f_u2]`` (3 × 2) and
        ``A = [f_ij · n̂]`` (2 × 2): the derivative of the support point ``f(u(n))``,
        with ``u(n)`` defined by ``Jᵀ n = 0``. Symmetric, ``H n̂ = 0`` (to the accuracy of
        the support point) and on the plane orthogonal to ``n̂`` the principal radii of
        curvature (m).

        Returns
        -------
        ndarray, shape (..., 3, 3)
        """
        nhat = _unit_directions(n)
        flat = nhat.reshape(-1, 3)
        u, _, _ = self._solve(flat)
        return self._hessian(u, flat).reshape(nhat.shape[:-1] + (3, 3))

    def support_and_hessian(self, n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The support point and :meth:`support_hessian` in direction(s) ``n``, from one solve."""
        nhat = _unit_directions(n)
        flat = nhat.reshape(-1, 3)
        u, q, _ = self._solve(flat)
        return q.reshape(nhat.shape), self._hessian(u, flat).reshape(nhat.shape[:-1] + (3, 3))

    # -- internals ---------------------------------------------------------------------
    def _hessian(self, u: np.ndarray, n: np.ndarray) -> np.ndarray:
        """The support function's Hessians (m, 3, 3) at unit directions n (m, 3) whose support
        points are at chart points u (m, 2)."""
        P = self._stencil_points(u, len(_STENCIL))
        J, S = _chart_derivatives(P, self._h, True)  # (m, 2, 3), (m, 2, 2, 3)
        A = np.einsum("mabj,mj->mab", S, n)
        det = A[:, 0, 0] * A[:, 1, 1] - A[:, 0, 1] ** 2
        inv = np.stack([np.stack([A[:, 1, 1], -A[:, 0, 1]], -1), np.stack([-A[:, 0, 1], A[:, 0, 0]], -1)], -2)
        inv = inv / det[:, None, None]
        H = -np.einsum("mai,mab,mbj->mij", J, inv, J)
        return 0.5 * (H + np.swapaxes(H, -1, -2))

    def _points(self, u: np.ndarray) -> np.ndarray:
        q = np.asarray(self._point_fn(np.ascontiguousarray(u, dtype=float)), dtype=float)
        if q.shape != u.shape[:-1] + (3,):
            raise ValueError(f"{self.name}: point_fn returned shape {q.shape} for chart points of shape {u.shape}")
        return q

    def _stencil_points(self, u: np.ndarray, count: int) -> np.ndarray:
        """Chart points (m, count, 3) at the first ``count`` stencil points around u (m, 2)."""
        U = u[:, None, :] + _STENCIL[None, :count, :] * self._h
        return self._points(U.reshape(-1, 2)).reshape(len(u), count, 3)

    def _wrap(self, u: np.ndarray) -> np.ndarray:
        for c in range(2):
            if self._periodic[c]:
                u[:, c] = self._lower[c] + np.mod(u[:, c] - self._lower[c], self._width[c])
        return u

    def _start(self, n: np.ndarray) -> np.ndarray:
        """Best start-grid point for each direction (m, 2)."""
        best = np.empty(len(n), dtype=np.int64)
        chunk = max(1, 4_000_000 // len(self._start_q))
        for i in range(0, len(n), chunk):
            best[i:i + chunk] = np.argmax(n[i:i + chunk] @ self._start_q.T, axis=1)
        return self._start_u[best].copy()

    def start_depth(self, n: np.ndarray) -> np.ndarray:
        """How deep (m,) in the domain the best start point of each unit direction (m, 3) is: its
        distance from the nearest bounded edge as a fraction of that coordinate's range (inf
        where both are periodic). Where it is deep, the support point is well inside."""
        u = self._start(n)
        depth = np.full(len(u), np.inf)
        for c in np.flatnonzero(~self._periodic):
            depth = np.minimum(depth, np.minimum(u[:, c] - self._lower[c], self._upper[c] - u[:, c]) / self._width[c])
        return depth

    def _solve(self, n: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Chart points (m, 2), support points (m, 3) and values (m,) for unit directions (m, 3)."""
        m = len(n)
        u = self._start(n)
        q = np.empty((m, 3))
        trust = np.broadcast_to(self._spacing, (m, 2)).copy()
        phi_prev = np.full(m, -np.inf)
        u_prev = u.copy()
        step_prev = np.zeros((m, 2))
        converged = np.zeros(m, dtype=bool)
        active = np.arange(m)
        tol = self.STEP_TOLERANCE * self.size
        noise = 1e-14 * self.size
        lo, hi, free = self._lower, self._upper, ~self._periodic
        for _ in range(self.MAX_ITERATIONS):
            if not active.size:
                break
            P = self._stencil_points(u[active], _NEWTON_POINTS)
            if not np.all(np.isfinite(P)):
                bad = active[~np.all(np.isfinite(P), axis=(1, 2))]
                raise NumericalFailure(f"{self.name}: non-finite chart points near u = "
                                       f"{np.round(u[bad[:3]], 6).tolist()} (support of n = "
                                       f"{np.round(n[bad[:3]], 6).tolist()})")
            nn = n[active]
            phi = np.einsum("mk,mk->m", P[:, 0], nn)
            # Safeguard: a step that lowered f·n̂ (beyond round-off) is halved and retried.
            worse = phi < phi_prev[active] - noise
            if np.any(worse):
                w = active[worse]
                step_prev[w] *= 0.5
                trust[w] *= 0.5
                u[w] = self._wrap(u_prev[w] + step_prev[w])
            ok = ~worse
            idx = active[ok]
            J, S = _chart_derivatives(P[ok], self._h, False)  # (k, 2, 3), (k, 2, 2, 3)
            g = np.einsum("kcj,kj->kc", J, nn[ok])
            A = np.einsum("kabj,kj->kab", S, nn[ok])
            a11, a12, a22 = A[:, 0, 0], A[:, 0, 1], A[:, 1, 1]
            det = a11 * a22 - a12 * a12
            concave = (a11 < 0.0) & (det > 0.0)
            safe_det = np.where(concave, det, 1.0)
            newton = -np.stack([a22 * g[:, 0] - a12 * g[:, 1], a11 * g[:, 1] - a12 * g[:, 0]], -1) / safe_det[:, None]
            # Where f·n̂ is not concave in u (far from the solution), a gradient step to the trust bound.
            scale = np.max(np.abs(g) / trust[idx], axis=1)
            ascent = g / np.where(scale > 0.0, scale, 1.0)[:, None]
            step = np.where(concave[:, None], newton, ascent)
            shrink = np.min(np.where(np.abs(step) > trust[idx], trust[idx] / np.maximum(np.abs(step), 1e-300), 1.0), axis=1)
            step = step * shrink[:, None]
            new = u[idx] + step
            new[:, free] = np.clip(new[:, free], lo[free], hi[free])
            step = new - u[idx]
            first = np.einsum("kcj,kc->kj", J, step)
            move = np.linalg.norm(first, axis=1)
            u_prev[idx] = u[idx]
            phi_prev[idx] = phi[ok]
            step_prev[idx] = step
            # The last step is small: the point after it by Taylor's formula to second order.
            q[idx] = P[ok, 0] + first + 0.5 * np.einsum("kabj,ka,kb->kj", S, step, step)
            u[idx] = self._wrap(new)
            done = move <= tol
            converged[idx[done]] = True
            active = np.concatenate([active[worse], idx[~done]])
            active.sort()
        value = np.einsum("mk,mk->m", q, n)
        at_edge = np.zeros(m, dtype=bool)
        for c in np.flatnonzero(free):
            at_edge |= (u[:, c] <= lo[c]) | (u[:, c] >= hi[c])
        if np.any(at_edge):
            bad = np.flatnonzero(at_edge)
            raise ChartDomainError(
                "n", np.round(n[bad[:3]], 9).tolist(),
                f"{len(bad)} of {m} directions have their support point outside the chart domain "
                f"{tuple(lo)} < u < {tuple(hi)} of {self.name} (at or beyond its edge, near a pole of the "
                f"chart, e.g. u = {np.round(u[bad[0]], 6).tolist()}): this body cannot represent it")
        if not np.all(converged):
            bad = np.flatnonzero(~converged)
            raise NumericalFailure(f"{self.name}: support point of {len(bad)} of {m} directions, e.g. n = "
                                   f"{np.round(n[bad[:3]], 6).tolist()}: Newton's method did not converge in "
                                   f"{self.MAX_ITERATIONS} iterations")
        return u, q, value

    def _sampled_curvature(self, points: np.ndarray, check_convex: bool) -> tuple[np.ndarray, np.ndarray]:
        """Largest |normal curvature| (1/m) and cell diameter (m) at each dense sample, by differences
        of the sample; with ``check_convex``, raise ValueError where the surface is not convex."""
        P = points
        for c in range(2):
            if self._periodic[c]:
                P = np.concatenate([np.take(P, [-1], axis=c), P, np.take(P, [0], axis=c)], axis=c)
        core = P[1:-1, 1:-1]
        d1 = 0.5 * (P[2:, 1:-1] - P[:-2, 1:-1])
        d2 = 0.5 * (P[1:-1, 2:] - P[1:-1, :-2])
        s11 = P[2:, 1:-1] - 2.0 * core + P[:-2, 1:-1]
        s22 = P[1:-1, 2:] - 2.0 * core + P[1:-1, :-2]
        s12 = 0.25 * (P[2:, 2:] - P[2:, :-2] - P[:-2, 2:] + P[:-2, :-2])
        normal = np.cross(d1, d2)
        length = np.linalg.norm(normal, axis=-1)
        regular = length > 1e-9 * np.linalg.norm(d1, axis=-1) * np.linalg.norm(d2, axis=-1) + 1e-300
        # Outward: the origin is inside a convex body, so the outward normal has n·q > 0.
        normal = normal * (np.sign(np.einsum("...k,...k", normal, core)) / np.where(regular, length, 1.0))[..., None]
        g11, g12, g22 = (np.einsum("...k,...k", a, b) for a, b in ((d1, d1), (d1, d2), (d2, d2)))
        b11, b12, b22 = (np.einsum("...k,...k", s, normal) for s in (s11, s12, s22))
        # Normal curvatures: eigenvalues of the second form in the metric, det(B − λG) = 0.
        a = g11 * g22 - g12 ** 2
        b = g11 * b22 + g22 * b11 - 2.0 * g12 * b12
        c = b11 * b22 - b12 ** 2
        a = np.where(regular & (a > 0.0), a, 1.0)
        disc = np.sqrt(np.maximum(b * b - 4.0 * a * c, 0.0))
        lam_hi = np.where(regular, (b + disc) / (2.0 * a), -np.inf)
        lam_lo = np.where(regular, (b - disc) / (2.0 * a), 0.0)
        if check_convex and np.any(lam_hi > 1e-3 / self.size):
            i = np.unravel_index(int(np.argmax(lam_hi)), lam_hi.shape)
            raise ValueError(f"{self.name}: the chart is not convex around the origin: a normal curvature of "
                             f"{float(-lam_hi[i]):.3g} 1/m (outwards) near the sample {i} at q = "
                             f"{np.round(core[i], 6).tolist()}; the support of a non-convex body is not "
                             "its local maximum")
        curvature = np.where(regular, np.maximum(np.abs(lam_lo), np.abs(lam_hi)), 0.0)
        spread = np.linalg.norm(d1, axis=-1) + np.linalg.norm(d2, axis=-1)
        return curvature, spread


# --------------------------------------------------------------------------- a body given by several charts

class AtlasBody:
    """The verifier's body for a surface given by several charts of it (a user's atlas): a
    :class:`ChartBody` per chart, each direction's support point solved in the chart that has
    its best start point deepest. Together the charts leave out no point of the surface (an
    atlas's charts cover it, with overlap), so no direction is refused for a chart's poles.

    ``size`` and ``bounding_radius`` are the largest of the charts'.
    """

    def __init__(self, bodies: Sequence[ChartBody], *, name: str = "atlas"):
        self._bodies = list(bodies)
        if not self._bodies or not all(isinstance(b, ChartBody) for b in self._bodies):
            raise TypeError("bodies: expected one or more ChartBody")
        self.name = str(name)
        self.size = max(b.size for b in self._bodies)
        self._bounding_radius = max(b.bounding_radius for b in self._bodies)

    def __repr__(self) -> str:
        return f"AtlasBody({self.name!r}, {len(self._bodies)} charts)"

    @property
    def bounding_radius(self) -> float:
        return self._bounding_radius

    def _by_chart(self, n: np.ndarray, solve):
        """``solve(body, directions)`` for each chart's share of the unit directions n (m, 3),
        reassembled in order: a list of arrays, one per output. Each direction goes to the chart
        that has its best start point deepest, then, where that chart refuses it (its support
        point lies beyond the domain: start points are never shallower than the start grid's
        margin, so where charts overlap thinly several tie), to the next deepest, and so on."""
        if not len(n):
            return list(solve(self._bodies[0], n))
        depth = np.stack([b.start_depth(n) for b in self._bodies])
        preference = np.argsort(-depth, axis=0, kind="stable")  # (charts, m): best first
        outputs = None
        pending = np.arange(len(n))
        refused = None
        for rank in range(len(self._bodies)):
            left = []
            for k, body in enumerate(self._bodies):
                rows = pending[preference[rank, pending] == k]
                if not rows.size:
                    continue
                try:
                    solved = [(rows, solve(body, n[rows]))]
                except ChartDomainError:  # some of them are beyond this chart: each alone
                    solved = []
                    for r in rows:
                        try:
                            solved.append((rows[rows == r], solve(body, n[r:r + 1])))
                        except ChartDomainError as exc:
                            left.append(r)
                            refused = exc
                for idx, part in solved:
                    if outputs is None:
                        outputs = [np.empty((len(n),) + p.shape[1:]) for p in part]
                    for out, p in zip(outputs, part):
                        out[idx] = p
            pending = np.array(left, dtype=np.int64)
            if not pending.size:
                return outputs
        raise ChartDomainError("n", np.round(n[pending[:3]], 9).tolist(),
                               f"{len(pending)} of {len(n)} directions have their support point outside every "
                               f"chart of {self.name}") from refused

    def support(self, n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        nhat = _unit_directions(n)
        q, value = self._by_chart(nhat.reshape(-1, 3), lambda body, d: body.support(d))
        return q.reshape(nhat.shape), value.reshape(nhat.shape[:-1])

    def support_hessian(self, n: np.ndarray) -> np.ndarray:
        nhat = _unit_directions(n)
        [H] = self._by_chart(nhat.reshape(-1, 3), lambda body, d: (body.support_hessian(d),))
        return H.reshape(nhat.shape[:-1] + (3, 3))

    def support_and_hessian(self, n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        nhat = _unit_directions(n)
        q, H = self._by_chart(nhat.reshape(-1, 3), lambda body, d: body.support_and_hessian(d))
        return q.reshape(nhat.shape), H.reshape(nhat.shape[:-1] + (3, 3))

