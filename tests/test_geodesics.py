"""Geodesics against closed forms: great circles, Clairaut's relation, round trips."""

import math

import numpy as np
import pytest

from ompl_rolling.errors import GeodesicNotFound
from ompl_rolling.geometry.development import DevelopmentFailed
from ompl_rolling.geometry.geodesics import exp_map, log_map, parallel_transport
from ompl_rolling.kinematics.pose import point_and_frame

from conftest import bottom_of, random_interior_points


def tangent_vector(surface, u, angle):
    frame = surface.frame(u)
    return math.cos(angle) * frame[:, 0] + math.sin(angle) * frame[:, 1]


def test_sphere_geodesics_are_great_circles(sphere):
    rng = np.random.default_rng(10)
    for u in random_interior_points(sphere, 20, rng, margin=0.6):
        beta, length = rng.uniform(-math.pi, math.pi), rng.uniform(0.01, 0.2)
        g = exp_map(sphere, u, beta, length)
        p0, t0 = sphere.point(u), tangent_vector(sphere, u, beta)
        expected = math.cos(length / 0.1) * p0 + 0.1 * math.sin(length / 0.1) * t0
        expected_tangent = -math.sin(length / 0.1) * p0 / 0.1 + math.cos(length / 0.1) * t0
        # 1e-10 accuracy relative to the object size.
        np.testing.assert_allclose(sphere.point(g.end), expected, atol=1e-11)
        np.testing.assert_allclose(tangent_vector(sphere, g.end, g.end_direction), expected_tangent, atol=1e-10)


def test_clairaut_relation_on_the_spheroid(spheroid):
    """On a surface of revolution about z, r·sin(angle to the meridian) = (p × t)_z is constant."""
    rng = np.random.default_rng(11)
    for u in random_interior_points(spheroid, 10, rng, margin=0.6):
        g = exp_map(spheroid, u, rng.uniform(-math.pi, math.pi), 0.25, max_step=0.002)
        p, frame = point_and_frame(spheroid, g.u, g.charts)  # (samples near the chart's poles are of others)
        t = np.cos(g.directions)[:, None] * frame[..., 0] + np.sin(g.directions)[:, None] * frame[..., 1]
        clairaut = np.cross(p, t)[:, 2]
        assert len(clairaut) > 100
        assert np.ptp(clairaut) < 1e-11, f"Clairaut constant varies by {np.ptp(clairaut):.2e}"
        # Unit speed: consecutive dense samples are one arc-length step apart along the chord.
        chord = np.linalg.norm(np.diff(p, axis=0), axis=1)
        np.testing.assert_allclose(chord, np.diff(g.s), rtol=1e-4)


def test_exp_log_round_trips(surface):
    rng = np.random.default_rng(12)
    for u0 in random_interior_points(surface, 15, rng, margin=0.5):
        beta, length = rng.uniform(-math.pi, math.pi), rng.uniform(0.005, 0.5 * surface.size)
        g = exp_map(surface, u0, beta, length)
        back = log_map(surface, u0, g.end)
        assert abs(back.length - length) < 1e-10 * surface.size
        assert abs(math.remainder(back.direction - beta, 2 * math.pi)) < 1e-9
        # and exp(log(u0, u1)) lands on u1
        np.testing.assert_allclose(surface.point(back.end), surface.point(g.end), atol=1e-11 * surface.size)


def test_log_map_finds_the_shortest_geodesic_on_the_sphere(sphere):
    """Distances against the spherical law of cosines, up to nearly antipodal points."""
    rng = np.random.default_rng(14)
    for _ in range(20):
        a, b = random_interior_points(sphere, 2, rng, margin=0.4)
        pa, pb = sphere.point(a), sphere.point(b)
        expected = 0.1 * math.acos(np.clip(pa @ pb / 0.01, -1, 1))
        if expected > 0.9 * math.pi * 0.1:
            continue
        g = log_map(sphere, a, b)
        assert abs(g.length - expected) < 1e-11, (a, b, g.length, expected)


def test_log_map_is_symmetric_on_ellipsoids(spheroid, triaxial):
    rng = np.random.default_rng(15)
    for surface in (spheroid, triaxial):
        for _ in range(10):
            a, b = random_interior_points(surface, 2, rng, margin=0.4)
            forward, backward = log_map(surface, a, b), log_map(surface, b, a)
            assert forward.length == pytest.approx(backward.length, abs=1e-10 * surface.size)
            # Each end direction is the other's start direction reversed.
            assert math.remainder(forward.end_direction - backward.direction - math.pi, 2 * math.pi) == \
                pytest.approx(0.0, abs=1e-8)


def test_log_map_reports_failure_instead_of_a_wrong_geodesic(sphere, spheroid):
    u0 = bottom_of(spheroid)
    with pytest.raises(GeodesicNotFound, match="did not converge after 1 iterations"):
        log_map(spheroid, u0, spheroid.support_chart([0.0, 0.3, 1.0]), max_iterations=1)


def test_log_map_over_a_chart_pole(sphere):
    """The shortest geodesic between these passes over the pole of their chart (outside its
    domain): found in another chart of the atlas, a great-circle arc of the right length."""
    a, b = np.array([0.1, 0.0]), np.array([0.1, 3.1])
    g = log_map(sphere, a, b, max_step=1e-3)
    p, q = sphere.point(a), sphere.point(b)
    assert g.length == pytest.approx(0.1 * math.acos(p @ q / 0.01), abs=1e-12)
    np.testing.assert_allclose(g.end, b, atol=1e-10)
    assert g.end_chart is sphere and set(g.charts.tolist()) > {0}  # it went through another chart
    pole = np.array([0.1, 0.0, 0.0])
    points = np.concatenate([sphere.atlas[k].point(g.u[g.charts == k]) for k in np.unique(g.charts)])
    assert np.min(np.linalg.norm(points - pole, axis=1)) < 0.1 * 0.02  # past the pole, not round it


def test_exp_map_leaving_the_domain_is_reported(spheroid):
    """A geodesic crosses the poles of the spheroid's chart (in another chart of its atlas); one that
    ends at a pole has no end in the chart asked for, and says so: unless any chart will do."""
    through = exp_map(spheroid, [1.0, 0.0], math.pi, 1.0)  # over the chart pole at u1 = 0
    assert through.end_chart is spheroid
    # From the short-axis pole along the x axis, the chart pole (-0.15, 0, 0) is a quarter
    # meridian away (0.19832 m).
    assert exp_map(spheroid, bottom_of(spheroid), 0.0, 0.5).end_chart is spheroid  # past it
    pole = exp_map(spheroid, bottom_of(spheroid), 0.0, 0.19832, ends_in="any")
    assert pole.end_chart is not spheroid
    np.testing.assert_allclose(pole.end_chart.point(pole.end), [-0.15, 0.0, 0.0], atol=1e-5)
    with pytest.raises(DevelopmentFailed, match=r"rolling stopped after 0\.19832 m: the contact left the chart") as failure:
        exp_map(spheroid, bottom_of(spheroid), 0.0, 0.19832)
    assert failure.value.s_reached == pytest.approx(0.19832)


def test_parallel_transport_on_the_sphere_follows_gauss_bonnet(sphere):
    """Transport round a geodesic triangle turns a vector by the enclosed area / r² (octant: π/2)."""
    # A small geodesic triangle, against the spherical excess by l'Huilier's theorem.
    u0 = bottom_of(sphere)
    pts = [u0, exp_map(sphere, u0, 0.3, 0.06).end, exp_map(sphere, u0, 1.6, 0.05).end]
    angle = 0.7
    for i in range(3):
        g = log_map(sphere, pts[i], pts[(i + 1) % 3])
        # Express the vector relative to this side's start frame: angles are Gauss-frame angles.
        angle = parallel_transport(sphere, pts[i], g.direction, g.length, angle)
    a, b, c = (log_map(sphere, pts[i], pts[(i + 1) % 3]).length / 0.1 for i in range(3))
    s = (a + b + c) / 2
    excess = 4 * math.atan(math.sqrt(math.tan(s / 2) * math.tan((s - a) / 2) * math.tan((s - b) / 2) * math.tan((s - c) / 2)))
    turned = math.remainder(angle - 0.7, 2 * math.pi)
    # The vertices run counter-clockwise seen from outside (0.3 rad, then 1.6 rad from x_o
    # towards y_o, with z_o outward): the transported vector turns counter-clockwise by the excess.
    assert turned == pytest.approx(excess, abs=1e-10)
