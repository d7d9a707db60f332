"""The shortest exact connection between two rolling states, by direct optimization.

The motion is a plane path of ``arcs`` circular arcs of equal length joined without
corners (a G¹ arc spline: the heading is continuous, so a robot never has to stop).
Its parameters are ``z = (α₀, L / size, κ₁·size, …, κ_n·size)``: the initial heading, the
total length and the arcs' curvatures, scaled to be of order one. Rolling the path from
the start gives the *endpoint map* ``F(z)`` (the final contact state); the connection
solves

    minimize  L  (+ a tiny bending term ``μ Σ (κ size)²``, so that arcs do not kink)
    subject to  F(z) = goal                                   (5 equations)
                clearance of the body ≥ margin,  plane contact inside the bounds,
                contact inside the chart's domain              (at sample points)

with scipy's SLSQP, from a few deterministic initial paths (turning left, right, and
S-shaped), then polishes the equations with Gauss–Newton to ``1e-9 × size`` and rolls
the winner densely: it is returned only if the dense motion is certified collision-free
(:meth:`~ompl_rolling.world.World.certify`, with the clearance asked for), stays inside
the bounds and ends on the goal. The constraints are sampled at ``samples_per_arc`` points
per arc; when the dense certification finds a collision between them, the samples are
doubled and the optimization resumes from where it was.

The work is counted in *rolls* (integrations of the path): every evaluation of ``F`` and
each column of a finite-difference Jacobian is one. A connection stops at ``max_rolls``
(or when ``should_stop`` says so) with the best certified path found, if any: the same
inputs always give the same path, whatever the machine's speed.

Equations are written in metres: the chart difference at the goal times the chart's
metric (a body distance to first order), the plane difference, and ψ times the size.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from scipy.optimize import minimize

from ..errors import InvalidInputError, NumericalFailure
from ..geometry.development import DEFAULT_TOLERANCE, develop_ends
from ..geometry.surface import Surface
from ..kinematics.pose import rotation_angle, state_to_pose
from ..kinematics.rolling import RolledPath, RollingState, dense_sample_spacing, roll_path

#: Integration accuracy while optimizing (the final path is rolled at the default 1e-12).
_SEARCH_TOLERANCE = 1e-10
#: Finite-difference step of the scaled parameters while optimizing, and when polishing.
_SEARCH_STEP = 1e-6
_POLISH_STEP = 1e-7
#: A connection is exact when its equations hold to this (times the size, in metres).
_EXACT = 1e-9
#: Weight of the bending term, relative to the length.
_BENDING = 1e-3
#: How far (rad) the contact keeps from the edge of a chart's non-periodic coordinate.
_CHART_MARGIN = 0.05


class _Stop(Exception):
    """The work budget is used up, or should_stop said so."""


class _Stalled(Exception):
    """SLSQP's iterate has stood still (see :class:`_StallWatch`)."""


#: SLSQP iterations in a row whose step is below STALL_STEP (relative to the iterate) that end a run:
#: stuck at a point it cannot leave (its line search fails there every time), it never recovers.
STALL_ITERATIONS = 10
STALL_STEP = 1e-8


class _StallWatch:
    """The objective's gradient for SLSQP, raising :class:`_Stalled` once STALL_ITERATIONS
    iterates in a row have moved less than STALL_STEP. SLSQP asks for the gradients once at
    each accepted iterate, so their points are the iterates (its ``callback`` is given the full
    step's trial point, which may stand still while a shortened line search moves the iterate)."""

    def __init__(self, gradient: Callable[[np.ndarray], np.ndarray]):
        self._gradient = gradient
        self._last: np.ndarray | None = None
        self._still = 0

    def __call__(self, z: np.ndarray) -> np.ndarray:
        z = np.array(z, dtype=float)
        if self._last is not None:
            still = np.linalg.norm(z - self._last) <= STALL_STEP * (1.0 + np.linalg.norm(z))
            self._still = self._still + 1 if still else 0
            if self._still >= STALL_ITERATIONS:
                raise _Stalled
        self._last = z
        return self._gradient(z)


@dataclass(frozen=True)
class ConnectionOptions:
    """How a connection is searched for.

    Attributes
    ----------
    arcs : number of arcs of the path.
    samples_per_arc : constraint samples per arc at the start (doubled, at most twice, when
        the dense certification fails between them).
    max_curvature : largest plane curvature of an arc, times the object's size.
    max_length_factor : by default the path is at most this many times ``max(distance, size)``
        long.
    candidates : initial paths tried (four fixed shapes, then random ones drawn with ``seed``).
    starts : how many initial paths that reach the equations are shortened by SLSQP.
    iterations : SLSQP iterations per start (fewer where its iterate stands still, :data:`STALL_ITERATIONS`).
    initial_length : length (m) of the initial paths; default ``distance + size × rotation``.
    max_length : longest path allowed (m); default ``max_length_factor × max(distance, size)``.
    max_rolls : work budget of one connection, in rolls of the path.
    seed : seed of the random initial shapes.
    keep_clear : clearance (m) the motion must keep from every obstacle.
    max_step : sample spacing (m) of the returned motion; default dense.
    """

    arcs: int = 8
    samples_per_arc: int = 4
    max_curvature: float = 10.0
    max_length_factor: float = 40.0
    candidates: int = 16
    starts: int = 3
    iterations: int = 120
    initial_length: float | None = None
    max_length: float | None = None
    max_rolls: int = 8000
    seed: int = 0
    keep_clear: float = 0.0
    max_step: float | None = None

    def __post_init__(self):
        for name in ("arcs", "samples_per_arc", "candidates", "starts", "iterations", "max_rolls"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise InvalidInputError(name, value, "expected a positive integer")
        if self.arcs < 3:
            raise InvalidInputError("arcs", self.arcs, "expected at least 3 arcs (5 equations to meet)")
        for name in ("max_curvature", "max_length_factor"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise InvalidInputError(name, value, "expected a positive number")
        if not (math.isfinite(self.keep_clear) and self.keep_clear >= 0):
            raise InvalidInputError("keep_clear", self.keep_clear, "expected a non-negative length")


@dataclass(frozen=True)
class Connection:
    """A certified exact connection.

    Attributes
    ----------
    segments : (n, 3) plane pieces (heading rad, length m, curvature 1/m) from the start.
    path : the motion rolled densely (samples at most ``max_step`` apart).
    length : rolled length (m).
    """

    segments: np.ndarray
    path: RolledPath = field(repr=False)
    length: float


@dataclass
class _Budget:
    max_rolls: int
    should_stop: Callable[[], bool] | None
    rolls: int = 0

    def spend(self, n: int = 1) -> None:
        if self.rolls + n > self.max_rolls or (self.should_stop is not None and self.should_stop()):
            raise _Stop
        self.rolls += n


class ArcSpline:
    """``arcs`` arcs of equal length joined without corners; parameters z (see the module)."""

    def __init__(self, arcs: int, size: float, max_curvature: float, max_length: float):
        self.arcs = arcs
        self.size = size
        self.bounds = [(None, None), (0.0, max_length / size)] + [(-max_curvature, max_curvature)] * arcs

    def pieces(self, z) -> np.ndarray:
        """(arcs, 3) plane pieces (heading, length, curvature) of z."""
        headings, lengths, curvatures = self.cut_pieces(np.asarray(z, dtype=float)[None])
        return np.column_stack([headings[0], lengths[0], curvatures[0]])

    def cut_pieces(self, Z: np.ndarray, parts: int = 1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Headings, lengths and curvatures (m, arcs × parts) of the path of each row of Z
        (m, parameters), every arc cut into ``parts`` equal pieces (the same path, more
        segment ends)."""
        m = len(Z)
        each = np.maximum(Z[:, 1], 0.0) * (self.size / self.arcs)
        curvatures = Z[:, 2:] / self.size
        turns = curvatures * each[:, None]
        starts = Z[:, :1] + (np.cumsum(turns, axis=1) - turns)  # each arc's initial heading
        headings = starts[:, :, None] + turns[:, :, None] * (np.arange(parts) / parts)
        lengths = np.repeat(each / parts, self.arcs * parts).reshape(m, -1)
        return headings.reshape(m, -1), lengths, np.repeat(curvatures, parts, axis=1)

    def objective(self, z) -> float:
        return float(z[1]) * (1.0 + _BENDING * float(np.mean(np.square(z[2:]))))

    def objective_gradient(self, z) -> np.ndarray:
        g = np.zeros(len(z))
        g[1] = 1.0 + _BENDING * float(np.mean(np.square(z[2:])))
        g[2:] = float(z[1]) * _BENDING * 2.0 * np.asarray(z[2:]) / self.arcs
        return g

    def initial(self, heading: float, length: float, shape: np.ndarray) -> np.ndarray:
        return np.concatenate([[heading, length / self.size], shape])

    def shapes(self, count: int, rng: np.random.Generator) -> list[np.ndarray]:
        """``count`` initial curvature profiles: turning left, right, S-shaped both ways, then
        random ones (normal, standard deviation 3, from ``rng``)."""
        t = (np.arange(self.arcs) + 0.5) / self.arcs
        s = 3.0 * np.sin(2 * math.pi * t)
        fixed = [np.full(self.arcs, 2.0), np.full(self.arcs, -2.0), s, -s]
        return (fixed + [rng.normal(0.0, 3.0, self.arcs) for _ in range(max(0, count - len(fixed)))])[:count]


def _shifted(z: np.ndarray, step: float) -> np.ndarray:
    """Rows z, then z with each coordinate in turn increased by ``step`` (a forward-difference
    stencil)."""
    Z = np.tile(z, (len(z) + 1, 1))
    Z[np.arange(1, len(z) + 1), np.arange(len(z))] += step
    return Z


class _Evaluator:
    """The endpoint equations and the constraints at z, from one cached roll per z (rolled
    together with its neighbours when a finite-difference Jacobian needs them all), with
    their Jacobians. Tracks the best point seen that meets both."""

    def __init__(self, surface: Surface, world, start: RollingState, goal: RollingState, spline: ArcSpline,
                 samples_per_arc: int, keep_clear: float, budget: _Budget):
        self.surface, self.world, self.start, self.goal = surface, world, start, goal
        self.spline, self.parts, self.keep_clear, self.budget = spline, samples_per_arc, keep_clear, budget
        D = surface.derivatives(np.asarray(goal.u, dtype=float))
        self._metric = np.linalg.cholesky(D[1:3] @ D[1:3].T).T  # |M du| = body distance to first order
        self._has_obstacles = bool(world.obstacles)
        self._bounds = None
        if world.bounds is not None:
            self._bounds = (np.array([world.bounds.x[0], world.bounds.y[0]]),
                            np.array([world.bounds.x[1], world.bounds.y[1]]))
        # A surface of one chart must keep the contact inside it; an atlas has the whole surface.
        self._chart_coords = [c for c in range(2) if not surface.domain.periodic[c]] if len(surface.atlas) == 1 else []
        # A body point moves at most (1 + κ_max R) per metre rolled (translation and rotation).
        self._motion_rate = 1.0 + surface.max_curvature * world.bounding_radius
        self._rolls: dict = {}
        self._values: dict = {}
        self.best: tuple[float, np.ndarray] | None = None  # (objective, z) of the best feasible point seen

    @property
    def constraint_count(self) -> int:
        per_sample = int(self._has_obstacles) + int(self._bounds is not None) + len(self._chart_coords)
        return per_sample * self.spline.arcs * self.parts

    # -- rolls -------------------------------------------------------------------------
    def _develop(self, Z: np.ndarray, tolerance: float) -> list:
        """States (pieces + 1, 6) at the start and every constraint sample of each row of Z's
        path, their chart's index in the atlas last (None where the path failed, or ended outside
        the start's chart), rolled in one call; each row is one roll."""
        self.budget.spend(len(Z))
        ok, ends, charts = develop_ends(self.surface, self.start.u, self.start.psi, self.start.x,
                                        *self.spline.cut_pieces(Z, self.parts), tolerance=tolerance)
        ends = np.concatenate([ends, charts[..., None]], axis=-1)
        return [e if good else None for good, e in zip(ok, ends)]

    def _ends(self, Z: np.ndarray) -> list:
        """:meth:`_develop` of the rows of Z at the search's accuracy, cached per z."""
        keys = [z.tobytes() for z in Z]
        missing = {k: i for i, k in enumerate(keys) if k not in self._rolls}
        if missing:
            if len(self._rolls) + len(missing) > 96:
                self._rolls.clear()
                self._values.clear()
                missing = {k: i for i, k in enumerate(keys)}
            for k, e in zip(missing, self._develop(Z[list(missing.values())], _SEARCH_TOLERANCE)):
                self._rolls[k] = e
        return [self._rolls[k] for k in keys]

    def _residuals(self, ends: list) -> np.ndarray:
        """(m, 5) F(z) − goal of each roll's final state in units of the size (body (metric),
        plane, ψ × size); ones for a roll that left the chart."""
        out = np.ones((len(ends), 5))
        good = [i for i, e in enumerate(ends) if e is not None]
        if good:
            # (Written to round as one state at a time would: the search's path depends on the last bit.)
            Y = np.array([ends[i][-1] for i in good])
            size, M, dom = self.surface.size, self._metric, self.surface.domain
            du = dom.difference(dom.wrap(Y[:, :2]), self.goal.u)
            dpsi = [math.remainder(psi - self.goal.psi, 2 * math.pi) for psi in Y[:, 2]]
            out[good] = np.column_stack([M[0, 0] * du[:, 0] + M[0, 1] * du[:, 1], M[1, 0] * du[:, 0] + M[1, 1] * du[:, 1],
                                         Y[:, 3:5] - self.goal.x, size * np.array(dpsi)]) / size
        return out

    def _constraint_rows(self, Z: np.ndarray, ends: list) -> np.ndarray:
        """(m, constraint_count) constraint values (≥ 0 where met) of each roll, per sample:
        clearance, plane bounds, chart edges; −1 for a roll that left the chart."""
        out = -np.ones((len(ends), self.constraint_count))
        good = [i for i, e in enumerate(ends) if e is not None]
        if not good or not self.constraint_count:
            return out
        samples = np.array([ends[i][1:] for i in good])  # (g, n, 6): the end of every piece
        u, psi, x, chart = samples[..., :2], samples[..., 2], samples[..., 3:5], samples[..., 5].astype(np.int64)
        size = self.surface.size
        values = []
        if self._has_obstacles:
            R, t = state_to_pose(self.surface, u.reshape(-1, 2), x.reshape(-1, 2), psi.reshape(-1), chart.reshape(-1))
            step = np.maximum(Z[good, 1], 0.0) * size / samples.shape[1]
            margin = self.keep_clear + 0.1 * step * self._motion_rate
            values.append((self.world.distances(R, t).reshape(psi.shape) - margin[:, None]) / size)
        if self._bounds is not None:
            lo, hi = self._bounds
            values.append(np.minimum(np.min(x - lo, axis=-1), np.min(hi - x, axis=-1)) / size)
        dom = self.surface.domain
        for c in self._chart_coords:
            values.append(np.minimum(u[..., c] - dom.lower[c], dom.upper[c] - u[..., c]) - _CHART_MARGIN)
        out[good] = np.concatenate(values, axis=1)
        return out

    def _note_feasible(self, Z: np.ndarray, residuals: np.ndarray, constraints: np.ndarray) -> None:
        for z, r, c in zip(Z, residuals, constraints):
            if np.max(np.abs(r)) <= 1e-7 and (c.size == 0 or c.min() >= 0.0):
                value = self.spline.objective(z)
                if self.best is None or value < self.best[0]:
                    self.best = (value, z.copy())

    # -- values ------------------------------------------------------------------------
    def _roll(self, z: np.ndarray):
        """The states of z's path at its constraint samples (None if it left the chart)."""
        return self._ends(np.asarray(z, dtype=float)[None])[0]

    def residual(self, z) -> np.ndarray:
        z = np.asarray(z, dtype=float)
        key = ("r", z.tobytes())
        if key not in self._values:
            self._values[key] = self._residuals([self._roll(z)])[0]
        return self._values[key]

    def constraints(self, z) -> np.ndarray:
        """Constraint values (≥ 0 where met), per sample: clearance, plane bounds, chart edges."""
        z = np.asarray(z, dtype=float)
        key = ("c", z.tobytes())
        if key not in self._values:
            self._values[key] = self._constraint_rows(z[None], [self._roll(z)])[0]
            self._note_feasible(z[None], self.residual(z)[None], self._values[key][None])
        return self._values[key]

    # -- Jacobians (forward differences, the stencil rolled in one call) ------------------
    def residual_jacobian(self, z) -> np.ndarray:
        Z = _shifted(np.asarray(z, dtype=float), _SEARCH_STEP)
        r = self._residuals(self._ends(Z))
        return (r[1:] - r[0]).T / _SEARCH_STEP

    def constraint_jacobian(self, z) -> np.ndarray:
        Z = _shifted(np.asarray(z, dtype=float), _SEARCH_STEP)
        ends = self._ends(Z)
        c = self._constraint_rows(Z, ends)
        self._note_feasible(Z, self._residuals(ends), c)
        return (c[1:] - c[0]).T / _SEARCH_STEP

    # -- reaching the equations ----------------------------------------------------------
    def levenberg_marquardt(self, z, iterations: int = 30, stall: int = 8) -> np.ndarray:
        """A point near z on F(z) = goal, by Levenberg–Marquardt with minimum-norm steps
        (the constraints ignored); z itself, or where it stalled, otherwise. It gives up
        when ``stall`` iterations have not halved the residual: most initial paths that
        end far off do not get there, and the next one is cheaper."""
        lo = np.array([-np.inf if b[0] is None else b[0] for b in self.spline.bounds])
        hi = np.array([np.inf if b[1] is None else b[1] for b in self.spline.bounds])
        z = np.array(z, dtype=float)
        if self._roll(z) is None:  # left the chart: no residual to reduce
            return z
        r = self.residual(z)
        damping = 1e-3
        norms = []
        for _ in range(iterations):
            norm = float(np.linalg.norm(r))
            norms.append(norm)
            if norm <= 1e-9 or (len(norms) > stall and norm > 0.5 * norms[-1 - stall]):
                break
            J = self.residual_jacobian(z)
            for _attempt in range(8):
                A = J @ J.T
                A[np.diag_indices(5)] += damping * float(np.trace(A)) / 5
                try:
                    trial = np.clip(z - J.T @ np.linalg.solve(A, r), lo, hi)
                except np.linalg.LinAlgError:
                    return z
                r_trial = self.residual(trial)
                # (A path that leaves the chart has a stand-in residual: never an improvement.)
                if self._roll(trial) is not None and float(np.linalg.norm(r_trial)) < norm:
                    z, r = trial, r_trial
                    damping = max(damping / 3, 1e-9)
                    break
                damping *= 4
            else:
                break
        return z

    def polish(self, z, iterations: int = 8) -> np.ndarray | None:
        """Gauss–Newton (minimum-norm) on F(z) = goal at full accuracy; None if it does not
        reach ``_EXACT``."""
        z = np.array(z, dtype=float)
        for _ in range(iterations + 1):
            [end] = self._develop(z[None], DEFAULT_TOLERANCE)
            if end is None:
                return None
            r0 = self._residuals([end])[0]
            if np.max(np.abs(r0)) <= _EXACT:
                return z
            shifted = self._develop(_shifted(z, _POLISH_STEP)[1:], DEFAULT_TOLERANCE)
            if any(e is None for e in shifted):
                return None
            J = (self._residuals(shifted) - r0).T / _POLISH_STEP
            try:
                z = z - J.T @ np.linalg.solve(J @ J.T, r0)
            except np.linalg.LinAlgError:
                return None
        return None


def rotation_between(surface: Surface, a: RollingState, b: RollingState) -> float:
    """Angle (rad) of the rotation between the orientations of states a and b."""
    Ra = state_to_pose(surface, a.u, a.x, a.psi)[0]
    Rb = state_to_pose(surface, b.u, b.x, b.psi)[0]
    return float(rotation_angle(Ra, Rb))



def certified_roll(surface: Surface, world, start: RollingState, pieces, *, clearance: float, max_step: float,
                   reached: Callable[[RollingState], bool] | None = None) -> RolledPath | None:
    """``pieces`` rolled densely from ``start`` if the roll succeeds, ends where ``reached``
    says it should (when given) and is certified inside the bounds and collision-free with
    ``clearance`` (:meth:`~ompl_rolling.world.World.certify_motion`); else None."""
    try:
        path = roll_path(surface, start, pieces, max_step=max_step)
    except NumericalFailure:
        return None
    if reached is not None and not reached(path.final_state):
        return None
    R, t = path.poses()
    return path if world.certify_motion(path.x, R, t, clearance=clearance).ok else None

def shortest_connection(surface: Surface, world, start: RollingState, goal: RollingState,
                        options: ConnectionOptions = ConnectionOptions(), *,
                        should_stop: Callable[[], bool] | None = None,
                        reached: Callable[[RollingState], bool] | None = None) -> tuple[Connection | None, int]:
    """The shortest certified exact connection found from ``start`` to ``goal``, and the
    rolls it took: ``(Connection or None, rolls)``.

    The straight plane segment from start to goal comes first: no connection is shorter, so it is
    taken when it rolls onto the goal, or when it ends where ``reached`` (the goal's tolerance,
    when given) accepts.

    ``world`` is a :class:`~ompl_rolling.world.World`. The search: ``candidates`` initial paths (their length
    ``distance + size × rotation angle``, or ``options.initial_length``) are each taken onto
    the equations by Levenberg–Marquardt, until ``starts`` of them are there; SLSQP then
    shortens each of those under the constraints, shortest first. Returns None when no
    certified exact connection was found within the budget.
    """
    size = surface.size
    distance = float(np.linalg.norm(np.asarray(goal.x, float) - np.asarray(start.x, float)))
    length = options.initial_length
    if length is None:
        length = distance + size * max(0.5, rotation_between(surface, start, goal))
    max_length = options.max_length or options.max_length_factor * max(distance, size)
    spline = ArcSpline(options.arcs, size, options.max_curvature, max_length)
    budget = _Budget(options.max_rolls, should_stop)
    heading = math.atan2(goal.x[1] - start.x[1], goal.x[0] - start.x[0]) if distance > 0 else 0.0
    max_step = options.max_step or dense_sample_spacing(surface)
    rng = np.random.default_rng(options.seed)
    best: Connection | None = None
    try:
        ev = _Evaluator(surface, world, start, goal, spline, options.samples_per_arc, options.keep_clear, budget)
        if distance > 0:
            # The straight segment is the shortest plane path there is: taken if it rolls onto the
            # goal (or, given ``reached``, near enough to it).
            straight = spline.initial(heading, distance, np.zeros(spline.arcs))
            end = ev._roll(straight)  # (None where it failed)
            found = None
            if end is not None and float(np.linalg.norm(ev.residual(straight))) <= 1e-8:
                found, _ = _certified(surface, world, start, spline, ev, straight, options.keep_clear, max_step)
            elif end is not None and reached is not None and reached(
                    RollingState(end[-1, :2], end[-1, 3:5], float(end[-1, 2]))):
                budget.spend(1)
                pieces = np.array([[heading, distance, 0.0]])
                path = certified_roll(surface, world, start, pieces, clearance=options.keep_clear, max_step=max_step,
                                      reached=reached)
                found = None if path is None else Connection(pieces, path, float(path.s[-1]))
            if found is not None:
                return found, budget.rolls
        on_goal = []
        for shape in spline.shapes(options.candidates, rng):
            z = ev.levenberg_marquardt(spline.initial(heading, min(length, 0.9 * max_length), shape))
            if float(np.linalg.norm(ev.residual(z))) <= 1e-8:
                on_goal.append(z)
                if len(on_goal) == 2 * options.starts:
                    break
        # The most nearly feasible first (SLSQP seldom recovers from deep violations), then the shortest.
        ranked = sorted(on_goal, key=lambda z: (-min(0.0, float(np.min(ev.constraints(z), initial=0.0))),
                                                spline.objective(z)))
        for z in ranked[:options.starts]:
            found = _shorten(surface, world, start, goal, spline, options, budget, z, max_step)
            if found is not None and (best is None or found.length < best.length):
                best = found
    except _Stop:
        pass
    return best, budget.rolls


def _shorten(surface, world, start, goal, spline: ArcSpline, options: ConnectionOptions, budget: _Budget,
             z, max_step) -> Connection | None:
    """SLSQP from z (on the equations), then polish and certify; the constraint samples are
    doubled (twice at most) when the dense certification fails between them. Raises _Stop
    when the budget runs out before a certified connection is in hand."""
    parts = options.samples_per_arc
    for _refinement in range(3):
        ev = _Evaluator(surface, world, start, goal, spline, parts, options.keep_clear, budget)
        constraints = [{"type": "eq", "fun": ev.residual, "jac": ev.residual_jacobian}]
        if ev.constraint_count:
            constraints.append({"type": "ineq", "fun": ev.constraints, "jac": ev.constraint_jacobian})
        try:
            minimize(spline.objective, z, jac=_StallWatch(spline.objective_gradient), method="SLSQP",
                     bounds=spline.bounds, constraints=constraints,
                     options={"maxiter": options.iterations, "ftol": 1e-10})
        except _Stop:
            if ev.best is None:
                raise
        except (_Stalled, ValueError, np.linalg.LinAlgError, ArithmeticError):
            pass
        if ev.best is None:
            return None
        found, z = _certified(surface, world, start, spline, ev, ev.best[1], options.keep_clear, max_step)
        if found is not None or z is None:
            return found
        parts *= 2  # met at the samples, not in between: sample more densely
    return None


def _certified(surface, world, start, spline: ArcSpline, ev: _Evaluator, z, keep_clear: float,
               max_step: float) -> tuple[Connection | None, np.ndarray | None]:
    """(the connection, z polished): z (on the equations) polished to full accuracy and rolled
    densely, a connection if it stays in the plane bounds and is certified clear of the obstacles
    (else None, and the polished z, None if it cannot be polished or rolled)."""
    z = ev.polish(z)
    if z is None:
        return None, None
    pieces = spline.pieces(z)
    try:
        path = roll_path(surface, start, pieces, max_step=max_step)
    except NumericalFailure:
        return None, None
    if world.first_contact_outside(path.x) is not None:
        return None, None
    if world.certify(*path.poses(), clearance=keep_clear).ok:
        return Connection(pieces, path, float(path.s[-1])), z
    return None, z
