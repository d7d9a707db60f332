"""Surface geometry against closed forms that do not use the chart's forms code."""

import math

import numpy as np
import pytest

from ompl_rolling.errors import ChartDomainError, InvalidInputError, NumericalFailure
from ompl_rolling.geometry.surface import ChartDomain, Ellipsoid, ParametricSurface, Sphere

from conftest import PAPER_SPHEROID, TRIAXIAL, random_interior_points


def ellipsoid_gaussian_curvature(axes, p):
    """Closed form K = 1 / (a²b²c² (x²/a⁴ + y²/b⁴ + z²/c⁴)²)."""
    a = np.asarray(axes)
    return 1.0 / (np.prod(a) ** 2 * np.sum(p ** 2 / a ** 4, axis=-1) ** 2)


def test_sphere_forms(sphere):
    u = random_interior_points(sphere, 50, np.random.default_rng(1))
    f = sphere.forms(u)
    np.testing.assert_allclose(f.curvature, np.broadcast_to(np.eye(2) / 0.1, f.curvature.shape), atol=1e-12)
    np.testing.assert_allclose(f.gaussian_curvature, 100.0, rtol=1e-12)
    # The outward normal of a sphere is the radial direction.
    np.testing.assert_allclose(f.frame[..., 2], f.point / 0.1, atol=1e-14)


@pytest.mark.parametrize("axes", [PAPER_SPHEROID, TRIAXIAL, (0.05, 0.2, 0.11)])
def test_ellipsoid_forms_against_closed_forms(axes):
    surface = Ellipsoid(axes)
    u = random_interior_points(surface, 200, np.random.default_rng(2))
    f = surface.forms(u)
    p = f.point
    # On the surface.
    np.testing.assert_allclose(np.sum(p ** 2 / np.square(axes), axis=-1), 1.0, rtol=1e-13)
    # Orthonormal right-handed frame, z_o the outward normal ∝ D⁻¹ p.
    np.testing.assert_allclose(f.frame.swapaxes(-1, -2) @ f.frame, np.broadcast_to(np.eye(3), f.frame.shape), atol=1e-13)
    np.testing.assert_allclose(np.linalg.det(f.frame), 1.0, atol=1e-13)
    grad = p / np.square(axes)
    np.testing.assert_allclose(f.frame[..., 2], grad / np.linalg.norm(grad, axis=-1, keepdims=True), atol=1e-13)
    # K_o symmetric positive definite with det K_o = Gaussian curvature (closed form).
    np.testing.assert_allclose(f.curvature, f.curvature.swapaxes(-1, -2), atol=1e-10)
    assert np.all(np.linalg.eigvalsh(f.curvature) > 0)
    np.testing.assert_allclose(f.gaussian_curvature, ellipsoid_gaussian_curvature(axes, p), rtol=1e-11)
    # M_o upper triangular with J = [x_o y_o] M_o.
    D = surface.derivatives(u)
    J = np.stack([D[..., 1, :], D[..., 2, :]], axis=-1)
    np.testing.assert_allclose(f.frame[..., :2] @ f.metric, J, atol=1e-14)
    assert np.all(f.metric[..., 1, 0] == 0)


def test_principal_radii_at_the_spheroid_pole(spheroid):
    """At the short-axis pole of (a, a, c) both radii of curvature are a²/c; K = c²/a⁴."""
    f = spheroid.forms(spheroid.support_chart([0.0, 0.0, -1.0]))
    np.testing.assert_allclose(f.curvature, np.eye(2) * 0.10 / 0.15 ** 2, atol=1e-12)
    np.testing.assert_allclose(f.gaussian_curvature, 19.753086419753, rtol=1e-12)


@pytest.mark.parametrize("axes", [PAPER_SPHEROID, TRIAXIAL, (0.05, 0.2, 0.11)])
def test_chart_regular_at_both_ends_of_the_shortest_axis(axes):
    surface = Ellipsoid(axes)
    short = int(np.argmin(axes))
    for sign in (-1.0, 1.0):
        n = np.zeros(3)
        n[short] = sign
        u = surface.support_chart(n)
        assert surface.domain.contains(u)
        # Far from the chart's poles (they are on the longest axis).
        assert 0.5 < u[0] < math.pi - 0.5
        f = surface.forms(u)
        np.testing.assert_allclose(f.frame[..., 2], n, atol=1e-14)
        assert np.all(np.isfinite(f.torsion)) and f.metric[0, 0] * f.metric[1, 1] > 1e-3 * min(axes) ** 2


def test_christoffel_symbols_against_metric_derivatives(triaxial):
    """Γ^k_ij = ½ g^kl (∂_i g_jl + ∂_j g_il - ∂_l g_ij), with ∂g by central differences."""
    u = random_interior_points(triaxial, 20, np.random.default_rng(3))

    def metric(u):
        D = triaxial.derivatives(u)
        J = np.stack([D[..., 1, :], D[..., 2, :]], axis=-1)
        return J.swapaxes(-1, -2) @ J

    h = 1e-5
    dg = np.stack([(metric(u + h * e) - metric(u - h * e)) / (2 * h) for e in np.eye(2)], axis=1)  # [n, l, i, j]
    g_inv = np.linalg.inv(metric(u))
    # dg[n, l, i, j] = ∂_l g_ij; A[n, i, j, m] = ∂_i g_jm + ∂_j g_im - ∂_m g_ij.
    A = dg + dg.transpose(0, 2, 1, 3) - dg.transpose(0, 2, 3, 1)
    expected = 0.5 * np.einsum("nkm,nijm->nkij", g_inv, A)
    got = triaxial.forms(u).christoffel
    np.testing.assert_allclose(got, expected, atol=1e-7 * np.abs(expected).max())


def test_batched_shapes(spheroid):
    u = random_interior_points(spheroid, 12, np.random.default_rng(4)).reshape(3, 4, 2)
    f = spheroid.forms(u)
    assert f.point.shape == (3, 4, 3) and f.frame.shape == (3, 4, 3, 3)
    assert f.metric.shape == (3, 4, 2, 2) and f.torsion.shape == (3, 4, 2)
    assert f.gaussian_curvature.shape == (3, 4) and f.christoffel.shape == (3, 4, 2, 2, 2)
    np.testing.assert_array_equal(f.point[1, 2], spheroid.point(u[1, 2]))


def test_support_chart_inverts_the_gauss_map(surface):
    rng = np.random.default_rng(5)
    u = random_interior_points(surface, 100, rng)
    normals = surface.frame(u)[..., 2]
    back = surface.support_chart(normals)
    np.testing.assert_allclose(surface.point(back), surface.point(u), atol=1e-13)


def test_domain_is_checked(spheroid):
    with pytest.raises(ChartDomainError, match=r"u: outside the chart domain"):
        spheroid.check_in_domain([0.001, 0.0])
    with pytest.raises(InvalidInputError, match="semi_axes"):
        Ellipsoid((0.1, -0.1, 0.1))
    with pytest.raises(InvalidInputError, match="radius"):
        Sphere(float("nan"))


def _ellipsoid_chart(u1, u2):
    # The built-in chart of the paper's spheroid, written as a user would.
    return (0.15 * math.cos(u1), 0.15 * math.sin(u1) * math.cos(u2), 0.10 * math.sin(u1) * math.sin(u2))


def _inward_chart(u1, u2):
    return (0.15 * math.cos(u1), 0.15 * math.sin(u1) * math.cos(-u2), 0.10 * math.sin(u1) * math.sin(-u2))


def test_parametric_surface_matches_the_analytic_ellipsoid(spheroid):
    custom = ParametricSurface(_ellipsoid_chart, spheroid.domain, name="user spheroid")
    u = random_interior_points(spheroid, 100, np.random.default_rng(6))
    a, b = custom.forms(u), spheroid.forms(u)
    np.testing.assert_allclose(a.point, b.point, atol=1e-15)
    np.testing.assert_allclose(a.frame, b.frame, atol=1e-10)
    np.testing.assert_allclose(a.metric, b.metric, atol=1e-11)
    np.testing.assert_allclose(a.curvature, b.curvature, rtol=1e-8, atol=1e-8)
    np.testing.assert_allclose(a.torsion, b.torsion, rtol=1e-8, atol=1e-8)
    np.testing.assert_allclose(a.gaussian_curvature, b.gaussian_curvature, rtol=1e-8)
    assert abs(custom.size - 0.15) < 1e-3


@pytest.mark.filterwarnings("ignore::numba.core.errors.NumbaWarning")
def test_parametric_surface_rejects_bad_charts(spheroid):
    with pytest.raises(InvalidInputError, match="inward"):
        ParametricSurface(_inward_chart, spheroid.domain)
    with pytest.raises(InvalidInputError, match="numba cannot compile"):
        ParametricSurface(lambda u1, u2: {"x": u1}, spheroid.domain)
    with pytest.raises(InvalidInputError, match="domain"):
        ParametricSurface(_ellipsoid_chart, ChartDomain((1.0, 0.0), (0.5, 1.0)))


def test_curvature_and_torsion_forms_against_frame_derivatives(triaxial):
    """K_o = [x_o y_o]ᵀ [∂z_o/∂u ∂z_o/∂v] M_o⁻¹ and T_o = y_oᵀ [∂x_o/∂u ∂x_o/∂v] M_o⁻¹, with the
    frame derivatives by central differences of the frame (a first-derivative quantity)."""
    u = random_interior_points(triaxial, 30, np.random.default_rng(7))
    f = triaxial.forms(u)
    h = 1e-6
    dF = np.stack([(triaxial.frame(u + h * e) - triaxial.frame(u - h * e)) / (2 * h) for e in np.eye(2)], axis=-1)
    M_inv = np.linalg.inv(f.metric)
    E = f.frame[..., :2]  # (n, 3, 2)
    K_fd = np.einsum("nri,nrj->nij", E, dF[:, :, 2, :]) @ M_inv
    T_fd = np.einsum("nr,nrj->nj", f.frame[..., 1], dF[:, :, 0, :])[:, None, :] @ M_inv
    np.testing.assert_allclose(f.curvature, K_fd, atol=1e-7 * np.abs(f.curvature).max())
    np.testing.assert_allclose(f.torsion, T_fd[:, 0, :], atol=1e-7 * np.abs(f.torsion).max())


@pytest.mark.parametrize("axes", [(0.09, 0.12, 0.06), (0.06, 0.09, 0.12)])
def test_longest_axis_along_y_or_z(axes):
    """The chart's poles follow the longest axis; the forms stay right (closed-form K, outward z_o)."""
    surface = Ellipsoid(axes)
    assert surface.polar_axis == int(np.argmax(axes))
    u = random_interior_points(surface, 100, np.random.default_rng(8))
    f = surface.forms(u)
    grad = f.point / np.square(axes)
    np.testing.assert_allclose(f.frame[..., 2], grad / np.linalg.norm(grad, axis=-1, keepdims=True), atol=1e-13)
    np.testing.assert_allclose(f.gaussian_curvature, ellipsoid_gaussian_curvature(axes, f.point), rtol=1e-11)
    assert surface.max_curvature == pytest.approx(max(axes) / min(axes) ** 2)


def test_bad_normals_and_poles_are_named(spheroid):
    with pytest.raises(InvalidInputError, match=r"normal: expected finite non-zero 3-D directions"):
        spheroid.support_chart([0.0, 0.0, 0.0])
    with pytest.raises(ChartDomainError, match=r"normal: its support point is at a pole of the chart"):
        spheroid.support_chart([1.0, 0.0, 0.0])
    with pytest.raises(ChartDomainError, match=r"u: outside the chart domain"):
        spheroid.forms([0.0, 0.3])


def _chart_with_a_nan_band(u1, u2):
    # A sphere chart that is NaN on a band 0.509 < u1 < 0.541, between the points the
    # constructor samples: as a user's chart can be where a sqrt goes negative.
    z = math.nan if 0.509 < u1 < 0.541 else -0.1 * math.cos(u1)
    return (0.1 * math.sin(u1) * math.cos(u2), -0.1 * math.sin(u1) * math.sin(u2), z)


def test_non_finite_chart_values_stop_the_integration():
    """A NaN in the chart never comes back as a successful roll."""
    from ompl_rolling.geometry.development import DevelopmentFailed, develop

    surface = ParametricSurface(_chart_with_a_nan_band, ChartDomain((0.05, -math.pi), (1.0, math.pi), (False, True)))
    frame = surface.frame([0.3, 0.0])
    assert frame[2, 2] < 0  # outward at the bottom: this chart is oriented right
    # Body direction +u1 is x_o: roll along the plane heading -β = 0 with ψ = 0, sampled
    # densely (a meridian of a sphere is so easy that unsampled steps could jump the band).
    with pytest.raises(DevelopmentFailed, match=r"stopped after 0\.02\d* m: .*non-finite chart values"):
        develop(surface, [0.3, 0.0], 0.0, [0.0, 0.0], [0.0], [0.06], max_step=1e-3)
    with pytest.raises(NumericalFailure, match="singular or non-finite chart derivatives"):
        surface.forms([0.52, 0.0])
