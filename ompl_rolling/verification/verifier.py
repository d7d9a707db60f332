"""First-principles checks of a sampled rolling trajectory (docs/method.md §6).

The checks use only rigid-body poses ``(R, t)`` (body to world,
``y = R q + t``) and the body's support function: no surface chart, Gauss
frame or contact equation. They are meant to test the code that uses those.

Checks
------
``resting``
    The lowest body point, at height ``t_z − h(Rᵀ(−e3))``, is on z = 0.
``contact``
    The reported contact is the xy of that lowest point.
``no_slip``
    For each step, the body point in contact at the screw midpoint of the two
    poses is moved by the step; its *horizontal* displacement, minus the
    pure-rolling cusp term ``−(1/24) r × (r × Δc)`` (``r`` the step's rotation
    vector, ``Δc`` the contact step), is compared with the contact step length.
    See :func:`slip_residuals` for why this is O(h⁵) for pure rolling.
``no_spin``
    ``Σ |r_z| / Σ |r|`` over the incremental world rotation vectors, and per step
    ``|r_z| / |r|`` at most ``SPIN_STEP_FACTOR`` times the same tolerance.
``sampling``
    Dense samples: contact steps at most ``body.size / 100`` and no body point
    moving more than ``body.size / 25`` per step.
``obstacles``
    Every sample is collision free and every step is certified by clearance or
    dense. A sample's distance is measured, or bounded below by a measured one
    minus how far any body point has moved since, where that decides nothing
    (see :func:`_clearances`).
``start_position``, ``start_orientation``, ``goal_position``, ``goal_orientation``
    Distances of the first / last sample from the requested start / goal.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from ..errors import OmplRollingError
from ..rotations import rotation_angle, rotation_exp, rotation_log  # noqa: F401 (also this module's API)
from .bodies import ConvexBody

__all__ = [
    "Check",
    "ObstacleDistance",
    "VerificationInputError",
    "VerificationReport",
    "rotation_angle",
    "rotation_exp",
    "rotation_log",
    "slip_residuals",
    "verify_trajectory",
]


#: The per-step spin ratio may be this many times the trajectory's spin tolerance.
SPIN_STEP_FACTOR = 10.0


class VerificationInputError(OmplRollingError, ValueError):
    """A trajectory handed to the verifier is malformed (shape, NaN, not a rotation)."""


@runtime_checkable
class ObstacleDistance(Protocol):
    """Obstacles as seen by the verifier."""

    def distance(self, R: np.ndarray, t: np.ndarray) -> float:
        """Minimum distance (m) between the body at pose ``(R, t)`` and the obstacles.

        Must be ``≤ 0`` in contact or penetration (a signed distance is best,
        but any value ``≤ 0`` there is enough).
        """
        ...

    # Optional: ``distances(R (N, 3, 3), t (N, 3)) -> (N,)``, the same for many poses at once; the
    # verifier then measures the samples its bounds leave undecided in one call.


# --------------------------------------------------------------------------- report


@dataclass(frozen=True)
class Check:
    """Outcome of one check.

    Attributes
    ----------
    name : str
    passed : bool
    value : float
        The measured quantity (units as in ``detail``).
    limit : float
        The bound it is compared with.
    detail : str
        One line saying what was measured.
    index : int or None
        First offending sample (or step ``i``: samples ``i → i+1``), if any.
    """

    name: str
    passed: bool
    value: float
    limit: float
    detail: str = ""
    index: int | None = None

    def line(self, s=None) -> str:
        """One line: name, status, value, limit, index (with its arc length, from the samples'
        arc lengths ``s`` when given) and detail."""
        status = "ok  " if self.passed else "FAIL"
        where = "" if self.index is None else f" at sample {self.index}"
        if self.index is not None and s is not None and 0 <= self.index < len(s):
            where += f" (s = {float(s[self.index]):.4f} m)"
        return f"{status} {self.name}: {self.value:.3e} (limit {self.limit:.3e}){where}; {self.detail}"


@dataclass(frozen=True)
class VerificationReport:
    """All checks run on one trajectory.

    Attributes
    ----------
    checks : tuple of Check
    """

    checks: tuple[Check, ...]

    @property
    def ok(self) -> bool:
        """True when every check passed."""
        return all(c.passed for c in self.checks)

    @property
    def failures(self) -> list[str]:
        """One line per failed check, naming it, its value and its limit."""
        return self.failures_at()

    def failures_at(self, s=None) -> list[str]:
        """:attr:`failures`, where each says the arc length (m) of its sample when ``s`` (the
        samples' arc lengths) is given."""
        return [c.line(s)[5:] for c in self.checks if not c.passed]

    def __getitem__(self, name: str) -> Check:
        for c in self.checks:
            if c.name == name:
                return c
        raise KeyError(name)

    def __contains__(self, name: object) -> bool:
        return any(c.name == name for c in self.checks)

    def summary(self, s=None) -> str:
        """Short multi-line text: verdict, then one line per check (with the arc length of
        the sample it names, given the samples' arc lengths ``s``)."""
        n_fail = sum(not c.passed for c in self.checks)
        head = (
            f"trajectory verification: OK ({len(self.checks)} checks)"
            if n_fail == 0
            else f"trajectory verification: {n_fail} of {len(self.checks)} checks FAILED"
        )
        return "\n".join([head] + ["  " + c.line(s) for c in self.checks])


# --------------------------------------------------------------------------- validation


def _array(name: str, value, shape: tuple) -> np.ndarray:
    """Float array with the given shape (None = any length, shared N checked by caller)."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise VerificationInputError(f"{name}: expected a numeric array, got {type(value).__name__}") from exc
    if a.ndim != len(shape) or any(s is not None and s != d for s, d in zip(shape, a.shape)):
        want = "(" + ", ".join("N" if s is None else str(s) for s in shape) + ")"
        raise VerificationInputError(f"{name}: expected shape {want}, got {a.shape}")
    bad = np.argwhere(~np.isfinite(a))
    if bad.size:
        idx = tuple(int(i) for i in bad[0])
        raise VerificationInputError(f"{name}: non-finite value {float(a[idx])!r} at index {idx}")
    return a


def _rotations(name: str, R: np.ndarray, tol: float = 1e-6) -> None:
    dev = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max(axis=(-1, -2))
    det = np.linalg.det(R)
    bad = np.flatnonzero(np.atleast_1d((dev > tol) | (det <= 0.0)))
    if bad.size:
        i = int(bad[0])
        d = np.atleast_1d(dev)[i]
        where = f"[{i}]" if R.ndim == 3 else ""
        raise VerificationInputError(
            f"{name}{where}: not a rotation (|RᵀR − I| = {d:.3g}, det = {np.atleast_1d(det)[i]:.3g})"
        )


def _tolerance(name: str, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise VerificationInputError(f"{name}: expected a positive number, got {value!r}") from exc
    if not (np.isfinite(v) and v > 0.0):
        raise VerificationInputError(f"{name}: expected a positive number, got {value!r}")
    return v


def _pose_target(name: str, value) -> tuple[np.ndarray, np.ndarray]:
    try:
        R, xy = value
    except (TypeError, ValueError) as exc:
        raise VerificationInputError(f"{name}: expected a pair (R (3, 3), contact_xy (2,)), got {value!r}") from exc
    R = _array(f"{name}.R", R, (3, 3))
    _rotations(f"{name}.R", R)
    return R, _array(f"{name}.contact", xy, (2,))


# --------------------------------------------------------------------------- measurements


def slip_residuals(body: ConvexBody, R: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Horizontal slip of the contact material point over each step.

    Parameters
    ----------
    body : ConvexBody
    R : ndarray, shape (N, 3, 3)
    t : ndarray, shape (N, 3)

    Returns
    -------
    residual : ndarray, shape (N-1,)
        Horizontal slip displacement per step (m).
    step : ndarray, shape (N-1,)
        Length of the contact step on the plane (m).

    Notes
    -----
    For step ``i`` let ``r = log(R1 R0ᵀ)`` and ``R_m = exp(r/2) R0`` (the
    rotation of the screw midpoint of the two poses; its translation does not
    matter here) and ``q`` the body point in contact at ``R_m``. For pure
    rolling the material point ``y(τ)`` that touches at ``τ = 0`` satisfies
    ``ẏ = ω × (y − c)``, so ``ẏ(0) = 0``, ``ÿ(0) = −ω × w`` (vertical) and
    ``y⃛(0) = −2 ω̇ × w − ω × (ω × w) − ω × ẇ``, whose horizontal part is
    ``−ω × (ω × w)`` (``ω, ω̇, w, ẇ`` are horizontal). Over a step centred on
    the touch the even terms cancel, and the horizontal displacement is
    ``−(1/24) r × (r × Δc) + O(h⁵)``. Picking ``q`` at the screw rather than
    the time midpoint moves the touch by O(h²), which changes the horizontal
    displacement by O(h⁵) only because ``ÿ(0)`` is vertical. So the
    pure-rolling residual is O(h⁵) while a slip fraction σ gives ``σ h``.
    Vertical displacement is left to the resting check: the contact point of
    a body that stays on the plane has no vertical velocity.
    """
    R0, R1, t0, t1 = R[:-1], R[1:], t[:-1], t[1:]
    r = rotation_log(R1 @ np.swapaxes(R0, -1, -2))
    R_mid = rotation_exp(0.5 * r) @ R0
    q, _ = body.support(-R_mid[:, 2, :])
    disp = np.einsum("nij,nj->ni", R1 - R0, q) + (t1 - t0)
    low, _ = body.support(-R[:, 2, :])
    c = np.einsum("nij,nj->ni", R, low) + t
    dc = c[1:] - c[:-1]
    dc[:, 2] = 0.0
    cusp = -np.cross(r, np.cross(r, dc)) / 24.0
    residual = np.linalg.norm(disp[:, :2] - cusp[:, :2], axis=-1)
    return residual, np.linalg.norm(dc[:, :2], axis=-1)


def _clearances(obstacles, R, t, motion, dense) -> tuple[np.ndarray, int]:
    """The body-obstacle distance at every sample where it decides the check, a lower bound of
    it elsewhere, and how many samples were measured.

    No body point moves more than the summed step motions ``|Δt| + θ·bounding radius``, so a
    measured distance minus the motion since bounds the distance of the samples after it from
    below; the next sample is measured where that bound would fall below half the measured
    distance. Then the endpoints of every coarse step the bounds do not certify, and every
    sample whose bound is below the smallest measured distance, are measured too: collisions,
    certified steps and the minimum are exactly those of measuring every sample, at a few
    measurements in a thousand on a long plan in open space.
    """
    n = R.shape[0]
    d = np.empty(n)
    measured = np.zeros(n, dtype=bool)

    def measure(i: int) -> float:
        value = float(obstacles.distance(R[i], t[i]))
        if np.isnan(value) or value == -np.inf:  # +inf: nothing to hit (a world without obstacles)
            raise VerificationInputError(f"obstacles.distance: invalid value {value!r} at sample {i}")
        d[i], measured[i] = value, True
        return value

    batched = getattr(obstacles, "distances", None)

    def measure_all(rows: np.ndarray) -> None:
        if batched is None:
            for i in rows:
                measure(int(i))
            return
        values = np.asarray(batched(R[rows], t[rows]), dtype=float)
        if values.shape != rows.shape:
            raise VerificationInputError(f"obstacles.distances: expected shape {rows.shape}, got {values.shape}")
        invalid = np.isnan(values) | (values == -np.inf)
        if invalid.any():
            i = int(np.argmax(invalid))
            raise VerificationInputError(f"obstacles.distances: invalid value {float(values[i])!r} at sample {rows[i]}")
        d[rows], measured[rows] = values, True

    moved = np.concatenate([[0.0], np.cumsum(motion)])
    i = 0
    while i < n:
        value = measure(i)
        end = i + 1 if value <= 0.0 else int(np.searchsorted(moved, moved[i] + 0.5 * value, side="right"))
        d[i + 1:end] = value - (moved[i + 1:end] - moved[i])
        i = max(end, i + 1)
    while True:
        weak = ~dense & ~(d[:-1] + d[1:] > motion)
        needed = d < d[measured].min()
        needed[:-1] |= weak
        needed[1:] |= weak
        needed &= ~measured
        if not needed.any():
            return d, int(measured.sum())
        measure_all(np.flatnonzero(needed))


def verify_trajectory(
    body: ConvexBody,
    R: np.ndarray,
    t: np.ndarray,
    contact: np.ndarray,
    *,
    start: tuple[np.ndarray, np.ndarray] | None = None,
    goal: tuple[np.ndarray, np.ndarray] | None = None,
    position_tolerance: float = 1e-3,
    orientation_tolerance: float = 1e-3,
    obstacles: ObstacleDistance | None = None,
    rest_tolerance: float | None = None,
    slip_tolerance: float = 1e-4,
    spin_tolerance: float = 1e-4,
) -> VerificationReport:
    """Check a sampled trajectory of a body rolling on z = 0 from first principles.

    Parameters
    ----------
    body : ConvexBody
        Support function of the body (body frame origin inside the body).
    R : array_like, shape (N, 3, 3)
        Orientations, body to world (rotations within 1e-6).
    t : array_like, shape (N, 3)
        Positions of the body-frame origin (m).
    contact : array_like, shape (N, 2)
        Reported contact points on the plane (m).
    start, goal : (R (3, 3), contact_xy (2,)), optional
        Requested first / last pose, as an orientation and a plane contact point.
    position_tolerance : float
        Bound on the start/goal contact-point error (m).
    orientation_tolerance : float
        Bound on the start/goal rotation angle error (rad).
    obstacles : ObstacleDistance, optional
        Object with ``distance(R, t) -> float``; enables the ``obstacles``
        check, in which clearance may certify a step that is not dense.
    rest_tolerance : float, optional
        Bound on the lowest point's height and on the contact error (m);
        default ``1e-9 * body.size``.
    slip_tolerance : float
        Bound on the per-step slip ratio (dimensionless).
    spin_tolerance : float
        Bound on ``Σ|r_z| / Σ|r|`` (dimensionless); each step's ratio may be
        ``SPIN_STEP_FACTOR`` times larger.

    Returns
    -------
    VerificationReport

    Raises
    ------
    VerificationInputError
        Mismatched shapes, non-finite values, non-rotations, bad tolerances.

    Notes
    -----
    Step quantities use consecutive samples, so the slip and spin ratios are
    only meaningful for dense samples (contact steps of the order of 1 mm on
    a 0.1 m body): pure rolling gives a slip ratio O((h/ρ)⁴) and a spin ratio
    O(h² |ω̇|) (Magnus commutator), ρ the smallest radius of curvature.
    Steps whose contact moves less than ``1e-6 * body.size`` are measured
    against that floor instead of their own length, so slipping on the spot
    still fails. The obstacle certificate bounds every body point's motion by
    ``|Δt| + θ · bounding_radius`` (θ the step's rotation angle), which holds
    for the interpolation "t linear, R along the geodesic"; for a dense step it
    relies on the sampling alone, as docs/method.md §6 prescribes.
    """
    R = _array("R", R, (None, 3, 3))
    n = R.shape[0]
    if n == 0:
        raise VerificationInputError("R: expected at least one sample, got 0")
    t = _array("t", t, (None, 3))
    contact = _array("contact", contact, (None, 2))
    for name, a in (("t", t), ("contact", contact)):
        if a.shape[0] != n:
            raise VerificationInputError(f"{name}: expected {n} samples (as R), got {a.shape[0]}")
    _rotations("R", R)
    size = float(body.size)
    rest_tol = 1e-9 * size if rest_tolerance is None else _tolerance("rest_tolerance", rest_tolerance)
    position_tolerance = _tolerance("position_tolerance", position_tolerance)
    orientation_tolerance = _tolerance("orientation_tolerance", orientation_tolerance)
    slip_tolerance = _tolerance("slip_tolerance", slip_tolerance)
    spin_tolerance = _tolerance("spin_tolerance", spin_tolerance)
    start_t = None if start is None else _pose_target("start", start)
    goal_t = None if goal is None else _pose_target("goal", goal)
    if obstacles is not None and not callable(getattr(obstacles, "distance", None)):
        raise VerificationInputError(
            f"obstacles: expected an object with distance(R, t), got {type(obstacles).__name__}"
        )

    checks: list[Check] = []

    # resting and contact ------------------------------------------------------
    q_low, h_low = body.support(-R[:, 2, :])
    low = np.einsum("nij,nj->ni", R, q_low) + t
    z_low = t[:, 2] - h_low  # = low[:, 2], written as the support-function identity
    i_z = int(np.argmax(np.abs(z_low)))
    checks.append(Check(
        "resting", bool(np.all(np.abs(z_low) <= rest_tol)), float(abs(z_low[i_z])), rest_tol,
        f"max |z| of the lowest body point (m); min z = {z_low.min():.3e}",
        i_z if abs(z_low[i_z]) > rest_tol else None,
    ))
    c_err = np.linalg.norm(contact - low[:, :2], axis=-1)
    i_c = int(np.argmax(c_err))
    checks.append(Check(
        "contact", bool(c_err[i_c] <= rest_tol), float(c_err[i_c]), rest_tol,
        "max distance of the reported contact from the lowest body point (m)",
        i_c if c_err[i_c] > rest_tol else None,
    ))

    # step quantities -----------------------------------------------------------
    if n >= 2:
        r = rotation_log(R[1:] @ np.swapaxes(R[:-1], -1, -2))
        theta = np.linalg.norm(r, axis=-1)
        residual, step = slip_residuals(body, R, t)
    else:
        r = np.zeros((0, 3))
        theta = residual = step = np.zeros(0)

    floor = 1e-6 * size
    ratio = residual / np.maximum(step, floor)
    i_s = int(np.argmax(ratio)) if ratio.size else None
    max_ratio = float(ratio[i_s]) if ratio.size else 0.0
    sum_ratio = float(residual.sum() / max(step.sum(), floor)) if ratio.size else 0.0
    checks.append(Check(
        "no_slip", max_ratio <= slip_tolerance, max_ratio, slip_tolerance,
        f"max over steps of horizontal slip / contact step; sum ratio = {sum_ratio:.3e}; "
        f"{int(np.sum(step < floor))} steps below the {floor:.1e} m floor",
        i_s if max_ratio > slip_tolerance else None,
    ))

    # Spin: summed over the trajectory, and per step, so that a pivot in place or a
    # yaw hidden in one step fails even in a long roll. Pure rolling leaves per step
    # only the O(θ³) Magnus term, a ratio ≲ θ²/12 (≤ 2e-4 at the 0.05 rad a dense step allows).
    total = float(theta.sum())
    spin = float(np.abs(r[:, 2]).sum() / total) if total > 0.0 else 0.0
    per_step = np.abs(r[:, 2]) / np.maximum(theta, 1e-12)
    step_limit = SPIN_STEP_FACTOR * spin_tolerance
    i_sp = int(np.argmax(per_step)) if per_step.size else None
    worst_step = float(per_step[i_sp]) if per_step.size else 0.0
    spin_ok = spin <= spin_tolerance and worst_step <= step_limit
    checks.append(Check(
        "no_spin", spin_ok, spin, spin_tolerance,
        f"Σ|r_z| / Σ|r| over {len(theta)} steps, total rotation {total:.4g} rad; "
        f"max per step {worst_step:.3e} (limit {step_limit:.1e})",
        i_sp if not spin_ok else None,
    ))

    # sampling: the step checks above and the obstacle check between samples are only
    # meaningful for dense samples. A step is dense when its contact moves at most
    # size/100 and no body point moves more than size/25 (|Δt| + θ·bounding radius):
    # the second bound matters on strongly curved bodies, where a short contact step
    # can be a large rotation. Round-off in the differences is allowed for.
    motion = np.linalg.norm(t[1:] - t[:-1], axis=-1) + theta * float(body.bounding_radius)
    slack = 1.0 + 1e-9
    dense = (step <= size / 100.0 * slack) & (motion <= size / 25.0 * slack)
    coarse = np.flatnonzero(~dense)
    checks.append(Check(
        "sampling", not coarse.size, float(step[coarse].max()) if coarse.size else 0.0, size / 100.0,
        f"max contact step (m) of the steps that are not dense; max body-point motion per step "
        f"{motion.max() if motion.size else 0.0:.3e} m (limit {size / 25.0:.3e})",
        int(coarse[0]) if coarse.size else None,
    ))

    # obstacles: every sample free, every step certified by clearance or dense ----------
    if obstacles is not None:
        d, queried = _clearances(obstacles, R, t, motion, dense)
        certified = dense | (d[:-1] + d[1:] > motion)
        collide = np.flatnonzero(d <= 0.0)
        uncert = np.flatnonzero(~certified)
        parts = [f"min body-obstacle distance (m) over {n} samples ({queried} measured, the others bounded "
                 "below by a measured one minus the motion since)"]
        if collide.size:
            parts.append(f"{collide.size} samples in collision, first {int(collide[0])}")
        if uncert.size:
            parts.append(f"{uncert.size} steps uncertified, first {int(uncert[0])} (samples {int(uncert[0])}→{int(uncert[0]) + 1})")
        first = [int(a[0]) for a in (collide, uncert) if a.size]
        checks.append(Check(
            "obstacles", not (collide.size or uncert.size), float(d.min()), 0.0,
            "; ".join(parts), min(first) if first else None,
        ))

    # start / goal --------------------------------------------------------------
    for label, target, i in (("start", start_t, 0), ("goal", goal_t, n - 1)):
        if target is None:
            continue
        R_target, xy = target
        pos = float(np.linalg.norm(contact[i] - xy))
        ang = float(rotation_angle(R[i].T @ R_target))
        checks.append(Check(
            f"{label}_position", pos <= position_tolerance, pos, position_tolerance,
            f"distance of sample {i}'s contact from the {label} contact (m)",
        ))
        checks.append(Check(
            f"{label}_orientation", ang <= orientation_tolerance, ang, orientation_tolerance,
            f"rotation angle between sample {i} and the {label} orientation (rad)",
        ))

    return VerificationReport(tuple(checks))
