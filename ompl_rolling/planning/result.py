"""The one result type of a rolling plan."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from ..geometry.surface import Surface
from ..kinematics.pose import state_to_pose
from ..kinematics.rolling import RollingState
from ..kinematics.plane_paths import corner_count, plane_pieces


@dataclass(frozen=True)
class RollingPlan:
    """A planned rolling motion from ``start``.

    Attributes
    ----------
    status : ``"exact"`` (final errors within the tolerance) or ``"approximate"``.
    final_error : ``{"position": m, "orientation": rad}`` of the final state to the goal.
    segments : (n, 3) plane pieces (heading rad, length m, curvature 1/m; 0 for straight
        segments) rolled from ``start``.
    s, u, x, psi : dense samples (arc length; chart point; plane contact; ψ).
    chart : (m,) index in ``surface.atlas`` of each sample's chart, or None: all of ``surface``
        (samples the plan's chart does not have, near its poles, are in another chart).
    stats : planning time (s), rolled length (m), corners (where the plane contact stops and
        leaves in a new direction), maneuvers, predicted maneuvers, local plans, rejected local
        plans, replans, collision checks, the direct search and the optimization,
        ``global_planner_used`` (what gave the holonomic paths: ``"straight segment"`` when the
        straight one in M was free, the global planner's name, or ``"none"`` when no γ was
        needed: a direct connection), ``global_time`` (s spent finding them),
        ``global_planning`` (each sampling planner's run: planner, iterations, exact, and
        ``stopped_by``: ``"first exact path"``, ``"iterations"`` (its work budget),
        ``"time limit"`` or ``"planner"`` (it returned by itself)), and
        ``cost_history``: ``{"time": s, "rolled_length": m}`` of every exact plan, in order.
        Wall-clock fields (they alone differ between runs of the same seed): ``planning_time``,
        ``global_time`` and every ``time``.
    reason : why planning stopped where it did (empty when exact).
    t : (m,) time of every sample (s) on the fastest execution within some limits, or None
        (see :meth:`timed`; its stats ``execution_time`` and ``execution_limits``).
    """

    surface: Surface
    start: RollingState
    goal: RollingState
    status: str
    final_error: dict
    segments: np.ndarray
    s: np.ndarray
    u: np.ndarray
    x: np.ndarray
    psi: np.ndarray
    stats: dict = field(default_factory=dict)
    reason: str = ""
    t: np.ndarray | None = None
    chart: np.ndarray | None = None

    @property
    def final_state(self) -> RollingState:
        return RollingState(self.u[-1].copy(), self.x[-1].copy(), float(self.psi[-1]))

    def poses(self) -> tuple[np.ndarray, np.ndarray]:
        """Body poses (R (m, 3, 3), t (m, 3)) at every sample."""
        return state_to_pose(self.surface, self.u, self.x, self.psi, self.chart)

    @property
    def charts(self) -> np.ndarray:
        """(m,) chart index of every sample (:attr:`chart`, filled in)."""
        return np.full(len(self.s), self.surface.chart_index) if self.chart is None else self.chart

    def timed(self, limits=None) -> "RollingPlan":
        """This plan with a time for every sample: the fastest execution within ``limits``
        (:class:`~ompl_rolling.kinematics.timing.ExecutionLimits`; default
        :data:`~ompl_rolling.kinematics.timing.DEFAULT_EXECUTION_LIMITS`), from rest to rest,
        stopping at every corner. Its stats gain ``execution_time`` (s) and
        ``execution_limits``."""
        from ..kinematics.timing import DEFAULT_EXECUTION_LIMITS, time_samples
        limits = DEFAULT_EXECUTION_LIMITS if limits is None else limits
        t = time_samples(self.s, self.poses()[0], self.segments, limits)
        stats = {**self.stats, "execution_time": float(t[-1]), "execution_limits": limits.as_dict()}
        return dataclasses.replace(self, t=t, stats=stats)

    def summary(self) -> str:
        """One line: status, final errors, rolled length, maneuvers, planning time, the
        execution time when timed (and why planning stopped, when not exact)."""
        st = self.stats
        line = (f"{self.status}: position error {self.final_error['position']:.3g} m, orientation error "
                f"{self.final_error['orientation']:.3g} rad; rolled {st.get('rolled_length', 0.0):.3f} m in "
                f"{st.get('maneuvers', 0)} maneuvers, {st.get('corners', 0)} corners; "
                f"planned in {st.get('planning_time', 0.0):.1f} s")
        if "execution_time" in st:
            line += f", executes in {st['execution_time']:.1f} s"
        return line + (f" ({self.reason})" if self.reason else "")

    def document(self) -> dict:
        """The plan as a trajectory document (format ``ompl_rolling/trajectory-1``)."""
        from ..trajectory import jsonable, trajectory_document
        return trajectory_document(self, self.segments, time=self.t, status=self.status,
                                   final_error=self.final_error, reason=self.reason, stats=jsonable(self.stats))

    def save(self, path):
        """Write the trajectory file atomically, JSON, ``.json.gz`` or ``.npz`` by the suffix
        (:func:`~ompl_rolling.trajectory.write_trajectory`); returns its path."""
        import gc

        from ..trajectory import write_trajectory
        enabled = gc.isenabled()
        gc.disable()  # a dict per sample (acyclic) would set off full collections of numba's large heap: seconds
        try:
            return write_trajectory(self.document(), path)
        finally:
            if enabled:
                gc.enable()

    @property
    def segment_ends(self) -> np.ndarray:
        """Sample index of every segment end (every one is a sample): the nearest sample to
        each cumulative length, robust to the round-off of long sums."""
        from ..kinematics.timing import nearest_samples
        return nearest_samples(self.s, np.cumsum(self.segments[:, 1]))


def assemble_plan(problem, start: RollingState, plans, stats: dict, reason: str, planning_time: float) -> RollingPlan:
    """Concatenate local plans into one :class:`RollingPlan` with its errors and counts."""
    surface = problem.surface
    if plans:
        segments = np.concatenate([plane_pieces(p.segments) for p in plans])
        offsets = np.concatenate([[0.0], np.cumsum([p.path.s[-1] for p in plans])[:-1]])

        def joined(values):
            # Each plan starts where the previous one ended: drop its repeated first sample.
            return np.concatenate([v if k == 0 else v[1:] for k, v in enumerate(values)])

        s = joined([p.path.s + o for p, o in zip(plans, offsets)])
        u = joined([p.path.u for p in plans])
        x = joined([p.path.x for p in plans])
        psi = joined([p.path.psi for p in plans])
        chart = joined([p.path.charts for p in plans])
        final = plans[-1].final
    else:
        segments = np.empty((0, 3))
        s, u, x, psi = np.zeros(1), start.u[None, :], start.x[None, :], np.array([start.psi])
        chart = np.full(1, surface.chart_index)
        final = start
    errors = problem.errors(final)
    exact = errors["position"] <= problem.position_tolerance and errors["orientation"] <= problem.orientation_tolerance
    stats = {"planning_time": planning_time, "rolled_length": float(s[-1]), "corners": corner_count(segments),
             "maneuvers": int(sum(p.maneuvers for p in plans)),
             "predicted_maneuvers": int(sum(p.predicted_maneuvers for p in plans)),
             "local_plans": len(plans), **stats}
    return RollingPlan(surface=surface, start=start, goal=problem.goal, status="exact" if exact else "approximate",
                       final_error=errors, segments=segments, s=s, u=u, x=x, psi=psi, stats=stats,
                       reason="" if exact else reason, chart=None if np.all(chart == surface.chart_index) else chart)
