"""The verifier's body for a general parametric surface (ChartBody), built from the chart's points only.

Checked against the closed-form EllipsoidBody on an ellipsoid written as a user chart, against brute
force and the independent rigid-body roller on a non-ellipsoid (an egg), and in the verifier: the
same verdicts and values as the EllipsoidBody, and exact rolls pass while slipping ones fail.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ompl_rolling.errors import ChartDomainError
from ompl_rolling.geometry.surface import ChartDomain, Ellipsoid, ParametricSurface
from ompl_rolling.kinematics.rolling import RollingState, roll_polyline
from ompl_rolling.verification import EllipsoidBody, body_of, roll_rigid_body, verify_trajectory
from ompl_rolling.verification.bodies import ChartBody

SPHEROID = (0.15, 0.15, 0.10)
EGG = (0.09, 0.12, 0.2)  # radial semi-axis a, axial semi-axis c, asymmetry k
ROLLING_CHECKS = ("resting", "contact", "no_slip", "no_spin", "sampling")
POLYLINE = [(0.0, 0.08), (1.2, 0.06), (2.8, 0.07), (-1.5, 0.05)]  # (heading rad, length m)
POLE_DOMAIN = ChartDomain((0.02, -math.pi), (math.pi - 0.02, math.pi), (False, True))


def _ellipsoid_chart(u1, u2):
    # The built-in chart of the paper's spheroid, written as a user would (poles on body x).
    return (0.15 * math.cos(u1), 0.15 * math.sin(u1) * math.cos(u2), 0.10 * math.sin(u1) * math.sin(u2))


def _egg_chart(u1, u2):
    # Surface of revolution about body z: z = c cos u1, radius a sin u1 (1 + k cos u1); blunt end up.
    r = 0.09 * math.sin(u1) * (1.0 + 0.2 * math.cos(u1))
    return (r * math.cos(u2), r * math.sin(u2), 0.12 * math.cos(u1))


@pytest.fixture(scope="module")
def ellipsoid_chart():
    return ParametricSurface(_ellipsoid_chart, Ellipsoid(SPHEROID).domain, name="user spheroid")


@pytest.fixture(scope="module")
def egg():
    return ParametricSurface(_egg_chart, POLE_DOMAIN, name="egg")


def directions(rng, count, avoid_axis, cos_limit=0.95):
    """Random directions (count, 3), not unit, away from the chart's polar axis ±e_avoid."""
    n = rng.normal(size=(4 * count, 3))
    n = n[np.abs(n[:, avoid_axis]) < cos_limit * np.linalg.norm(n, axis=1)][:count]
    return n * rng.uniform(0.2, 5.0, size=(len(n), 1))


def with_slip(R, t, contact, fraction=1e-3):
    """Drift of `fraction` × arc length along the heading, added to t and the contact (as in
    tests/test_verification.py)."""
    drift = fraction * (contact - contact[0])
    t = t.copy()
    t[:, :2] += drift
    return R, t, contact + drift


def statuses(report) -> dict[str, bool]:
    return {c.name: c.passed for c in report.checks}


_ROLLS: dict = {}


def rolled(surface, u0):
    """Cached exact roll along POLYLINE by the package (contact equations on the chart's forms)."""
    key = surface.name
    if key not in _ROLLS:
        path = roll_polyline(surface, RollingState.of(u0, [0.0, 0.0], 0.3), POLYLINE)
        _ROLLS[key] = (path, *path.poses())
    return _ROLLS[key]


# --------------------------------------------------------------------------- the body itself


def test_support_matches_the_closed_form_ellipsoid(ellipsoid_chart):
    body = body_of(ellipsoid_chart)
    exact = EllipsoidBody(SPHEROID)
    assert isinstance(body, ChartBody)
    n = directions(np.random.default_rng(1), 4000, avoid_axis=0).reshape(2, -1, 3)  # batched on 2 axes
    point, value = body.support(n)
    point_e, value_e = exact.support(n)
    assert point.shape == n.shape and value.shape == n.shape[:-1]
    assert np.abs(point - point_e).max() <= 1e-10 * exact.size
    assert np.abs(value - value_e).max() <= 1e-10 * exact.size
    # One direction, no batch axis; the resting pole (0, 0, -c).
    q, h = body.support(np.array([0.0, 0.0, -2.0]))
    assert q.shape == (3,) and h.shape == ()
    np.testing.assert_allclose(q, [0.0, 0.0, -0.10], atol=1e-12)
    # Size and bounding radius from the dense sample: the poles (±0.15 on x) are just outside
    # the domain, and the margin over-estimates by a fraction of a millimetre at most.
    assert body.size == pytest.approx(0.15, rel=1e-4)
    assert 0.15 <= body.bounding_radius <= 0.15 * (1.0 + 1e-3)


def test_support_hessian_matches_the_closed_form_ellipsoid(ellipsoid_chart):
    body = body_of(ellipsoid_chart)
    exact = EllipsoidBody(SPHEROID)
    n = directions(np.random.default_rng(2), 200, avoid_axis=0)
    H, H_e = body.support_hessian(n), exact.support_hessian(n)
    assert H.shape == (len(n), 3, 3)
    assert np.abs(H - H_e).max() <= 1e-7 * np.abs(H_e).max()
    nhat = n / np.linalg.norm(n, axis=1, keepdims=True)
    assert np.abs(np.einsum("nij,nj->ni", H, nhat)).max() <= 1e-10 * exact.size


def test_support_and_hessian_at_once_are_the_two_alone(ellipsoid_chart):
    """``support_and_hessian`` (one solve; the reference roller's call) gives what ``support`` and
    ``support_hessian`` give, for a chart's body and for the exact ellipsoid, batched or not."""
    n = directions(np.random.default_rng(3), 40, avoid_axis=0)
    for body in (body_of(ellipsoid_chart), EllipsoidBody(SPHEROID)):
        q, H = body.support_and_hessian(n)
        np.testing.assert_array_equal(q, body.support(n)[0])
        np.testing.assert_array_equal(H, body.support_hessian(n))
        for k in (0, 17):
            q1, H1 = body.support_and_hessian(n[k])
            assert q1.shape == (3,) and H1.shape == (3, 3)
            np.testing.assert_allclose(q1, q[k], rtol=0, atol=1e-15)
            np.testing.assert_allclose(H1, H[k], rtol=0, atol=1e-14)


def test_a_support_point_outside_the_chart_domain_is_an_error(ellipsoid_chart):
    """Normals near ±x have their support point in the pole caps the chart leaves out."""
    body = body_of(ellipsoid_chart)
    with pytest.raises(ChartDomainError, match=r"1 of 2 directions have their support point outside the chart"):
        body.support(np.array([[0.0, 0.0, -1.0], [1.0, 1e-3, 0.0]]))
    with pytest.raises(ChartDomainError, match="near a pole"):
        body.support_hessian(np.array([-1.0, 0.0, 1e-4]))


def test_egg_support_against_brute_force_and_its_own_curvature(egg):
    lo, hi = egg.domain.lower[0], egg.domain.upper[0]
    grid = np.stack(np.meshgrid(np.linspace(lo + 1e-6, hi - 1e-6, 400),
                                np.linspace(-math.pi, math.pi, 400, endpoint=False), indexing="ij"), -1)
    # Convex: positive Gaussian curvature all over the domain (the package's forms, as a precondition).
    assert egg.gaussian_curvature(grid.reshape(-1, 2)).min() > 50.0
    body = body_of(egg)
    n = directions(np.random.default_rng(3), 300, avoid_axis=2)
    nhat = n / np.linalg.norm(n, axis=1, keepdims=True)
    q, h = body.support(n)
    samples = egg.point(grid.reshape(-1, 2))
    brute = (samples @ nhat.T).max(axis=0)
    assert np.all(h >= brute - 1e-15) and np.all(h - brute <= 1e-4 * body.size)  # the grid's gap
    np.testing.assert_allclose(np.einsum("nk,nk->n", q, nhat), h, atol=1e-15)
    # The support point is a chart point and the Hessian is the derivative of the support point.
    np.testing.assert_allclose(egg.point(body.support_chart(n)), q, atol=1e-12 * body.size)
    eps = 1e-5
    fd = np.stack([(body.support(nhat[:20] + eps * e)[0] - body.support(nhat[:20] - eps * e)[0]) / (2 * eps)
                   for e in np.eye(3)], -1)
    np.testing.assert_allclose(body.support_hessian(nhat[:20]), fd, atol=1e-7 * body.size)
    assert body.bounding_radius >= np.linalg.norm(samples, axis=1).max()


def test_non_convex_charts_are_refused():
    def peanut(u):  # a sphere pinched at its waist: normal curvature outwards there
        u1, u2 = u[..., 0], u[..., 1]
        r = 0.1 * (1.0 + 0.4 * np.cos(2.0 * u1))
        return np.stack([r * np.sin(u1) * np.cos(u2), r * np.sin(u1) * np.sin(u2), r * np.cos(u1)], -1)

    with pytest.raises(ValueError, match="not convex"):
        ChartBody(peanut, POLE_DOMAIN, name="peanut")
    with pytest.raises(NotImplementedError, match="no first-principles body"):
        body_of(object())


# --------------------------------------------------------------------------- in the verifier


def test_verifier_gives_the_ellipsoid_body_verdicts_on_an_ellipsoid_chart(ellipsoid_chart):
    path, R, t = rolled(ellipsoid_chart, [math.pi / 2 + 0.2, -math.pi / 2 + 0.3])
    chart, exact = body_of(ellipsoid_chart), EllipsoidBody(SPHEROID)
    for trajectory, slipping in (((R, t, path.x), False), (with_slip(R, t, path.x), True)):
        a, b = verify_trajectory(chart, *trajectory), verify_trajectory(exact, *trajectory)
        expected = {**dict.fromkeys(ROLLING_CHECKS, True), "no_slip": not slipping}
        assert statuses(a) == statuses(b) == expected, a.summary() + "\n" + b.summary()
        for name in ROLLING_CHECKS:
            assert a[name].value == pytest.approx(b[name].value, rel=1e-6, abs=1e-12), name
    assert a["no_slip"].value == pytest.approx(1e-3 / 1.001, rel=1e-5)


def test_verifier_on_an_egg_passes_exact_rolling_and_fails_slip(egg):
    path, R, t = rolled(egg, [1.2, 0.3])
    body = body_of(egg)
    report = verify_trajectory(body, R, t, path.x)
    assert report.ok, report.summary()
    assert report["no_slip"].value < 1e-8 and report["contact"].value < 1e-10 * body.size
    slipping = verify_trajectory(body, *with_slip(R, t, path.x))
    assert statuses(slipping) == {**dict.fromkeys(ROLLING_CHECKS, True), "no_slip": False}, slipping.summary()
    assert slipping["no_slip"].value == pytest.approx(1e-3 / 1.001, rel=1e-5)


def test_rigid_body_roller_with_the_chart_body_agrees_with_the_package_on_an_egg(egg):
    """The reference roller (support function and its Hessian only) against the contact equations."""
    path, R, t = rolled(egg, [1.2, 0.3])
    reference = roll_rigid_body(body_of(egg), R[0], t[0], POLYLINE[:2])
    end = path.segment_ends[1]
    np.testing.assert_allclose(reference.final_R, R[end], atol=1e-8)
    np.testing.assert_allclose(reference.final_t, t[end], atol=1e-9)
    np.testing.assert_allclose(reference.contact[-1], path.x[end], atol=1e-9)
