"""Rolling along a route, with the orientation work done where there is room.

Rolling along any plane path is possible; what it leaves open is the orientation at the
end, and whether the motion on the way is free. So: take the plane route of the holonomic
path γ (its contact points, straight pieces). Roll it backwards from the goal as far as it
goes (collision-free, inside the chart): from any state of that backward part, rolling the
rest of the route forward lands exactly on the goal. Roll it forward from the start as far as
it goes. Where the two parts overlap, choose the place with the most room (the body's
clearance there) and join them with the shortest exact connection
(:func:`~ompl_rolling.optimize.shortest_connection`), which turns the body in place, in the
room the place has. Where they do not overlap, the forward part ends at its roomiest place
with a turn about the vertical (a change of ψ alone, also a connection) chosen so that the
route then rolls farthest, and so on, at most ``max_turns`` times. The plan (route, turns,
route) is kept only if it is certified collision-free as a whole.

For a ball, collision depends on the contact point alone, so any route that γ keeps free is
free whatever the orientation: only the turns need room (and the chart: rolling straight
from resting unturned runs the contact through the ends of the sphere chart's axis, where
turns about the vertical steer it away). For other bodies the orientation along the route
matters and the certificates decide; the planner falls back to the local-local steering
when this fails.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from ..errors import NumericalFailure
from ..geometry.development import DevelopmentFailed
from ..geometry.surface import Surface
from ..kinematics.plane_paths import reversed_path
from ..kinematics.rolling import RolledPath, RollingState, roll_path
from ..optimize import ConnectionOptions, certified_roll, shortest_connection

#: Turns about the vertical (rad) tried where the route can no longer be rolled.
_YAWS = (0.5 * math.pi, -0.5 * math.pi, math.pi, 0.25 * math.pi, -0.25 * math.pi)


@dataclass(frozen=True)
class RoutePlan:
    """A plan along a route: its plane pieces, its dense roll, and where it turned the body."""

    segments: np.ndarray
    path: RolledPath
    turns_at: tuple  # arc lengths of the route (m) where the body was turned
    rolls: int


def route_pieces(points) -> np.ndarray:
    """The plane polyline through ``points`` (m, 2) as pieces (heading, length, 0), with
    repeated points dropped and collinear pieces merged."""
    pts = np.asarray(points, dtype=float)
    steps = np.diff(pts, axis=0)
    lengths = np.linalg.norm(steps, axis=1)
    keep = lengths > 1e-12
    steps, lengths = steps[keep], lengths[keep]
    headings = np.arctan2(steps[:, 1], steps[:, 0])
    pieces: list[list[float]] = []
    for h, ell in zip(headings, lengths):
        if pieces and abs(math.remainder(h - pieces[-1][0], 2 * math.pi)) < 1e-9:
            pieces[-1][1] += ell
        else:
            pieces.append([float(h), float(ell), 0.0])
    return np.array(pieces, dtype=float).reshape(-1, 3)


def path_between(pieces: np.ndarray, a: float, b: float) -> np.ndarray:
    """The pieces of the path between arc lengths a ≤ b (the end pieces cut)."""
    starts = np.concatenate([[0.0], np.cumsum(pieces[:, 1])[:-1]])
    out = []
    for (h, ell, k), s0 in zip(pieces, starts):
        lo, hi = max(a, s0), min(b, s0 + ell)
        if hi > lo:
            out.append([h + k * (lo - s0), hi - lo, k])
    return np.array(out, dtype=float).reshape(-1, 3)


class _Route:
    """The route, the world, and how far a state rolls along it."""

    def __init__(self, surface, world, route, keep_clear, max_step):
        self.surface, self.world, self.route = surface, world, route
        self.keep_clear, self.max_step = keep_clear, max_step
        self.total = float(np.sum(route[:, 1]))
        self.margin = 2.0 * surface.size  # a turn needs some room before the route fails

    def free_prefix(self, state: RollingState, pieces: np.ndarray) -> tuple[RolledPath | None, float]:
        """The longest collision-free, rollable beginning of ``pieces`` from ``state``: (its dense
        roll, its length), cut ``margin`` before the first collision, a quarter of the body's
        size before the contact leaves the chart."""
        length = float(np.sum(pieces[:, 1]))
        if length <= 0:
            return None, 0.0
        try:
            path = roll_path(self.surface, state, pieces, max_step=self.max_step)
        except DevelopmentFailed as exc:  # the contact reached the chart's edge: a turn there needs no room
            length = exc.s_reached - 0.25 * self.surface.size
            if length <= 0:
                return None, 0.0
            return self.free_prefix(state, path_between(pieces, 0.0, length))
        except NumericalFailure:
            return None, 0.0
        R, t = path.poses()
        cert = self.world.certify_motion(path.x, R, t, clearance=self.keep_clear)
        if cert.ok:
            return path, length
        length = float(path.s[cert.first_bad]) - self.margin
        if length <= 0:
            return None, 0.0
        return self.free_prefix(state, path_between(pieces, 0.0, length))

    def roomiest(self, path: RolledPath, offset: float, lo: float, hi: float, places: int) -> list[float]:
        """Up to ``places`` route arc lengths in [lo, hi], at least two sizes apart, where the
        body rolled along ``path`` (which starts at route arc length ``offset``) has the most
        room, roomiest first."""
        s = offset + path.s
        rows = np.flatnonzero((s >= lo) & (s <= hi))
        if rows.size == 0:
            return []
        rows = rows[:: max(1, rows.size // 200)]
        R, t = path.poses()
        room = self.world.distances(R[rows], t[rows])
        chosen: list[float] = []
        for row in rows[np.argsort(-room, kind="stable")]:
            if len(chosen) == places:
                break
            if all(abs(s[row] - c) >= 2.0 * self.surface.size for c in chosen):
                chosen.append(float(s[row]))
        return chosen


def plan_along_route(surface: Surface, world, route: np.ndarray, start: RollingState, goal: RollingState,
                     reached: Callable[[RollingState], bool], connection: ConnectionOptions, *, keep_clear: float,
                     max_step: float, places: int = 3, max_turns: int = 4,
                     should_stop: Callable[[], bool] | None = None) -> tuple[RoutePlan | None, int]:
    """A certified exact plan along ``route`` (plane pieces from the start's contact to the
    goal's), turning the body at its roomiest places (see the module), and the rolls it took:
    ``(RoutePlan or None, rolls)``."""
    r = _Route(surface, world, route, keep_clear, max_step)
    rolls = 0
    if r.total <= 0:
        return None, rolls
    options = replace(connection, keep_clear=keep_clear, max_step=max_step)
    # The route backwards from the goal: from any of its states, the rest of the route lands on the goal.
    _, back_length = r.free_prefix(goal, reversed_path(route))
    joinable_from = r.total - back_length  # route arc length from which the backward part is free

    def backward_state(s: float) -> RollingState:
        rest = path_between(route, s, r.total)
        return roll_path(surface, goal, reversed_path(rest), max_step=max_step).final_state if len(rest) else goal

    def rolled_to(t: float) -> RollingState:  # the state at route arc length t ≥ s, from the current one
        return roll_path(surface, state, path_between(route, s, t), max_step=max_step).final_state if t > s else state

    def stopped() -> bool:
        return should_stop is not None and should_stop()

    pieces_so_far: list[np.ndarray] = []
    turns: list[float] = []
    state, s = start, 0.0
    while not stopped():
        ahead = path_between(route, s, r.total)
        forward, length = r.free_prefix(state, ahead)
        reach = s + length
        if forward is None:
            return None, rolls
        if reach >= joinable_from:  # join the backward part: the last turn
            for t in r.roomiest(forward, s, max(s, joinable_from), reach, places):
                here = rolled_to(t)
                turn, spent = shortest_connection(surface, world, here, backward_state(t), options,
                                                  should_stop=should_stop)
                rolls += spent
                if turn is None:
                    continue
                pieces = np.vstack(pieces_so_far + [path_between(route, s, t), turn.segments,
                                                    path_between(route, t, r.total)])
                plan = certified_roll(surface, world, start, pieces, clearance=keep_clear, max_step=max_step,
                                      reached=reached)
                if plan is not None:
                    return RoutePlan(pieces, plan, tuple(turns + [t]), rolls), rolls
            return None, rolls
        if len(turns) == max_turns:
            return None, rolls
        # The route cannot be rolled to the backward part from here: turn about the vertical at
        # the roomiest place on the way, the way that then rolls farthest.
        best = None
        for t in r.roomiest(forward, s, s, reach, 1):
            here = rolled_to(t)
            for yaw in _YAWS:
                turned = RollingState(here.u.copy(), here.x.copy(), here.psi + yaw)
                _, farther = r.free_prefix(turned, path_between(route, t, r.total))
                if best is None or t + farther > best[0]:
                    best = (t + farther, t, here, turned)
        if best is None or best[0] <= reach + r.margin:
            return None, rolls
        _, t, here, turned = best
        turn, spent = shortest_connection(surface, world, here, turned, options, should_stop=should_stop)
        rolls += spent
        if turn is None:
            return None, rolls
        pieces_so_far += [path_between(route, s, t), turn.segments]
        turns.append(t)
        state, s = turn.path.final_state, t
    return None, rolls
