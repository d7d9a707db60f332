"""Reference roller: a convex body rolling on z = 0, integrated as a rigid body.

This is an *independent* implementation of pure rolling (no slip, no spin),
written only in terms of the rigid-body pose ``(R, t)`` and the body's support
function. It does not use surface charts or the contact equations, so that it
can test the code that does.

Physics
-------
At every instant the contact is the lowest body point ``q_c = grad h(n_b)``
with ``n_b = Rᵀ(−e3)``. The world angular velocity ``ω`` is horizontal (no
spin) and the material point at the contact is at rest (no slip)::

    Ṙ = [ω]× R,        ṫ = ω × (t − c) = −ω × (R q_c).

Differentiating ``c = R q_c + t`` gives the contact's velocity
``ċ = R H(n_b) Rᵀ (ω × e3)`` (``H`` the support-function Hessian), a
horizontal vector. Prescribing ``ċ = w = (cos α, sin α, 0)`` gives a 2×2
symmetric positive definite system for ``ω × e3 = (ω_y, −ω_x, 0)``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .bodies import ConvexBody

__all__ = ["RigidRollResult", "roll_rigid_body", "nearest_rotation", "rolling_angular_velocity"]


@dataclass(frozen=True)
class RigidRollResult:
    """Sampled poses of a rolling body.

    Attributes
    ----------
    R : ndarray, shape (N, 3, 3)
        Orientations (body to world).
    t : ndarray, shape (N, 3)
        Positions of the body-frame origin (m).
    contact : ndarray, shape (N, 2)
        World contact points on the plane, computed from the poses (lowest
        body point) (m).
    s : ndarray, shape (N,)
        Arc length along the plane path (m); equals the time at unit speed.
    segment : ndarray of int, shape (N,)
        Index of the segment each sample belongs to (the first sample, the
        initial pose, is attributed to segment 0; segment ends belong to the
        segment they end).
    final_R : ndarray, shape (3, 3)
    final_t : ndarray, shape (3,)
    """

    R: np.ndarray
    t: np.ndarray
    contact: np.ndarray
    s: np.ndarray
    segment: np.ndarray
    final_R: np.ndarray
    final_t: np.ndarray


def nearest_rotation(R: np.ndarray) -> np.ndarray:
    """Closest rotation matrix in the Frobenius norm (polar factor via SVD).

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (..., 3, 3)
        Proper rotations (det = +1).
    """
    u, _, vt = np.linalg.svd(np.asarray(R, dtype=float))
    # Flip the last singular direction where needed so that det = +1.
    sign = np.sign(np.linalg.det(u @ vt))
    u = u.copy()
    u[..., :, 2] *= sign[..., None]
    return u @ vt


def rolling_angular_velocity(body: ConvexBody, R: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Horizontal angular velocity that rolls the contact with plane velocity ``w``.

    Parameters
    ----------
    body : ConvexBody
    R : array_like, shape (3, 3)
        Orientation of a resting body.
    w : array_like, shape (2,)
        Desired contact velocity on the plane (m/s, or per metre of path).

    Returns
    -------
    ndarray, shape (3,)
        World angular velocity ``ω`` (rad/s), ``ω_z = 0``.
    """
    R = np.asarray(R, dtype=float)
    w = np.asarray(w, dtype=float)
    v0, v1 = _rolling_rates(R, body.support_hessian(-R[2]), float(w[0]), float(w[1]))  # n_b = Rᵀ(−e3)
    return np.array([-v1, v0, 0.0])


def _rolling_rates(R: np.ndarray, H: np.ndarray, w0: float, w1: float) -> tuple[float, float]:
    """``v = B⁻¹ w``, B the horizontal block of ``R H Rᵀ`` (the radii-of-curvature matrix of the
    contact seen in world axes, H the support function's Hessian in the body frame): the rolling
    angular velocity is ``ω = (−v₁, v₀, 0)``."""
    G = R[:2] @ H
    b00, b01, b11 = float(G[0] @ R[0]), float(G[0] @ R[1]), float(G[1] @ R[1])
    det = b00 * b11 - b01 * b01
    return (b11 * w0 - b01 * w1) / det, (b00 * w1 - b01 * w0) / det


def _lowest_point(body: ConvexBody, R: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World lowest points (..., 3) and the body points (..., 3) they are."""
    q, _ = body.support(-R[..., 2, :])
    return np.einsum("...ij,...j->...i", R, q) + t, q


def roll_rigid_body(
    body: ConvexBody,
    R0: np.ndarray,
    t0: np.ndarray,
    segments: Sequence[tuple[float, float]],
    *,
    rtol: float = 1e-12,
    atol: float = 1e-14,
    samples_per_metre: float | None = None,
) -> RigidRollResult:
    """Roll a resting body so that its contact follows a plane path (straight pieces and
    circular arcs) at unit speed.

    Parameters
    ----------
    body : ConvexBody
        Strictly convex body (support function with a positive definite
        tangential Hessian).
    R0 : array_like, shape (3, 3)
        Initial orientation (body to world); re-orthonormalised if within
        1e-6 of a rotation.
    t0 : array_like, shape (3,)
        Initial position (m). The lowest body point must be on z = 0 within
        ``1e-9 * body.size``.
    segments : sequence of (heading, length) or (heading, length, curvature)
        Pieces of the contact path on the plane, concatenated: initial heading in
        radians from world x towards y, length in metres (≥ 0), plane curvature in 1/m
        (default 0: straight; the heading turns by curvature × arc length).
    rtol, atol : float
        Tolerances for ``solve_ivp`` (DOP853) on the 12 components of
        ``(R, t)``.
    samples_per_metre : float, optional
        If given, every segment is also sampled uniformly with spacing at most
        ``1 / samples_per_metre`` (m). Segment ends are always sampled.

    Returns
    -------
    RigidRollResult
        ``N = 1 + Σ (samples per segment)`` samples, starting with the
        initial pose.

    Raises
    ------
    ValueError
        Bad pose, not resting, bad segments or integration failure.
    """
    R0 = np.asarray(R0, dtype=float)
    t0 = np.asarray(t0, dtype=float)
    if R0.shape != (3, 3) or not np.all(np.isfinite(R0)):
        raise ValueError(f"R0: expected a finite (3, 3) array, got shape {R0.shape}")
    if t0.shape != (3,) or not np.all(np.isfinite(t0)):
        raise ValueError(f"t0: expected a finite (3,) array, got {t0!r}")
    dev = np.abs(R0.T @ R0 - np.eye(3)).max()
    if dev > 1e-6 or np.linalg.det(R0) <= 0.0:
        raise ValueError(f"R0: not a rotation (|RᵀR − I| = {dev:.3g}, det = {np.linalg.det(R0):.3g})")
    R0 = nearest_rotation(R0)
    low, _ = _lowest_point(body, R0, t0)
    rest_tol = 1e-9 * body.size
    if abs(low[2]) > rest_tol:
        raise ValueError(
            f"t0: body is not resting on z = 0 (lowest point z = {low[2]:.3g} m, "
            f"tolerance {rest_tol:.3g} m)"
        )
    if samples_per_metre is not None and not (np.isfinite(samples_per_metre) and samples_per_metre > 0):
        raise ValueError(f"samples_per_metre: expected a positive number, got {samples_per_metre!r}")
    segs = []
    for k, seg in enumerate(segments):
        try:
            values = [float(x) for x in seg]
            if len(values) not in (2, 3):
                raise ValueError
        except (TypeError, ValueError) as exc:
            raise ValueError(f"segments[{k}]: expected (heading, length[, curvature]), got {seg!r}") from exc
        heading, length, curvature = (values + [0.0])[:3]
        if not (np.isfinite(heading) and np.isfinite(length) and np.isfinite(curvature) and length >= 0.0):
            raise ValueError(f"segments[{k}]: need finite heading, length ≥ 0 and curvature, got {seg!r}")
        segs.append((heading, length, curvature))

    from scipy.integrate import solve_ivp  # here: importing it costs 0.1 s of every start

    support_and_hessian = getattr(body, "support_and_hessian", None)
    if support_and_hessian is None:  # a body of the protocol alone: two calls
        def support_and_hessian(n):
            return body.support(n)[0], body.support_hessian(n)

    Rs, ts, ss, seg_idx = [R0], [t0], [0.0], [0]
    R, t, s0 = R0, t0, 0.0
    for k, (heading, length, curvature) in enumerate(segs):
        if length == 0.0:
            continue

        def rhs(s: float, y: np.ndarray, heading: float = heading, curvature: float = curvature) -> np.ndarray:
            R = y[:9].reshape(3, 3)
            q, H = support_and_hessian(-R[2])
            a = heading + curvature * s
            v0, v1 = _rolling_rates(R, H, math.cos(a), math.sin(a))
            p = R @ q  # the contact, relative to the centre, in world axes
            # d/ds (R, t) = ([ω]× R, −ω × Rq) with ω = (−v₁, v₀, 0), written out.
            rate = np.empty(12)
            rate[0:3] = v0 * R[2]
            rate[3:6] = v1 * R[2]
            rate[6:9] = -v0 * R[0] - v1 * R[1]
            rate[9:12] = -v0 * p[2], -v1 * p[2], v0 * p[0] + v1 * p[1]
            return rate

        n_steps = 1 if samples_per_metre is None else max(1, int(np.ceil(length * samples_per_metre - 1e-9)))
        s_eval = np.linspace(0.0, length, n_steps + 1)[1:]
        sol = solve_ivp(
            rhs, (0.0, length), np.concatenate([R.ravel(), t]),
            method="DOP853", t_eval=s_eval, rtol=rtol, atol=atol,
        )
        if not sol.success:
            raise ValueError(f"segments[{k}]: integration failed: {sol.message}")
        R_seg = sol.y[:9].T.reshape(-1, 3, 3)
        t_seg = sol.y[9:].T
        # Dense samples inside the segment drift from SO(3) only at the
        # integration tolerance; project them (and the segment end, which
        # restarts the next segment) back onto rotations.
        R_seg = nearest_rotation(R_seg)
        Rs.extend(R_seg)
        ts.extend(t_seg)
        ss.extend(s0 + s_eval)
        seg_idx.extend([k] * len(s_eval))
        R, t, s0 = R_seg[-1], t_seg[-1], s0 + length

    R_all = np.array(Rs)
    t_all = np.array(ts)
    contact, _ = _lowest_point(body, R_all, t_all)
    return RigidRollResult(
        R=R_all,
        t=t_all,
        contact=contact[:, :2],
        s=np.array(ss),
        segment=np.array(seg_idx, dtype=int),
        final_R=R_all[-1].copy(),
        final_t=t_all[-1].copy(),
    )
