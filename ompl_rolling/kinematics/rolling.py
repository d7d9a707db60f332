"""Rolled trajectories: integrate the contact equations along plane paths, with poses."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError
from ..geometry import _kernels
from ..geometry.development import DEFAULT_TOLERANCE, DevelopmentFailed, develop
from ..geometry.surface import Surface
from .pose import contact_points, state_to_pose


@dataclass(frozen=True)
class RollingState:
    """Contact state p = (u, x, ψ) ∈ R² × R² × S¹ (docs/method.md §1)."""

    u: np.ndarray
    x: np.ndarray
    psi: float

    @classmethod
    def of(cls, u, x, psi) -> "RollingState":
        """A validated state (arrays copied)."""
        arrays = {}
        for name, value in (("u", u), ("x", x)):
            try:
                v = np.array(value, dtype=float)
            except (TypeError, ValueError):
                raise InvalidInputError(f"state.{name}", value, "expected two finite numbers") from None
            if v.shape != (2,) or not np.all(np.isfinite(v)):
                raise InvalidInputError(f"state.{name}", v.tolist(), "expected two finite numbers")
            arrays[name] = v
        u, x = arrays["u"], arrays["x"]
        if not (isinstance(psi, numbers.Real) and math.isfinite(psi)):
            raise InvalidInputError("state.psi", psi, "expected a finite angle")
        return cls(u, x, float(psi))


@dataclass(frozen=True)
class RolledPath:
    """Dense samples of a rolling motion.

    Attributes
    ----------
    surface : the rolling object.
    s : (m,) arc length rolled on the plane, metres.
    u : (m, 2), x : (m, 2), psi : (m,) the contact state at each sample.
    segment_ends : (n,) sample row of each segment's end.
    chart : (m,) index in ``surface.atlas`` of each sample's chart, or None: all of ``surface``
        (the segment ends always are: a development through another chart comes back).
    """

    surface: Surface
    s: np.ndarray
    u: np.ndarray
    x: np.ndarray
    psi: np.ndarray
    segment_ends: np.ndarray
    chart: np.ndarray | None = None

    @property
    def final_state(self) -> RollingState:
        return RollingState(self.u[-1].copy(), self.x[-1].copy(), float(self.psi[-1]))

    def poses(self) -> tuple[np.ndarray, np.ndarray]:
        """Body poses (R (m, 3, 3), t (m, 3)) at every sample."""
        return state_to_pose(self.surface, self.u, self.x, self.psi, self.chart)

    def contact_points(self) -> np.ndarray:
        """The contact on the body (m, 3) at every sample."""
        return contact_points(self.surface, self.u, self.chart)

    @property
    def charts(self) -> np.ndarray:
        """(m,) chart index of every sample (:attr:`chart`, filled in)."""
        return np.full(len(self.s), self.surface.chart_index) if self.chart is None else self.chart


def dense_sample_spacing(surface: Surface) -> float:
    """Default spacing (metres) of trajectory samples along the plane path.

    At most size/200, and small enough on strongly curved surfaces that no body
    point moves more than about size/25 between samples: what the first-principles
    verifier calls dense (the body turns by up to κ_max per metre rolled).
    """
    return min(surface.size / 200.0, surface.size / (50.0 * (1.0 + surface.max_curvature * surface.size)))


def _segments_array(segments) -> np.ndarray:
    seg = np.asarray(segments, dtype=float)
    if seg.ndim != 2 or seg.shape[1] not in (2, 3):
        raise InvalidInputError("segments", np.shape(segments),
                                "expected rows (heading, length) or (heading, length, curvature)")
    return seg


def roll_path(surface: Surface, state: RollingState, segments, *, max_step: float | None = None,
              tolerance: float = DEFAULT_TOLERANCE) -> RolledPath:
    """Roll from ``state`` so that the plane contact follows ``segments``.

    Parameters
    ----------
    segments : (n, 2) rows (heading, length) of a polyline, or (n, 3) rows
        (heading at start, length, curvature) of straight segments and circular arcs;
        radians, metres, 1/metres.
    max_step : sample spacing bound in metres (default: :func:`dense_sample_spacing`).
    """
    seg = _segments_array(segments)
    curv = seg[:, 2] if seg.shape[1] == 3 else None
    if max_step is None:
        max_step = dense_sample_spacing(surface)
    dev = develop(surface, state.u, state.psi, state.x, seg[:, 0], seg[:, 1], curv,
                  tolerance=tolerance, max_step=max_step)
    return RolledPath(surface, dev.s, dev.u, dev.x, dev.psi, dev.segment_ends, dev.chart)


def roll_polyline(surface: Surface, state: RollingState, segments, **kwargs) -> RolledPath:
    """Roll along a plane polyline given as (heading, length) rows; see :func:`roll_path`."""
    seg = _segments_array(segments)
    if seg.shape[1] != 2:
        raise InvalidInputError("segments", seg.shape, "a polyline has rows (heading, length)")
    return roll_path(surface, state, seg, **kwargs)


def roll_curve(surface: Surface, state: RollingState, heading, length: float, *,
               max_step: float | None = None, tolerance: float = 1e-11) -> RolledPath:
    """Roll along a general plane curve given by its heading ``heading(s)`` (radians)
    at arc length s ∈ [0, length] (metres), with scipy's DOP853.

    Samples are evenly spaced, at most ``max_step`` apart (default
    :func:`dense_sample_spacing`). The integration stops, with
    :class:`DevelopmentFailed`, as soon as the contact leaves the chart's domain.
    For paths of segments and arcs prefer :func:`roll_path` (compiled, faster).
    """
    if not (np.isfinite(length) and length > 0):
        raise InvalidInputError("length", length, "expected a positive length")
    if max_step is None:
        max_step = dense_sample_spacing(surface)
    if not (np.isfinite(max_step) and max_step > 0):
        raise InvalidInputError("max_step", max_step, "expected a positive length")
    surface.check_in_domain(state.u, "state.u")
    D = np.empty((6, 3))
    rate = np.empty(_kernels.STATE_SIZE)

    def rhs(s, y):
        _kernels.surface_derivs(*surface._kernel_args, y[0], y[1], D)
        if not _kernels.contact_rates(D, y[2], float(heading(s)), rate):
            raise DevelopmentFailed(_kernels.STEP_UNDERFLOW, y.copy(), s)
        return rate.copy()

    def boundary(c, bound):
        def event(s, y):
            return y[c] - bound
        event.terminal = True
        return event

    dom = surface.domain
    events = [boundary(c, b) for c in range(2) if not dom.periodic[c] for b in (dom.lower[c], dom.upper[c])]
    y0 = np.array([*state.u, state.psi, *state.x])
    s_eval = np.linspace(0.0, length, max(2, int(np.ceil(length / max_step)) + 1))
    from scipy.integrate import solve_ivp  # here: importing it costs 0.1 s of every start

    sol = solve_ivp(rhs, (0.0, length), y0, method="DOP853", t_eval=s_eval, events=events,
                    rtol=tolerance, atol=tolerance * surface.size * 1e-2)
    if sol.status == 1:  # a domain boundary was reached
        s_hit = min(float(e[0]) for e in sol.t_events if len(e))
        raise DevelopmentFailed(_kernels.LEFT_DOMAIN, sol.y[:, -1], s_hit)
    if not sol.success:
        raise DevelopmentFailed(_kernels.STEP_UNDERFLOW, sol.y[:, -1], float(sol.t[-1]))
    return RolledPath(surface, sol.t, dom.wrap(sol.y[:2].T), sol.y[3:5].T, sol.y[2],
                      np.array([len(sol.t) - 1]))
