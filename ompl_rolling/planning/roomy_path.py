"""A holonomic path γ through the room the workspace has, turning the body in one place.

Where the object cannot simply roll along a route (under a ceiling that limits its tilt,
say), the local plans move it by loops, and a loop of size ρ translates ∝ ρ³, so a metre
of translation costs rolling ∝ 1/ρ²: a route that squeezes past an obstacle costs many
times one around it, and turning the body (Step 2's loops, Δψ ∝ ρ²) costs less where large
loops fit. So γ is chosen for room, with the orientation held:

- On a grid of plane contacts, the body resting with the start's orientation and with the
  goal's: its clearance (the state must be valid, beyond ``margin``) and its *room*
  (:meth:`~ompl_rolling.world.World.clearance_and_room`: the clearance from what a
  horizontal move can come nearer to, and the contact's distance from the bounds).
- Crossing a cell costs its length times ``(ρ / min(room, ρ))²`` with ρ the object's size:
  the rolling that loops of the size the room allows take, relative to loops of size ρ.
- Shortest paths (Dijkstra) from the start in the start's orientation and from the goal in
  the goal's; the turn is at the cell where the cost to it, from it, and of the turn (the
  rotation angle × ρ, times the cell's density) is least.

γ holds the start's contact point on the body and ψ along the first path, turns in place at
that cell, and holds the goal's along the second. The grid, and so γ, depends on the task
alone: no sampling, no time.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from ..kinematics.pose import state_to_pose
from ..kinematics.rolling import RollingState
from ..optimize.connection import rotation_between

#: The grid has at most about this many cells (its cells are at least a tenth of the size).
MAX_CELLS = 6000
#: States γ turns through at the turning cell (ψ and the contact on the body interpolated).
_TURN_STATES = 16
_NEIGHBOURS = ((1, 0), (0, 1), (1, 1), (1, -1))


class _Stopped(Exception):
    """should_stop() said so while the grid was measured."""


def roomy_path(surface, world, start: RollingState, goal: RollingState, margin: float,
               should_stop: Callable[[], bool] = lambda: False) -> list | None:
    """γ from ``start`` to ``goal`` through the roomiest places, turning at one (see the
    module), as a list of states; None if the grid has no free path in either orientation, or
    when ``should_stop()`` (polled every row of the grid: a time limit, Ctrl-C) says so."""
    bounds = world.bounds
    if bounds is None:
        return None
    size = surface.size
    width, depth = bounds.x[1] - bounds.x[0], bounds.y[1] - bounds.y[0]
    cell = max(math.sqrt(width * depth / MAX_CELLS), 0.1 * size)
    nx, ny = max(2, int(width / cell) + 1), max(2, int(depth / cell) + 1)
    gx = np.linspace(bounds.x[0], bounds.x[1], nx)
    gy = np.linspace(bounds.y[0], bounds.y[1], ny)
    X, Y = np.meshgrid(gx, gy, indexing="ij")
    points = np.column_stack([X.ravel(), Y.ravel()])
    to_bounds = np.minimum.reduce([points[:, 0] - bounds.x[0], bounds.x[1] - points[:, 0],
                                   points[:, 1] - bounds.y[0], bounds.y[1] - points[:, 1]])

    def density(state: RollingState) -> np.ndarray:
        """Cost per metre of each cell with the orientation of ``state`` (inf where invalid)."""
        R, offset = state_to_pose(surface, state.u, np.zeros(2), state.psi)  # the pose with the contact at 0
        out = np.empty(len(points))
        for i, p in enumerate(points):
            if i % ny == 0 and should_stop():
                raise _Stopped
            clearance, room = world.clearance_and_room(R, offset + np.array([p[0], p[1], 0.0]))
            room = min(room, to_bounds[i], size)
            out[i] = (size / room) ** 2 if clearance > margin and room > 0 else math.inf
        return out

    def graph(d: np.ndarray):
        rows, cols, weights = [], [], []
        index = np.arange(nx * ny).reshape(nx, ny)
        for di, dj in _NEIGHBOURS:
            a = index[max(0, -di):nx - max(0, di), max(0, -dj):ny - max(0, dj)].ravel()
            b = index[max(0, di):nx - max(0, -di), max(0, dj):ny - max(0, -dj)].ravel()
            step = math.hypot(di * (gx[1] - gx[0]), dj * (gy[1] - gy[0]))
            w = 0.5 * step * (d[a] + d[b])
            free = np.isfinite(w)
            rows.append(a[free])
            cols.append(b[free])
            weights.append(w[free])
        rows, cols, weights = map(np.concatenate, (rows, cols, weights))
        n = nx * ny
        return coo_matrix((weights, (rows, cols)), shape=(n, n)).tocsr()

    def nearest(x) -> int:
        return int(np.argmin(np.sum((points - np.asarray(x)) ** 2, axis=1)))

    try:
        d_start, d_goal = density(start), density(goal)
    except _Stopped:
        return None
    s, g = nearest(start.x), nearest(goal.x)
    if not (math.isfinite(d_start[s]) and math.isfinite(d_goal[g])):
        return None
    cost_from_start, before = dijkstra(graph(d_start), directed=False, indices=s, return_predecessors=True)
    cost_to_goal, after = dijkstra(graph(d_goal), directed=False, indices=g, return_predecessors=True)
    turning_density = np.maximum(d_start, d_goal)
    turn = np.full(len(points), math.inf)
    free = np.isfinite(turning_density)
    turn[free] = rotation_between(surface, start, goal) * size * turning_density[free]
    total = cost_from_start + cost_to_goal + turn
    if not np.isfinite(total).any():
        return None
    k = int(np.argmin(total))

    def cells_from(tree, root: int, leaf: int) -> list[int]:
        cells = [leaf]
        while cells[-1] != root:
            cells.append(int(tree[cells[-1]]))
        return cells

    first = cells_from(before, s, k)[::-1]  # s … k
    second = cells_from(after, g, k)  # k … g
    du = surface.domain.difference(goal.u, start.u)
    dpsi = math.remainder(goal.psi - start.psi, 2 * math.pi)
    turning = [RollingState(surface.domain.wrap(start.u + f * du), points[k].copy(), start.psi + f * dpsi)
               for f in np.linspace(0.0, 1.0, _TURN_STATES + 2)[1:-1]]
    return ([start] + [RollingState(start.u, points[c].copy(), start.psi) for c in first] + turning
            + [RollingState(goal.u, points[c].copy(), goal.psi) for c in second] + [goal])
