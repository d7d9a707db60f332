"""Compiled kernel: the time-optimal speed profile under limits linear in (s̈, ṡ²).

TOPP-RA's two passes (Pham & Pham, "A new approach to time-optimal path parameterization
based on reachability analysis", IEEE T-RO 2018) on one path parameter ``s``: with
``x_i = ṡ²`` at grid point i and ``u_i = s̈`` constant on interval i (so that
``x_{i+1} = x_i + 2 Δ_i u_i``), interval i's constraints are rows ``A u_i + B x_i ≤ C``.

- Backwards, the controllable sets ``K_i = [lo_i, hi_i]``: the x_i from which some u_i keeps
  to interval i's rows and lands in ``K_{i+1}``; ``K_n = {0}`` (rest at the end). Eliminating
  u (Fourier–Motzkin: every pair of an upper and a lower bound on u gives one bound on x)
  gives K_i exactly, without an LP solver.
- Forwards from ``x_0 = 0``, the largest u_i that keeps to the rows at x_i and lands in
  ``K_{i+1}`` (greedy, and time-optimal: Pham & Pham, Theorem 1).

Rows are normalised (``|(A, B)| = 1``) so that one tolerance serves all of them. Everything
a cached kernel calls lives in this file (numba checks a cache against its own file).
"""

import math

import numpy as np
from numba import njit

#: Slack (in the normalised rows' units, x scaled to order one) forgiven to round-off.
_SLACK = 1e-12

OK = 0
INFEASIBLE = 1  # some K_i is empty, or does not contain the rest state at the start


@njit(cache=True)
def _interval_rows(i, delta, Pa, Pb, g, lo_next, hi_next, rows):
    """Rows (A, B, C) of interval i (A u + B x ≤ C, x = x_i), normalised; returns their count.

    Facet f of a sample k's limits is ``Pa[k, f] u + Pb[k, f] x ≤ g[f]``: at sample i as it
    is, at sample i+1 with ``x_{i+1} = x + 2 Δ u``; then ``lo ≤ x + 2 Δ u ≤ hi`` (K_{i+1})."""
    nf = g.shape[0]
    for f in range(nf):
        rows[f, 0], rows[f, 1], rows[f, 2] = Pa[i, f], Pb[i, f], g[f]
        rows[nf + f, 0] = Pa[i + 1, f] + 2.0 * delta * Pb[i + 1, f]
        rows[nf + f, 1], rows[nf + f, 2] = Pb[i + 1, f], g[f]
    m = 2 * nf
    rows[m, 0], rows[m, 1], rows[m, 2] = 2.0 * delta, 1.0, hi_next
    rows[m + 1, 0], rows[m + 1, 1], rows[m + 1, 2] = -2.0 * delta, -1.0, -lo_next
    m += 2
    for r in range(m):
        norm = math.hypot(rows[r, 0], rows[r, 1])
        if norm > 0.0:
            rows[r, 0] /= norm
            rows[r, 1] /= norm
            rows[r, 2] /= norm
    return m


@njit(cache=True)
def _x_range(rows, m, x_max):
    """[lo, hi] of the x in [0, x_max] for which some u meets all m rows (lo > hi: none)."""
    lo, hi = 0.0, x_max
    for p in range(m):
        Ap, Bp, Cp = rows[p, 0], rows[p, 1], rows[p, 2]
        if Ap == 0.0:  # a bound on x alone
            if Bp > 0.0:
                hi = min(hi, (Cp + _SLACK) / Bp)
            elif Bp < 0.0:
                lo = max(lo, (Cp + _SLACK) / Bp)
            elif Cp < -_SLACK:
                return 1.0, 0.0
            continue
        if Ap < 0.0:
            continue
        for q in range(m):  # p bounds u from above, q from below: together they bound x
            Aq = rows[q, 0]
            if not Aq < 0.0:
                continue
            beta = Ap * rows[q, 1] - Aq * Bp
            gamma = Ap * rows[q, 2] - Aq * Cp + _SLACK
            if beta > 1e-300:
                hi = min(hi, gamma / beta)
            elif beta < -1e-300:
                lo = max(lo, gamma / beta)
            elif gamma < 0.0:
                return 1.0, 0.0
    return lo, hi


@njit(cache=True)
def _largest_u(rows, m, x):
    """The largest u that meets every row bounding u from above at x (the row of K_{i+1}'s
    upper end is one, so it is finite)."""
    u = np.inf
    for r in range(m):
        if rows[r, 0] > 0.0:
            u = min(u, (rows[r, 2] - rows[r, 1] * x) / rows[r, 0])
    return u


@njit(cache=True)
def speed_profile(grid, Pa, Pb, g, x_max):
    """Squared speeds x (n,) at the grid points (n,) of the time-optimal profile from rest
    to rest under ``Pa[k] u + Pb[k] x ≤ g`` (one column per facet) and ``x ≤ x_max[k]`` at
    every sample k, each interval's constant u checked at both of its ends.
    Returns ``(status, x)``."""
    n = grid.shape[0]
    x = np.zeros(n)
    lo = np.zeros(n)
    hi = np.zeros(n)
    rows = np.empty((2 * g.shape[0] + 2, 3))
    for i in range(n - 2, -1, -1):
        delta = grid[i + 1] - grid[i]
        m = _interval_rows(i, delta, Pa, Pb, g, lo[i + 1], hi[i + 1], rows)
        lo[i], hi[i] = _x_range(rows, m, x_max[i])
        if lo[i] > hi[i]:
            return INFEASIBLE, x
    if lo[0] > 0.0:
        return INFEASIBLE, x
    for i in range(n - 1):
        delta = grid[i + 1] - grid[i]
        m = _interval_rows(i, delta, Pa, Pb, g, lo[i + 1], hi[i + 1], rows)
        u = _largest_u(rows, m, x[i])
        x[i + 1] = min(max(x[i] + 2.0 * delta * u, lo[i + 1]), hi[i + 1])
    x[n - 1] = 0.0
    return OK, x
