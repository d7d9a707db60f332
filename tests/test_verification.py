"""Tests of the independent verifier and reference roller (ompl_rolling.verification).

Only the verification modules are used here: they must stand on their own, since
they are what tests the contact-equation code.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ompl_rolling.verification import (
    EllipsoidBody,
    SphereBody,
    VerificationInputError,
    roll_rigid_body,
    rolling_angular_velocity,
    verify_trajectory,
)
from ompl_rolling.verification.verifier import rotation_angle, rotation_exp, rotation_log

ROLLING_CHECKS = ("resting", "contact", "no_slip", "no_spin", "sampling")
POLYLINE = [(0.0, 0.08), (1.2, 0.06), (2.8, 0.07), (-1.5, 0.05)]  # (heading rad, length m)
TILT = np.array([0.5, -0.8, 0.3])  # rotation vector of the tilted start: no axis end down
SPHEROID = (0.15, 0.15, 0.10)
TRIAXIAL = (0.12, 0.09, 0.06)


def rotz(phi: float) -> np.ndarray:
    c, s = np.cos(phi), np.sin(phi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def resting_pose(body, R0: np.ndarray, xy=(0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    """Position putting the lowest body point of orientation R0 at (xy, 0)."""
    q, _ = body.support(-R0[2])
    return R0, np.array([xy[0], xy[1], 0.0]) - R0 @ q


_ROLLS: dict = {}


def rolled(axes, samples_per_metre=1000.0):
    """Cached reference roll of the tilted body along POLYLINE."""
    key = (axes, samples_per_metre)
    if key not in _ROLLS:
        body = EllipsoidBody(axes)
        R0, t0 = resting_pose(body, rotation_exp(TILT))
        _ROLLS[key] = (body, roll_rigid_body(body, R0, t0, POLYLINE, samples_per_metre=samples_per_metre))
    return _ROLLS[key]


def statuses(report) -> dict[str, bool]:
    return {c.name: c.passed for c in report.checks}


# --------------------------------------------------------------------------- bodies


@pytest.mark.parametrize("axes", [SPHEROID, TRIAXIAL])
def test_support_matches_brute_force_maximum(axes):
    body = EllipsoidBody(axes)
    rng = np.random.default_rng(1)
    n = rng.normal(size=(20, 3)) * rng.uniform(0.1, 5.0, size=(20, 1))  # not unit on purpose
    point, value = body.support(n)
    # Brute force: dense surface sample, x = diag(axes) · unit sphere.
    u = rng.normal(size=(200_000, 3))
    surface = u / np.linalg.norm(u, axis=1, keepdims=True) * np.asarray(axes)
    nhat = n / np.linalg.norm(n, axis=1, keepdims=True)
    brute = (surface @ nhat.T).max(axis=0)
    assert np.all(value >= brute - 1e-15)
    assert np.allclose(value, brute, atol=2e-4 * max(axes))
    # The support point is on the surface and attains the value.
    assert np.allclose(np.sum((point / np.asarray(axes)) ** 2, axis=1), 1.0, atol=1e-14)
    assert np.allclose(np.sum(point * nhat, axis=1), value, atol=1e-15)


@pytest.mark.parametrize("axes", [SPHEROID, TRIAXIAL])
def test_support_hessian_is_the_derivative_of_the_support_point(axes):
    body = EllipsoidBody(axes)
    rng = np.random.default_rng(2)
    for n in rng.normal(size=(5, 3)):
        n /= np.linalg.norm(n)
        H = body.support_hessian(n)
        eps = 1e-6
        # grad h(n) is the support point for any (non-unit) n: central differences.
        fd = np.stack([(body.support(n + eps * e)[0] - body.support(n - eps * e)[0]) / (2 * eps) for e in np.eye(3)], 1)
        assert np.allclose(H, fd, atol=1e-8)
        assert np.allclose(H, H.T, atol=1e-15)
        assert np.allclose(H @ n, 0.0, atol=1e-15)


def test_sphere_hessian_is_radius_on_the_tangent_plane():
    body = SphereBody(0.1)
    n = np.array([0.3, -0.4, 0.5])
    nhat = n / np.linalg.norm(n)
    assert np.allclose(body.support_hessian(n), 0.1 * (np.eye(3) - np.outer(nhat, nhat)), atol=1e-15)
    assert body.size == body.bounding_radius == 0.1
    assert EllipsoidBody(TRIAXIAL).size == 0.12


def test_body_rejects_bad_axes():
    with pytest.raises(ValueError, match="semi_axes"):
        EllipsoidBody((0.1, -0.1, 0.1))
    with pytest.raises(ValueError, match="n"):
        SphereBody(0.1).support(np.zeros(3))


# --------------------------------------------------------------------------- SO(3)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3), st.floats(0.0, np.pi))
def test_rotation_log_inverts_exp(axis, angle):
    a = np.asarray(axis)
    if np.linalg.norm(a) < 1e-3:
        a = np.array([0.0, 0.0, 1.0])
    r = a / np.linalg.norm(a) * angle
    R = rotation_exp(r)
    assert np.allclose(R.T @ R, np.eye(3), atol=1e-14)
    r2 = rotation_log(R)
    if angle < np.pi - 1e-6:
        assert np.allclose(r2, r, atol=1e-12)
    else:  # at π the axis sign is ambiguous
        assert np.allclose(rotation_exp(r2), R, atol=1e-12)
    assert abs(rotation_angle(R) - angle) < 1e-12


def test_rotation_log_small_angles_keep_relative_precision():
    r = np.array([3e-9, -1e-10, 2e-12])
    assert np.allclose(rotation_log(rotation_exp(r)), r, rtol=1e-6, atol=1e-22)


# --------------------------------------------------------------------------- rigid-body roller


@pytest.mark.parametrize("heading", [0.0, 0.7, -2.4])
def test_sphere_straight_roll_closed_form(heading):
    r, L = 0.1, 0.3
    body = SphereBody(r)
    R0 = rotation_exp(np.array([0.2, 0.4, -1.0]))  # any orientation rests on a sphere
    R0, t0 = resting_pose(body, R0, xy=(0.05, -0.02))
    res = roll_rigid_body(body, R0, t0, [(heading, L)])
    w = np.array([np.cos(heading), np.sin(heading), 0.0])
    axis = np.cross([0.0, 0.0, 1.0], w)  # horizontal, perpendicular to the heading
    assert np.allclose(res.final_R, rotation_exp(axis * L / r) @ R0, atol=1e-9)
    assert np.allclose(res.final_t, t0 + L * w, atol=1e-9)
    assert np.allclose(res.contact[-1], t0[:2] + L * w[:2], atol=1e-9)
    assert res.s[-1] == pytest.approx(L, abs=1e-15)


def test_sphere_lambert_quadrilateral_closes_with_known_yaw():
    """docs/method.md §2–§3: r = 0.1, ρ = 0.04 gives φ − π/2 = 0.1522340, ρ1 = 0.0371351."""
    r, rho = 0.1, 0.04
    phi = np.pi / 2 + np.arcsin(np.sin(rho / r) ** 2)
    rho1 = r * np.arctan(np.sin(rho / r))
    assert phi - np.pi / 2 == pytest.approx(0.1522340, abs=1e-7)
    assert rho1 == pytest.approx(0.0371351, abs=1e-7)
    body = SphereBody(r)
    R0, t0 = resting_pose(body, np.eye(3))
    th = 0.3
    segs = [(th, rho), (th + np.pi / 2, rho1), (th + 3 * np.pi / 2 - phi, rho1), (th - phi, rho)]
    res = roll_rigid_body(body, R0, t0, segs)
    # The body contact returns: the net motion is a pure yaw of −(φ − π/2) (left-turning loop).
    r_net = rotation_log(res.final_R @ R0.T)
    assert np.allclose(r_net[:2], 0.0, atol=1e-10)
    assert r_net[2] == pytest.approx(-(phi - np.pi / 2), abs=1e-10)


@pytest.mark.parametrize("axes", [SPHEROID, TRIAXIAL])
def test_roller_follows_the_polyline_and_rests(axes):
    body, res = rolled(axes)
    corners = np.cumsum([[0.0, 0.0]] + [[L * np.cos(a), L * np.sin(a)] for a, L in POLYLINE], axis=0)
    ends = np.flatnonzero(np.diff(res.segment, append=-1) != 0)  # last sample of each segment
    assert np.allclose(res.contact[ends], corners[1:], atol=1e-10)
    assert res.s[-1] == pytest.approx(sum(L for _, L in POLYLINE), abs=1e-15)
    assert np.diff(res.s).max() <= 1e-3 + 1e-15
    assert np.allclose(np.swapaxes(res.R, 1, 2) @ res.R, np.eye(3), atol=1e-14)
    # The contact moved at unit speed along each segment's heading (integration accuracy).
    for k, (a, _) in enumerate(POLYLINE):
        idx = np.flatnonzero(res.segment == k)
        idx = np.r_[idx[0] - 1, idx] if k else idx
        v = np.diff(res.contact[idx], axis=0) / np.diff(res.s[idx])[:, None]
        assert np.allclose(v, [np.cos(a), np.sin(a)], atol=1e-8)


def test_rolling_angular_velocity_on_a_sphere():
    """Sphere: ω = e3 × w / r, whatever the orientation."""
    body = SphereBody(0.1)
    w = np.array([0.6, -0.8])
    om = rolling_angular_velocity(body, rotation_exp(TILT), w)
    assert np.allclose(om, np.cross([0.0, 0.0, 1.0], np.r_[w, 0.0]) / 0.1, atol=1e-13)


def test_roller_rejects_a_body_that_is_not_resting():
    body = SphereBody(0.1)
    with pytest.raises(ValueError, match="resting"):
        roll_rigid_body(body, np.eye(3), np.array([0.0, 0.0, 0.1 + 1e-6]), [(0.0, 0.1)])
    with pytest.raises(ValueError, match=r"segments\[1\]"):
        roll_rigid_body(body, np.eye(3), np.array([0.0, 0.0, 0.1]), [(0.0, 0.1), (0.0, -1.0)])


# --------------------------------------------------------------------------- verifier: rolling checks


@pytest.mark.parametrize("axes", [SPHEROID, TRIAXIAL])
def test_exact_rolling_passes(axes):
    body, res = rolled(axes)
    rep = verify_trajectory(body, res.R, res.t, res.contact)
    slip, spin = rep["no_slip"].value, rep["no_spin"].value
    msg = f"{axes}: slip ratio {slip:.3e}, spin ratio {spin:.3e}\n{rep.summary()}"
    assert rep.ok, msg
    assert set(ROLLING_CHECKS) == {c.name for c in rep.checks}, msg
    # Far below the limits: pure rolling gives O((h/ρ)⁴) slip and O(h²) spin.
    assert slip < 1e-8, msg
    assert spin < 1e-5, msg


def test_slip_residual_is_fourth_order_in_the_step():
    """Halving the step divides the pure-rolling slip ratio by about 16 (h⁴)."""
    body, coarse = rolled(TRIAXIAL, 250.0)  # 4 mm steps, above the noise floor
    _, fine = rolled(TRIAXIAL, 500.0)
    r_coarse = verify_trajectory(body, coarse.R, coarse.t, coarse.contact)["no_slip"].value
    r_fine = verify_trajectory(body, fine.R, fine.t, fine.contact)["no_slip"].value
    assert 10.0 < r_coarse / r_fine < 24.0, (r_coarse, r_fine)


def with_slip(res, fraction=1e-3):
    """Drift of `fraction` × arc length along the heading, added to t and the contact."""
    drift = fraction * (res.contact - res.contact[0])  # = fraction · ∫ w ds
    t = res.t.copy()
    t[:, :2] += drift
    return res.R, t, res.contact + drift


def with_spin(res, fraction=1e-3):
    """Add a spin of `fraction` × the rolling rotation about the vertical through the contact.

    Each step gets an extra yaw of fraction·θ_i about the vertical through its
    midpoint contact, accumulated along the trajectory as a planar rigid motion
    A_i (y ↦ Q y + b): this is slip-free spin, and the contacts move with A_i.
    """
    theta = rotation_angle(res.R[1:] @ np.swapaxes(res.R[:-1], 1, 2))
    Q, b = np.eye(3), np.zeros(3)
    R, t, c = [res.R[0]], [res.t[0]], [res.contact[0]]
    for i, th in enumerate(theta):
        pivot = Q @ np.r_[0.5 * (res.contact[i] + res.contact[i + 1]), 0.0] + b
        Z = rotz(fraction * th)
        Q, b = Z @ Q, Z @ (b - pivot) + pivot
        R.append(Q @ res.R[i + 1])
        t.append(Q @ res.t[i + 1] + b)
        c.append((Q @ np.r_[res.contact[i + 1], 0.0] + b)[:2])
    return np.array(R), np.array(t), np.array(c)


@pytest.mark.parametrize("axes", [SPHEROID, TRIAXIAL])
def test_slip_of_a_tenth_of_a_percent_fails_no_slip_only(axes):
    body, res = rolled(axes)
    rep = verify_trajectory(body, *with_slip(res))
    msg = f"{axes}: slip ratio {rep['no_slip'].value:.3e}\n{rep.summary()}"
    assert statuses(rep) == {**dict.fromkeys(ROLLING_CHECKS, True), "no_slip": False}, msg
    # The drift is 0.1 % of every step, whose contact step is then 1.001 times longer.
    assert rep["no_slip"].value == pytest.approx(1e-3 / 1.001, rel=1e-5), msg
    assert "no_slip" in rep.failures[0]


@pytest.mark.parametrize("axes", [SPHEROID, TRIAXIAL])
def test_spin_of_a_tenth_of_a_percent_fails_no_spin_only(axes):
    body, res = rolled(axes)
    R, t, c = with_spin(res)
    rep = verify_trajectory(body, R, t, c)
    msg = f"{axes}: spin ratio {rep['no_spin'].value:.3e}, slip ratio {rep['no_slip'].value:.3e}\n{rep.summary()}"
    assert statuses(rep) == {**dict.fromkeys(ROLLING_CHECKS, True), "no_spin": False}, msg
    assert rep["no_spin"].value == pytest.approx(1e-3, rel=1e-2), msg
    assert rep["no_slip"].value < 1e-6, msg


def test_yawing_each_pose_about_its_own_contact_is_also_slip():
    """Rotating pose i about the vertical through its own (unchanged) contact by φ_i makes the
    body's rolling direction disagree with the contact path by φ_i: slip fraction φ_i."""
    body, res = rolled(TRIAXIAL)
    theta = rotation_angle(res.R[1:] @ np.swapaxes(res.R[:-1], 1, 2))
    phi = 1e-3 * np.r_[0.0, np.cumsum(theta)]
    c3 = np.c_[res.contact, np.zeros(len(phi))]
    R = np.array([rotz(p) @ Ri for p, Ri in zip(phi, res.R)])
    t = np.array([rotz(p) @ (ti - ci) + ci for p, ti, ci in zip(phi, res.t, c3)])
    rep = verify_trajectory(body, R, t, res.contact)
    assert not rep["no_spin"].passed and not rep["no_slip"].passed
    assert rep["resting"].passed and rep["contact"].passed
    assert rep["no_slip"].value == pytest.approx(phi[-1], rel=2e-2)


def test_a_pivot_in_place_fails_no_spin_even_in_a_long_roll():
    """1e-4 rad of pure yaw about the contact, inserted as one extra sample of a 2 rad roll:
    below the whole-trajectory spin tolerance, but the per-step bound catches it."""
    body, res = rolled(TRIAXIAL)
    k = len(res.R) // 2
    c = np.r_[res.contact[k], 0.0]
    yaw = rotz(1e-4)
    R = np.concatenate([res.R[:k + 1], [yaw @ res.R[k]], [yaw @ Ri for Ri in res.R[k + 1:]]])
    t = np.concatenate([res.t[:k + 1], [yaw @ (res.t[k] - c) + c],
                        [yaw @ (ti - c) + c for ti in res.t[k + 1:]]])
    contact = np.concatenate([res.contact[:k + 1], [res.contact[k]],
                              [(yaw @ np.r_[ci, 0.0] - yaw @ c + c)[:2] for ci in res.contact[k + 1:]]])
    rep = verify_trajectory(body, R, t, contact)
    assert rep["no_spin"].value < 1e-4  # the summed ratio alone would pass
    assert not rep["no_spin"].passed and rep["no_spin"].index == k, rep.summary()
    assert rep["no_slip"].passed and rep["resting"].passed and rep["contact"].passed


def test_lifted_pose_fails_resting_and_wrong_contact_fails_contact():
    body, res = rolled(SPHEROID)
    t = res.t.copy()
    t[100, 2] += 1e-6
    rep = verify_trajectory(body, res.R, t, res.contact)
    assert not rep["resting"].passed and rep["resting"].index == 100
    assert rep["resting"].value == pytest.approx(1e-6, rel=1e-6)
    assert rep["contact"].passed
    t[100, 2] -= 2e-6  # sunk into the plane
    assert not verify_trajectory(body, res.R, t, res.contact)["resting"].passed

    c = res.contact.copy()
    c[57] += [3e-5, -4e-5]
    rep = verify_trajectory(body, res.R, res.t, c)
    assert statuses(rep) == {**dict.fromkeys(ROLLING_CHECKS, True), "contact": False}
    assert rep["contact"].index == 57
    assert rep["contact"].value == pytest.approx(5e-5, rel=1e-8)
    assert "contact" in rep.failures[0] and "FAIL" in rep.summary()


def test_coarse_sampling_fails_sampling():
    body, res = rolled(SPHEROID, 500.0)  # 2 mm > size / 100 = 1.5 mm
    rep = verify_trajectory(body, res.R, res.t, res.contact)
    assert not rep["sampling"].passed
    assert rep["sampling"].value == pytest.approx(2e-3, rel=1e-9)


# --------------------------------------------------------------------------- start / goal


def test_start_and_goal_errors():
    body, res = rolled(SPHEROID)
    u = np.array([0.6, 0.0, 0.8])
    goal_R = res.R[-1] @ rotation_exp(0.002 * u)  # 0.002 rad about a body axis
    goal_xy = res.contact[-1] + [3e-4, 4e-4]  # 0.5 mm away
    start = (res.R[0], res.contact[0])
    rep = verify_trajectory(body, res.R, res.t, res.contact, start=start, goal=(goal_R, goal_xy))
    assert rep["start_position"].value == pytest.approx(0.0, abs=1e-15)
    assert rep["start_orientation"].value == pytest.approx(0.0, abs=1e-12)
    assert rep["goal_position"].value == pytest.approx(5e-4, rel=1e-9)
    assert rep["goal_orientation"].value == pytest.approx(2e-3, rel=1e-9)
    assert rep["goal_position"].passed and not rep["goal_orientation"].passed
    assert [f.split(":")[0] for f in rep.failures] == ["goal_orientation"]
    rep = verify_trajectory(
        body, res.R, res.t, res.contact, goal=(goal_R, goal_xy),
        position_tolerance=4e-4, orientation_tolerance=2.5e-3,
    )
    assert not rep["goal_position"].passed and rep["goal_orientation"].passed


# --------------------------------------------------------------------------- obstacles


class HalfSpaceWall:
    """Obstacle {y : m · y ≥ offset}; exact signed distance from the support function."""

    def __init__(self, body, normal, offset):
        self.body, self.m, self.offset = body, np.asarray(normal, dtype=float), float(offset)

    def distance(self, R, t):
        return self.offset - self.m @ t - self.body.support(R.T @ self.m)[1]

    def reach(self, R, t):
        """Largest m · y over the body at each pose (N,)."""
        return np.einsum("i,ni->n", self.m, t) + self.body.support(np.einsum("nji,j->ni", R, self.m))[1]


def test_obstacles_catch_a_collision():
    body, res = rolled(SPHEROID)
    wall = HalfSpaceWall(body, [1.0, 0.0, 0.0], 0.0)
    reach = wall.reach(res.R, res.t)
    wall.offset = 0.5 * (reach.min() + reach.max())  # the body crosses it
    rep = verify_trajectory(body, res.R, res.t, res.contact, obstacles=wall)
    first = int(np.flatnonzero(wall.offset - reach <= 0.0)[0])
    assert not rep["obstacles"].passed
    assert rep["obstacles"].index == first
    assert rep["obstacles"].value == pytest.approx((wall.offset - reach).min(), abs=1e-15)
    assert rep["obstacles"].value < 0.0


def test_obstacles_certify_coarse_steps_by_clearance():
    body, res = rolled(SPHEROID)
    sub = slice(None, None, 20)  # 2 cm steps, far above size / 100
    R, t, c = res.R[sub], res.t[sub], res.contact[sub]
    reach = HalfSpaceWall(body, [0.0, 1.0, 0.0], 0.0).reach(R, t)
    far = HalfSpaceWall(body, [0.0, 1.0, 0.0], reach.max() + 0.05)
    rep = verify_trajectory(body, R, t, c, obstacles=far)
    assert rep["obstacles"].passed, rep.summary()
    assert rep["obstacles"].value == pytest.approx(0.05, rel=1e-9)
    # Clearance certifies the obstacles only: slip and spin cannot be judged on such
    # coarse samples, so they still fail `sampling`.
    assert not rep["sampling"].passed
    # 1 mm clearance does not cover 2 cm steps: every sample is free, the motion is not certified.
    near = HalfSpaceWall(body, [0.0, 1.0, 0.0], reach.max() + 1e-3)
    rep = verify_trajectory(body, R, t, c, obstacles=near)
    assert rep["obstacles"].value > 0.0
    d = near.offset - reach
    motion = np.linalg.norm(np.diff(t, axis=0), axis=1) + rotation_angle(
        R[1:] @ np.swapaxes(R[:-1], 1, 2)) * body.bounding_radius
    first_uncertified = int(np.flatnonzero(d[:-1] + d[1:] <= motion)[0])
    assert not rep["obstacles"].passed and rep["obstacles"].index == first_uncertified
    assert f"first {first_uncertified} " in rep["obstacles"].detail
    assert not rep["sampling"].passed
    # Dense samples certify the same tight clearance.
    reach_all = near.reach(res.R, res.t)
    near_dense = HalfSpaceWall(body, [0.0, 1.0, 0.0], reach_all.max() + 1e-3)
    assert verify_trajectory(body, res.R, res.t, res.contact, obstacles=near_dense).ok


class BatchedWall(HalfSpaceWall):
    """The same wall with ``distances`` for many poses at once (as the package's World has)."""

    batches = 0

    def distances(self, R, t):
        self.batches += 1
        return self.offset - self.reach(R, t)


def test_obstacles_measured_in_batches_give_the_same_report():
    body, res = rolled(SPHEROID)
    reach = HalfSpaceWall(body, [1.0, 0.0, 0.0], 0.0).reach(res.R, res.t)
    for offset in (0.5 * (reach.min() + reach.max()), reach.max() + 1e-3, reach.max() + 0.05):
        alone = verify_trajectory(body, res.R, res.t, res.contact, obstacles=HalfSpaceWall(body, [1.0, 0, 0], offset))
        wall = BatchedWall(body, [1.0, 0.0, 0.0], offset)
        batched = verify_trajectory(body, res.R, res.t, res.contact, obstacles=wall)
        a, b = alone["obstacles"], batched["obstacles"]
        assert (b.passed, b.index, b.detail) == (a.passed, a.index, a.detail)
        assert b.value == pytest.approx(a.value, abs=1e-15)  # (the test wall's two sums round apart)
    assert wall.batches >= 1
    wall.distances = lambda R, t: np.full(len(R), np.nan)
    with pytest.raises(VerificationInputError, match="obstacles.distances: invalid value nan"):
        verify_trajectory(body, res.R, res.t, res.contact, obstacles=wall)


# --------------------------------------------------------------------------- bad inputs


def test_bad_inputs_name_the_field():
    body, res = rolled(SPHEROID)
    R, t, c = res.R[:10], res.t[:10], res.contact[:10]
    with pytest.raises(VerificationInputError, match=r"^t: expected 10 samples"):
        verify_trajectory(body, R, t[:9], c)
    with pytest.raises(VerificationInputError, match=r"^contact: expected shape \(N, 2\)"):
        verify_trajectory(body, R, t, np.c_[c, c[:, :1]])
    with pytest.raises(VerificationInputError, match=r"^R: expected shape \(N, 3, 3\)"):
        verify_trajectory(body, R[:, :2], t, c)
    bad = t.copy()
    bad[4, 1] = np.nan
    with pytest.raises(VerificationInputError, match=r"^t: non-finite value nan at index \(4, 1\)"):
        verify_trajectory(body, R, bad, c)
    badR = R.copy()
    badR[3] *= 1.01
    with pytest.raises(VerificationInputError, match=r"^R\[3\]: not a rotation"):
        verify_trajectory(body, badR, t, c)
    with pytest.raises(VerificationInputError, match="goal.contact"):
        verify_trajectory(body, R, t, c, goal=(R[-1], [np.inf, 0.0]))
    with pytest.raises(VerificationInputError, match="slip_tolerance"):
        verify_trajectory(body, R, t, c, slip_tolerance=-1.0)
    with pytest.raises(VerificationInputError, match="obstacles"):
        verify_trajectory(body, R, t, c, obstacles=object())
    assert issubclass(VerificationInputError, ValueError)


def test_single_sample_trajectory_is_checked():
    body, res = rolled(SPHEROID)
    rep = verify_trajectory(body, res.R[:1], res.t[:1], res.contact[:1])
    assert rep.ok and rep["no_slip"].value == 0.0 and rep["no_spin"].value == 0.0
