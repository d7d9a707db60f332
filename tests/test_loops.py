"""Loops as group elements (paper §3, docs/method.md §2–§3): every predicted action is checked
by rolling the composite's concrete segments with the contact equations."""

import math

import numpy as np
import pytest

from ompl_rolling.errors import InvalidInputError
from ompl_rolling.kinematics.rolling import RollingState, roll_polyline
from ompl_rolling.local import Loop, commutator, compose, geodesic_quadrilateral

from conftest import bottom_of

#: Agreement asked of predicted and rolled actions, relative to the prediction, plus the
#: integrator's floor (about 1e-12 of the length rolled, DEFAULT_TOLERANCE; 10× margin)
#: for the small translations left by cancellation in commutators.
REL = 1e-9
FLOOR = 1e-11


def quad_loop(surface, base, psi, theta, rho):
    return Loop.from_quadrilateral(surface, geodesic_quadrilateral(surface, base, psi, theta, rho))


def rolled_action(loop, psi=None, x0=(0.3, -0.1)):
    """Roll ``loop`` from (base, x0, ψ): (contact miss on the body m, translation (2,), Δψ)."""
    psi = loop.psi_ref if psi is None else psi
    state = RollingState.of(loop.base, x0, psi)
    end = roll_polyline(loop.surface, state, loop.segments_at(psi)).final_state
    miss = np.linalg.norm(loop.surface.point(end.u) - loop.surface.point(loop.base))
    return miss, end.x - state.x, end.psi - state.psi


def assert_acts_as_predicted(loop, psi=None):
    psi = loop.psi_ref if psi is None else psi
    miss, dx, dpsi = rolled_action(loop, psi)
    v, dpsi_predicted = loop.xi_at(psi)
    assert miss <= FLOOR * loop.length, f"contact misses the base by {miss:.2e} m"
    error = np.linalg.norm(dx - v)
    assert error <= REL * np.linalg.norm(v) + FLOOR * loop.length, f"|Δx − v| = {error:.2e} m"
    assert abs(dpsi - dpsi_predicted) <= REL * abs(dpsi_predicted) + FLOOR * loop.length / loop.surface.size
    return dx, dpsi, error


def tilted_base(surface):
    return surface.support_chart([0.3, -0.2, -1.0])


@pytest.mark.parametrize("name", ["spheroid", "triaxial"])
def test_composition_law_by_rolling(name, request):
    surface = request.getfixturevalue(name)
    base = tilted_base(surface)
    l1 = quad_loop(surface, base, 0.4, 0.3, 0.05)
    l2 = quad_loop(surface, base, -1.2, 2.0, 0.04)  # built at another ψ: re-expressed by compose
    l3 = quad_loop(surface, base, 0.4, -2.6, 0.03)
    for loop in (compose(l2, l1), l2 @ l1, compose(l3, l2.inverse(), l1), l1.power(3) @ l3):
        dx, _, error = assert_acts_as_predicted(loop)
        print(f"{name}: {len(loop.segments)} segments, |v| = {np.linalg.norm(dx):.4e} m, "
              f"|rolled − predicted| = {error:.1e} m")
    # The law itself, written out: Ξ(l2 ∘ l1) = (v1 + v2 e^{−iΔψ1}, Δψ1 + Δψ2), all at ψ_ref of l1.
    c = compose(l2, l1)
    v2 = complex(*l2.xi_at(l1.psi_ref)[0])
    expected = complex(*l1.v) + v2 * np.exp(-1j * l1.dpsi)
    # The same algebra evaluated in another order: equal to a few ulps of |v|.
    np.testing.assert_allclose(c.v, [expected.real, expected.imag], rtol=0, atol=1e-14 * abs(expected))
    assert c.dpsi == l1.dpsi + l2.dpsi
    # A composite started at another ψ: segments and v turn by −δ.
    assert_acts_as_predicted(c, psi=c.psi_ref + 1.3)


def test_the_papers_sign_is_measurably_wrong(spheroid):
    """The paper's v1 + v2 e^{+iΔψ1} misses the rolled composite by 2|v2| sin Δψ1."""
    base = bottom_of(spheroid)
    l1 = quad_loop(spheroid, base, 0.0, 0.0, 0.04)
    l2 = quad_loop(spheroid, base, 0.0, 1.0, 0.04)
    dx, _, error = assert_acts_as_predicted(compose(l2, l1))
    paper = complex(*l1.v) + complex(*l2.v) * np.exp(1j * l1.dpsi)
    paper_error = abs(paper - complex(*dx))
    print(f"paper's sign off by {paper_error:.3e} m, corrected law by {error:.1e} m")
    assert paper_error == pytest.approx(2 * np.linalg.norm(l2.v) * math.sin(l1.dpsi), rel=1e-6)
    assert paper_error > 5e-5 and paper_error > 1e6 * error


def test_inverse_returns_to_the_start_state(triaxial):
    base = tilted_base(triaxial)
    loop = quad_loop(triaxial, base, 0.7, -0.4, 0.05)
    inv = loop.inverse()
    v, dpsi = inv.xi
    expected = -complex(*loop.v) * np.exp(1j * loop.dpsi)
    np.testing.assert_allclose(v, [expected.real, expected.imag], atol=1e-18)
    assert dpsi == -loop.dpsi
    assert_acts_as_predicted(inv)
    for there_and_back in (compose(inv, loop), compose(loop, inv)):
        assert np.linalg.norm(there_and_back.v) < 1e-18
        assert there_and_back.dpsi == 0.0
        miss, dx, dpsi = rolled_action(there_and_back)
        scale = FLOOR * there_and_back.length
        assert miss <= scale and np.linalg.norm(dx) <= scale and abs(dpsi) <= scale / triaxial.size


def test_powers(spheroid):
    base = tilted_base(spheroid)
    loop = quad_loop(spheroid, base, 0.2, 1.0, 0.04)
    cube = loop.power(3)
    assert len(cube.segments) == 12 and cube.dpsi == pytest.approx(3 * loop.dpsi, abs=1e-15)
    chained = compose(loop, loop, loop)
    np.testing.assert_allclose(cube.v, chained.v, atol=1e-17)
    np.testing.assert_allclose(cube.segments, chained.segments, atol=1e-15)
    assert_acts_as_predicted(cube)
    assert_acts_as_predicted(loop.power(-2))
    np.testing.assert_allclose(loop.power(-2).v, loop.inverse().power(2).v, atol=1e-18)
    identity = loop.power(0)
    assert identity.segments.shape == (0, 2) and identity.dpsi == 0.0 and np.all(identity.v == 0.0)
    with pytest.raises(InvalidInputError, match="n"):
        loop.power(1.5)


def test_commutator_has_no_rotation_and_translates_as_rho_to_the_fifth(spheroid):
    base = bottom_of(spheroid)
    translations = {}
    for rho in (0.04, 0.02, 0.01):
        c = commutator(quad_loop(spheroid, base, 0.0, 0.0, rho), quad_loop(spheroid, base, 0.0, math.pi / 2, rho))
        assert c.dpsi == 0.0  # exactly, by the algebra
        dx, dpsi, _ = assert_acts_as_predicted(c)
        assert abs(dpsi) <= FLOOR * c.length / spheroid.size
        translations[rho] = np.linalg.norm(dx)
    coarse = translations[0.04] / translations[0.02]
    fine = translations[0.02] / translations[0.01]
    print(f"commutator |v|: {translations}; halving ρ divides it by {coarse:.2f}, then {fine:.2f}")
    assert 20 < coarse < 45 and 20 < fine < 45
    assert abs(fine - 32) < abs(coarse - 32)  # the O(ρ⁵) law is approached as ρ → 0


def test_commutator_on_the_triaxial_ellipsoid(triaxial):
    base = tilted_base(triaxial)
    l1, l2 = quad_loop(triaxial, base, 0.5, 0.2, 0.04), quad_loop(triaxial, base, 0.5, 1.9, 0.03)
    assert l1.dpsi != pytest.approx(l2.dpsi, rel=1e-3)
    c = commutator(l1, l2)
    assert c.dpsi == 0.0 and len(c.segments) == 16
    assert_acts_as_predicted(c)


def test_rotation_free_pair(spheroid, triaxial):
    """R(θ1, ρ) ∘ R(θ2, ρ)⁻¹ has Δψ = Δψ1 − Δψ2 and translates by (v1 − v2) e^{iΔψ}."""
    base = bottom_of(spheroid)
    translations = {}
    for rho in (0.04, 0.02, 0.01):
        l1, l2 = quad_loop(spheroid, base, 0.0, 0.3, rho), quad_loop(spheroid, base, 0.0, 0.3 + math.pi, rho)
        # Equal Δψ on the axis of revolution, by symmetry: the pair does not rotate.
        assert l1.dpsi == pytest.approx(l2.dpsi, abs=FLOOR * l1.length / spheroid.size)
        pair = compose(l1, l2.inverse())
        dx, dpsi, _ = assert_acts_as_predicted(pair)
        assert abs(dpsi) <= FLOOR * pair.length / spheroid.size
        expected = (complex(*l1.v) - complex(*l2.v)) * np.exp(1j * l2.dpsi)
        np.testing.assert_allclose(pair.v, [expected.real, expected.imag], atol=1e-18)
        translations[rho] = np.linalg.norm(dx)
    coarse = translations[0.04] / translations[0.02]
    fine = translations[0.02] / translations[0.01]
    print(f"pair |v|: {translations}; halving ρ divides it by {coarse:.3f}, then {fine:.3f}")
    assert 7.5 < coarse < 9 and 7.5 < fine < 9 and abs(fine - 8) < abs(coarse - 8)
    # Off the axis of revolution two orientations generally enclose different curvature,
    # and the pair then rotates by the difference (rolling agrees).
    base = tilted_base(triaxial)
    l1, l2 = quad_loop(triaxial, base, 0.0, 0.4, 0.04), quad_loop(triaxial, base, 0.0, 0.4 + math.pi / 2, 0.04)
    pair = compose(l1, l2.inverse())
    _, dpsi, _ = assert_acts_as_predicted(pair)
    print(f"triaxial pair: Δψ1 − Δψ2 = {l1.dpsi - l2.dpsi:.3e}")
    assert abs(dpsi) > 1e-4 and pair.dpsi == pytest.approx(l1.dpsi - l2.dpsi, abs=1e-16)


def test_loops_must_share_surface_and_base(spheroid, triaxial):
    l1 = quad_loop(spheroid, bottom_of(spheroid), 0.0, 0.0, 0.03)
    other_base = quad_loop(spheroid, tilted_base(spheroid), 0.0, 0.0, 0.03)
    other_surface = quad_loop(triaxial, bottom_of(triaxial), 0.0, 0.0, 0.03)
    with pytest.raises(InvalidInputError, match="different point"):
        compose(l1, other_base)
    with pytest.raises(InvalidInputError, match="different surfaces"):
        compose(other_surface, l1)
    with pytest.raises(InvalidInputError, match="at least one"):
        compose()
    with pytest.raises(InvalidInputError, match="segments"):
        Loop(spheroid, l1.base, 0.0, [[0.0, -1.0]], [0.0, 0.0], 0.0)
    with pytest.raises(ValueError):
        l1.segments[0, 0] = 1.0  # frozen: the arrays are read-only too
