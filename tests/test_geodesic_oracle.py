"""Geodesics anywhere on the surface against independent references: on the paper's spheroid,
Karney's algorithm in its exact variant (PyGeodesy's GeodesicExact), which holds at the
spheroid's flattening 1/3; on a triaxial ellipsoid, the rigid-body roller.

The spheroid (0.15, 0.15, 0.10) is an ellipsoid of revolution about body z: geodetic latitude
φ (of the normal), longitude λ about z, azimuth clockwise from north. Geodesics start anywhere
(in the chart of the atlas that has the start deepest inside) and run up to 1 m, through the
poles of any chart: none may fail, and each must agree with the reference to 1e-10 m.
"""

import math

import numpy as np
import pytest

from ompl_rolling.geometry.atlas import deepest_chart
from ompl_rolling.geometry.development import develop
from ompl_rolling.geometry.geodesics import exp_map, log_map
from ompl_rolling.kinematics.pose import rotation_angle, state_to_pose
from ompl_rolling.verification import body_of, roll_rigid_body

A, B = 0.15, 0.10  # equatorial and polar semi-axes (m)
E2 = 1.0 - (B / A) ** 2


def geodetic(q):
    """(φ, λ) in degrees of a surface point q (3,)."""
    rho = math.hypot(q[0], q[1])
    return math.degrees(math.atan2(q[2] / B ** 2, rho / A ** 2)), math.degrees(math.atan2(q[1], q[0]))


def surface_point(lat, lon):
    phi, lam = math.radians(lat), math.radians(lon)
    n = A / math.sqrt(1.0 - E2 * math.sin(phi) ** 2)
    return np.array([n * math.cos(phi) * math.cos(lam), n * math.cos(phi) * math.sin(lam),
                     n * (1.0 - E2) * math.sin(phi)])


def azimuth(q, tangent):
    """Azimuth (degrees, clockwise from north towards east) of a tangent vector at q."""
    lat, lon = (math.radians(v) for v in geodetic(q))
    north = np.array([-math.sin(lat) * math.cos(lon), -math.sin(lat) * math.sin(lon), math.cos(lat)])
    east = np.array([-math.sin(lon), math.cos(lon), 0.0])
    return math.degrees(math.atan2(tangent @ east, tangent @ north))


def starts_anywhere(surface, count, rng):
    """``count`` (chart, u) of random surface points (uniform normals), each in the chart of the
    atlas that has it deepest inside its domain."""
    normals = rng.normal(size=(count, 3))
    charts = [deepest_chart(surface, [n]) for n in normals]
    return [(chart, chart.support_chart(n)) for chart, n in zip(charts, normals)]


def test_geodesics_agree_with_karneys_exact_algorithm(spheroid):
    geodesicx = pytest.importorskip("pygeodesy.geodesicx")
    oracle = geodesicx.GeodesicExact(A, 1.0 - B / A)
    rng = np.random.default_rng(12)
    starts = starts_anywhere(spheroid, 40, rng)
    assert len({chart.chart_index for chart, _ in starts}) == 3  # every chart of the atlas
    directions = rng.uniform(-math.pi, math.pi, 40)
    lengths = rng.uniform(0.005, 1.0, 40)
    for (chart, u), beta, length in zip(starts, directions, lengths):
        q = chart.point(u)
        frame = chart.frame(u)
        tangent = math.cos(beta) * frame[:, 0] + math.sin(beta) * frame[:, 1]
        lat, lon = geodetic(q)
        reference = oracle.Direct(lat, lon, azimuth(q, tangent), length)
        expected = surface_point(reference.lat2, reference.lon2)
        g = exp_map(chart, u, beta, length, ends_in="any")
        assert np.linalg.norm(g.end_chart.point(g.end) - expected) <= 1e-10, (u, beta, length)
        if length < math.pi / spheroid.max_curvature:  # the shortest geodesic to its end
            # The logarithm map back to the start point finds the oracle's length.
            back = log_map(chart, u, g.end, to_chart=g.end_chart)
            assert back.length == pytest.approx(length, abs=1e-10)


def test_geodesics_agree_with_the_rigid_body_roller_on_a_triaxial_ellipsoid(triaxial):
    """A geodesic is the contact trace of rolling along a straight line: rolled from anywhere for
    up to 1 m, its final pose is the rigid-body roller's (an independent integration of a body
    resting on the plane, without slip or spin) to 1e-10 m."""
    rng = np.random.default_rng(5)
    body = body_of(triaxial)
    for chart, u in starts_anywhere(triaxial, 8, rng):
        heading, length = rng.uniform(-math.pi, math.pi), rng.uniform(0.3, 1.0)
        dev = develop(chart, u, 0.3, [0.0, 0.0], [heading], [length], ends_in="any")
        R, t = state_to_pose(triaxial, dev.u[[0, -1]], dev.x[[0, -1]], dev.psi[[0, -1]], dev.chart[[0, -1]])
        reference = roll_rigid_body(body, R[0], t[0], [[heading, length]], samples_per_metre=1000)
        assert rotation_angle(R[1], reference.final_R) * triaxial.size < 1e-10
        np.testing.assert_allclose(t[1], reference.final_t, atol=1e-10)
