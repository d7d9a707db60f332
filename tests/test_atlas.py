"""Charts of one surface and the transition of a state between them (ψ' = ψ + δ)."""

import math

import numpy as np
import pytest

from ompl_rolling.errors import ChartDomainError, InvalidInputError
from ompl_rolling.geometry.atlas import transition
from ompl_rolling.kinematics.pose import rotation_angle, state_to_pose
from ompl_rolling.kinematics.rolling import RollingState, roll_path

from conftest import random_interior_points


def other_chart(surface):
    """The chart with poles on the next body axis after the default chart's polar axis."""
    return surface.with_poles_on((surface.polar_axis + 1) % 3)


def in_both(surface, other, n, seed):
    """Chart points of ``surface`` whose contact is well inside ``other``'s domain too."""
    u = random_interior_points(surface, 4 * n, np.random.default_rng(seed))
    inside = np.abs(other.chart_coordinates(surface.point(u))[:, 0] - math.pi / 2) < math.pi / 2 - 0.3
    return u[inside][:n]


@pytest.mark.parametrize("name", ["sphere", "spheroid", "triaxial"])
def test_a_state_in_another_chart_is_the_same_pose(name, request):
    surface = request.getfixturevalue(name)
    other = other_chart(surface)
    assert other.polar_axis != surface.polar_axis and other.semi_axes == surface.semi_axes
    u = in_both(surface, other, 40, 1)
    psi = np.random.default_rng(2).uniform(-math.pi, math.pi, len(u))
    x = np.random.default_rng(3).uniform(-1.0, 1.0, (len(u), 2))
    u2, psi2 = transition(surface, other, u, psi)
    R, t = state_to_pose(surface, u, x, psi)
    R2, t2 = state_to_pose(other, u2, x, psi2)
    assert np.max(rotation_angle(R, R2)) < 1e-12
    np.testing.assert_allclose(t2, t, atol=1e-14)
    # And back: the same state (ψ up to whole turns).
    u_back, psi_back = transition(other, surface, u2, psi2)
    np.testing.assert_allclose(surface.domain.difference(u_back, u), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.remainder(psi_back - psi + math.pi, 2 * math.pi) - math.pi, 0.0, atol=1e-12)


@pytest.mark.parametrize("name", ["sphere", "spheroid", "triaxial"])
def test_rolling_before_or_after_the_transition_ends_in_the_same_pose(name, request):
    """The contact equations in two charts describe one motion."""
    surface = request.getfixturevalue(name)
    other = other_chart(surface)
    segments = [[0.3, 0.05, 6.0], [1.4, 0.04, -9.0], [2.5, 0.03, 0.0]]
    for u in in_both(surface, other, 5, 4):
        start = RollingState.of(u, [0.1, -0.2], 0.7)
        u2, psi2 = transition(surface, other, u, 0.7)
        here = roll_path(surface, start, segments)
        there = roll_path(other, RollingState.of(u2, [0.1, -0.2], float(psi2)), segments)
        R, t = here.poses()
        R2, t2 = there.poses()
        assert rotation_angle(R[-1], R2[-1]) < 1e-9
        np.testing.assert_allclose(t2[-1], t[-1], atol=1e-10)


def test_a_pole_of_one_chart_is_regular_in_the_other(spheroid):
    """The paper's spheroid: the default chart's poles are the ends of body x, two points of its
    rim; with poles on body z, the rim is the equator u1 = π/2."""
    rim = np.array([[0.15, 0.0, 0.0], [-0.15, 0.0, 0.0]])
    with pytest.raises(ChartDomainError):
        spheroid.chart_coordinates(rim)
    on_z = spheroid.with_poles_on(2)
    np.testing.assert_allclose(on_z.chart_coordinates(rim)[:, 0], math.pi / 2, atol=1e-15)
    with pytest.raises(InvalidInputError, match="axis"):
        spheroid.with_poles_on(3)


def ellipsoid_chart(axes, polar: int):
    """A user's latitude/longitude chart of an ellipsoid with poles on body axis ``polar``."""
    a = axes
    j, k = (polar + 1) % 3, (polar + 2) % 3

    def chart(u1, u2):
        p = [0.0, 0.0, 0.0]
        p[polar] = a[polar] * math.cos(u1)
        p[j] = a[j] * math.sin(u1) * math.cos(u2)
        p[k] = a[k] * math.sin(u1) * math.sin(u2)
        return (p[0], p[1], p[2])

    from ompl_rolling.geometry.surface import ChartDomain, ParametricSurface
    return ParametricSurface(chart, ChartDomain((0.02, -math.pi), (math.pi - 0.02, math.pi), (False, True)),
                             name=f"poles on {polar}")


def test_a_users_charts_of_one_surface_agree_and_carry_a_state_across():
    """Two parametric charts of one ellipsoid (poles on z, poles on x) agree where they overlap;
    a third of a slightly other ellipsoid does not; a state carried between the two has one pose."""
    from ompl_rolling.geometry.atlas import chart_disagreement

    on_z, on_x = ellipsoid_chart((0.12, 0.10, 0.08), 2), ellipsoid_chart((0.12, 0.10, 0.08), 0)
    other = ellipsoid_chart((0.12, 0.10, 0.085), 0)
    assert chart_disagreement(on_z, on_x, samples=12) < 1e-9
    assert chart_disagreement(on_x, on_z, samples=12) < 1e-9
    assert chart_disagreement(on_z, other, samples=12) > 1e-3
    u = np.array([[1.2, 0.4], [2.0, -2.5], [0.7, 2.9]])
    u2, psi2 = transition(on_z, on_x, u, [0.3, -1.0, 2.0])
    R, t = state_to_pose(on_z, u, np.zeros((3, 2)), [0.3, -1.0, 2.0])
    R2, t2 = state_to_pose(on_x, u2, np.zeros((3, 2)), psi2)
    assert np.max(rotation_angle(R, R2)) < 1e-9
    np.testing.assert_allclose(t2, t, atol=1e-10)


def test_a_users_atlas_rolls_through_the_poles_of_its_first_chart():
    """Two of a user's charts joined into an atlas (checked to agree; one of another ellipsoid
    is refused): a geodesic over the first chart's pole goes on in the second (the compiled
    transition finds the point by its normal) and ends where the built-in ellipsoid's does."""
    from ompl_rolling.geometry.atlas import join_charts
    from ompl_rolling.geometry.geodesics import exp_map
    from ompl_rolling.geometry.surface import Ellipsoid

    axes = (0.12, 0.10, 0.08)
    with pytest.raises(InvalidInputError, match="not charts of one surface"):
        join_charts([ellipsoid_chart(axes, 2), ellipsoid_chart((0.12, 0.10, 0.085), 0)], samples=8)
    user = join_charts([ellipsoid_chart(axes, 2), ellipsoid_chart(axes, 0)], samples=8)
    assert len(user.atlas) == 2 and user.atlas[1].chart_index == 1
    builtin = Ellipsoid(axes).with_poles_on(2)  # the same chart as the user's first
    u0 = np.array([0.6, 0.3])
    mine = exp_map(user, u0, math.pi, 0.25, ends_in="any", max_step=2e-3)
    theirs = exp_map(builtin, u0, math.pi, 0.25, ends_in="any")
    assert set(mine.charts.tolist()) == {0, 1}  # over the pole at u1 = 0: in the other chart there
    assert mine.end_chart is user  # and back
    np.testing.assert_allclose(user.point(mine.end), theirs.end_chart.point(theirs.end), atol=1e-8)


@pytest.mark.parametrize("name", ["spheroid", "triaxial"])
def test_the_compiled_transition_is_the_documented_one(name, request):
    """The development's own transition (``_kernels._transition``) gives ψ' = ψ + δ as
    :func:`transition` does, and the same point."""
    from ompl_rolling.geometry import _kernels

    surface = request.getfixturevalue(name)
    other = other_chart(surface)
    u = in_both(surface, other, 10, seed=3)
    psi = np.linspace(-3.0, 3.0, len(u))
    expected_u, expected_psi = transition(surface, other, u, psi)
    for (u1, u2), p, eu, ep in zip(u, psi, expected_u, expected_psi):
        y = np.empty(5)
        assert _kernels._transition_scratch(*surface._atlas_args, surface.chart_index, np.array([u1, u2, p, 0.1, 0.2]),
                                            other.chart_index, y)
        np.testing.assert_allclose(y[:2], eu, atol=1e-12)
        assert y[2] == pytest.approx(ep, abs=1e-12) and list(y[3:]) == [0.1, 0.2]


def test_charts_of_another_surface_are_refused(spheroid):
    """A chart to end in must be of the surface's own atlas; a chart already in an atlas is not
    joined into another; a geodesic of length 0 starts where it was asked to, in its chart."""
    from ompl_rolling.geometry.atlas import join_charts
    from ompl_rolling.geometry.development import develop
    from ompl_rolling.geometry.geodesics import exp_map, log_map
    from ompl_rolling.geometry.surface import Ellipsoid

    stranger = Ellipsoid((0.2, 0.1, 0.05)).with_poles_on(1)
    with pytest.raises(InvalidInputError, match="ends_in"):
        develop(spheroid, [1.0, 0.0], 0.0, [0.0, 0.0], [0.0], [0.01], ends_in=stranger)
    with pytest.raises(InvalidInputError, match="to_chart"):
        log_map(spheroid, [1.0, 0.0], [1.0, 0.1], to_chart=stranger)
    with pytest.raises(InvalidInputError, match="already a chart of an atlas"):
        join_charts([spheroid, ellipsoid_chart((0.15, 0.15, 0.10), 2)])
    other = other_chart(spheroid)
    still = exp_map(spheroid, [1.0, 0.3], 0.4, 0.0, ends_in=other)
    np.testing.assert_allclose(still.start, [1.0, 0.3])
    np.testing.assert_allclose(other.point(still.end), spheroid.point([1.0, 0.3]), atol=1e-15)


def test_a_users_atlas_that_leaves_out_a_point_stops_there():
    """Two charts that both leave out the same poles: a roll towards one stops there, saying it
    left the domains (it does not wear its steps down to nothing)."""
    from ompl_rolling.geometry.atlas import join_charts
    from ompl_rolling.geometry.development import DevelopmentFailed, develop

    axes = (0.12, 0.10, 0.08)
    twice = join_charts([ellipsoid_chart(axes, 2), ellipsoid_chart(axes, 2)], samples=8)
    with pytest.raises(DevelopmentFailed, match="left the chart's regular domain") as failure:
        develop(twice, [0.5, 0.0], 0.0, [0.0, 0.0], [math.pi], [0.2])  # along x_o backwards: to u1 = 0
    assert failure.value.s_reached < 0.2


def test_the_verifiers_body_of_a_users_atlas_has_every_chart():
    """The verifier's body of a user's atlas (AtlasBody: a ChartBody per chart) gives the exact
    ellipsoid's support and its Hessian in every direction, also where the first chart alone
    refuses them (its poles); a roll over that pole verifies, and the same roll slipping fails."""
    from ompl_rolling.errors import ChartDomainError
    from ompl_rolling.geometry.atlas import join_charts
    from ompl_rolling.kinematics.rolling import RollingState, roll_polyline
    from ompl_rolling.verification import AtlasBody, ChartBody, EllipsoidBody, body_of, verify_trajectory

    axes = (0.12, 0.10, 0.08)
    user = join_charts([ellipsoid_chart(axes, 2), ellipsoid_chart(axes, 0)], samples=8)
    body, exact = body_of(user), EllipsoidBody(axes)
    assert isinstance(body, AtlasBody)
    rng = np.random.default_rng(8)
    n = np.concatenate([rng.normal(size=(200, 3)), [0.0, 0.0, 1.0] + 0.01 * rng.normal(size=(40, 3)),
                        [0.0, 0.0, -1.0] + 0.01 * rng.normal(size=(40, 3))])
    with pytest.raises(ChartDomainError):
        ChartBody(user.point, user.domain).support(n)
    q, value = body.support(n)
    q_exact, value_exact = exact.support(n)
    np.testing.assert_allclose(q, q_exact, atol=1e-12)
    np.testing.assert_allclose(value, value_exact, atol=1e-12)
    np.testing.assert_allclose(body.support_hessian(n[180:]), exact.support_hessian(n[180:]), atol=1e-8)

    path = roll_polyline(user, RollingState.of([0.6, 0.3], [0.0, 0.0], 0.2), [(0.0, 0.25), (1.0, 0.1)])
    assert set(path.charts.tolist()) == {0, 1}  # over the first chart's pole (u1 = 0)
    R, t = path.poses()
    report = verify_trajectory(body, R, t, path.x)
    assert report.ok, report.failures
    t_slip = t.copy()
    drift = 1e-3 * (path.x - path.x[0])
    t_slip[:, :2] += drift
    slipping = verify_trajectory(body, R, t_slip, path.x + drift)
    assert not slipping.ok and not slipping["no_slip"].passed


def test_the_verifiers_body_where_a_users_charts_overlap_thinly():
    """A band (latitudes 0.5 to π − 0.5) and two caps that overlap it by 3 %: where they overlap,
    each chart's best start point is as deep as the start grid's margin allows, whether or not it
    has the support point; a direction refused by the chart chosen goes to the next, and every
    support is the exact ellipsoid's."""
    from ompl_rolling.geometry.atlas import join_charts
    from ompl_rolling.geometry.surface import ChartDomain, ParametricSurface
    from ompl_rolling.verification import EllipsoidBody, body_of

    a, b, c = 0.12, 0.10, 0.08
    edge = 0.5

    def band(u1, u2):
        return (a * math.sin(u1) * math.cos(u2), b * math.sin(u1) * math.sin(u2), c * math.cos(u1))

    def top(u1, u2):
        return (a * u1, b * u2, c * math.sqrt(1.0 - u1 * u1 - u2 * u2))

    def bottom(u1, u2):
        return (a * u2, b * u1, -c * math.sqrt(1.0 - u1 * u1 - u2 * u2))

    s = 1.03 * math.sin(edge)
    cap = ChartDomain((-s, -s), (s, s), (False, False))
    user = join_charts([ParametricSurface(band, ChartDomain((edge, -math.pi), (math.pi - edge, math.pi), (False, True))),
                        ParametricSurface(top, cap), ParametricSurface(bottom, cap)], samples=8)
    theta, phi = np.meshgrid(np.concatenate([np.linspace(0.4, 0.53, 14), math.pi - np.linspace(0.4, 0.53, 14)]),
                             np.linspace(-math.pi, math.pi, 24, endpoint=False), indexing="ij")
    p = np.stack([a * np.sin(theta) * np.cos(phi), b * np.sin(theta) * np.sin(phi), c * np.cos(theta)], -1)
    n = (p / np.array([a * a, b * b, c * c])).reshape(-1, 3)  # the outward normals at latitudes near the band's edge
    q, value = body_of(user).support(n)
    q_exact, value_exact = EllipsoidBody((a, b, c)).support(n)
    np.testing.assert_allclose(q, q_exact, atol=1e-12)
    np.testing.assert_allclose(value, value_exact, atol=1e-12)
