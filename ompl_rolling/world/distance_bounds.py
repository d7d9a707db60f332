"""Rigorous lower bounds on the distance between the rolling body and an obstacle.

GJK on curved shapes stops early and *over*-estimates, and a clearance that certifies a
motion must never be too large. So every distance the world reports is a separating-plane
bound: for any unit ``n``, ``min_{b ∈ obstacle} n·b − max_{a ∈ body} n·a ≤ dist``, at a
start direction (FCL's nearest points) refined by an ascent over directions. Compiled
kernels (numba) for the body's support function (an ellipsoid in closed form, or a
sampled convex hull enlarged by its sampling gap), boxes, cylinders and triangle meshes,
and the body's collision model (:func:`body_model`). :mod:`.collision` is the FCL glue
that calls them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import fcl
import numpy as np
from numba import njit

from ..errors import InvalidInputError
from ..geometry.surface import Ellipsoid, Surface

ELLIPSOID, HULL = 0, 1  # body kinds in the kernels
BOX, CYLINDER, TRIANGLE = 0, 1, 2  # convex pieces in the kernels
_REFINE_STEPS = 24  # steps refining a separating direction (each: a few flops)

# --------------------------------------------------------------------------- kernels
# (A constant argument in a kernel's call of another is typed as a literal, a compilation of
# its own: such calls wrap it, ``np.int64(TRIANGLE)``. Copies go through :func:`_copy`.)

@njit(cache=True)
def _copy(src, dst):
    """dst[:] = src for 1-D arrays of one length (numba's slice assignment compiles its
    shape-mismatch message, seconds of string code, in every process)."""
    for i in range(src.shape[0]):
        dst[i] = src[i]


@njit(cache=True)
def support_value(kind, axes, hull, delta, R, t, n):
    """max over the body at pose (R, t) of n·y, for a unit world direction n."""
    m0 = R[0, 0] * n[0] + R[1, 0] * n[1] + R[2, 0] * n[2]
    m1 = R[0, 1] * n[0] + R[1, 1] * n[1] + R[2, 1] * n[2]
    m2 = R[0, 2] * n[0] + R[1, 2] * n[1] + R[2, 2] * n[2]
    if kind == ELLIPSOID:
        h = math.sqrt((axes[0] * m0) ** 2 + (axes[1] * m1) ** 2 + (axes[2] * m2) ** 2)
    else:
        h = -np.inf
        for i in range(hull.shape[0]):
            v = hull[i, 0] * m0 + hull[i, 1] * m1 + hull[i, 2] * m2
            if v > h:
                h = v
        h += delta
    return t[0] * n[0] + t[1] * n[1] + t[2] * n[2] + h


@njit(cache=True)
def support_point(kind, axes, hull, delta, R, t, n, out):
    """A body point (world) maximising n·y (for the hull: a vertex pushed out by delta)."""
    m = np.empty(3)
    for i in range(3):
        m[i] = R[0, i] * n[0] + R[1, i] * n[1] + R[2, i] * n[2]
    q = np.empty(3)
    if kind == ELLIPSOID:
        h = math.sqrt((axes[0] * m[0]) ** 2 + (axes[1] * m[1]) ** 2 + (axes[2] * m[2]) ** 2)
        for i in range(3):
            q[i] = axes[i] * axes[i] * m[i] / h
    else:
        best, arg = -np.inf, 0
        for k in range(hull.shape[0]):
            v = hull[k, 0] * m[0] + hull[k, 1] * m[1] + hull[k, 2] * m[2]
            if v > best:
                best, arg = v, k
        for i in range(3):
            q[i] = hull[arg, i] + delta * m[i]
    for i in range(3):
        out[i] = R[i, 0] * q[0] + R[i, 1] * q[1] + R[i, 2] * q[2] + t[i]


@njit(cache=True)
def halfspace_distances(kind, axes, hull, delta, R, t, normals, offsets):
    """Signed distances (k,) to half-spaces ``normals[k]·p > offsets[k]`` (unit normals)."""
    out = np.empty(normals.shape[0])
    for k in range(normals.shape[0]):
        out[k] = offsets[k] - support_value(kind, axes, hull, delta, R, t, normals[k])
    return out


@njit(cache=True)
def halfspace_min(kind, axes, hull, delta, R, t, normals, offsets):
    """(smallest signed distance, its index) over half-spaces ``normals[k]·p > offsets[k]`` (unit normals)."""
    best, arg = np.inf, -1
    for k in range(normals.shape[0]):
        v = offsets[k] - support_value(kind, axes, hull, delta, R, t, normals[k])
        if v < best:
            best, arg = v, k
    return best, arg


@njit(cache=True)
def ball_distances(radius, centres, count, hs_index, hs_normals, hs_offsets, box_index, box_centres, box_rotations,
                   box_halves, cyl_index, cyl_centres, cyl_axes, cyl_radii, cyl_halves):
    """Signed distances (N, count) of a ball of ``radius`` at centres (N, 3) to half-spaces
    (``n·p ≥ offset``, unit n), boxes (centre, rotation box to world, half sizes) and
    cylinders (centre, unit axis, radius, half height), each written to its obstacle's column
    (``*_index``): the centre's distance to the obstacle, or minus its depth inside, less the
    radius. Exact, to rounding."""
    out = np.full((centres.shape[0], count), np.inf)
    q = np.empty(3)
    for n in range(centres.shape[0]):
        c = centres[n]
        for k in range(hs_index.shape[0]):
            height = hs_normals[k, 0] * c[0] + hs_normals[k, 1] * c[1] + hs_normals[k, 2] * c[2]
            out[n, hs_index[k]] = hs_offsets[k] - height - radius
        for k in range(box_index.shape[0]):
            outside, inside = 0.0, -np.inf
            for j in range(3):
                local = 0.0
                for i in range(3):
                    local += (c[i] - box_centres[k, i]) * box_rotations[k, i, j]
                q[j] = abs(local) - box_halves[k, j]
                outside += max(q[j], 0.0) ** 2
                inside = max(inside, q[j])
            out[n, box_index[k]] = (math.sqrt(outside) if outside > 0.0 else inside) - radius
        for k in range(cyl_index.shape[0]):
            along = 0.0
            for i in range(3):
                along += (c[i] - cyl_centres[k, i]) * cyl_axes[k, i]
            across = 0.0
            for i in range(3):
                across += (c[i] - cyl_centres[k, i] - along * cyl_axes[k, i]) ** 2
            dr = math.sqrt(across) - cyl_radii[k]
            dz = abs(along) - cyl_halves[k]
            if dr > 0.0 or dz > 0.0:
                out[n, cyl_index[k]] = math.hypot(max(dr, 0.0), max(dz, 0.0)) - radius
            else:
                out[n, cyl_index[k]] = max(dr, dz) - radius
    return out


@njit(cache=True)
def _unit(v):
    norm = math.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2)
    out = np.empty(3)
    if norm == 0.0 or not math.isfinite(norm):
        out[:] = np.nan
        return out
    for i in range(3):
        out[i] = v[i] / norm
    return out


@njit(cache=True)
def _closest_on_triangle(a, b, c, p, out):
    """Closest point of triangle abc to p (Ericson, Real-Time Collision Detection §5.1.5).

    Written with scalars: temporaries would be heap arrays in this inner loop."""
    ab0, ab1, ab2 = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    ac0, ac1, ac2 = c[0] - a[0], c[1] - a[1], c[2] - a[2]
    ap0, ap1, ap2 = p[0] - a[0], p[1] - a[1], p[2] - a[2]
    d1 = ab0 * ap0 + ab1 * ap1 + ab2 * ap2
    d2 = ac0 * ap0 + ac1 * ap1 + ac2 * ap2
    if d1 <= 0.0 and d2 <= 0.0:
        out[0], out[1], out[2] = a[0], a[1], a[2]
        return
    bp0, bp1, bp2 = p[0] - b[0], p[1] - b[1], p[2] - b[2]
    d3 = ab0 * bp0 + ab1 * bp1 + ab2 * bp2
    d4 = ac0 * bp0 + ac1 * bp1 + ac2 * bp2
    if d3 >= 0.0 and d4 <= d3:
        out[0], out[1], out[2] = b[0], b[1], b[2]
        return
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v = d1 / (d1 - d3)
        out[0], out[1], out[2] = a[0] + v * ab0, a[1] + v * ab1, a[2] + v * ab2
        return
    cp0, cp1, cp2 = p[0] - c[0], p[1] - c[1], p[2] - c[2]
    d5 = ab0 * cp0 + ab1 * cp1 + ab2 * cp2
    d6 = ac0 * cp0 + ac1 * cp1 + ac2 * cp2
    if d6 >= 0.0 and d5 <= d6:
        out[0], out[1], out[2] = c[0], c[1], c[2]
        return
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        w = d2 / (d2 - d6)
        out[0], out[1], out[2] = a[0] + w * ac0, a[1] + w * ac1, a[2] + w * ac2
        return
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        out[0], out[1], out[2] = b[0] + w * (c[0] - b[0]), b[1] + w * (c[1] - b[1]), b[2] + w * (c[2] - b[2])
        return
    denom = 1.0 / (va + vb + vc)
    v = vb * denom
    w = vc * denom
    out[0], out[1], out[2] = a[0] + ab0 * v + ac0 * w, a[1] + ab1 * v + ac1 * w, a[2] + ab2 * v + ac2 * w


# Convex obstacle pieces, packed in P (float64):
#   box:      [centre (3), rotation B row-major (9), half sizes (3)]
#   cylinder: [centre (3), unit axis (3), radius, half height]
#   triangle: [vertex a (3), vertex b (3), vertex c (3)]

@njit(cache=True)
def _convex_min(otype, P, n):
    """min over the piece of n·p, for a unit n."""
    if otype == TRIANGLE:
        return min(P[0] * n[0] + P[1] * n[1] + P[2] * n[2],
                   min(P[3] * n[0] + P[4] * n[1] + P[5] * n[2], P[6] * n[0] + P[7] * n[1] + P[8] * n[2]))
    s = P[0] * n[0] + P[1] * n[1] + P[2] * n[2]
    if otype == BOX:
        for i in range(3):
            s -= P[12 + i] * abs(P[3 + i] * n[0] + P[6 + i] * n[1] + P[9 + i] * n[2])
    else:
        na = P[3] * n[0] + P[4] * n[1] + P[5] * n[2]
        s -= P[7] * abs(na) + P[6] * math.sqrt(max(0.0, 1.0 - na * na))
    return s


@njit(cache=True)
def _convex_project(otype, P, p, out):
    """Closest point of the piece to p."""
    if otype == TRIANGLE:
        _closest_on_triangle(P[0:3], P[3:6], P[6:9], p, out)
        return
    d = np.empty(3)
    for i in range(3):
        d[i] = p[i] - P[i]
    if otype == BOX:
        loc = np.empty(3)
        for i in range(3):
            v = P[3 + i] * d[0] + P[6 + i] * d[1] + P[9 + i] * d[2]
            loc[i] = min(max(v, -P[12 + i]), P[12 + i])
        for i in range(3):
            out[i] = P[i] + P[3 + 3 * i] * loc[0] + P[4 + 3 * i] * loc[1] + P[5 + 3 * i] * loc[2]
    else:  # a disc × a segment: project on each factor
        s = P[3] * d[0] + P[4] * d[1] + P[5] * d[2]
        w = np.empty(3)
        for i in range(3):
            w[i] = d[i] - s * P[3 + i]
        wn = math.sqrt(w[0] ** 2 + w[1] ** 2 + w[2] ** 2)
        scale = 1.0 if wn <= P[6] else P[6] / wn
        s = min(max(s, -P[7]), P[7])
        for i in range(3):
            out[i] = P[i] + s * P[3 + i] + scale * w[i]


@njit(cache=True)
def _normalise_into(v, out) -> bool:
    """out = v / |v|; False (out untouched) when v is zero or not finite."""
    norm = math.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2)
    if not (norm > 0.0 and math.isfinite(norm)):
        return False
    for i in range(3):
        out[i] = v[i] / norm
    return True


@njit(cache=True)
def convex_lower_bound(kind, axes, hull, delta, R, t, otype, P, candidates, enough, n_out):
    """Separating-plane lower bound on dist(body, convex piece): max over directions n of
    ``min_piece n·p − max_body n·y`` (valid for *any* unit n). Returns as soon as the
    bound reaches ``enough`` (the caller needs no better: another piece is nearer).

    Returns (bound, gap): ``gap`` is the smallest distance seen between a body support
    point and its nearest piece point, an upper bound on the distance for exact bodies
    (inf if none was computed), so ``gap − bound`` measures how tight the bound is.
    The bound's direction is written to ``n_out``.

    Starts from the best of ``candidates`` (k, 3) (non-unit or nan rows allowed) and of
    the direction from the body centre to its nearest piece point (exact for a sphere),
    then ascends: step towards the direction from the body's support point to its
    nearest piece point (the optimum is that map's fixed point), halving the step when
    the bound does not improve (near a vertex the plain iteration oscillates).
    """
    p = np.empty(3)
    q = np.empty(3)
    n = np.empty(3)
    trial = np.empty(3)
    target = np.empty(3)
    _convex_project(otype, P, t, q)
    best = -np.inf
    for k in range(candidates.shape[0] + 1):
        if k == candidates.shape[0]:
            for i in range(3):
                p[i] = q[i] - t[i]
            ok = _normalise_into(p, trial)
        else:
            ok = _normalise_into(candidates[k], trial)
        if ok:
            v = _convex_min(otype, P, trial) - support_value(kind, axes, hull, delta, R, t, trial)
            if v > best:
                best = v
                _copy(trial, n)
                if best >= enough:
                    _copy(n, n_out)
                    return best, np.inf
    if not math.isfinite(best):  # no direction at all: the centre is on the piece
        n_out[:] = np.nan
        return 0.0, 0.0
    _copy(n, n_out)
    upper = np.inf
    if best >= enough:
        return best, upper
    step = 1.0
    have_target = False
    for _ in range(_REFINE_STEPS):
        if not have_target:
            support_point(kind, axes, hull, delta, R, t, n, p)
            _convex_project(otype, P, p, q)
            gap = math.sqrt((q[0] - p[0]) ** 2 + (q[1] - p[1]) ** 2 + (q[2] - p[2]) ** 2)
            upper = min(upper, gap)
            if gap <= 1e-300 or gap - best <= 1e-13:  # support point inside, or bound tight
                break
            for i in range(3):
                target[i] = (q[i] - p[i]) / gap
            have_target = True
        for i in range(3):
            p[i] = n[i] + step * (target[i] - n[i])
        if not _normalise_into(p, trial):
            break
        lb = _convex_min(otype, P, trial) - support_value(kind, axes, hull, delta, R, t, trial)
        if lb > best:
            best = lb
            _copy(trial, n)
            if best >= enough:
                break
            have_target = False
            step = min(1.0, 2.0 * step)
        else:
            step *= 0.5
            if step < 1e-6:
                break
    _copy(n, n_out)
    return best, upper


#: A convex pair's bound is refined until it is within this (m) of the smallest support-point gap
#: seen (the true distance lies between them, for an exact body) ...
TIGHT = 1e-9
#: ... or for this many ascents of :func:`convex_lower_bound`, each from the last one's direction.
_TIGHT_ROUNDS = 16


@njit(cache=True)
def tight_convex_bound(kind, axes, hull, delta, R, t, otype, P, enough, n_out):
    """:func:`convex_lower_bound` from the body centre's direction alone, restarted from its own
    direction until within :data:`TIGHT` of the gap, at least ``enough`` or ≤ 0 (touching):
    ``(bound, settled)``, ``settled`` False when the rounds ran out first (near a box's edge the
    ascent creeps: there FCL's nearest points are the better start). Random ellipsoid–box and
    –cylinder pairs take 2 rounds on average."""
    start = np.full((1, 3), np.nan)
    best = -np.inf
    for _ in range(_TIGHT_ROUNDS):
        v, gap = convex_lower_bound(kind, axes, hull, delta, R, t, otype, P, start, enough, n_out)
        best = max(best, v)
        if v >= enough or v <= 0.0 or not gap - v > TIGHT or not math.isfinite(n_out[0]):
            return best, True
        _copy(n_out, start[0])
    return best, False


@njit(cache=True)
def pose_distances(kind, axes, hull, delta, radius, R, t, hs_normals, hs_offsets, otypes, params):
    """Distance bounds of an exact body (ellipsoid kind, bounding radius ``radius``) at poses R (N, 3, 3),
    t (N, 3) to half-spaces and convex pieces (``otypes`` (m,), packed ``params`` (m, 15)):
    ``(bounds (N,), resolved (N,))``, each the least over the obstacles, a piece skipped when
    its distance from the body centre less ``radius`` is no nearer than the least so far.
    ``resolved`` is False where a piece's bound is ≤ 0 (touching, penetrating or within the
    bound's slack, which FCL's signed distance tells apart) or not settled: the caller asks
    FCL there; and where the pose is not finite (nan)."""
    N = t.shape[0]
    out = np.empty(N)
    resolved = np.ones(N, dtype=np.bool_)
    q = np.empty(3)
    n = np.empty(3)
    for i in range(N):
        finite = True
        for j in range(3):
            finite = finite and math.isfinite(t[i, j])
            for m in range(3):
                finite = finite and math.isfinite(R[i, j, m])
        if not finite:
            out[i], resolved[i] = np.nan, False
            continue
        best = halfspace_min(kind, axes, hull, delta, R[i], t[i], hs_normals, hs_offsets)[0]
        for k in range(otypes.shape[0]):
            if best <= 0.0:
                break
            _convex_project(otypes[k], params[k], t[i], q)
            if math.sqrt((q[0] - t[i, 0]) ** 2 + (q[1] - t[i, 1]) ** 2 + (q[2] - t[i, 2]) ** 2) - radius >= best:
                continue
            v, settled = tight_convex_bound(kind, axes, hull, delta, R[i], t[i], otypes[k], params[k], best, n)
            if v < best:
                best = v
                if best <= 0.0 or not settled:
                    resolved[i] = False
        out[i] = best
    return out, resolved


@njit(cache=True)
def _ellipsoid_point_direction(axes, R, t, v, out) -> bool:
    """World unit direction from the ellipsoid's nearest point to the point v, into out;
    False if v is not outside.

    Nearest point ``q_i = a_i² y_i / (a_i² + λ)`` (y = v in the body frame), λ > 0 the
    root of ``F(λ) = Σ (a_i y_i / (a_i² + λ))² − 1``: F is convex and decreasing, so
    Newton from λ = 0 approaches the root monotonically from below.
    """
    y = np.empty(3)
    for i in range(3):
        y[i] = R[0, i] * (v[0] - t[0]) + R[1, i] * (v[1] - t[1]) + R[2, i] * (v[2] - t[2])
    if (y[0] / axes[0]) ** 2 + (y[1] / axes[1]) ** 2 + (y[2] / axes[2]) ** 2 <= 1.0:
        return False
    lam = 0.0
    for _ in range(100):
        F = -1.0
        dF = 0.0
        for i in range(3):
            d = axes[i] * axes[i] + lam
            F += (axes[i] * y[i] / d) ** 2
            dF -= 2.0 * (axes[i] * y[i]) ** 2 / d ** 3
        if F <= 1e-15 or dF == 0.0:
            break
        lam -= F / dF
    for i in range(3):
        y[i] -= axes[i] * axes[i] * y[i] / (axes[i] * axes[i] + lam)  # y - q: along the outward normal
    norm = math.sqrt(y[0] ** 2 + y[1] ** 2 + y[2] ** 2)
    if not norm > 0.0:
        return False
    for i in range(3):
        out[i] = (R[i, 0] * y[0] + R[i, 1] * y[1] + R[i, 2] * y[2]) / norm
    return True


@njit(cache=True)
def _triangle_feature_bound(axes, R, t, tri, piece, n_out):
    """Lower bound on dist(ellipsoid, triangle) from the separating directions of its
    vertices and edges: the direction at the nearest point of the nearest feature is
    exact, so this is tight where the plain ascent converges slowly (edge or vertex
    nearest, where the bound is not smooth)."""
    best = -np.inf
    n = np.empty(3)
    x = np.empty(3)
    hull = np.zeros((1, 3))
    for k in range(3):
        if _ellipsoid_point_direction(axes, R, t, tri[k], n):
            v = _convex_min(np.int64(TRIANGLE), piece, n) - support_value(np.int64(ELLIPSOID), axes, hull, 0.0, R, t, n)
            if v > best:
                best = v
                _copy(n, n_out)
    for k in range(3):
        a = tri[k]
        b = tri[(k + 1) % 3]
        # The distance to the ellipsoid is convex along the edge: bisect on the sign of its
        # derivative (b − a)·n(s), n the outward direction at the point s.
        lo, hi = 0.0, 1.0
        found = False
        for _ in range(40):
            s = 0.5 * (lo + hi)
            for i in range(3):
                x[i] = a[i] + s * (b[i] - a[i])
            if not _ellipsoid_point_direction(axes, R, t, x, n):
                break  # the edge enters the body: the bound will be ≤ 0 anyway
            found = True
            if (b[0] - a[0]) * n[0] + (b[1] - a[1]) * n[1] + (b[2] - a[2]) * n[2] > 0.0:
                hi = s
            else:
                lo = s
        if found:
            v = _convex_min(np.int64(TRIANGLE), piece, n) - support_value(np.int64(ELLIPSOID), axes, hull, 0.0, R, t, n)
            if v > best:
                best = v
                _copy(n, n_out)
    return best


@njit(cache=True)
def mesh_lower_bound(kind, axes, hull, delta, R, t, tris, centres, radii, enough):
    """Lower bound on dist(body, triangles); stops refining at ``enough``.

    Each triangle first gets a cheap bound: its bounding sphere against the body's
    support towards it. The most promising triangle is evaluated first, so that the
    others are skipped as soon as their cheap bound reaches the running minimum
    (their distance is then no smaller). An evaluated triangle gets
    :func:`convex_lower_bound` from its face normal and (ellipsoids) the body
    normal nearest to it in the metric where the body is the unit ball.
    """
    n_tris = tris.shape[0]
    cheap = np.empty(n_tris)
    cw = np.empty(3)
    direction = np.empty(3)
    first = 0
    for f in range(n_tris):
        for i in range(3):
            cw[i] = centres[f, i] - t[i]
        if _normalise_into(cw, direction):
            dc = math.sqrt(cw[0] ** 2 + cw[1] ** 2 + cw[2] ** 2)
            reach = support_value(kind, axes, hull, delta, R, t, direction) - (
                t[0] * direction[0] + t[1] * direction[1] + t[2] * direction[2])
            cheap[f] = dc - radii[f] - reach
        else:
            cheap[f] = -np.inf
        if cheap[f] < cheap[first]:
            first = f
    cand = np.empty((2, 3))
    w = np.empty((3, 3))
    zero = np.zeros(3)
    piece = np.empty(9)
    n_tri = np.empty(3)
    n_feat = np.empty(3)
    plane = np.full(3, np.nan)  # separating direction of the nearest triangle so far
    plane_support = 0.0
    best = enough
    for step in range(n_tris + 1):
        f = first if step == 0 else step - 1
        if (step > 0 and f == first) or cheap[f] >= best:
            continue
        tri = tris[f]
        if step > 0 and math.isfinite(plane[0]):
            # That plane separates this triangle too, by at least this much.
            lo = min(tri[0, 0] * plane[0] + tri[0, 1] * plane[1] + tri[0, 2] * plane[2],
                     min(tri[1, 0] * plane[0] + tri[1, 1] * plane[1] + tri[1, 2] * plane[2],
                         tri[2, 0] * plane[0] + tri[2, 1] * plane[1] + tri[2, 2] * plane[2]))
            if lo - plane_support >= best:
                continue
        for k in range(3):
            for i in range(3):
                piece[3 * k + i] = tri[k, i]
        e1 = tri[1] - tri[0]
        e2 = tri[2] - tri[0]
        cand[0, 0] = e1[1] * e2[2] - e1[2] * e2[1]
        cand[0, 1] = e1[2] * e2[0] - e1[0] * e2[2]
        cand[0, 2] = e1[0] * e2[1] - e1[1] * e2[0]
        towards = (cand[0, 0] * (centres[f, 0] - t[0]) + cand[0, 1] * (centres[f, 1] - t[1])
                   + cand[0, 2] * (centres[f, 2] - t[2]))
        if towards < 0.0:  # orient the face normal from the body towards the triangle
            for i in range(3):
                cand[0, i] = -cand[0, i]
        cand[1, :] = np.nan
        if kind == ELLIPSOID:
            for k in range(3):
                for i in range(3):
                    w[k, i] = (R[0, i] * (tri[k, 0] - t[0]) + R[1, i] * (tri[k, 1] - t[1])
                               + R[2, i] * (tri[k, 2] - t[2])) / axes[i]
            _closest_on_triangle(w[0], w[1], w[2], zero, cw)
            for i in range(3):
                cw[i] /= axes[i]
            for i in range(3):
                cand[1, i] = R[i, 0] * cw[0] + R[i, 1] * cw[1] + R[i, 2] * cw[2]
        v, upper = convex_lower_bound(kind, axes, hull, delta, R, t, np.int64(TRIANGLE), piece, cand, best, n_tri)
        if kind == ELLIPSOID and v < best and upper - v > 1e-9:  # ascent not tight to 1 nm
            vf = _triangle_feature_bound(axes, R, t, tri, piece, n_feat)
            if vf > v:
                v = vf
                _copy(n_feat, n_tri)
        if v < best:
            best = v
            if math.isfinite(n_tri[0]):
                _copy(n_tri, plane)
                plane_support = support_value(kind, axes, hull, delta, R, t, plane)
    return best


@njit(cache=True)
def inside_mesh(p, tris, lo, hi):
    """Whether p is inside a closed triangle mesh: parity of the crossings of a ray.

    The ray direction is fixed and generic, so that it meets no edge of a
    practical mesh exactly (Möller–Trumbore intersection).
    """
    for i in range(3):
        if p[i] < lo[i] or p[i] > hi[i]:
            return False
    d = np.array([0.5395, 0.6073, 0.5833])
    d /= math.sqrt(d @ d)
    count = 0
    for f in range(tris.shape[0]):
        e1 = tris[f, 1] - tris[f, 0]
        e2 = tris[f, 2] - tris[f, 0]
        h = np.cross(d, e2)
        a = e1 @ h
        if abs(a) < 1e-300:
            continue
        s = p - tris[f, 0]
        u = (s @ h) / a
        if u < 0.0 or u > 1.0:
            continue
        qv = np.cross(s, e1)
        v = (d @ qv) / a
        if v < 0.0 or u + v > 1.0:
            continue
        if (e2 @ qv) / a > 0.0:
            count += 1
    return count % 2 == 1


# --------------------------------------------------------------------------- the body

@dataclass(frozen=True)
class BodyModel:
    """Collision model of the rolling object (body frame)."""

    kind: int
    axes: np.ndarray  # (3,) semi-axes (ellipsoid kind), else zeros
    hull: np.ndarray  # (k, 3) hull vertices (hull kind), else one zero row
    hull_margin: float  # sampling gap added to the hull's support (m)
    bounding_radius: float  # largest distance of a body point from the body origin (m)
    min_height: float  # smallest height of the body resting on the plane, over orientations (m)
    geometry: object  # the FCL geometry

    @property
    def exact(self) -> bool:
        return self.kind == ELLIPSOID


def body_model(surface: Surface, samples: int = 40) -> BodyModel:
    if isinstance(surface, Ellipsoid):
        axes = np.array(surface.semi_axes, dtype=float)
        if np.ptp(axes) == 0.0:
            geometry = fcl.Sphere(float(axes[0]))
        else:
            geometry = fcl.Ellipsoid(*map(float, axes))
        return BodyModel(ELLIPSOID, axes, np.zeros((1, 3)), 0.0, float(axes.max()), 2.0 * float(axes.min()), geometry)
    if not isinstance(surface, Surface):
        raise InvalidInputError("surface", type(surface).__name__, "expected an ompl_rolling Surface")
    import trimesh

    def points(n):  # on a grid of every chart of the atlas: together they cover the surface
        out = []
        for chart in surface.atlas:
            lo, hi = np.array(chart.domain.lower), np.array(chart.domain.upper)
            axes_ = [np.linspace(lo[c], hi[c], n, endpoint=not chart.domain.periodic[c]) for c in range(2)]
            out.append(chart.point(np.stack(np.meshgrid(*axes_, indexing="ij"), axis=-1).reshape(-1, 2)))
        return np.concatenate(out)

    hull = trimesh.convex.convex_hull(points(samples))
    # The hull of samples lies inside the surface; the gap, measured on samples 2.5
    # times denser and doubled for the peaks between them, is added to its support.
    dense = points(int(2.5 * samples))
    planes = hull.face_normals
    offsets = np.einsum("ij,ij->i", planes, hull.triangles[:, 0])
    outside = 0.0
    for rows in range(0, len(dense), 1024):  # (in blocks: all at once is an array of GBs for an atlas)
        outside = max(outside, float(np.max(dense[rows:rows + 1024] @ planes.T - offsets)))
    margin = 2.0 * outside + 1e-9 * surface.size
    vertices = np.ascontiguousarray(hull.vertices, dtype=float)
    widths = vertices @ planes.T
    min_height = float(np.min(widths.max(axis=0) - widths.min(axis=0)))
    faces = np.asarray(hull.faces, dtype=np.int64)
    geometry = fcl.Convex(vertices, len(faces), np.hstack([np.full((len(faces), 1), 3), faces]).ravel())
    radius = float(np.max(np.linalg.norm(vertices, axis=1))) + margin
    return BodyModel(HULL, np.zeros(3), vertices, margin, radius, min_height, geometry)
