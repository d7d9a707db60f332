"""Geodesics of the paper's spheroid against an external oracle: Karney's algorithm in its exact
variant (PyGeodesy's GeodesicExact), which holds at the spheroid's flattening 1/3.

The spheroid (0.15, 0.15, 0.10) is an ellipsoid of revolution about body z: geodetic latitude
φ (of the normal), longitude λ about z, azimuth clockwise from north. The chart's poles are the
ends of body x (two points of the rim); geodesics that reach them leave the chart, the others
must agree with the oracle to 1e-10 m (lengths up to 12 cm).
"""

import math

import numpy as np
import pytest

from ompl_rolling.geometry.development import DevelopmentFailed
from ompl_rolling.geometry.geodesics import exp_map, log_map

from conftest import random_interior_points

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


def test_geodesics_agree_with_karneys_exact_algorithm(spheroid):
    geodesicx = pytest.importorskip("pygeodesy.geodesicx")
    oracle = geodesicx.GeodesicExact(A, 1.0 - B / A)
    rng = np.random.default_rng(12)
    starts = random_interior_points(spheroid, 40, rng)
    directions = rng.uniform(-math.pi, math.pi, 40)
    lengths = rng.uniform(0.005, 0.12, 40)
    agreed, left = 0, 0
    for u, beta, length in zip(starts, directions, lengths):
        q = spheroid.point(u)
        frame = spheroid.frame(u)
        tangent = math.cos(beta) * frame[:, 0] + math.sin(beta) * frame[:, 1]
        lat, lon = geodetic(q)
        reference = oracle.Direct(lat, lon, azimuth(q, tangent), length)
        expected = surface_point(reference.lat2, reference.lon2)
        try:
            end = exp_map(spheroid, u, beta, length).end
        except DevelopmentFailed:
            left += 1  # through a pole of the chart (issue 13: an atlas will roll on)
            continue
        assert np.linalg.norm(spheroid.point(end) - expected) <= 1e-10, (u, beta, length)
        # The logarithm map back to the start point finds the oracle's length.
        assert log_map(spheroid, u, end).length == pytest.approx(length, abs=1e-10)
        agreed += 1
    assert agreed >= 35 and left <= 5, (agreed, left)
