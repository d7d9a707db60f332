"""Rolled trajectories: integrate the contact equations along plane paths, with poses."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError
from ..geometry import _kernels
from ..geometry.atlas import normal_depth, transition
from ..geometry.development import DEFAULT_TOLERANCE, DevelopmentFailed, develop, wrap_rows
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
    :func:`dense_sample_spacing`). Like :func:`roll_path` the contact may cross any point of
    the surface: near the edge of its chart's domain the integration goes on in the chart of
    ``surface.atlas`` that has it deepest, and, between an ellipsoid's charts, back in ``surface``
    once that has it :data:`~ompl_rolling.geometry._kernels.RETURN_DEPTH` deep (the compiled
    development's rules; samples elsewhere carry their chart, :attr:`RolledPath.chart`). The final state
    is of ``surface``. :class:`DevelopmentFailed` as soon as the contact leaves every chart's
    domain, or at the end if ``surface`` does not have it.
    For paths of segments and arcs prefer :func:`roll_path` (compiled, faster).
    """
    if not (np.isfinite(length) and length > 0):
        raise InvalidInputError("length", length, "expected a positive length")
    if max_step is None:
        max_step = dense_sample_spacing(surface)
    if not (np.isfinite(max_step) and max_step > 0):
        raise InvalidInputError("max_step", max_step, "expected a positive length")
    surface.check_in_domain(state.u, "state.u")
    from scipy.integrate import solve_ivp  # here: importing it costs 0.1 s of every start

    D = np.empty((6, 3))
    rate = np.empty(_kernels.STATE_SIZE)
    s_eval = np.linspace(0.0, length, max(2, int(np.ceil(length / max_step)) + 1))
    atol = tolerance * surface.size * 1e-2
    chart, y, s = surface, np.array([*state.u, state.psi, *state.x]), 0.0
    offset = 0.0  # what the chart switches added to ψ, negated: ψ + offset is continuous
    # With other charts to go on in, a chart is left SWITCH_DEPTH from its domain's edge (unless
    # none has the contact deeper: then at the edge itself), as the compiled development does.
    edge_depth = _kernels.SWITCH_DEPTH if len(surface.atlas) > 1 else 0.0
    pieces = []  # (arc lengths, states, chart index) of every stretch in one chart
    at_edge = returning = False
    while True:
        if returning or at_edge or chart.domain.depth_of_point(y[:2]) < edge_depth:
            depths = {other.chart_index: normal_depth(other, [_normal(chart, y)]) for other in surface.atlas}
            target = surface if returning else surface.atlas[max(depths, key=depths.get)]
            if target is chart:  # no chart has it deeper: go on to this one's edge
                if edge_depth == 0.0 or depths[chart.chart_index] <= 0.0:
                    raise DevelopmentFailed(_kernels.LEFT_DOMAIN, y, s, chart)
                edge_depth = 0.0
            else:
                y, offset = _carry(surface, chart, target, y, offset)
                chart = target
                edge_depth = _kernels.SWITCH_DEPTH if depths[chart.chart_index] > _kernels.SWITCH_DEPTH else 0.0
        events = _chart_events(surface, chart, edge_depth)
        sol = solve_ivp(_curve_rates(chart, heading, D, rate), (s, length), y, method="DOP853",
                        t_eval=s_eval[s_eval > s] if pieces else s_eval, rtol=tolerance, atol=atol,
                        events=events)
        pieces.append((sol.t, sol.y, chart.chart_index))
        if sol.status == 0:
            break
        if sol.status != 1:
            raise DevelopmentFailed(_kernels.STEP_UNDERFLOW, sol.y[:, -1], float(sol.t[-1]), chart)
        s, event = min((float(e[0]), k) for k, e in enumerate(sol.t_events) if len(e))
        y = sol.y_events[event][0]
        returning = getattr(events[event], "returns_home", False)
        at_edge = not returning

    s_all = np.concatenate([t for t, _, _ in pieces])
    Y = np.concatenate([states for _, states, _ in pieces], axis=1).T
    charts = np.concatenate([np.full(len(t), k) for t, _, k in pieces])
    if chart is not surface:  # the end, in the start's chart
        if normal_depth(surface, [_normal(chart, Y[-1])]) <= 0.0:
            raise DevelopmentFailed(_kernels.LEFT_DOMAIN, Y[-1], length, chart)
        Y[-1], _ = _carry(surface, chart, surface, Y[-1], offset)
        charts[-1] = surface.chart_index
    u = wrap_rows(surface, Y[:, :2], charts)
    away = None if (charts == surface.chart_index).all() else charts
    return RolledPath(surface, s_all, u, Y[:, 3:5], Y[:, 2], np.array([len(s_all) - 1]), away)


def _normal(chart: Surface, y) -> np.ndarray:
    """The outward normal at the contact of state y (u1, u2, ψ, x1, x2) of ``chart`` (y may be on
    the edge of its domain, where an event stopped)."""
    return chart._frame_unchecked(y[:2])[:, 2]


def _carry(surface: Surface, chart: Surface, target: Surface, y, offset: float) -> tuple[np.ndarray, float]:
    """State y of ``chart`` in chart ``target`` of the same atlas, and the new ``offset`` (what the
    switches added to ψ, negated). Back in ``surface``, the start's chart, ψ takes the branch
    nearest ψ + offset, the continuation of ψ across the switches."""
    u_new, psi_new = transition(chart, target, y[:2], y[2])
    psi_new = float(psi_new)
    if target is surface:
        continued = y[2] + offset
        psi_new = continued + math.remainder(psi_new - continued, 2 * math.pi)
    return np.array([*u_new, psi_new, *y[3:]]), offset + y[2] - psi_new


def _curve_rates(chart: Surface, heading, D, rate):
    """The contact equations' right-hand side in ``chart``, for scipy."""
    def rhs(s, y):
        _kernels.surface_derivs(*chart._kernel_args, y[0], y[1], D)
        if not _kernels.contact_rates(D, y[2], float(heading(s)), rate):
            raise DevelopmentFailed(_kernels.STEP_UNDERFLOW, y.copy(), s, chart)
        return rate.copy()
    return rhs


def _chart_events(surface: Surface, chart: Surface, edge_depth: float) -> list:
    """scipy's terminal events of a stretch in ``chart``: each bounded coordinate within
    ``edge_depth`` of its range from an edge, and (last) away from ``surface``, ``surface``
    having the contact RETURN_DEPTH deep, where both are an ellipsoid's charts (as in the compiled
    development: a user's chart is left for the start's only at its edge, or at the end)."""
    dom, events = chart.domain, []
    for c in range(2):
        if dom.periodic[c]:
            continue
        margin = edge_depth * (dom.upper[c] - dom.lower[c])
        for bound, sign in ((dom.lower[c] + margin, 1.0), (dom.upper[c] - margin, -1.0)):
            def edge(s, y, c=c, bound=bound, sign=sign):
                return sign * (y[c] - bound)
            edge.terminal, edge.direction = True, -1
            events.append(edge)
    if chart is not surface and chart._kernel_args[0] == surface._kernel_args[0] == _kernels.ELLIPSOID:
        def home(s, y):  # (finite where surface does not have it, for the root finder)
            return max(normal_depth(surface, [_normal(chart, y)]), -1.0) - _kernels.RETURN_DEPTH
        home.terminal, home.direction, home.returns_home = True, 1, True
        events.append(home)
    return events
