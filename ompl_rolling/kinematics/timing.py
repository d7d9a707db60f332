"""Time for a rolled path: the fastest execution within speed and acceleration limits.

A rolling motion is a path in one parameter, the length ``s`` rolled on the plane (the
contact moves at speed ``ṡ``; without slip the body's contact point moves as fast). At a
sample the contact's velocity is ``T ṡ`` (``T`` the unit tangent of the plane path), its
acceleration ``T s̈ + κ N ṡ²`` (``κ`` the plane path's curvature), and the body's angular
velocity ``w ṡ`` with ``w = dθ/ds`` read off the poses (world frame; horizontal, since
the body does not spin), its angular acceleration ``w s̈ + w' ṡ²``. With ``x = ṡ²`` and
``u = s̈`` every limit is a constraint on ``(u, x)`` at that sample:

- contact speed ``x ≤ V²`` and angular speed ``x |w|² ≤ W²``;
- contact acceleration ``|(u, κ x)| ≤ A``;
- angular acceleration ``|(|w| u + (w'·e₁) x, (w'·e₂) x)| ≤ α`` (``e₁ = w/|w|``, ``e₂`` the unit
  part of ``w'`` across it: the vector lies in that plane, so the 3-D norm is this 2-D one).

Each norm is replaced by the regular polygon inscribed in its circle with a vertex on the
``u`` axis (:data:`POLYGON_SIDES` sides): exact when the path is straight and at most
``1 − cos(π/n)`` (0.5 %) conservative elsewhere. The fastest profile under linear
constraints in ``(u, x)`` is TOPP-RA's (:mod:`._speed_profile`): the controllable sets
backwards, then the greedy forward pass. Between samples the acceleration ``u`` is
constant; it is checked at both ends of its interval (TOPP-RA's *interpolation*
discretization), and as the constraints are linear in ``x``, which is
linear in ``s`` there, the limits hold all along it, at the values (``κ``, ``w``, ``w'``) of
the samples.

A *corner* (the heading jumps) is a stop: the path is cut there into sections, each
timed from rest to rest.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import NumericalFailure
from ..rotations import rotation_exp, rotation_log
from ..world.obstacles import real
from ._speed_profile import OK, speed_profile
from .plane_paths import CORNER_ANGLE, end_headings, plane_pieces

#: The fields of :class:`ExecutionLimits`, in order (the task file's ``execution`` keys), and
#: those every set of limits has.
LIMIT_FIELDS = ("max_speed", "max_accel", "max_angular_speed", "max_angular_accel")
REQUIRED_LIMITS = LIMIT_FIELDS[:2]


def check_limit(name: str, value) -> float:
    """A limit's value as a float: a positive finite number (an InvalidInputError naming
    ``name`` otherwise)."""
    return real(name, value, positive=True)
#: Samples nearer than this along the path (m) are one grid point of the profile.
MIN_STEP = 1e-9
#: Sides of the polygons that stand for the acceleration limits' circles.
POLYGON_SIDES = 32


@dataclass(frozen=True)
class ExecutionLimits:
    """What the robot that executes a plan can do.

    Attributes
    ----------
    max_speed : largest contact speed on the plane (m/s).
    max_accel : largest acceleration of the contact point (m/s²), centripetal included.
    max_angular_speed : largest angular speed of the body (rad/s), or None (no limit).
    max_angular_accel : largest angular acceleration of the body (rad/s²), or None.
    """

    max_speed: float
    max_accel: float
    max_angular_speed: float | None = None
    max_angular_accel: float | None = None

    def __post_init__(self):
        for name in LIMIT_FIELDS:
            value = getattr(self, name)
            if value is not None or name in REQUIRED_LIMITS:
                object.__setattr__(self, name, check_limit(name, value))

    def as_dict(self) -> dict:
        return {k: v for k, v in vars(self).items() if v is not None}


#: The limits a plan is timed with when its user gives none: a tabletop manipulator's
#: gentle motion (10 cm/s, 0.5 m/s²; 3 rad/s, 30 rad/s² at most for the body).
DEFAULT_EXECUTION_LIMITS = ExecutionLimits(max_speed=0.1, max_accel=0.5, max_angular_speed=3.0,
                                           max_angular_accel=30.0)


def corner_lengths(pieces, angle: float = CORNER_ANGLE) -> np.ndarray:
    """Arc lengths ``s`` where the plane path has a corner (a heading jump larger than
    ``angle`` between pieces of positive length)."""
    p = plane_pieces(pieces)
    ends = np.cumsum(p[:, 1])
    keep = p[:, 1] > 0
    p, ends = p[keep], ends[keep]
    if len(p) < 2:
        return np.zeros(0)
    jumps = p[1:, 0] - end_headings(p)[:-1]
    corner = np.abs(np.remainder(jumps + math.pi, 2 * math.pi) - math.pi) > angle
    return ends[:-1][corner]


def nearest_samples(s, lengths) -> np.ndarray:
    """Index of the sample nearest to each arc length (where a piece ends, say: robust to the
    round-off of long sums, which may leave that sample a little before or after it)."""
    s = np.asarray(s, dtype=float)
    if len(s) < 2:
        return np.zeros(len(lengths), dtype=int)
    i = np.clip(np.searchsorted(s, lengths), 1, len(s) - 1)
    return np.where(np.abs(s[i - 1] - lengths) <= np.abs(s[i] - lengths), i - 1, i)


def time_samples(s, R, pieces, limits: ExecutionLimits) -> np.ndarray:
    """The time (s) of every sample of a rolled path on its fastest profile within
    ``limits``, from rest at the first sample to rest at the last, stopping at corners.

    Parameters
    ----------
    s : (m,) arc lengths rolled on the plane, non-decreasing.
    R : (m, 3, 3) body orientations at the samples.
    pieces : the plane path's pieces, rows (heading, length[, curvature]) (for its corners
        and curvature).
    limits : :class:`ExecutionLimits`.
    """
    s = np.asarray(s, dtype=float)
    R = np.asarray(R, dtype=float)
    p = plane_pieces(pieces)
    t = np.zeros(len(s))
    # Sections from rest to rest, between corners.
    stops = np.unique(np.concatenate([[0], nearest_samples(s, corner_lengths(p)), [len(s) - 1]]))
    for a, b in zip(stops[:-1], stops[1:]):
        section = slice(a, b + 1)
        # Samples nearer than MIN_STEP (round-off where pieces join) are one grid point.
        keep = np.concatenate([[True], np.diff(s[section]) > MIN_STEP])
        if not keep[-1]:  # the section's end is such a sample: it takes the place of the last one kept
            last_kept = np.flatnonzero(keep)[-1]
            keep[last_kept] = last_kept == 0
            keep[-1] = True
        grid = s[section][keep]
        if len(grid) < 2:
            t[a + 1:b + 1] = t[a]
            continue
        t_grid = _time_section(grid, R[section][keep], p, limits)
        t[a + 1:b + 1] = t[a] + np.interp(s[a + 1:b + 1], grid, t_grid)
    return t


def _curvature(p: np.ndarray, at: np.ndarray) -> np.ndarray:
    """|curvature| of the piece that contains each arc length ``at``."""
    if not len(p):
        return np.zeros(len(at))
    starts = np.concatenate([[0.0], np.cumsum(p[:, 1])[:-1]])
    return np.abs(p[np.clip(np.searchsorted(starts, at, side="right") - 1, 0, len(p) - 1), 2])


def _time_section(grid, R, p, limits: ExecutionLimits) -> np.ndarray:
    """Times at the distinct arc lengths ``grid`` (orientations ``R``), from rest to rest."""
    halved = len(grid) == 2
    if halved:  # one interval: halve it (one constant acceleration cannot start and end at rest)
        half = rotation_log(R[1] @ R[0].T) / 2
        grid = np.array([grid[0], (grid[0] + grid[1]) / 2, grid[1]])
        R = np.stack([R[0], rotation_exp(half) @ R[0], R[1]])
    # Each interval's angular rate per metre (world frame) and the plane path's curvature.
    h = np.diff(grid)
    w = rotation_log(np.einsum("mij,mkj->mik", R[1:], R[:-1])) / h[:, None]
    kappa = _curvature(p, grid[:-1] + h / 2)
    # Per sample: the mean of its two intervals' rates, the larger curvature.
    w_at = np.concatenate([w[:1], (w[:-1] + w[1:]) / 2, w[-1:]])
    kappa_at = np.concatenate([kappa[:1], np.maximum(kappa[:-1], kappa[1:]), kappa[-1:]])
    dw = np.zeros_like(w_at)
    dw[1:-1] = (w[1:] - w[:-1]) / ((h[:-1] + h[1:]) / 2)[:, None]
    x_max = np.full(len(grid), limits.max_speed ** 2)
    rate = np.linalg.norm(w_at, axis=1)
    if limits.max_angular_speed is not None:
        # The larger adjacent interval's rate: an interval's mean angular speed, |w| times the
        # mean of its ends' speeds, is then within the limit too.
        interval_rate = np.linalg.norm(w, axis=1)
        fastest = np.concatenate([interval_rate[:1], np.maximum(interval_rate[:-1], interval_rate[1:]),
                                  interval_rate[-1:]])
        x_max = np.minimum(x_max, np.divide(limits.max_angular_speed ** 2, fastest ** 2,
                                            out=np.full(len(grid), np.inf), where=fastest > 0))
    sd = _optimal_speeds(grid, w_at, rate, dw, kappa_at, x_max, limits)
    dt = 2.0 * h / (sd[:-1] + sd[1:])  # constant acceleration on each interval
    t_grid = np.concatenate([[0.0], np.cumsum(dt)])
    return t_grid[[0, 2]] if halved else t_grid


def _optimal_speeds(grid, w_at, rate, dw, kappa_at, x_max, limits: ExecutionLimits) -> np.ndarray:
    """Speeds ṡ at the grid points of the time-optimal profile from rest to rest."""
    n = len(grid)
    # v = a u + b x, four components: the contact's acceleration (tangential, normal) and the
    # body's angular acceleration in the plane of w and w' (along w, across it).
    e1 = np.divide(w_at, rate[:, None], out=np.zeros_like(w_at), where=rate[:, None] > 0)
    along = np.einsum("ij,ij->i", dw, e1)
    across = np.linalg.norm(dw - along[:, None] * e1, axis=1)
    a = np.zeros((n, 4))
    b = np.zeros((n, 4))
    a[:, 0] = 1.0
    b[:, 1] = kappa_at
    a[:, 2] = rate
    b[:, 2] = along
    b[:, 3] = across
    # In a length unit of max_speed × 1 s the top speed is 1: x is of order one, as the
    # profile's tolerance expects.
    scale = limits.max_speed
    a, b, x_max = a * scale, b * scale ** 2, x_max / scale ** 2
    angles = (2 * np.arange(POLYGON_SIDES) + 1) * math.pi / POLYGON_SIDES  # facet normals; a vertex on u
    normals = np.column_stack([np.cos(angles), np.sin(angles)])
    inner = math.cos(math.pi / POLYGON_SIDES)
    blocks = [(slice(0, 2), limits.max_accel)]
    if limits.max_angular_accel is not None:
        blocks.append((slice(2, 4), limits.max_angular_accel))
    # Facet f of a polygon: normals[f] · (a u + b x)[its two columns] ≤ radius cos(π / sides).
    Pa = np.concatenate([a[:, columns] @ normals.T for columns, _ in blocks], axis=1)
    Pb = np.concatenate([b[:, columns] @ normals.T for columns, _ in blocks], axis=1)
    g = np.concatenate([np.full(POLYGON_SIDES, radius * inner) for _, radius in blocks])
    status, x = speed_profile(grid / scale, Pa, Pb, g, x_max)
    if status != OK or not np.all(np.isfinite(x)):
        raise NumericalFailure(f"no speed profile within the limits over s in [{grid[0]:.6g}, {grid[-1]:.6g}] m")
    return np.sqrt(np.maximum(x, 0.0)) * scale
