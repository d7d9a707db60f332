"""The rolling object among obstacles: distances, collision tests and certified motions.

FCL (python-fcl) supplies the broadphase (``DynamicAABBTreeCollisionManager``
instances of the static obstacles), the intersection tests, and for each nearby box or cylinder a
distance with its nearest points. Added here:

- **Half-spaces** in closed form, ``offset − max_body n·y`` from the body's support
  function: exact and signed. (python-fcl 0.7.0.11 segfaults on any ``distance``
  query involving ``fcl.Halfspace``, and its AABB is unbounded anyway.)
- **A rigorous lower bound on every distance.** GJK on curved shapes stops early and
  *over*-estimates: ellipsoid distances were measured up to 1e-4 m too large. A
  clearance used to certify a motion must never be too large, so each distance is a
  separating-plane bound: for any unit ``n``,
  ``min_{b ∈ obstacle} n·b − max_{a ∈ body} n·a ≤ dist(body, obstacle)``, at FCL's
  nearest-point direction refined by an ascent over directions. Measured against
  independent minimisations: exact (to round-off) for a sphere against every obstacle
  kind and for an ellipsoid against half-spaces and meshes; for an ellipsoid against
  boxes and cylinders never more than 1e-6 m below the true distance (median 3e-14 m).
- **Mesh distances** from a compiled triangle kernel (FCL's ellipsoid–mesh distance
  took 0.3 ms for 1280 triangles), with its own culling; closed meshes are solids.

The body's geometry is exact for spheres and ellipsoids (``fcl.Sphere``,
``fcl.Ellipsoid``); any other surface is the convex hull of chart samples,
enlarged in the bounds by the sampling gap ``hull_margin``.

FCL's continuous collision is not used: it does not support ellipsoids. A motion is
certified instead from clearances (:meth:`World.certify`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import fcl
import numpy as np
from numba import njit

from ..errors import InvalidInputError
from ..geometry.surface import Ellipsoid, Surface
from .obstacles import Box, Cylinder, HalfSpace, Mesh, real, vector

__all__ = ["Certification", "PlaneBounds", "World"]

_ELLIPSOID, _HULL = 0, 1  # body kinds in the kernels
_BOX, _CYLINDER, _TRIANGLE = 0, 1, 2  # convex pieces in the kernels
_REFINE_STEPS = 24  # steps refining a separating direction (each: a few flops)


# --------------------------------------------------------------------------- plane bounds

@dataclass(frozen=True)
class PlaneBounds:
    """Rectangle ``x[0] ≤ x ≤ x[1]``, ``y[0] ≤ y ≤ y[1]`` for the contact point on the plane (m)."""

    x: tuple[float, float]
    y: tuple[float, float]

    def __post_init__(self):
        for axis in ("x", "y"):
            lo, hi = vector(axis, getattr(self, axis), 2)
            if not lo < hi:
                raise InvalidInputError(axis, [lo, hi], "expected [lo, hi] with lo < hi")
            object.__setattr__(self, axis, (lo, hi))

    def contains(self, xy) -> bool:
        """Whether the plane point xy (2,) is inside (boundary included)."""
        x, y = float(xy[0]), float(xy[1])
        return self.x[0] <= x <= self.x[1] and self.y[0] <= y <= self.y[1]


# --------------------------------------------------------------------------- certification

@dataclass(frozen=True)
class Certification:
    """Outcome of :meth:`World.certify`.

    Attributes
    ----------
    ok : every sample is collision free and every motion between consecutive samples
        is certified.
    first_bad : index of the first sample in collision, or of the first step
        ``i → i+1`` that could not be certified; None when ``ok``.
    min_distance : smallest distance bound (m) among the samples evaluated (the
        adaptive method skips samples inside certified runs).
    reason : one line for messages.
    clearance : lower bound (m) on the clearance over the whole motion when ``ok``
        (what the certified runs prove: at least the clearance asked for), else nan.
    queries : distance queries made.
    """

    ok: bool
    first_bad: int | None
    min_distance: float
    reason: str
    clearance: float = math.nan
    queries: int = 0


# --------------------------------------------------------------------------- kernels

@njit(cache=True)
def _support_value(kind, axes, hull, delta, R, t, n):
    """max over the body at pose (R, t) of n·y, for a unit world direction n."""
    m0 = R[0, 0] * n[0] + R[1, 0] * n[1] + R[2, 0] * n[2]
    m1 = R[0, 1] * n[0] + R[1, 1] * n[1] + R[2, 1] * n[2]
    m2 = R[0, 2] * n[0] + R[1, 2] * n[1] + R[2, 2] * n[2]
    if kind == _ELLIPSOID:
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
def _support_point(kind, axes, hull, delta, R, t, n, out):
    """A body point (world) maximising n·y (for the hull: a vertex pushed out by delta)."""
    m = np.empty(3)
    for i in range(3):
        m[i] = R[0, i] * n[0] + R[1, i] * n[1] + R[2, i] * n[2]
    q = np.empty(3)
    if kind == _ELLIPSOID:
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
def _halfspace_min(kind, axes, hull, delta, R, t, normals, offsets):
    """(smallest signed distance, its index) over half-spaces ``normals[k]·p > offsets[k]`` (unit normals)."""
    best, arg = np.inf, -1
    for k in range(normals.shape[0]):
        v = offsets[k] - _support_value(kind, axes, hull, delta, R, t, normals[k])
        if v < best:
            best, arg = v, k
    return best, arg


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
    if otype == _TRIANGLE:
        return min(P[0] * n[0] + P[1] * n[1] + P[2] * n[2],
                   min(P[3] * n[0] + P[4] * n[1] + P[5] * n[2], P[6] * n[0] + P[7] * n[1] + P[8] * n[2]))
    s = P[0] * n[0] + P[1] * n[1] + P[2] * n[2]
    if otype == _BOX:
        for i in range(3):
            s -= P[12 + i] * abs(P[3 + i] * n[0] + P[6 + i] * n[1] + P[9 + i] * n[2])
    else:
        na = P[3] * n[0] + P[4] * n[1] + P[5] * n[2]
        s -= P[7] * abs(na) + P[6] * math.sqrt(max(0.0, 1.0 - na * na))
    return s


@njit(cache=True)
def _convex_project(otype, P, p, out):
    """Closest point of the piece to p."""
    if otype == _TRIANGLE:
        _closest_on_triangle(P[0:3], P[3:6], P[6:9], p, out)
        return
    d = np.empty(3)
    for i in range(3):
        d[i] = p[i] - P[i]
    if otype == _BOX:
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
def _convex_lower_bound(kind, axes, hull, delta, R, t, otype, P, candidates, enough, n_out):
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
            v = _convex_min(otype, P, trial) - _support_value(kind, axes, hull, delta, R, t, trial)
            if v > best:
                best = v
                n[:] = trial
                if best >= enough:
                    n_out[:] = n
                    return best, np.inf
    if not math.isfinite(best):  # no direction at all: the centre is on the piece
        n_out[:] = np.nan
        return 0.0, 0.0
    n_out[:] = n
    upper = np.inf
    if best >= enough:
        return best, upper
    step = 1.0
    have_target = False
    for _ in range(_REFINE_STEPS):
        if not have_target:
            _support_point(kind, axes, hull, delta, R, t, n, p)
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
        lb = _convex_min(otype, P, trial) - _support_value(kind, axes, hull, delta, R, t, trial)
        if lb > best:
            best = lb
            n[:] = trial
            if best >= enough:
                break
            have_target = False
            step = min(1.0, 2.0 * step)
        else:
            step *= 0.5
            if step < 1e-6:
                break
    n_out[:] = n
    return best, upper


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
            v = _convex_min(_TRIANGLE, piece, n) - _support_value(_ELLIPSOID, axes, hull, 0.0, R, t, n)
            if v > best:
                best = v
                n_out[:] = n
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
            v = _convex_min(_TRIANGLE, piece, n) - _support_value(_ELLIPSOID, axes, hull, 0.0, R, t, n)
            if v > best:
                best = v
                n_out[:] = n
    return best


@njit(cache=True)
def _mesh_lower_bound(kind, axes, hull, delta, R, t, tris, centres, radii, enough):
    """Lower bound on dist(body, triangles); stops refining at ``enough``.

    Each triangle first gets a cheap bound: its bounding sphere against the body's
    support towards it. The most promising triangle is evaluated first, so that the
    others are skipped as soon as their cheap bound reaches the running minimum
    (their distance is then no smaller). An evaluated triangle gets
    :func:`_convex_lower_bound` from its face normal and (ellipsoids) the body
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
            reach = _support_value(kind, axes, hull, delta, R, t, direction) - (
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
        if kind == _ELLIPSOID:
            for k in range(3):
                for i in range(3):
                    w[k, i] = (R[0, i] * (tri[k, 0] - t[0]) + R[1, i] * (tri[k, 1] - t[1])
                               + R[2, i] * (tri[k, 2] - t[2])) / axes[i]
            _closest_on_triangle(w[0], w[1], w[2], zero, cw)
            for i in range(3):
                cw[i] /= axes[i]
            for i in range(3):
                cand[1, i] = R[i, 0] * cw[0] + R[i, 1] * cw[1] + R[i, 2] * cw[2]
        v, upper = _convex_lower_bound(kind, axes, hull, delta, R, t, _TRIANGLE, piece, cand, best, n_tri)
        if kind == _ELLIPSOID and v < best and upper - v > 1e-9:  # ascent not tight to 1 nm
            vf = _triangle_feature_bound(axes, R, t, tri, piece, n_feat)
            if vf > v:
                v = vf
                n_tri[:] = n_feat
        if v < best:
            best = v
            if math.isfinite(n_tri[0]):
                plane[:] = n_tri
                plane_support = _support_value(kind, axes, hull, delta, R, t, plane)
    return best


@njit(cache=True)
def _inside_mesh(p, tris, lo, hi):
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
class _Body:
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
        return self.kind == _ELLIPSOID


def _body_of(surface: Surface, samples: int = 40) -> _Body:
    if isinstance(surface, Ellipsoid):
        axes = np.array(surface.semi_axes, dtype=float)
        if np.ptp(axes) == 0.0:
            geometry = fcl.Sphere(float(axes[0]))
        else:
            geometry = fcl.Ellipsoid(*map(float, axes))
        return _Body(_ELLIPSOID, axes, np.zeros((1, 3)), 0.0, float(axes.max()), 2.0 * float(axes.min()), geometry)
    if not isinstance(surface, Surface):
        raise InvalidInputError("surface", type(surface).__name__, "expected an ompl_rolling Surface")
    import trimesh

    def grid(n):
        lo, hi = np.array(surface.domain.lower), np.array(surface.domain.upper)
        axes_ = [np.linspace(lo[c], hi[c], n, endpoint=not surface.domain.periodic[c]) for c in range(2)]
        return np.stack(np.meshgrid(*axes_, indexing="ij"), axis=-1).reshape(-1, 2)

    hull = trimesh.convex.convex_hull(surface.point(grid(samples)))
    # The hull of samples lies inside the surface; the gap, measured on samples 2.5
    # times denser and doubled for the peaks between them, is added to its support.
    dense = surface.point(grid(int(2.5 * samples)))
    planes = hull.face_normals
    offsets = np.einsum("ij,ij->i", planes, hull.triangles[:, 0])
    outside = float(np.max(dense @ planes.T - offsets, initial=0.0))
    margin = 2.0 * outside + 1e-9 * surface.size
    vertices = np.ascontiguousarray(hull.vertices, dtype=float)
    widths = vertices @ planes.T
    min_height = float(np.min(widths.max(axis=0) - widths.min(axis=0)))
    faces = np.asarray(hull.faces, dtype=np.int64)
    geometry = fcl.Convex(vertices, len(faces), np.hstack([np.full((len(faces), 1), 3), faces]).ravel())
    radius = float(np.max(np.linalg.norm(vertices, axis=1))) + margin
    return _Body(_HULL, np.zeros(3), vertices, margin, radius, min_height, geometry)


# --------------------------------------------------------------------------- the world

@dataclass(frozen=True)
class _Entry:
    """One obstacle as the queries see it."""

    spec: object
    name: str
    kind: str
    fcl_object: object | None  # None for half-spaces
    params: np.ndarray | None = None  # packed box/cylinder parameters (kernels)
    triangles: np.ndarray | None = None  # (m, 3, 3) mesh triangles
    centres: np.ndarray | None = None
    radii: np.ndarray | None = None
    box: tuple | None = None  # mesh AABB (lo, hi), for the inside test of closed meshes


class World:
    """The rolling object's surroundings: obstacles, and bounds for the plane contact point.

    Parameters
    ----------
    surface : Surface
        The rolling object (body frame).
    obstacles : sequence of Box, HalfSpace, Cylinder, Mesh
        Static obstacles, world frame. The floor ``z = 0`` is not one.
    bounds : PlaneBounds, optional
        Region for the contact point; None for the whole plane.

    Attributes
    ----------
    names : tuple of str, the obstacles' names, e.g. ``"obstacles[2] (box)"`` for unnamed ones.
    bounding_radius : float, largest distance (m) of a body point from the body origin:
        a rotation by θ moves no body point farther than ``θ · bounding_radius``.
    checks : int, pose queries (distance or collision tests of one pose) made since
        construction or :meth:`reset_counter`.

    Notes
    -----
    Poses ``(R, t)`` map body to world, ``y = R q + t``. Obstacles are static: they
    are registered once in the broadphase; only the body's transform changes per
    query, so the broadphase can never be stale. For the same reason a world is not
    thread-safe: give each thread its own.
    """

    def __init__(self, surface: Surface, obstacles=(), bounds: PlaneBounds | None = None):
        if bounds is not None and not isinstance(bounds, PlaneBounds):
            raise InvalidInputError("bounds", bounds, "expected a PlaneBounds or None")
        self.surface = surface
        self.bounds = bounds
        self._body = _body_of(surface)
        self.bounding_radius = self._body.bounding_radius
        self.checks = 0
        self.obstacles = tuple(obstacles)
        # FCL hands callbacks fresh wrappers of the objects; their geometry (the Python
        # object kept as FCL user data) identifies the obstacle: id(geometry) → index.
        self._geoms: dict[int, int] = {}
        self._entries = tuple(self._entry(i, spec) for i, spec in enumerate(self.obstacles))
        self.names = tuple(e.name for e in self._entries)

        halfspaces = [i for i, e in enumerate(self._entries) if e.kind == "halfspace"]
        self._hs_index = np.array(halfspaces, dtype=np.int64)
        self._hs_normals = np.array([self.obstacles[i].unit_normal for i in halfspaces]).reshape(-1, 3)
        self._hs_offsets = np.array([self.obstacles[i].unit_offset for i in halfspaces], dtype=float)
        self._meshes = [i for i, e in enumerate(self._entries) if e.kind == "mesh"]
        self._mesh_lo = np.array([self._entries[i].box[0] for i in self._meshes]).reshape(-1, 3)
        self._mesh_hi = np.array([self._entries[i].box[1] for i in self._meshes]).reshape(-1, 3)

        self._body_geom = self._body.geometry
        self._body_obj = fcl.CollisionObject(self._body_geom, fcl.Transform())
        # Two broadphases: collision tests see every FCL object; distances see boxes and
        # cylinders only. FCL's ellipsoid–mesh distance is slow (0.3 ms for 1280
        # triangles) and only a distance call tells a callback which obstacle it got,
        # so mesh distances come from the triangle kernel, after an AABB prefilter.
        self._manager = self._broadphase([e.fcl_object for e in self._entries if e.fcl_object is not None])
        self._distance_manager = self._broadphase([e.fcl_object for e in self._entries
                                                   if e.kind in ("box", "cylinder")])
        # Signed distances give penetration depths for primitive pairs.
        self._dreq = fcl.DistanceRequest(enable_nearest_points=True, enable_signed_distance=True)
        self._query_best = math.inf
        self._query_error: BaseException | None = None

    # -- construction -------------------------------------------------------------
    @staticmethod
    def _broadphase(objects):
        if not objects:
            return None
        manager = fcl.DynamicAABBTreeCollisionManager()
        manager.registerObjects(objects)
        manager.setup()
        return manager

    def _entry(self, i: int, spec) -> _Entry:
        if not isinstance(spec, (Box, HalfSpace, Cylinder, Mesh)):
            raise InvalidInputError(f"obstacles[{i}]", type(spec).__name__,
                                    "expected a Box, HalfSpace, Cylinder or Mesh")
        name = spec.name or f"obstacles[{i}] ({spec.kind})"
        if isinstance(spec, HalfSpace):
            return _Entry(spec, name, spec.kind, None)
        if isinstance(spec, Box):
            geom = fcl.Box(*spec.size)
            obj = fcl.CollisionObject(geom, fcl.Transform(spec.rotation, np.array(spec.center)))
            params = np.concatenate([spec.center, spec.rotation.ravel(), 0.5 * np.array(spec.size)])
            entry = _Entry(spec, name, spec.kind, obj, params=params)
        elif isinstance(spec, Cylinder):
            geom = fcl.Cylinder(spec.radius, spec.height)
            obj = fcl.CollisionObject(geom, fcl.Transform(spec.rotation, np.array(spec.center)))
            params = np.concatenate([spec.center, spec.axis_vector, [spec.radius, 0.5 * spec.height]])
            entry = _Entry(spec, name, spec.kind, obj, params=params)
        else:
            geom = fcl.BVHModel()
            geom.beginModel(len(spec.vertices), len(spec.faces))
            geom.addSubModel(spec.vertices, spec.faces)
            geom.endModel()
            obj = fcl.CollisionObject(geom, fcl.Transform())
            tris = np.ascontiguousarray(spec.vertices[spec.faces])
            centres = tris.mean(axis=1)
            radii = np.linalg.norm(tris - centres[:, None, :], axis=2).max(axis=1)
            entry = _Entry(spec, name, spec.kind, obj, triangles=tris, centres=np.ascontiguousarray(centres),
                           radii=radii, box=(spec.vertices.min(axis=0), spec.vertices.max(axis=0)))
        self._geoms[id(geom)] = i  # the collision object holds a reference: the id stays valid
        return entry

    # -- inputs ---------------------------------------------------------------------
    @staticmethod
    def _pose(R, t) -> tuple[np.ndarray, np.ndarray]:
        R = np.ascontiguousarray(R, dtype=float)
        t = np.ascontiguousarray(t, dtype=float)
        if R.shape != (3, 3) or t.shape != (3,):
            raise InvalidInputError("pose", (R.shape, t.shape), "expected R of shape (3, 3) and t of shape (3,)")
        if not (np.all(np.isfinite(R)) and np.all(np.isfinite(t))):
            raise InvalidInputError("pose", [R.tolist(), t.tolist()], "non-finite values")
        return R, t

    def _kernel_body(self):
        b = self._body
        return b.kind, b.axes, b.hull, b.hull_margin

    # -- single pairs -----------------------------------------------------------------
    def _pair_value(self, k: int, d_fcl: float, p_body, p_obs, R, t, enough: float = math.inf) -> float:
        """Distance bound for box or cylinder k from FCL's answer: ≤ 0 iff in contact (or unresolved).

        Refinement stops once the bound reaches ``enough`` (a nearer obstacle is known)."""
        e = self._entries[k]
        if d_fcl <= 0.0:
            return min(float(d_fcl), 0.0)
        b = self._body
        n = np.asarray(p_obs, dtype=float) - np.asarray(p_body, dtype=float)
        lb = float(_convex_lower_bound(b.kind, b.axes, b.hull, b.hull_margin, R, t,
                                       _BOX if e.kind == "box" else _CYLINDER, e.params, n[None, :], enough,
                                       np.empty(3))[0])
        return 0.0 if math.isnan(lb) else min(float(d_fcl), lb)  # nan: unresolved, so not free

    def _mesh_value(self, k: int, R, t, enough: float = math.inf) -> float:
        """Distance bound for mesh k: ≤ 0 in contact, negative inside a closed mesh."""
        e = self._entries[k]
        b = self._body
        lb = float(_mesh_lower_bound(b.kind, b.axes, b.hull, b.hull_margin, R, t, e.triangles, e.centres, e.radii,
                                     enough))
        if math.isnan(lb):
            return 0.0
        if lb > 0.0 and e.spec.watertight and _inside_mesh(t, e.triangles, e.box[0], e.box[1]):
            return -lb  # wholly inside the solid: touching no triangle, still a collision
        return lb

    def _fcl_pair(self, o1, o2) -> tuple[int, float, np.ndarray, np.ndarray]:
        res = fcl.DistanceResult()
        d = fcl.distance(o1, o2, self._dreq, res)
        body_first = res.o1 is self._body_geom
        k = self._geoms[id(res.o2 if body_first else res.o1)]
        p1, p2 = res.nearest_points
        return k, d, (p1 if body_first else p2), (p2 if body_first else p1)

    def _distance_callback(self, o1, o2, _data):
        # python-fcl ignores exceptions raised here (noexcept): keep them for the caller.
        try:
            k, d, p_body, p_obs = self._fcl_pair(o1, o2)
            value = self._pair_value(k, d, p_body, p_obs, self._query_R, self._query_t, self._query_best)
        except BaseException as exc:  # noqa: BLE001 - re-raised by the caller
            self._query_error = exc
            return True, -math.inf
        if value < self._query_best:
            self._query_best = value
        return self._query_best <= 0.0, self._query_best

    def _set_body(self, R, t) -> None:
        self._body_obj.setTransform(fcl.Transform(R, t))

    def _raise_query_error(self) -> None:
        if self._query_error is not None:
            exc, self._query_error = self._query_error, None
            raise exc

    # -- queries ------------------------------------------------------------------------
    def distance(self, R, t) -> float:
        """Lower bound (m) on the distance between the body at pose (R, t) and the obstacles.

        Parameters
        ----------
        R : (3, 3) rotation, body to world.
        t : (3,) translation, metres.

        Returns
        -------
        float
            ``≤ 0`` in contact or penetration (for half-spaces and primitive pairs a
            penetration depth, for meshes some value ≤ 0), ``+inf`` without obstacles.
            Never larger than the true distance: safe to certify motions with.
        """
        R, t = self._pose(R, t)
        self.checks += 1
        best = math.inf
        if self._hs_offsets.size:
            best = _halfspace_min(*self._kernel_body(), R, t, self._hs_normals, self._hs_offsets)[0]
            if best <= 0.0:
                return float(best)
        if self._distance_manager is not None:
            self._query_R, self._query_t = R, t
            self._query_best = best
            self._set_body(R, t)
            self._distance_manager.distance(self._body_obj, None, self._distance_callback)
            self._raise_query_error()
            best = self._query_best
        if self._meshes and best > 0.0:
            # The body's bounding sphere against each mesh's AABB: nearest first, stop when no nearer.
            gap = np.linalg.norm(np.maximum(np.maximum(self._mesh_lo - t, t - self._mesh_hi), 0.0), axis=1)
            gap -= self.bounding_radius
            for j in np.argsort(gap):
                if gap[j] >= best:
                    break
                best = min(best, self._mesh_value(self._meshes[j], R, t, best))
                if best <= 0.0:
                    break
        return float(best)

    def distances(self, R, t) -> np.ndarray:
        """:meth:`distance` of each pose: R (N, 3, 3), t (N, 3) → (N,)."""
        R = np.asarray(R, dtype=float)
        t = np.asarray(t, dtype=float)
        if R.ndim != 3 or R.shape[1:] != (3, 3) or t.shape != (R.shape[0], 3):
            raise InvalidInputError("poses", (R.shape, t.shape), "expected R (N, 3, 3) and t (N, 3)")
        return np.array([self.distance(R[i], t[i]) for i in range(R.shape[0])])

    def obstacle_distances(self, R, t) -> np.ndarray:
        """Distance bound to each obstacle separately (m), (n_obstacles,); no broadphase."""
        R, t = self._pose(R, t)
        self.checks += 1
        out = np.empty(len(self._entries))
        kb = self._kernel_body()
        self._set_body(R, t)
        for k, e in enumerate(self._entries):
            if e.kind == "halfspace":
                row = int(np.flatnonzero(self._hs_index == k)[0])
                out[k] = _halfspace_min(*kb, R, t, self._hs_normals[row:row + 1], self._hs_offsets[row:row + 1])[0]
            elif e.kind == "mesh":
                out[k] = self._mesh_value(k, R, t)
            else:
                kk, d, p_body, p_obs = self._fcl_pair(self._body_obj, e.fcl_object)
                out[k] = self._pair_value(kk, d, p_body, p_obs, R, t)
        return out

    def in_collision(self, R, t) -> bool:
        """Whether the body at pose (R, t) touches or penetrates an obstacle.

        For spheres and ellipsoids, FCL's intersection test (and the exact half-space
        test); it may call a pose free that lies within the distance bound's slack
        (about 1e-6 m) of contact, where :meth:`distance` already returns ≤ 0.
        For hull bodies, ``distance(R, t) ≤ 0``.
        """
        if not self._body.exact:
            return self.distance(R, t) <= 0.0
        R, t = self._pose(R, t)
        self.checks += 1
        if self._hs_offsets.size and _halfspace_min(*self._kernel_body(), R, t, self._hs_normals,
                                                    self._hs_offsets)[0] <= 0.0:
            return True
        if self._manager is None:
            return False
        self._set_body(R, t)
        data = fcl.CollisionData()
        self._manager.collide(self._body_obj, data, fcl.defaultCollisionCallback)
        if data.result.is_collision:
            return True
        for k in self._meshes:  # a body wholly inside a closed mesh touches no triangle
            e = self._entries[k]
            if e.spec.watertight and _inside_mesh(t, e.triangles, e.box[0], e.box[1]):
                return True
        return False

    def colliding_obstacles(self, R, t) -> list[str]:
        """Names of the obstacles the body at pose (R, t) touches (distance bound ≤ 0)."""
        return [self.names[k] for k in np.flatnonzero(self.obstacle_distances(R, t) <= 0.0)]

    def contains_contact(self, xy) -> bool:
        """Whether the plane contact point xy (2,) is inside the bounds (always, without bounds)."""
        return True if self.bounds is None else self.bounds.contains(xy)

    def reset_counter(self) -> None:
        self.checks = 0

    # -- ceilings -----------------------------------------------------------------------
    def lowest_ceiling(self) -> tuple[int, float] | None:
        """(obstacle index, height in m) of the lowest horizontal ceiling, or None.

        Only half-spaces with a normal straight up count: they cover the whole plane.
        """
        found = [(spec.ceiling_height, i) for i, spec in enumerate(self.obstacles)
                 if isinstance(spec, HalfSpace) and spec.ceiling_height is not None]
        if not found:
            return None
        height, i = min(found)
        return i, height

    def height_limit(self) -> float:
        """Height (m) of the lowest horizontal ceiling; ``inf`` without one."""
        low = self.lowest_ceiling()
        return math.inf if low is None else low[1]

    @property
    def min_body_height(self) -> float:
        """Smallest height of the resting body over orientations (m): 2 × smallest semi-axis
        for ellipsoids; the hull's smallest facet width otherwise."""
        return self._body.min_height

    def fits_under_ceilings(self) -> bool:
        """Whether some resting orientation clears the lowest horizontal ceiling (touching does not)."""
        return self._body.min_height < self.height_limit()

    # -- motions ------------------------------------------------------------------------
    def motion_bounds(self, R, t) -> np.ndarray:
        """Largest displacement (m) of any body point over each step between poses, (N-1,).

        ``|t_{i+1} − t_i| + θ_i · bounding_radius`` with θ_i the angle of ``R_{i+1} R_iᵀ``:
        the bound for the motion that interpolates the two poses (rotation about the
        body origin, by the shortest angle, and translation).
        """
        R = np.asarray(R, dtype=float)
        t = np.asarray(t, dtype=float)
        if len(R) < 2:
            return np.zeros(0)
        # ‖R_{i+1} − R_i‖_F = 2√2 sin(θ_i/2): no cancellation at small angles, and ~20×
        # faster than converting to rotation vectors (it dominated certify's cost).
        # The relative pad covers round-off (and non-orthogonality up to 1e-12).
        chord = np.linalg.norm(np.diff(R, axis=0).reshape(-1, 9), axis=1) / (2.0 * math.sqrt(2.0))
        theta = 2.0 * np.arcsin(np.minimum(chord * (1.0 + 1e-12), 1.0))
        return np.linalg.norm(np.diff(t, axis=0), axis=1) + theta * self.bounding_radius

    def certify(self, R, t, *, adaptive: bool = True, clearance: float = 0.0) -> Certification:
        """Certify a sampled motion collision free, optionally with a clearance to keep.

        A step ``i → i+1`` is certified when ``d_i + d_{i+1} > m_i + 2c`` (``d`` the
        distance bounds, ``m_i`` the :meth:`motion_bounds`, ``c`` the clearance): at any
        moment of the step every body point has moved less than ``d_i − c`` from pose i
        or less than ``d_{i+1} − c`` from pose i+1, so it stays farther than ``c`` from
        the obstacles. The same holds for a run ``i → j`` with the summed bound
        ``m_i + … + m_{j-1}``, which certifies the run's samples and steps at once.

        Parameters
        ----------
        R : (N, 3, 3) rotations, t : (N, 3) translations (m), the samples in order.
        adaptive : bool
            True: bisect from the whole motion, evaluating distances only at run ends
            where a run is not certified (with exact distances, the same verdicts as
            the per-step rule, from far fewer queries). False: every sample, per step.
        clearance : float
            Distance (m) the body must keep from every obstacle throughout, ≥ 0. Ask
            for it here rather than comparing the result's ``clearance`` afterwards:
            that is only the bound the runs needed, far below the true clearance on
            long runs, while here the runs are refined until they prove it.

        Returns
        -------
        Certification
        """
        R = np.asarray(R, dtype=float)
        t = np.asarray(t, dtype=float)
        if R.ndim != 3 or R.shape[1:] != (3, 3) or t.shape != (R.shape[0], 3) or len(R) == 0:
            raise InvalidInputError("poses", (R.shape, t.shape), "expected R (N, 3, 3) and t (N, 3), N ≥ 1")
        keep = real("clearance", clearance, nonnegative=True)
        n = len(R)
        cum = np.concatenate([[0.0], np.cumsum(self.motion_bounds(R, t))])
        d = np.full(n, np.nan)

        def dist(i: int) -> float:
            if np.isnan(d[i]):
                d[i] = self.distance(R[i], t[i])
            return d[i]

        def result(ok, bad, reason, bound=math.nan):
            evaluated = d[~np.isnan(d)]
            return Certification(ok, bad, float(evaluated.min()) if evaluated.size else math.inf, reason,
                                 bound, int(evaluated.size))

        def too_close(i):
            if d[i] <= 0.0:
                names = ", ".join(self.colliding_obstacles(R[i], t[i])) or "an obstacle"
                return result(False, i, f"sample {i} in collision with {names} (distance {d[i]:.3g} m)")
            nearest = self.names[int(np.argmin(self.obstacle_distances(R[i], t[i])))]
            return result(False, i, f"sample {i} within {d[i]:.3g} m of {nearest}, closer than the clearance "
                                    f"{keep:.3g} m to keep")

        def uncertified(i):
            return result(False, i, f"step {i}→{i + 1} not certified: clearances {d[i]:.3g} + {d[i + 1]:.3g} m do "
                                    f"not exceed the motion bound {cum[i + 1] - cum[i]:.3g} m"
                                    + (f" + 2 × {keep:.3g} m" if keep else "") + " (sample more densely)")

        # Failures are reported in order along the motion: sample 0, then for each step
        # i → i+1 its end sample (too close) or the step itself (not certified).
        proven = math.inf
        if dist(0) <= keep:
            return too_close(0)
        if not adaptive:
            for i in range(n - 1):
                if dist(i + 1) <= keep:
                    return too_close(i + 1)
                slack = d[i] + d[i + 1] - (cum[i + 1] - cum[i])
                if not slack > 2.0 * keep:
                    return uncertified(i)
                proven = min(proven, 0.5 * slack)
        elif n > 1:
            stack = [(0, n - 1)]
            while stack:  # depth first, left half first: the first failure found is the earliest
                i, j = stack.pop()  # d[i] > keep is known here
                slack = d[i] + dist(j) - (cum[j] - cum[i])
                if d[j] > keep and slack > 2.0 * keep:
                    proven = min(proven, 0.5 * slack)
                    continue
                if j == i + 1:
                    return too_close(j) if d[j] <= keep else uncertified(i)
                mid = (i + j) // 2
                stack.append((mid, j))
                stack.append((i, mid))
        if n == 1:
            proven = float(d[0])
        return result(True, None, f"{n} samples certified collision free with {int(np.sum(~np.isnan(d)))} "
                                  f"distance queries (clearance ≥ {proven:.3g} m)", float(proven))

