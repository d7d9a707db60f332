"""Rolling along plane paths against closed forms and independent quadratures."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from ompl_rolling.geometry.development import plane_heading
from ompl_rolling.geometry.geodesics import exp_map, log_map
from ompl_rolling.kinematics.pose import rotation_angle
from ompl_rolling.kinematics.rolling import RollingState, roll_curve, roll_path, roll_polyline

from conftest import ROOT, bottom_of, gauss_image_solid_angle


def lambert_quadrilateral(r, rho, theta):
    """Plane trace of the sphere's geodesic quadrilateral R(θ, ρ), closed form (docs/method.md §2–§3)."""
    phi = math.pi / 2 + math.asin(math.sin(rho / r) ** 2)
    rho1 = r * math.atan(math.sin(rho / r))
    segments = [[theta, rho], [theta + math.pi / 2, rho1], [theta + 1.5 * math.pi - phi, rho1], [theta - phi, rho]]
    return phi, rho1, segments


def test_sphere_roll_turns_by_length_over_radius(sphere):
    state = RollingState.of(bottom_of(sphere), [0.3, -0.2], 0.4)
    heading, length = 0.7, 0.25
    path = roll_polyline(sphere, state, [[heading, length]])
    R, t = path.poses()
    rotvec = Rotation.from_matrix(R[-1] @ R[0].T).as_rotvec()
    assert np.linalg.norm(rotvec) == pytest.approx(length / 0.1, abs=1e-10)
    # Rolling towards the heading turns the ball about the horizontal axis e3 × heading.
    axis = np.cross([0, 0, 1], [math.cos(heading), math.sin(heading), 0])
    np.testing.assert_allclose(rotvec / np.linalg.norm(rotvec), axis, atol=1e-12)
    np.testing.assert_allclose(t[-1] - t[0], length * np.array([math.cos(heading), math.sin(heading), 0]), atol=1e-12)
    np.testing.assert_allclose(path.x[-1], state.x + length * np.array([math.cos(heading), math.sin(heading)]), atol=1e-14)


def test_lambert_quadrilateral_on_the_sphere(sphere):
    phi, rho1, segments = lambert_quadrilateral(0.1, 0.04, 0.3)
    assert phi - math.pi / 2 == pytest.approx(0.1522340, abs=5e-8)
    assert rho1 == pytest.approx(0.0371351, abs=5e-8)
    state = RollingState.of(bottom_of(sphere), [0.0, 0.0], 0.0)
    end = roll_polyline(sphere, state, segments).final_state
    # The contact returns to its start and ψ changes by φ - π/2 (left-turning loop).
    np.testing.assert_allclose(sphere.point(end.u), sphere.point(state.u), atol=1e-12)
    assert end.psi - state.psi == pytest.approx(phi - math.pi / 2, abs=1e-11)


def _geodesic_polygon(surface, vertices):
    """Plane polyline whose development is the closed geodesic polygon through ``vertices``."""
    segments, psi = [], 0.0
    for a, b in zip(vertices, vertices[1:] + vertices[:1]):
        g = log_map(surface, a, b)
        segments.append([plane_heading(g.direction, psi), g.length])
        psi += g.holonomy
    return segments


def _chart_quadrature_of_curvature(surface, axes, boundary):
    """∫∫ K dA over the chart region inside ``boundary`` (m, 2), with K from the ellipsoid's
    closed form and dA = |f_u × f_v| from central differences of the chart points: a fan of
    triangles from the centroid, Gauss–Legendre in the Duffy square of each."""
    c = boundary.mean(axis=0)
    p, q = boundary, np.roll(boundary, -1, axis=0)
    xs, ws = np.polynomial.legendre.leggauss(8)
    s, ws_s = (xs + 1) / 2, ws / 2
    ts, ws_t = np.array([0.5 - 0.5 / math.sqrt(3), 0.5 + 0.5 / math.sqrt(3)]), np.array([0.5, 0.5])
    S, Tt = np.meshgrid(s, ts, indexing="ij")
    W = np.outer(ws_s, ws_t) * S  # Duffy Jacobian factor s
    pts = c + S[None, :, :, None] * ((p - c)[:, None, None, :] + Tt[None, :, :, None] * (q - p)[:, None, None, :])
    e, f = p - c, q - p
    det = np.abs(e[:, 0] * f[:, 1] - e[:, 1] * f[:, 0])
    h = 1e-6
    fu = (surface.point(pts + [h, 0]) - surface.point(pts - [h, 0])) / (2 * h)
    fv = (surface.point(pts + [0, h]) - surface.point(pts - [0, h])) / (2 * h)
    area_element = np.linalg.norm(np.cross(fu, fv), axis=-1)
    x = surface.point(pts)
    a = np.asarray(axes)
    K = 1.0 / (np.prod(a) ** 2 * np.sum(x ** 2 / a ** 4, axis=-1) ** 2)
    return float(np.sum(det[:, None, None] * W * K * area_element))


@pytest.mark.parametrize("name", ["spheroid", "triaxial"])
def test_gauss_bonnet_holonomy_of_closed_loops(name, request):
    """Rolling a closed geodesic polygon changes ψ by the integral of K over the enclosed region."""
    surface = request.getfixturevalue(name)
    axes = surface.semi_axes
    base = surface.support_chart([0.3, -0.2, -1.0])
    vertices = [base, exp_map(surface, base, 0.2, 0.06).end, exp_map(surface, base, 1.5, 0.05).end,
                exp_map(surface, base, 2.8, 0.04).end]
    segments = _geodesic_polygon(surface, vertices)
    state = RollingState.of(base, [0.0, 0.0], 0.0)
    path = roll_polyline(surface, state, segments, max_step=2e-5)
    np.testing.assert_allclose(surface.point(path.u[-1]), surface.point(base), atol=1e-12)
    holonomy = path.psi[-1] - path.psi[0]
    # Independent 1: the solid angle of the Gauss image of the loop (closed-form normals ∝ D⁻¹p),
    # signed counter-clockwise seen from outside. Parallel transport round a loop turns a vector
    # by +∫∫K dA counter-clockwise, and body angles change by -Δψ, so Δψ = -Ω.
    p = surface.point(path.u[:-1])
    normals = p / np.square(axes)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    solid_angle = gauss_image_solid_angle(normals)
    print(f"{name}: holonomy {holonomy:.12f}, solid angle {solid_angle:.12f}", end=" ")
    assert -solid_angle == pytest.approx(holonomy, rel=1e-8)
    # Independent 2: quadrature of the closed-form K over the chart region (chord error ~ (h κ)² ≲ 1e-8).
    integral = _chart_quadrature_of_curvature(surface, axes, path.u[:-1])
    print(f"quadrature {integral:.12f}")
    assert integral == pytest.approx(abs(holonomy), rel=1e-8)
    assert abs(holonomy) > 0.01  # a loop that actually encloses curvature


def test_arcs_agree_with_the_general_curve_integrator(triaxial):
    """The compiled path of arcs and scipy's DOP853 on a heading function agree."""
    state = RollingState.of(triaxial.support_chart([0.2, 0.1, -1.0]), [0.1, 0.2], 0.5)
    segments = [[0.3, 0.05, 12.0], [0.9, 0.04, -20.0]]
    arcs = roll_path(triaxial, state, segments).final_state

    def heading(s):
        return 0.3 + 12.0 * s if s <= 0.05 else 0.9 - 20.0 * (s - 0.05)

    curve = roll_curve(triaxial, state, heading, 0.05).final_state
    first = roll_path(triaxial, state, segments[:1]).final_state
    np.testing.assert_allclose(curve.u, first.u, atol=1e-10)
    np.testing.assert_allclose(curve.x, first.x, atol=1e-11)
    assert curve.psi == pytest.approx(first.psi, abs=1e-10)
    # The plane trace of an arc is a circle of radius 1/κ.
    x = np.array(state.x)
    for a0, length, k in segments:
        x = x + np.array([math.sin(a0 + k * length) - math.sin(a0), math.cos(a0) - math.cos(a0 + k * length)]) / k
    np.testing.assert_allclose(arcs.x, x, atol=1e-12)


def test_integration_accuracy_converges(spheroid):
    """The default tolerance is within 1e-10 × size of a much tighter integration."""
    state = RollingState.of(bottom_of(spheroid), [0.0, 0.0], 0.0)
    segments = [[0.1, 0.1], [1.7, 0.08], [3.0, 0.12], [-1.9, 0.09]]
    a = roll_polyline(spheroid, state, segments).final_state
    b = roll_polyline(spheroid, state, segments, tolerance=1e-14).final_state
    R_a = roll_polyline(spheroid, state, segments).poses()[0][-1]
    R_b = roll_polyline(spheroid, state, segments, tolerance=1e-14).poses()[0][-1]
    assert np.max(np.abs(spheroid.point(a.u) - spheroid.point(b.u))) < 1e-10 * spheroid.size
    assert abs(a.psi - b.psi) < 1e-10
    assert rotation_angle(R_a, R_b) < 1e-10


def test_samples_are_dense_and_include_segment_ends(spheroid):
    state = RollingState.of(bottom_of(spheroid), [0.0, 0.0], 0.0)
    segments = [[0.0, 0.01], [2.0, 0.0173], [4.0, 0.004]]
    path = roll_polyline(spheroid, state, segments, max_step=1e-3)
    assert np.max(np.diff(path.s)) <= 1e-3 + 1e-15
    np.testing.assert_allclose(path.s[path.segment_ends], np.cumsum([0.01, 0.0173, 0.004]), atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(np.diff(path.x, axis=0), axis=1), np.diff(path.s), atol=1e-14)


@pytest.mark.parametrize("axes, length, curvature", [((0.1, 0.1, 0.1), 2 * math.pi * 0.1, 0.0),
                                                     ((0.04, 0.04, 0.07), 0.35, 0.0),
                                                     ((0.09, 0.12, 0.06), 0.3, 3.0)])
def test_general_curve_crosses_the_poles_of_its_chart(axes, length, curvature):
    """roll_curve goes on in the atlas's other charts near its chart's poles: a ball rolled straight
    for a whole turn (over both poles), an egg end over end, a triaxial body on an arc over the end
    of its longest axis; against the rigid-body roller (no chart, no contact equation) and the
    compiled development of the same arc."""
    from ompl_rolling.geometry.surface import Ellipsoid
    from ompl_rolling.verification import body_of, roll_rigid_body, verify_trajectory

    surface = Ellipsoid(axes)
    state = RollingState.of([0.4, 0.3], [0.1, -0.2], 0.0)  # heading π runs to the pole u1 = 0
    path = roll_curve(surface, state, lambda s: math.pi + curvature * s, length)
    assert len(np.unique(path.charts)) >= 2 and path.charts[-1] == surface.chart_index
    R, t = path.poses()
    reference = roll_rigid_body(body_of(surface), R[0], t[0], [[math.pi, length, curvature]])
    assert rotation_angle(R[-1], reference.final_R) < 1e-9
    np.testing.assert_allclose(t[-1], reference.final_t, atol=1e-9 * surface.size)
    assert verify_trajectory(body_of(surface), R, t, path.x).ok
    compiled = roll_path(surface, state, [[math.pi, length, curvature]]).final_state
    end = path.final_state
    np.testing.assert_allclose(end.u, compiled.u, atol=1e-9)
    assert end.psi == pytest.approx(compiled.psi, abs=1e-9)  # the same branch of ψ


def test_general_curve_stops_at_the_edge_of_a_single_chart():
    """On a user's surface of one chart roll_curve checks the domain continuously, not only at
    its samples."""
    from ompl_rolling.geometry.development import DevelopmentFailed
    from ompl_rolling.geometry.surface import ChartDomain, ParametricSurface

    def ball(u1, u2):
        return (0.1 * math.cos(u1), 0.1 * math.sin(u1) * math.cos(u2), 0.1 * math.sin(u1) * math.sin(u2))

    one_chart = ParametricSurface(ball, ChartDomain((0.02, -math.pi), (math.pi - 0.02, math.pi), (False, True)))
    # From u1 = 0.3 straight over the chart pole at u1 = 0 (domain: u1 > 0.02).
    state = RollingState.of([0.3, 0.0], [0.0, 0.0], 0.0)
    with pytest.raises(DevelopmentFailed, match=r"left the chart's regular domain") as failure:
        roll_curve(one_chart, state, lambda s: math.pi, 0.04, max_step=0.02)
    assert failure.value.s_reached == pytest.approx(0.028, abs=1e-6)
    path = roll_curve(one_chart, state, lambda s: 0.0, 0.01)
    assert np.max(np.diff(path.s)) <= 0.1 / 200 + 1e-15 and path.s[-1] == 0.01 and path.chart is None
    # Obliquely to the edge too (the event's point is on it, where the chart's frame is still read).
    with pytest.raises(DevelopmentFailed, match=r"left the chart's regular domain"):
        roll_curve(one_chart, RollingState.of([0.1297, -0.7154], [0.0, 0.0], 0.0), lambda s: 3.0995, 0.02297)


def test_general_curve_and_the_compiled_development_agree_on_users_atlases():
    """On a user's atlas both leave a chart at its edge (and return to the start's chart only
    there, or at the end): the same end, ψ on the same branch. The ball with a thin patch over
    its pole: the compiled development stopped with a spurious LEFT_DOMAIN where the contact left
    the patch (the main chart still had it)."""
    from ompl_rolling.geometry.atlas import join_charts
    from ompl_rolling.geometry.surface import ChartDomain, ParametricSurface
    from ompl_rolling.task import load_task

    def around_x(u1, u2):
        return (0.1 * math.cos(u1), 0.1 * math.sin(u1) * math.cos(u2), 0.1 * math.sin(u1) * math.sin(u2))

    def around_z(v1, v2):
        return (0.1 * math.sin(v1) * math.cos(v2), 0.1 * math.sin(v1) * math.sin(v2), 0.1 * math.cos(v1))

    ball = join_charts([
        ParametricSurface(around_x, ChartDomain((0.02, -math.pi), (math.pi - 0.02, math.pi), (False, True))),
        ParametricSurface(around_z, ChartDomain((math.pi / 2 - 0.06, -0.06), (math.pi / 2 + 0.06, 0.06), (False, False)))])
    egg = load_task(ROOT / "configs" / "egg_end_over_end.yaml").surface  # configs/egg.py: egg_atlas
    for surface, u, psi, heading, length in [(ball, [0.4, 0.00709297], 2.7027822, 0.5235988, 0.06),
                                             (ball, [0.4, -0.11290113], -0.4600413, -2.6179939, 0.06),
                                             (egg, [0.23501416, 0.15893185], 2.5960033, -0.9217929, 0.3789648)]:
        state = RollingState.of(u, [0.0, 0.0], psi)
        curve = roll_curve(surface, state, lambda s: heading, length).final_state
        compiled = roll_path(surface, state, [[heading, length]]).final_state
        np.testing.assert_allclose(curve.u, compiled.u, atol=1e-9)
        assert curve.psi == pytest.approx(compiled.psi, abs=1e-9)


def test_the_sphere_rolls_in_closed_form_as_the_integrator_does(sphere):
    """A sphere is developed in closed form (R(h) = R_z(κh) exp(h[ω₀ − κe₃]×) R(0)); the
    integrator, on an ellipsoid one rounding step away from that sphere, agrees at every
    segment end (ψ to a whole turn: these paths cross the chart's poles, in the other charts of
    the atlas, where ψ of this chart winds), and both cross a pole alike."""
    from ompl_rolling.geometry.development import DevelopmentFailed, develop
    from ompl_rolling.geometry.surface import Ellipsoid

    near = Ellipsoid((np.nextafter(0.1, 1.0), 0.1, 0.1))
    assert near._kernel_args[2][0] != near._kernel_args[2][1]  # the integrator's path
    rng = np.random.default_rng(3)
    for _ in range(30):
        n = int(rng.integers(1, 10))
        pieces = (rng.uniform(-math.pi, math.pi, n), rng.uniform(0.0, 0.25, n),
                  rng.normal(0.0, 15.0, n) * (rng.random(n) < 0.7))
        u0 = [rng.uniform(0.5, math.pi - 0.5), rng.uniform(-math.pi, math.pi)]
        psi0 = rng.uniform(-3.0, 3.0)
        try:
            reference = develop(near, u0, psi0, [0.1, -0.2], *pieces, max_step=0.01)
        except DevelopmentFailed:  # a segment ends at a pole of the chart
            with pytest.raises(DevelopmentFailed, match="left the chart"):
                develop(sphere, u0, psi0, [0.1, -0.2], *pieces)
            continue
        exact = develop(sphere, u0, psi0, [0.1, -0.2], *pieces, max_step=0.01)
        assert np.max(np.diff(exact.s)) <= 0.01 + 1e-15
        a, b = reference.segment_ends, exact.segment_ends
        np.testing.assert_allclose(exact.s[b], reference.s[a], atol=1e-14)
        np.testing.assert_allclose(exact.u[b], reference.u[a], atol=1e-10)
        np.testing.assert_allclose(np.remainder(exact.psi[b] - reference.psi[a] + math.pi, 2 * math.pi) - math.pi,
                                   0.0, atol=1e-10)
        np.testing.assert_allclose(exact.x[b], reference.x[a], atol=1e-12)
    # Straight over the pole at u1 = 0 (the domain ends at 0.02): 0.4 rad of a great circle.
    for body in (sphere, near):
        over = develop(body, [0.3, 0.0], 0.0, [0.0, 0.0], [math.pi], [0.04], max_step=1e-3)
        np.testing.assert_allclose(over.final_u, [0.1, -math.pi], atol=1e-10)
        assert set(over.chart.tolist()) > {0}


@pytest.mark.parametrize("name", ["sphere", "triaxial"])
def test_many_paths_in_one_call_roll_as_each_alone(name, request):
    """develop_ends (one call for many paths, as finite-difference Jacobians roll them) gives
    each path's segment ends bit for bit as develop does, each in its chart; a path whose last end
    is outside the start's chart (at its pole), or with a non-finite or negative value, fails alone."""
    from ompl_rolling.geometry.development import develop, develop_ends

    surface = request.getfixturevalue(name)
    u0 = bottom_of(surface)
    rng = np.random.default_rng(8)
    H, L, K = rng.uniform(-3, 3, (8, 5)), rng.uniform(0.0, 0.1, (8, 5)), rng.normal(0.0, 8.0, (8, 5))
    L[1, 2] = 0.0  # a piece of zero length
    H[2, 0], L[3, 1] = math.nan, -0.01
    # Along x_o (β = 0, so α = -ψ): the meridian of the x-z plane, to the chart's pole at -a e_x (a
    # quarter ellipse: there it fails), and over it (in the atlas's other charts).
    a, c = surface.semi_axes[0], surface.semi_axes[2]
    t = np.linspace(0.0, math.pi / 2, 200_001)
    quarter = float(np.trapezoid(np.hypot(a * np.sin(t), c * np.cos(t)), t))
    H[4], L[4], K[4] = -0.4, [quarter, 0, 0, 0, 0], 0.0
    H[6], L[6], K[6] = -0.4, [3.0, 0, 0, 0, 0], 0.0
    H[7], L[7], K[7] = -0.4, [quarter, quarter, 0, 0, 0], 0.0  # a segment ends at the pole, the last past it
    ok, ends, charts = develop_ends(surface, u0, 0.4, [0.1, 0.2], H, L, K)
    assert ok.tolist() == [True, True, False, False, False, True, True, True]
    assert charts[7].tolist() == [0, charts[7, 1], 0, 0, 0, 0] and charts[7, 1] != 0
    for r in np.flatnonzero(ok):
        one = develop(surface, u0, 0.4, [0.1, 0.2], H[r], L[r], K[r], ends_in="any")
        rows = np.concatenate([[0], one.segment_ends])
        np.testing.assert_array_equal(charts[r], one.chart[rows])
        np.testing.assert_array_equal(surface.domain.wrap(ends[r][:, :2]), one.u[rows])  # u2 comes unwrapped
        np.testing.assert_array_equal(ends[r][:, 2], one.psi[rows])
        np.testing.assert_array_equal(ends[r][:, 3:], one.x[rows])
    assert np.all(np.isnan(ends[~ok]))
