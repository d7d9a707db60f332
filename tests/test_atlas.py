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
