"""Compiled kernels: surface forms from chart derivatives, and the development of
plane curves onto the surface (the contact equations of rolling).

Everything here is scalar numba code called once per point; the public, batched
numpy API lives in :mod:`ompl_rolling.geometry.surface` and
:mod:`ompl_rolling.geometry.geodesics`. A surface enters these kernels as three
values ``(kind, chart, params)``: its kind (:data:`ELLIPSOID`, or :data:`CHART` for a
user's chart, a compiled C function whose address is ``chart``) and a parameter
array; :func:`surface_derivs` fills the (6, 3) block ``D`` with the chart
derivatives, one row each:

    D[0] = f,  D[1] = f_u,  D[2] = f_v,  D[3] = f_uu,  D[4] = f_uv,  D[5] = f_vv

:func:`develop` integrates the contact equations, but for a sphere (an ellipsoid with equal
axes), which it rolls in closed form (:func:`_develop_sphere`).

Every kernel is compiled once per machine and cached on disk (``cache=True``), for
every surface: nothing here depends on a particular surface at compile time (a compiled
function passed as an argument would make numba specialise, and refuse to cache, each
caller). numba checks a cached kernel against this file only, so everything a cached
kernel calls lives in this file. A constant argument in a kernel's call of another is typed
as a literal, a specialisation of its own (seconds of compilation for :func:`develop`):
such calls wrap their constants, ``np.bool_(False)``, ``np.int64(0)``, to type them plain.

Conventions are those of ``docs/method.md``: Gauss frame
``x_o = f_u/|f_u|``, ``y_o`` the unit part of ``f_v`` orthogonal to ``x_o``,
``z_o = x_o × y_o`` outward; the metric form ``M_o`` is upper triangular.
"""

import math

import numpy as np
from llvmlite import ir
from numba import cfunc, njit, types
from numba.core import cgutils
from numba.extending import intrinsic

# State vector of the development, in this order (one place for the layout).
U1, U2, PSI, X1, X2 = 0, 1, 2, 3, 4
STATE_SIZE = 5

# An atlas (several charts of one surface) as the development takes it: ``kinds`` (n,) and
# ``charts`` (n,) int64 as above, and ``table`` (n, ATLAS_COLUMNS) with a chart per row: its
# params (padded to 4), then lower (2), upper (2) and periodic (2, 1.0 or 0.0) of its domain.
PARAMS, LOWER, UPPER, PERIODIC = 0, 4, 6, 8
ATLAS_COLUMNS = 10
#: The development leaves a chart for another of the atlas when the contact comes within this
#: fraction of a bounded coordinate's range of its domain's edge (the other chart has it deeper).
SWITCH_DEPTH = 0.1
#: ... and comes back to the start's chart where that one has it at least this deep.
RETURN_DEPTH = 0.15
#: Sample rows of a development: (s, u1, u2, ψ, x1, x2, chart, ψ offset); the last is the
#: development's own (see :func:`_record`).
SAMPLE_COLUMNS = 8

# Surface kinds.
ELLIPSOID = 0  # params (a_i, a_j, a_k, i): the latitude/longitude chart, poles on axis i
CHART = 1      # chart: address of a compiled ``point(u1, u2, out)``; params (h1, h2): its FD steps

# Status codes returned by ``develop``.
OK = 0
LEFT_DOMAIN = 1        # the contact left the chart's regular domain
STEP_UNDERFLOW = 2     # the step size collapsed (a singularity)
TOO_MANY_STEPS = 3
NOT_CONVERGED = 4      # Newton shooting (the logarithm map)

STATUS_TEXT = {
    OK: "ok",
    LEFT_DOMAIN: "the contact left the chart's regular domain",
    STEP_UNDERFLOW: "the integration step collapsed (near a chart singularity, or non-finite chart values)",
    TOO_MANY_STEPS: "the integration needed more steps than allowed",
    NOT_CONVERGED: "Newton's method did not converge",
}


@njit(cache=True)
def _copy(src, dst):
    """dst[:] = src for 1-D arrays of one length. (numba's slice assignment compiles its
    shape-mismatch message, seconds of string code per array rank, in every process.)"""
    for i in range(src.shape[0]):
        dst[i] = src[i]


@njit(cache=True)
def _dot(D, i, j):
    return D[i, 0] * D[j, 0] + D[i, 1] * D[j, 1] + D[i, 2] * D[j, 2]


@njit(cache=True)
def metric_and_torsion(D):
    """Metric form M_o = [[m11, m12], [0, m22]] and torsion form T_o = (T1, T2) from ``D``.

    ``T_o = y_oᵀ [∂x_o/∂u, ∂x_o/∂v] M_o⁻¹`` with ``y_o · ∂x_o/∂u_i = (y_o · f_ui) / |f_u|``.
    The one place these are computed: the contact equations and :func:`forms_at` share it.
    Returns m22 = 0 where the frame degenerates (a chart singularity).
    """
    m11 = math.sqrt(_dot(D, 1, 1))
    if not m11 > 1e-300:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    m12 = _dot(D, 1, 2) / m11
    y0 = D[2, 0] - m12 * D[1, 0] / m11
    y1 = D[2, 1] - m12 * D[1, 1] / m11
    y2 = D[2, 2] - m12 * D[1, 2] / m11
    m22 = math.sqrt(y0 * y0 + y1 * y1 + y2 * y2)
    if not m22 > 1e-12 * m11:
        return m11, m12, 0.0, 0.0, 0.0
    t1 = (D[3, 0] * y0 + D[3, 1] * y1 + D[3, 2] * y2) / (m11 * m22)
    t2 = (D[4, 0] * y0 + D[4, 1] * y1 + D[4, 2] * y2) / (m11 * m22)
    return m11, m12, m22, t1 / m11, t2 / m22 - t1 * m12 / (m11 * m22)


@njit(cache=True)
def _gauss_frame(D, m11, m12, m22, F):
    """The Gauss frame as the columns [x_o y_o z_o] of F, from ``D`` and the metric form."""
    for r in range(3):
        F[r, 0] = D[1, r] / m11
        F[r, 1] = (D[2, r] - m12 * F[r, 0]) / m22
    F[0, 2] = F[1, 0] * F[2, 1] - F[2, 0] * F[1, 1]
    F[1, 2] = F[2, 0] * F[0, 1] - F[0, 0] * F[2, 1]
    F[2, 2] = F[0, 0] * F[1, 1] - F[1, 0] * F[0, 1]


@njit(cache=True)
def forms_at(D, F, M, K, T, G):
    """Gauss frame and Montana forms at one point from its derivative block ``D``.

    Fills F (3, 3) with the frame as columns [x_o y_o z_o], M (2, 2) the metric
    form, K (2, 2) the curvature form, T (2,) the torsion form and G (2, 2, 2) the
    Christoffel symbols ``G[k, i, j] = Γ^k_ij``. Returns the Gaussian curvature.
    """
    m11, m12, m22, T[0], T[1] = metric_and_torsion(D)
    if m22 == 0.0:  # singular or non-finite chart: NaN forms, which the caller reports
        F[:] = np.nan
        M[:] = np.nan
        K[:] = np.nan
        T[:] = np.nan
        G[:] = np.nan
        return np.nan
    _gauss_frame(D, m11, m12, m22, F)
    M[0, 0] = m11
    M[0, 1] = m12
    M[1, 0] = 0.0
    M[1, 1] = m22
    # Inverse of the upper-triangular metric form.
    i11 = 1.0 / m11
    i12 = -m12 / (m11 * m22)
    i22 = 1.0 / m22
    # Second fundamental form against the outward normal: II_ij = z_o · f_ij.
    II11 = D[3, 0] * F[0, 2] + D[3, 1] * F[1, 2] + D[3, 2] * F[2, 2]
    II12 = D[4, 0] * F[0, 2] + D[4, 1] * F[1, 2] + D[4, 2] * F[2, 2]
    II22 = D[5, 0] * F[0, 2] + D[5, 1] * F[1, 2] + D[5, 2] * F[2, 2]
    # K_o = -M^-T II M^-1 (positive definite on a convex surface, outward normal).
    A11 = II11 * i11
    A12 = II11 * i12 + II12 * i22
    A21 = II12 * i11
    A22 = II12 * i12 + II22 * i22
    K[0, 0] = -(i11 * A11)
    K[0, 1] = -(i11 * A12)
    K[1, 0] = -(i12 * A11 + i22 * A21)
    K[1, 1] = -(i12 * A12 + i22 * A22)
    # Christoffel symbols of the induced metric g = J^T J: Γ^k_ij = g^kl (f_ij · f_l).
    g11 = _dot(D, 1, 1)
    g12 = _dot(D, 1, 2)
    g22 = _dot(D, 2, 2)
    det = g11 * g22 - g12 * g12
    h11 = g22 / det
    h12 = -g12 / det
    h22 = g11 / det
    for i in range(2):
        for j in range(2):
            row = 3 + i + j  # f_uu, f_uv, f_vv
            p1 = _dot(D, row, 1)
            p2 = _dot(D, row, 2)
            G[0, i, j] = h11 * p1 + h12 * p2
            G[1, i, j] = h12 * p1 + h22 * p2
    return K[0, 0] * K[1, 1] - K[0, 1] * K[1, 0]


@njit(cache=True)
def contact_rates(D, psi, alpha, rate):
    """Right-hand side of the contact equations for plane velocity (cos α, sin α).

    ``u' = M_o^-1 R_ψ w``, ``ψ' = T_o R_ψ w``, ``x' = w`` with ``R_ψ w`` =
    (cos β, sin β), β = -α - ψ (docs/method.md §2). Fills ``rate`` (5,).
    Returns False where the frame degenerates (a chart singularity).
    """
    m11, m12, m22, T1, T2 = metric_and_torsion(D)
    if m22 == 0.0:
        return False
    beta = -alpha - psi
    cb = math.cos(beta)
    sb = math.sin(beta)
    rate[U1] = cb / m11 - sb * m12 / (m11 * m22)
    rate[U2] = sb / m22
    rate[PSI] = T1 * cb + T2 * sb
    rate[X1] = math.cos(alpha)
    rate[X2] = math.sin(alpha)
    return True


# -- chart derivatives of each kind of surface -------------------------------------------

@njit(cache=True)
def ellipsoid_derivs(p, u1, u2, D):
    # Latitude/longitude chart whose poles are the ends of the longest axis i:
    # f = (A cos u1, B sin u1 cos u2, C sin u1 sin u2) on axes (i, j, k), cyclic.
    A, B, C = p[0], p[1], p[2]
    i = int(p[3])
    j = (i + 1) % 3
    k = (i + 2) % 3
    s1, c1 = math.sin(u1), math.cos(u1)
    s2, c2 = math.sin(u2), math.cos(u2)
    D[0, i] = A * c1
    D[0, j] = B * s1 * c2
    D[0, k] = C * s1 * s2
    D[1, i] = -A * s1
    D[1, j] = B * c1 * c2
    D[1, k] = C * c1 * s2
    D[2, i] = 0.0
    D[2, j] = -B * s1 * s2
    D[2, k] = C * s1 * c2
    for r in range(3):
        D[3, r] = -D[0, r]
    D[4, i] = 0.0
    D[4, j] = -B * c1 * s2
    D[4, k] = C * c1 * c2
    D[5, i] = 0.0
    D[5, j] = -B * s1 * c2
    D[5, k] = -C * s1 * s2


#: C signature of a user's chart as the kernels call it: ``point(u1, u2, out)`` writes f(u) to out[0:3].
CHART_SIGNATURE = types.void(types.float64, types.float64, types.CPointer(types.float64))


def chart_point_function(chart):
    """The C function (a numba ``cfunc``) of a compiled ``chart(u1, u2) -> (x, y, z)``, whose
    ``address`` the kernels take. Keep it alive while its address is in use."""

    @cfunc(CHART_SIGNATURE)
    def point(u1, u2, out):
        f = chart(u1, u2)
        out[0] = f[0]
        out[1] = f[1]
        out[2] = f[2]

    return point


@intrinsic
def _call_chart(typingctx, address, u1, u2, out):
    """Call the chart function at ``address`` (an integer) with ``out`` (3,) as its output."""
    sig = types.void(types.int64, types.float64, types.float64, out)

    def codegen(context, builder, signature, args):
        fn_address, a, b, array = args
        double = ir.DoubleType()
        fn_type = ir.FunctionType(ir.VoidType(), [double, double, double.as_pointer()])
        fn = builder.inttoptr(fn_address, fn_type.as_pointer())
        data = cgutils.create_struct_proxy(signature.args[3])(context, builder, value=array).data
        builder.call(fn, [a, b, data])
        return context.get_dummy_value()

    return sig, codegen


@njit(cache=True)
def chart_derivs(address, p, u1, u2, D):
    """Derivatives of a user's chart by fourth-order central differences, steps p = (h1, h2),
    from 17 chart points.

    Truncation falls as h⁴ and round-off in the second derivatives grows as ε/h²:
    steps near 1e-3 of the coordinate range balance them at about 1e-10 relative.
    """
    h1, h2 = p[0], p[1]
    f = np.empty((9, 3))  # f0, f(u1 ± h1), f(u1 ± 2h1), f(u2 ± h2), f(u2 ± 2h2)
    steps = ((0.0, 0.0), (h1, 0.0), (-h1, 0.0), (2 * h1, 0.0), (-2 * h1, 0.0),
             (0.0, h2), (0.0, -h2), (0.0, 2 * h2), (0.0, -2 * h2))
    for n in range(9):
        _call_chart(address, u1 + steps[n][0], u2 + steps[n][1], f[n])
    for r in range(3):
        D[0, r] = f[0, r]
        D[1, r] = (8.0 * (f[1, r] - f[2, r]) - (f[3, r] - f[4, r])) / (12.0 * h1)
        D[2, r] = (8.0 * (f[5, r] - f[6, r]) - (f[7, r] - f[8, r])) / (12.0 * h2)
        D[3, r] = (16.0 * (f[1, r] + f[2, r]) - (f[3, r] + f[4, r]) - 30.0 * f[0, r]) / (12.0 * h1 * h1)
        D[5, r] = (16.0 * (f[5, r] + f[6, r]) - (f[7, r] + f[8, r]) - 30.0 * f[0, r]) / (12.0 * h2 * h2)
        D[4, r] = 0.0
    # Mixed derivative: the diagonal crosses at steps h and 2h, (f(+,+) − f(+,−) − f(−,+) +
    # f(−,−)) / (4 h1 h2) = f_uv + (h1² f_uuuv + h2² f_uvvv) / 6 + O(h⁴) and four times that
    # term at 2h: Richardson's (4 near − far) / 3 is fourth order, from 8 points.
    g = f[0]
    for scale, w in ((1.0, 4.0 / (3.0 * 4.0 * h1 * h2)), (2.0, -1.0 / (3.0 * 16.0 * h1 * h2))):
        for s1 in (1.0, -1.0):
            for s2 in (1.0, -1.0):
                _call_chart(address, u1 + s1 * scale * h1, u2 + s2 * scale * h2, g)
                for r in range(3):
                    D[4, r] += s1 * s2 * w * g[r]


@njit(cache=True)
def surface_derivs(kind, chart, params, u1, u2, D):
    """Fill D (6, 3) with the chart derivatives of a surface of ``kind`` at (u1, u2)."""
    if kind == ELLIPSOID:
        ellipsoid_derivs(params, u1, u2, D)
    else:
        chart_derivs(chart, params, u1, u2, D)


# Dormand–Prince 5(4) tableau (FSAL). Rows of A, nodes C, 5th-order weights B
# (= the last row of A) and the difference E between the 5th- and 4th-order weights.
_C = np.array([0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0])
_A = np.array([
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
])
_B = np.append(_A[6], 0.0)
_E = _B - np.array([5179.0 / 57600.0, 0.0, 7571.0 / 16695.0, 393.0 / 640.0,
                    -92097.0 / 339200.0, 187.0 / 2100.0, 1.0 / 40.0])


@njit(cache=True)
def _rates(kind, chart, params, y, alpha, D, rate):
    """Contact rates at state y (:func:`contact_rates`) of the chart (kind, chart, params)."""
    surface_derivs(kind, chart, params, y[U1], y[U2], D)
    return contact_rates(D, y[PSI], alpha, rate)


@njit(cache=True)
def _depth(table, c, u1, u2):
    """How deep (u1, u2) is inside chart c's domain: its distance to the nearest edge of a bounded
    coordinate, as a fraction of that coordinate's range (≤ 0 outside, and for NaN; 1 when no
    coordinate is bounded)."""
    if not (u1 == u1 and u2 == u2):
        return -1.0
    depth = 1.0
    for k in range(2):
        if table[c, PERIODIC + k] == 0.0:
            lo = table[c, LOWER + k]
            hi = table[c, UPPER + k]
            u = u1 if k == 0 else u2
            depth = min(depth, (u - lo) / (hi - lo), (hi - u) / (hi - lo))
    return depth


@njit(cache=True)
def _frame_at(kind, chart, params, u1, u2, D, F):
    """Chart derivatives (D) and Gauss frame (F, columns x_o y_o z_o) at (u1, u2); False where the
    frame degenerates."""
    surface_derivs(kind, chart, params, u1, u2, D)
    m11, m12, m22, _, _ = metric_and_torsion(D)
    if m22 == 0.0:
        return False
    _gauss_frame(D, m11, m12, m22, F)
    return True


@njit(cache=True)
def _chart_point(kind, chart, params, u1, u2, D):
    """The point f(u1, u2) in D[0] (a user's chart: one call, no derivatives)."""
    if kind == ELLIPSOID:
        ellipsoid_derivs(params, u1, u2, D)
    else:
        _call_chart(chart, u1, u2, D[0])


@njit(cache=True)
def _point_with_normal(kind, chart, params, lower, upper, n, u, D, F, M, K, T, G):
    """The point u (2,) of a chart whose outward normal is the unit vector n: the best of a 16 × 16
    grid of the domain (the support point in direction n), then Newton's method on
    ``x_o·n = y_o·n = 0`` with ``d z_o = [x_o y_o] K_o M_o du``. Returns whether it converged."""
    best = -np.inf
    for a in range(16):
        for b in range(16):
            u1 = lower[0] + (a + 0.5) / 16.0 * (upper[0] - lower[0])
            u2 = lower[1] + (b + 0.5) / 16.0 * (upper[1] - lower[1])
            _chart_point(kind, chart, params, u1, u2, D)
            reach = D[0, 0] * n[0] + D[0, 1] * n[1] + D[0, 2] * n[2]
            if reach > best:
                best = reach
                u[0], u[1] = u1, u2
    for _ in range(50):
        surface_derivs(kind, chart, params, u[0], u[1], D)
        kg = forms_at(D, F, M, K, T, G)
        if not kg > 0.0:
            return False
        r0 = F[0, 0] * n[0] + F[1, 0] * n[1] + F[2, 0] * n[2]
        r1 = F[0, 1] * n[0] + F[1, 1] * n[1] + F[2, 1] * n[2]
        det = K[0, 0] * K[1, 1] - K[0, 1] * K[1, 0]
        w0 = (K[1, 1] * r0 - K[0, 1] * r1) / det
        w1 = (K[0, 0] * r1 - K[1, 0] * r0) / det
        du2 = w1 / M[1, 1]
        du1 = (w0 - M[0, 1] * du2) / M[0, 0]
        u[0] += du1
        u[1] += du2
        # Converged at round-off, or where a finite-difference chart's noisy frame stalls Newton.
        if (abs(r0) < 1e-15 and abs(r1) < 1e-15) or (abs(r0) + abs(r1) < 1e-10 and abs(du1) + abs(du2) < 1e-13):
            return True
    return False


@njit(cache=True)
def _ellipsoid_chart(p, q):
    """Coordinates (u1, u2) of the body point q in the ellipsoid chart of params p (its inverse)."""
    i = int(p[3])
    j = (i + 1) % 3
    k = (i + 2) % 3
    ej, ek = q[j] / p[1], q[k] / p[2]
    return math.atan2(math.hypot(ej, ek), q[i] / p[0]), math.atan2(ek, ej)


@njit(cache=True)
def _transition(kinds, charts, table, c, y, c_new, y_new, D, F, F2, M, K, T, G):
    """The state y of chart c in chart c_new of the same surface, in y_new (docs/method.md §7):
    the contact is the point with the same outward normal (the same point: on an ellipsoid's
    charts in closed form), and ψ' = ψ + δ, δ the angle from x_o to the new x_o' (both frames
    share the normal). Returns whether the point is inside the domain of c_new."""
    if not _frame_at(kinds[c], charts[c], table[c, PARAMS:LOWER], y[U1], y[U2], D, F):
        return False
    p = table[c_new, PARAMS:LOWER]
    if kinds[c] == ELLIPSOID and kinds[c_new] == ELLIPSOID:
        y_new[U1], y_new[U2] = _ellipsoid_chart(p, D[0])
    else:
        u = np.empty(2)
        if not _point_with_normal(kinds[c_new], charts[c_new], p, table[c_new, LOWER:UPPER],
                                  table[c_new, UPPER:PERIODIC], F[:, 2].copy(), u, D, F2, M, K, T, G):
            return False
        for m in range(2):
            lo = table[c_new, LOWER + m]
            if table[c_new, PERIODIC + m] != 0.0:
                width = table[c_new, UPPER + m] - lo
                u[m] = lo + (u[m] - lo) % width
        y_new[U1], y_new[U2] = u[0], u[1]
    if not _frame_at(kinds[c_new], charts[c_new], p, y_new[U1], y_new[U2], D, F2):
        return False
    cos_d = F[0, 0] * F2[0, 0] + F[1, 0] * F2[1, 0] + F[2, 0] * F2[2, 0]
    sin_d = F[0, 1] * F2[0, 0] + F[1, 1] * F2[1, 0] + F[2, 1] * F2[2, 0]
    y_new[PSI] = y[PSI] + math.atan2(sin_d, cos_d)
    y_new[X1], y_new[X2] = y[X1], y[X2]
    return _depth(table, c_new, y_new[U1], y_new[U2]) > 0.0


@njit(cache=True)
def _ellipsoid_depth(table, c, q):
    """:func:`_depth` in chart c, an ellipsoid's, of the body point q (its u2 is periodic)."""
    return _depth(table, c, _ellipsoid_chart(table[c, PARAMS:LOWER], q)[0], 0.0)


@njit(cache=True)
def _rechart(kinds, charts, table, c, y, D, home, offset):
    """The chart to go on in from state y of chart c (D: its chart derivatives there), and the
    state in it: ``(chart, state, offset, switched)``. Back in ``home`` where it has the contact
    at least :data:`RETURN_DEPTH` deep (looked up from the body point, for ellipsoids' charts);
    else, within :data:`SWITCH_DEPTH` of the edge of c's domain, the chart that has it deepest.
    ``offset`` (what the switches so far added to ψ, negated) keeps ψ + offset continuous, and a
    state back in home takes the branch of ψ nearest to that."""
    depth = _depth(table, c, y[U1], y[U2])
    ellipsoids = kinds[c] == ELLIPSOID and kinds[home] == ELLIPSOID
    target = c  # on ellipsoids' charts, chosen from the body point; else by transitions to every chart
    if c != home and ellipsoids and _ellipsoid_depth(table, home, D[0]) >= RETURN_DEPTH:
        target = home
    elif depth < SWITCH_DEPTH and ellipsoids:
        for other in range(kinds.shape[0]):
            if kinds[other] == ELLIPSOID:
                d = _ellipsoid_depth(table, other, D[0])
                if d > depth:
                    target, depth = other, d
    search = depth < SWITCH_DEPTH and not ellipsoids
    if target == c and not search:  # (every step while away from home: nothing allocated)
        return c, y, offset, False
    best, y_best = c, y
    y_try = np.empty(STATE_SIZE)
    for other in range(kinds.shape[0]):  # (one call of the transition: compiled code is shared)
        if other != c and (search or other == target) and _transition_scratch(kinds, charts, table, c, y, other,
                                                                               y_try):
            d = _depth(table, other, y_try[U1], y_try[U2])
            if not search or d > depth:
                best, depth, y_best = other, d, y_try.copy()
    if best == c:
        return c, y, offset, False
    if best == home:
        continued = y[PSI] + offset
        y_best[PSI] = continued + _angle_difference(y_best[PSI], continued)
    return best, y_best, offset + y[PSI] - y_best[PSI], True


@njit(cache=True)
def _transition_scratch(kinds, charts, table, c, y, c_new, y_new):
    """:func:`_transition` with its own work arrays (a switch is rare)."""
    return _transition(kinds, charts, table, c, y, c_new, y_new, np.empty((6, 3)), np.empty((3, 3)),
                       np.empty((3, 3)), np.empty((2, 2)), np.empty((2, 2)), np.empty(2), np.empty((2, 2, 2)))


@njit(cache=True)
def _sample_buffer(lengths, max_step, record):
    """Rows (s, u1, u2, ψ, x1, x2, chart, ψ offset) for the start, every segment end and, when
    ``record``, a sample at least every ``max_step`` (grown by :func:`_record` if that is not enough)."""
    cap = lengths.shape[0] + 2
    if record:
        total = 0.0
        for k in range(lengths.shape[0]):
            total += lengths[k]
        cap += int(total / max_step) + 16
    return np.empty((cap, SAMPLE_COLUMNS))


@njit(cache=True)
def _record(samples, n, s, y, c, offset):
    """Write sample n (arc length s, state y of chart c; ``offset`` is what the chart switches so far
    added to ψ, negated), growing the buffer when full: (samples, n + 1)."""
    if n == samples.shape[0]:
        grown = np.empty((2 * n, samples.shape[1]))
        for r in range(n):
            _copy(samples[r], grown[r])
        samples = grown
    samples[n, 0] = s
    _copy(y, samples[n, 1:1 + STATE_SIZE])
    samples[n, 1 + STATE_SIZE] = c
    samples[n, 2 + STATE_SIZE] = offset
    return samples, n + 1


@njit(cache=True)
def _to_home(kinds, charts, table, home, samples, n, seg_rows, y, c, offset):
    """Every segment end (``seg_rows``, -1 for those not reached) of another chart expressed in
    chart ``home`` where that chart has it inside its domain, and so the final state (y of chart
    c): ``(y, c, away)``, y in home if it can be, and how many of the n samples are not in home.
    ψ keeps the branch nearest to ψ + offset, the continuation of ψ across the switches."""
    y_home = np.empty(STATE_SIZE)
    source = np.empty(STATE_SIZE)
    ends = seg_rows.shape[0]
    for k in range(ends + 1):  # the segment ends, then the final state
        if k < ends:
            r = seg_rows[k]
            if r < 0:
                continue
            chart, shift = int(samples[r, 1 + STATE_SIZE]), samples[r, 2 + STATE_SIZE]
            _copy(samples[r, 1:1 + STATE_SIZE], source)
        else:
            chart, shift = c, offset
            _copy(y, source)
        if chart == home or not _transition_scratch(kinds, charts, table, chart, source, home, y_home):
            continue
        continued = source[PSI] + shift
        y_home[PSI] = continued + _angle_difference(y_home[PSI], continued)
        if k < ends:
            _copy(y_home, samples[r, 1:1 + STATE_SIZE])
            samples[r, 1 + STATE_SIZE] = home
        else:
            y, c = y_home, home
    away = 0
    for r in range(n):
        if samples[r, 1 + STATE_SIZE] != home:
            away += 1
    return y, c, away


@njit(cache=True)
def develop(kinds, charts, table, c0, home, y0, headings, lengths, curvatures,
            rtol, atol, h_init, max_step, record, max_steps):
    """Roll along a plane path of arcs (heading at start, length, curvature), from state y0 of chart
    c0 of an atlas (see ``table``).

    The plane heading along segment k is ``headings[k] + curvatures[k] * σ`` at arc
    length σ from its start (curvature 0: a straight segment). Adaptive
    Dormand–Prince 5(4) on the 5-vector (u1, u2, ψ, x1, x2) with arc length as time. Where the
    contact comes near the edge of its chart's domain (:data:`SWITCH_DEPTH`), the integration
    goes on in the chart of the atlas that has it deepest inside (:func:`_transition`); an atlas
    of one chart stops there, with ``LEFT_DOMAIN``, as soon as the contact leaves the domain.

    Returns ``(status, y_end, chart_end, samples, segment_end_rows, s_reached, away)``: ``samples``
    (m, 8) holds rows (s, u1, u2, ψ, x1, x2, chart, ψ offset): the start, every segment end and,
    when ``record``, every accepted step (so that consecutive samples are at most ``max_step``
    apart); ``segment_end_rows[k]`` is the row of the end of segment k. Rows and the end are
    given in chart ``home`` wherever its domain has them (:func:`_to_home`); ``away`` counts the
    samples of other charts. Periodic chart coordinates are not wrapped here.
    """
    sphere = True  # every chart of the atlas a sphere's
    for k in range(kinds.shape[0]):
        if not (kinds[k] == ELLIPSOID and table[k, 0] == table[k, 1] and table[k, 1] == table[k, 2]):
            sphere = False
    if sphere:
        return _develop_sphere(kinds, charts, table, c0, home, y0, headings, lengths, curvatures,
                               max_step, record, max_steps)
    n_seg = headings.shape[0]
    atlas = kinds.shape[0] > 1
    samples = _sample_buffer(lengths, max_step, record)
    seg_rows = np.full(n_seg, -1, dtype=np.int64)
    D = np.empty((6, 3))
    k_stage = np.empty((7, STATE_SIZE))
    y = y0.copy()
    y_new = np.empty(STATE_SIZE)
    y_stage = np.empty(STATE_SIZE)
    c = c0
    offset = 0.0
    samples, n = _record(samples, np.int64(0), 0.0, y, c, offset)
    if atlas:
        surface_derivs(kinds[c], charts[c], table[c, PARAMS:LOWER], y[U1], y[U2], D)
        c, y, offset, _ = _rechart(kinds, charts, table, c, y, D, home, offset)
    kind, address, params = kinds[c], charts[c], table[c, PARAMS:LOWER]  # chart c's, for the rates
    s_total = 0.0
    h = h_init
    steps = 0
    status = OK  # (one exit, below: each carries the samples back to home, in code compiled once)
    for seg in range(n_seg):
        length = lengths[seg]
        a0 = headings[seg]
        kap = curvatures[seg]
        sigma = 0.0
        if not _rates(kind, address, params, y, a0, D, k_stage[0]):
            status = STEP_UNDERFLOW
            break
        while sigma < length:
            if steps >= max_steps:
                status = TOO_MANY_STEPS
                break
            # h is the proposed step; h_try is clamped to max_step and the segment end.
            h_try = min(h, max_step)
            last = sigma + h_try >= length * (1.0 - 1e-14)
            if last:
                h_try = length - sigma
            ok = True
            beyond = False
            for st in range(1, 7):
                for m in range(STATE_SIZE):
                    acc = 0.0
                    for j in range(st):
                        acc += _A[st, j] * k_stage[j, m]
                    y_stage[m] = y[m] + h_try * acc
                ok = _rates(kind, address, params, y_stage, a0 + kap * (sigma + _C[st] * h_try), D, k_stage[st])
                if not ok:
                    break
            if ok:
                err = 0.0
                for m in range(STATE_SIZE):
                    y_new[m] = y_stage[m]  # stage 7 is evaluated at the 5th-order solution (FSAL)
                    e = 0.0
                    for j in range(7):
                        e += _E[j] * k_stage[j, m]
                    scale = atol + rtol * max(abs(y[m]), abs(y_new[m]))
                    e = abs(h_try * e) / scale
                    if not e <= err:  # also catches NaN (a chart with non-finite derivatives)
                        err = e
                if not err < 1e10:
                    err = 1e10
                if atlas and kinds[c] != ELLIPSOID and err <= 1.0 and not _depth(table, c, y_new[U1], y_new[U2]) > 0.0:
                    # Past the edge of a user's domain, where the chart may not be regular: a shorter
                    # step, to switch charts before it (an ellipsoid's chart is regular but at its
                    # poles); after each accepted one, _rechart takes a chart that has the contact
                    # deeper. Where the steps have shrunk to nothing at the edge, no chart had it:
                    # it leaves the atlas's domains.
                    if _depth(table, c, y[U1], y[U2]) < SWITCH_DEPTH and h_try <= 1e-9 * (length + 1e-300):
                        _copy(y_new, y)
                        sigma += h_try
                        samples, n = _record(samples, n, s_total + sigma, y, c, offset)
                        status = LEFT_DOMAIN
                        break
                    beyond = True
                    err = 1e10
            else:
                err = 1e10
            if err <= 1.0:
                for m in range(STATE_SIZE):
                    y[m] = y_new[m]
                    k_stage[0, m] = k_stage[6, m]
                sigma = length if last else sigma + h_try
                steps += 1
                if atlas and (c != home or _depth(table, c, y[U1], y[U2]) < SWITCH_DEPTH):
                    # (D holds the chart derivatives at y: the last stage's, FSAL)
                    c, y, offset, switched = _rechart(kinds, charts, table, c, y, D, home, offset)
                    if switched:
                        kind, address, params = kinds[c], charts[c], table[c, PARAMS:LOWER]
                        if not _rates(kind, address, params, y, a0 + kap * sigma, D, k_stage[0]):
                            status = STEP_UNDERFLOW
                            break
                if record or last:
                    samples, n = _record(samples, n, s_total + sigma, y, c, offset)
                if not _depth(table, c, y[U1], y[U2]) > 0.0:
                    status = LEFT_DOMAIN
                    break
                if not last:
                    h = h_try * (5.0 if err < 1e-4 else min(5.0, 0.9 * err ** -0.2))
            else:
                h = h_try * (max(0.2, 0.9 * err ** -0.2) if ok and not beyond else 0.25)
                if h < 1e-14 * (length + 1e-300):
                    status = STEP_UNDERFLOW
                    break
        if status != OK:
            s_total += sigma
            break
        s_total += length
        seg_rows[seg] = n - 1
    y, c, away = _to_home(kinds, charts, table, home, samples, n, seg_rows, y, c, offset)
    return status, y, c, samples[:n], seg_rows, s_total, away


@njit(cache=True)
def develop_ends(kinds, charts, table, c0, y0, headings, lengths, curvatures, rtol, atol, h_init, max_steps):
    """:func:`develop` of m plane paths of n pieces each (rows of the (m, n) arrays), all from
    y0 in chart c0: ``(status (m,), ends (m, n + 1, 5), end_charts (m, n + 1))``, ends holding
    the start and every segment end, in chart c0 where it has them, else in the chart
    ``end_charts`` names (NaN where that path failed; a path whose last end chart c0 does not
    have fails with ``LEFT_DOMAIN``). One call for many rolls, as a finite-difference Jacobian
    needs. (``rtol``, ``atol``, ``h_init`` are the integrator's: a sphere, in closed form, needs none.)"""
    m, n = headings.shape
    status = np.empty(m, dtype=np.int64)
    ends = np.full((m, n + 1, STATE_SIZE), np.nan)
    end_charts = np.full((m, n + 1), c0, dtype=np.int64)
    for r in range(m):
        st, _, c_end, samples, rows, _, _ = develop(kinds, charts, table, c0, c0, y0, headings[r], lengths[r],
                                                 curvatures[r], rtol, atol, h_init, np.inf, np.bool_(False), max_steps)
        if st == OK and c_end != c0:
            st = LEFT_DOMAIN
        status[r] = st
        if st == OK:
            _copy(y0, ends[r, 0])
            for k in range(n):
                _copy(samples[rows[k], 1:1 + STATE_SIZE], ends[r, k + 1])
                end_charts[r, k + 1] = int(samples[rows[k], 1 + STATE_SIZE])
    return status, ends, end_charts


@njit(cache=True)
def _rest_rotation(params, u1, u2, psi, D, F, R):
    """R = W(ψ) F(u)ᵀ (the body's orientation at a contact state), F the Gauss frame."""
    _frame_at(np.int64(ELLIPSOID), np.int64(0), params, u1, u2, D, F)
    c, s = math.cos(psi), math.sin(psi)
    for col in range(3):
        R[0, col] = c * F[col, 0] - s * F[col, 1]
        R[1, col] = -s * F[col, 0] - c * F[col, 1]
        R[2, col] = -F[col, 2]


@njit(cache=True)
def _angle_difference(a, b):
    """a - b in [-π, π]."""
    d = a - b
    return d - 2.0 * math.pi * math.floor(d / (2.0 * math.pi) + 0.5)


@njit(cache=True)
def _sinc(z):
    return 1.0 - z * z / 6.0 * (1.0 - z * z / 20.0) if abs(z) < 1e-3 else math.sin(z) / z


@njit(cache=True)
def _sphere_step(params, y, alpha, kap, h, D, F, R, E, Rh, y_new):
    """Exact roll of a sphere for arc length h along a plane arc (heading α at its start,
    curvature κ), without slip or spin.

    The angular velocity is ω(σ) = e3 × w(σ) / r, w the plane velocity; it turns with the
    heading, so ``R(h) = R_z(κh) exp(h [ω(0) - κ e3]×) R(0)``. The new state is read off
    R(h): the contact is the body point ``-r R(h)ᵀ e3``, and ψ follows from
    ``R x_o = (cos ψ, -sin ψ, 0)``; u2 and ψ are continued from y (the caller keeps the
    step short enough that neither changes by π)."""
    rad = params[0]
    i = int(params[3])
    j = (i + 1) % 3
    k = (i + 2) % 3
    _rest_rotation(params, y[U1], y[U2], y[PSI], D, F, R)
    # Rotation vector h (ω(0) - κ e3), and Rodrigues' formula for its exponential E.
    w0 = -math.sin(alpha) * h / rad
    w1 = math.cos(alpha) * h / rad
    w2 = -kap * h
    theta = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    a = _sinc(theta)
    half = _sinc(0.5 * theta)
    b = 0.5 * half * half  # (1 - cos θ) / θ²
    E[0, 0] = 1.0 - b * (w1 * w1 + w2 * w2)
    E[1, 1] = 1.0 - b * (w0 * w0 + w2 * w2)
    E[2, 2] = 1.0 - b * (w0 * w0 + w1 * w1)
    E[0, 1] = -a * w2 + b * w0 * w1
    E[1, 0] = a * w2 + b * w0 * w1
    E[0, 2] = a * w1 + b * w0 * w2
    E[2, 0] = -a * w1 + b * w0 * w2
    E[1, 2] = -a * w0 + b * w1 * w2
    E[2, 1] = a * w0 + b * w1 * w2
    cz, sz = math.cos(kap * h), math.sin(kap * h)
    # R(h) = R_z E R(0).
    for col in range(3):
        e0 = E[0, 0] * R[0, col] + E[0, 1] * R[1, col] + E[0, 2] * R[2, col]
        e1 = E[1, 0] * R[0, col] + E[1, 1] * R[1, col] + E[1, 2] * R[2, col]
        Rh[0, col] = cz * e0 - sz * e1
        Rh[1, col] = sz * e0 + cz * e1
        Rh[2, col] = E[2, 0] * R[0, col] + E[2, 1] * R[1, col] + E[2, 2] * R[2, col]
    # The contact on the body, -r R(h)ᵀ e3, in the chart (axes i, j, k).
    pi_, pj, pk = -Rh[2, i], -Rh[2, j], -Rh[2, k]
    y_new[U1] = math.atan2(math.hypot(pj, pk), pi_)
    y_new[U2] = y[U2] + _angle_difference(math.atan2(pk, pj), y[U2])
    ellipsoid_derivs(params, y_new[U1], y_new[U2], D)
    norm = math.sqrt(_dot(D, 1, 1))
    cx = (Rh[0, 0] * D[1, 0] + Rh[0, 1] * D[1, 1] + Rh[0, 2] * D[1, 2]) / norm
    cy = (Rh[1, 0] * D[1, 0] + Rh[1, 1] * D[1, 1] + Rh[1, 2] * D[1, 2]) / norm
    y_new[PSI] = y[PSI] + _angle_difference(math.atan2(-cy, cx), y[PSI])
    # The plane contact moves along the arc's chord.
    chord = h * _sinc(0.5 * kap * h)
    mid = alpha + 0.5 * kap * h
    y_new[X1] = y[X1] + chord * math.cos(mid)
    y_new[X2] = y[X2] + chord * math.sin(mid)


@njit(cache=True)
def _develop_sphere(kinds, charts, table, c0, home, y0, headings, lengths, curvatures, max_step, record,
                    max_steps):
    """:func:`develop` on a sphere, in closed form (:func:`_sphere_step`): exact to round-off.

    Steps are short enough to continue the angles and to stop, like the integrator, where
    the contact leaves the chart's domain: a step rolls at most r sin u1 (about a radian of
    u2 and of ψ, at the rates where it starts), and at most the distance to
    the domain's edge (r times the latitude to go) plus 1e-3 r, so the contact never goes
    more than 1e-3 rad into the pole margin and, near a pole, where the rates change
    fast, u2 turns by less than π/2 in a step. With an atlas, the state goes over to another
    chart as in :func:`develop`."""
    n_seg = headings.shape[0]
    atlas = kinds.shape[0] > 1
    samples = _sample_buffer(lengths, max_step, record)
    seg_rows = np.full(n_seg, -1, dtype=np.int64)
    D = np.empty((6, 3))
    F = np.empty((3, 3))
    R = np.empty((3, 3))
    E = np.empty((3, 3))
    Rh = np.empty((3, 3))
    y = y0.copy()
    y_new = np.empty(STATE_SIZE)
    c = c0
    offset = 0.0
    samples, n = _record(samples, np.int64(0), 0.0, y, c, offset)
    if atlas:
        ellipsoid_derivs(table[c, PARAMS:LOWER], y[U1], y[U2], D)
        c, y, offset, _ = _rechart(kinds, charts, table, c, y, D, home, offset)
    s_total = 0.0
    steps = 0
    status = OK  # (one exit, as in develop)
    for seg in range(n_seg):
        length = lengths[seg]
        kap = curvatures[seg]
        sigma = 0.0
        while sigma < length:
            if steps >= max_steps:
                status = TOO_MANY_STEPS
                break
            params = table[c, PARAMS:LOWER]
            rad = params[0]
            alpha = headings[seg] + kap * sigma
            # |u2'| = |sin β| / (r sin u1) and |ψ'| ≤ |cot u1| / r: at most about a radian of each.
            h = rad * math.sin(y[U1])
            for m in range(2):
                if table[c, PERIODIC + m] == 0.0:
                    h = min(h, rad * (min(y[m] - table[c, LOWER + m], table[c, UPPER + m] - y[m]) + 1e-3))
            h = min(h, max_step)
            last = sigma + h >= length * (1.0 - 1e-14)
            if last:
                h = length - sigma
            _sphere_step(params, y, alpha, kap, h, D, F, R, E, Rh, y_new)
            for m in range(STATE_SIZE):
                y[m] = y_new[m]
            sigma = length if last else sigma + h
            steps += 1
            if atlas and (c != home or _depth(table, c, y[U1], y[U2]) < SWITCH_DEPTH):
                # (D holds the chart derivatives at y: _sphere_step's)
                c, y, offset, _ = _rechart(kinds, charts, table, c, y, D, home, offset)
            if record or last:
                samples, n = _record(samples, n, s_total + sigma, y, c, offset)
            if not _depth(table, c, y[U1], y[U2]) > 0.0:
                status = LEFT_DOMAIN
                break
        if status != OK:
            s_total += sigma
            break
        s_total += length
        seg_rows[seg] = n - 1
    y, c, away = _to_home(kinds, charts, table, home, samples, n, seg_rows, y, c, offset)
    return status, y, c, samples[:n], seg_rows, s_total, away


@njit(cache=True)
def forms_batch(kind, chart, params, U):
    """Points, frames, forms, Gaussian curvature and Christoffel symbols at U (N, 2)."""
    N = U.shape[0]
    P = np.empty((N, 3))
    F = np.empty((N, 3, 3))
    M = np.empty((N, 2, 2))
    K = np.empty((N, 2, 2))
    T = np.empty((N, 2))
    G = np.empty((N, 2, 2, 2))
    KG = np.empty(N)
    D = np.empty((6, 3))
    for i in range(N):
        surface_derivs(kind, chart, params, U[i, 0], U[i, 1], D)
        _copy(D[0], P[i])
        KG[i] = forms_at(D, F[i], M[i], K[i], T[i], G[i])
    return P, F, M, K, T, KG, G


@njit(cache=True)
def derivatives_batch(kind, chart, params, U):
    """Chart derivative blocks (N, 6, 3) at U (N, 2)."""
    N = U.shape[0]
    out = np.empty((N, 6, 3))
    for i in range(N):
        surface_derivs(kind, chart, params, U[i, 0], U[i, 1], out[i])
    return out


@njit(cache=True)
def _geodesic_end(kinds, charts, table, c0, u0, v, c_end, rtol, atol, h_init, out):
    """End point (out[0:2]) in chart c_end and ψ (out[2]) of the geodesic from u0 of chart c0 with
    Gauss-frame initial vector v (its length is the geodesic's). Returns a status code
    (``LEFT_DOMAIN`` where the end is outside chart c_end's domain)."""
    length = math.hypot(v[0], v[1])
    y0 = np.array([u0[0], u0[1], 0.0, 0.0, 0.0])
    if length == 0.0 and c0 == c_end:
        out[0], out[1], out[2] = u0[0], u0[1], 0.0
        return OK
    # ψ0 = 0, so the plane heading is α = -β for the body direction β (β = -α - ψ).
    status, y, chart, _, _, _, _ = develop(kinds, charts, table, c0, c_end, y0, np.array([-math.atan2(v[1], v[0])]),
                                        np.array([length]), np.zeros(1), rtol, atol, h_init, np.inf, np.bool_(False),
                                        np.int64(2_000_000))
    out[0], out[1], out[2] = y[U1], y[U2], y[PSI]
    if status == OK and chart != c_end:
        return LEFT_DOMAIN
    return status


@njit(cache=True)
def _chart_residual(table, c, target, end, r):
    for m in range(2):
        d = target[m] - end[m]
        if table[c, PERIODIC + m] != 0.0:
            p = table[c, UPPER + m] - table[c, LOWER + m]
            d -= p * np.round(d / p)
        r[m] = d


@njit(cache=True)
def shoot(kinds, charts, table, c0, u0, c_target, target, v_init, rtol, atol, h_init, tolerance, max_iter):
    """Logarithm map by Newton shooting on the Gauss-frame initial vector v, from u0 of chart c0
    to ``target`` of chart ``c_target`` (of the same atlas).

    Residual: chart difference target - end(v), measured in metres with the metric
    form at the target. Jacobian by forward differences (the integrator's noise,
    ~rtol, over a 1e-7 relative step keeps it accurate to ~1e-5: fast linear
    convergence). Backtracking when a step does not reduce the residual.
    Returns (status, v, residual in metres, iterations).
    """
    D = np.empty((6, 3))
    Fm = np.empty((3, 3))
    Mm = np.empty((2, 2))
    Km = np.empty((2, 2))
    Tm = np.empty(2)
    Gm = np.empty((2, 2, 2))
    surface_derivs(kinds[c_target], charts[c_target], table[c_target, PARAMS:LOWER], target[0], target[1], D)
    forms_at(D, Fm, Mm, Km, Tm, Gm)
    v = v_init.copy()
    end = np.empty(3)
    trial_end = np.empty(3)
    r = np.empty(2)
    r_trial = np.empty(2)
    col = np.empty(2)
    status = _geodesic_end(kinds, charts, table, c0, u0, v, c_target, rtol, atol, h_init, end)
    if status != OK:
        return status, v, np.inf, 0
    _chart_residual(table, c_target, target, end, r)
    norm = math.hypot(Mm[0, 0] * r[0] + Mm[0, 1] * r[1], Mm[1, 1] * r[1])
    J = np.empty((2, 2))
    vp = np.empty(2)
    for it in range(max_iter):
        if norm <= tolerance:
            return OK, v, norm, it
        step = 1e-7 * max(math.hypot(v[0], v[1]), 1e-3 * h_init)
        for m in range(2):
            vp[0], vp[1] = v[0], v[1]
            vp[m] += step
            status = _geodesic_end(kinds, charts, table, c0, u0, vp, c_target, rtol, atol, h_init, trial_end)
            if status != OK:
                return status, v, norm, it
            _chart_residual(table, c_target, trial_end, end, col)
            # d(end)/dv_m; the residual's derivative is its negative.
            J[0, m] = col[0] / step
            J[1, m] = col[1] / step
        det = J[0, 0] * J[1, 1] - J[0, 1] * J[1, 0]
        if det == 0.0 or not math.isfinite(det):
            return NOT_CONVERGED, v, norm, it
        d0 = (J[1, 1] * r[0] - J[0, 1] * r[1]) / det
        d1 = (-J[1, 0] * r[0] + J[0, 0] * r[1]) / det
        lam = 1.0
        improved = False
        for _ in range(12):
            vp[0] = v[0] + lam * d0
            vp[1] = v[1] + lam * d1
            status = _geodesic_end(kinds, charts, table, c0, u0, vp, c_target, rtol, atol, h_init, trial_end)
            if status == OK:
                _chart_residual(table, c_target, target, trial_end, r_trial)
                trial = math.hypot(Mm[0, 0] * r_trial[0] + Mm[0, 1] * r_trial[1], Mm[1, 1] * r_trial[1])
                if trial < norm:
                    v[0], v[1] = vp[0], vp[1]
                    _copy(trial_end, end)
                    _copy(r_trial, r)
                    norm = trial
                    improved = True
                    break
            lam *= 0.5
        if not improved:
            return NOT_CONVERGED, v, norm, it
    return (OK if norm <= tolerance else NOT_CONVERGED), v, norm, max_iter
