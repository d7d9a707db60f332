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

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

__all__ = ["ConvexBody", "EllipsoidBody", "SphereBody"]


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
        """Support point(s) (..., 3) and support value(s) (...,) in direction(s) ``n`` (..., 3)."""
        ...

    def support_hessian(self, n: np.ndarray) -> np.ndarray:
        """Hessian (..., 3, 3) of the support function at the unit direction(s) ``n / |n|``."""
        ...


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
    def bounding_radius(self) -> float:
        """Largest semi-axis (m): every body point is within it of the centre."""
        return max(self.semi_axes)

    @property
    def size(self) -> float:
        """Largest semi-axis (m), the length tolerances are scaled by."""
        return max(self.semi_axes)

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
        u = _unit_directions(n)
        d = self._d
        dn = d * u
        h = np.sqrt(np.einsum("...i,...i->...", u, dn))[..., None, None]
        return (
            np.eye(3) * d / h
            - dn[..., :, None] * dn[..., None, :] / h**3
        )


def SphereBody(radius: float) -> EllipsoidBody:  # noqa: N802 - reads as a type
    """A sphere of the given radius (m) as an :class:`EllipsoidBody`."""
    return EllipsoidBody.sphere(radius)


def body_of(surface) -> EllipsoidBody:
    """The verifier's body for a package surface, built from its shape parameters only.

    Only ellipsoids and spheres (anything with ``semi_axes``) have an exact support
    function so far; a body for a general parametric surface is not implemented.
    """
    axes = getattr(surface, "semi_axes", None)
    if axes is None:
        raise NotImplementedError(f"no first-principles body for {surface!r} yet: only ellipsoids and spheres")
    return EllipsoidBody(tuple(axes))
