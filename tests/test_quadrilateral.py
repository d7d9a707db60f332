"""Geodesic quadrilaterals R(θ, ρ) (paper §4): closed forms, rolling, the verifier, failures."""

import math

import numpy as np
import pytest

from ompl_rolling.errors import InvalidInputError, NumericalFailure
from ompl_rolling.kinematics.pose import state_to_pose
from ompl_rolling.kinematics.rolling import RollingState, roll_polyline
from ompl_rolling.local import QuadrilateralError, geodesic_quadrilateral
from ompl_rolling.verification import body_of, verify_trajectory

from conftest import bottom_of, gauss_image_solid_angle

#: Relative agreement asked of predicted and rolled actions; the integrator's own error
#: is about 1e-12 of the length rolled (DEFAULT_TOLERANCE), far below.
REL = 1e-9
#: Accuracy of quantities integrated along a path of length L on a body of size S: lengths
#: within ACC·L metres, angles within ACC·L/S radians (DEFAULT_TOLERANCE = 1e-12, measured
#: against closed forms in test_geodesics; a factor 10 of margin).
ACC = 1e-11


def tilted_base(surface):
    """A contact point away from the axis ends (no symmetry to hide a sign error)."""
    return surface.support_chart([0.3, -0.2, -1.0])


def roll_quadrilateral(surface, q, x0=(0.2, -0.1), **kwargs):
    state = RollingState.of(q.u_base, x0, q.psi)
    return state, roll_polyline(surface, state, q.segments, **kwargs)


def assert_rolls_as_predicted(surface, q):
    """Rolling q.segments returns the contact to u_base and acts by q.xi (to REL)."""
    state, path = roll_quadrilateral(surface, q)
    end = path.final_state
    closure = np.linalg.norm(surface.point(end.u) - surface.point(q.u_base))
    assert closure <= REL * q.rho, f"contact misses the base by {closure:.3e} m"
    v, dpsi = q.xi
    assert np.linalg.norm(end.x - state.x - v) <= REL * np.linalg.norm(v)
    # ψ is an angle: a loop around a singularity of the chart's frame (here the chart
    # poles, on the sphere's x axis) adds a whole turn to the continuous ψ.
    assert abs(math.remainder(end.psi - state.psi - dpsi, 2 * math.pi)) <= REL * abs(dpsi)
    return path


def test_sphere_matches_the_lambert_quadrilateral_closed_form(sphere):
    r = 0.1
    q = geodesic_quadrilateral(sphere, bottom_of(sphere), 0.0, 0.3, 0.04)
    assert q.phi - math.pi / 2 == pytest.approx(0.1522340, abs=5e-8)
    assert q.rho1 == pytest.approx(0.0371351, abs=5e-8)
    rng = np.random.default_rng(30)
    # Up to just below the range limit πr/2 = 0.15708 m (where u2 reaches u1').
    for rho in (0.005, 0.04, 0.1, 0.155):
        u = sphere.support_chart(rng.normal(size=3))
        psi, theta = rng.uniform(-math.pi, math.pi, 2)
        q = geodesic_quadrilateral(sphere, u, psi, theta, rho)
        path_length = rho + q.rho1  # integrated to reach u2
        assert q.phi == pytest.approx(math.pi / 2 + math.asin(math.sin(rho / r) ** 2), abs=ACC * path_length / r)
        assert q.rho1 == pytest.approx(r * math.atan(math.sin(rho / r)), abs=ACC * path_length)
        assert q.rho1_prime == pytest.approx(q.rho1, abs=ACC * path_length)
        assert q.dpsi == q.phi - math.pi / 2
        assert_rolls_as_predicted(sphere, q)


def test_segments_follow_eq_11_and_roll_as_predicted(surface):
    rng = np.random.default_rng(31)
    for _ in range(3):
        u = tilted_base(surface) if _ == 0 else surface.support_chart(rng.normal(size=3) * [1, 1, 3])
        psi, theta = rng.uniform(-math.pi, math.pi, 2)
        q = geodesic_quadrilateral(surface, u, psi, theta, rng.uniform(0.02, 0.05))
        # Headings from the geodesics' directions and the running ψ agree with eq. 11 ...
        expected = np.array([theta, theta + math.pi / 2, theta + 1.5 * math.pi - q.phi, theta - q.phi])
        gap = np.remainder(q.segments[:, 0] - expected + math.pi, 2 * math.pi) - math.pi
        np.testing.assert_allclose(gap, 0.0, atol=1e-12)
        np.testing.assert_array_equal(q.segments[:, 1], [q.rho, q.rho1, q.rho1_prime, q.rho])
        # ... and so does v: eq. 11 is the sum of the segments.
        v = np.sum(q.segments[:, 1] * np.exp(1j * q.segments[:, 0]))
        np.testing.assert_allclose(q.v, [v.real, v.imag], atol=1e-16)
        assert q.miss <= 1e-12 * surface.size
        assert q.corners.shape == (4, 2) and q.length == pytest.approx(2 * q.rho + q.rho1 + q.rho1_prime)
        assert_rolls_as_predicted(surface, q)


# The paper's spheroid on its short-axis pole (docs/method.md §2–§3, measured with an independent
# rigid-body simulation): ρ, φ − π/2, |v|, translation per metre rolled by the best pair 2|v|,
# each to the digits quoted there.
SPHEROID_TABLE = [
    (0.04, 0.032971, 5e-7, 9.423e-4, 5e-8, 0.006, 5e-4),
    (0.06, 0.0782, 5e-5, 3.40e-3, 5e-6, 0.014, 5e-4),
    (0.08, 0.1498, 5e-5, 8.82e-3, 5e-6, 0.029, 5e-4),
    (0.10, 0.2571, 5e-5, 1.93e-2, 5e-5, 0.051, 5e-4),
]


@pytest.mark.parametrize("rho, excess, excess_tol, v_norm, v_tol, per_metre, per_metre_tol", SPHEROID_TABLE)
def test_spheroid_pole_table(spheroid, rho, excess, excess_tol, v_norm, v_tol, per_metre, per_metre_tol):
    q = geodesic_quadrilateral(spheroid, bottom_of(spheroid), 0.0, 0.0, rho)
    print(f"ρ = {rho}: φ − π/2 = {q.dpsi:.7f}, |v| = {np.linalg.norm(q.v):.5e}, "
          f"pair {np.linalg.norm(q.v) / q.length:.4%} per metre")
    assert q.dpsi == pytest.approx(excess, abs=excess_tol)
    assert np.linalg.norm(q.v) == pytest.approx(v_norm, abs=v_tol)
    # A pair R(θ, ρ) ∘ R(θ + π, ρ)⁻¹ translates by 2|v| over twice the perimeter.
    assert np.linalg.norm(q.v) / q.length == pytest.approx(per_metre, abs=per_metre_tol)
    assert_rolls_as_predicted(spheroid, q)


def test_spheroid_pole_symmetry_and_scaling(spheroid):
    """On the axis of revolution R(θ, ρ) is R(0, ρ) turned by θ; |v| = O(ρ³), Δψ = O(ρ²)."""
    base = bottom_of(spheroid)
    q0 = geodesic_quadrilateral(spheroid, base, 0.0, 0.0, 0.04)
    angle_tol, length_tol = ACC * q0.length / spheroid.size, ACC * q0.length
    for theta in (0.7, 2.5, -1.9):
        q = geodesic_quadrilateral(spheroid, base, 0.0, theta, 0.04)
        assert q.dpsi == pytest.approx(q0.dpsi, abs=angle_tol)
        turned = np.exp(1j * theta) * complex(*q0.v)
        np.testing.assert_allclose(q.v, [turned.real, turned.imag], atol=length_tol)
    # Starting at another ψ with the same body directions gives the same loop, trace turned by −δ.
    delta = 0.9
    q = geodesic_quadrilateral(spheroid, base, delta, 0.4 - delta, 0.04)
    q_ref = geodesic_quadrilateral(spheroid, base, 0.0, 0.4, 0.04)
    assert q.dpsi == pytest.approx(q_ref.dpsi, abs=angle_tol)
    turned = np.exp(-1j * delta) * complex(*q_ref.v)
    np.testing.assert_allclose(q.v, [turned.real, turned.imag], atol=length_tol)
    # Halving ρ: slightly more than 8 and 4, the curvature growing away from the pole.
    q_half = geodesic_quadrilateral(spheroid, base, 0.0, 0.0, 0.02)
    v_ratio = np.linalg.norm(q0.v) / np.linalg.norm(q_half.v)
    excess_ratio = q0.dpsi / q_half.dpsi
    print(f"halving ρ = 0.04: |v| / {v_ratio:.3f}, φ − π/2 / {excess_ratio:.3f}")
    assert 8.2 < v_ratio < 8.4 and 4.05 < excess_ratio < 4.15


def test_gauss_bonnet_on_the_triaxial_ellipsoid(triaxial):
    """Δψ = φ − π/2 equals ∫∫K dA, the solid angle of the Gauss image of the rolled boundary."""
    q = geodesic_quadrilateral(triaxial, tilted_base(triaxial), 0.3, 1.1, 0.04)
    _, path = roll_quadrilateral(triaxial, q, max_step=2e-5)
    p = triaxial.point(path.u[:-1])
    normals = p / np.square(triaxial.semi_axes)  # closed-form normals ∝ D⁻¹p, no chart frame
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    # Chord error of the sampled boundary ~ (h κ)² ≈ 1e-7.
    assert abs(gauss_image_solid_angle(normals)) == pytest.approx(q.dpsi, rel=2e-7)
    assert q.dpsi > 0.02


@pytest.mark.parametrize("name", ["spheroid", "triaxial"])
def test_verifier_passes_the_rolled_quadrilateral(name, request):
    surface = request.getfixturevalue(name)
    q = geodesic_quadrilateral(surface, tilted_base(surface), -0.6, 2.2, 0.05)
    state, path = roll_quadrilateral(surface, q)
    R, t = path.poses()
    # The goal is the predicted end state (base, x0 + v, ψ0 + Δψ).
    R_goal, _ = state_to_pose(surface, q.u_base, state.x + q.v, q.psi + q.dpsi)
    report = verify_trajectory(body_of(surface), R, t, path.x, start=(R[0], state.x),
                               goal=(R_goal, state.x + q.v), position_tolerance=1e-12,
                               orientation_tolerance=1e-11)
    assert report.ok, report.summary()


def test_too_large_rho_is_reported_not_built(sphere, spheroid):
    base = bottom_of(sphere)
    # On a sphere the far sides meet behind u1' beyond ρ = πr/2 (Newton then finds the
    # antipodal crossing, with the wrong orientation).
    for rho in (0.158, 0.2):
        with pytest.raises(QuadrilateralError, match=r"ρ exceeds the range") as info:
            geodesic_quadrilateral(sphere, base, 0.0, math.pi / 4, rho)
        assert isinstance(info.value, NumericalFailure) and info.value.rho == rho
    # On the spheroid a side of 0.2 m from the pole runs past the chart's pole margin.
    with pytest.raises(QuadrilateralError, match=r"ρ exceeds the chart's range: a side left"):
        geodesic_quadrilateral(spheroid, bottom_of(spheroid), 0.0, 0.0, 0.2)
    # Newton is not allowed to give up silently either.
    with pytest.raises(QuadrilateralError, match=r"did not converge in 1 iterations"):
        geodesic_quadrilateral(spheroid, bottom_of(spheroid), 0.0, 0.0, 0.08, max_iterations=1)


def test_bad_arguments(spheroid):
    base = bottom_of(spheroid)
    for kwargs, field in (({"rho": 0.0}, "rho"), ({"rho": math.nan}, "rho"), ({"theta": math.inf}, "theta")):
        args = {"psi": 0.0, "theta": 0.0, "rho": 0.04} | kwargs
        with pytest.raises(InvalidInputError, match=field):
            geodesic_quadrilateral(spheroid, base, **args)
    with pytest.raises(InvalidInputError, match="u_base"):
        geodesic_quadrilateral(spheroid, [0.0, 0.0], 0.0, 0.0, 0.04)
