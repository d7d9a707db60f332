"""The contact equations against an independent rigid-body simulation, and the verifier on both."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from ompl_rolling.geometry.surface import Ellipsoid
from ompl_rolling.kinematics.pose import contact_state, rotation_angle
from ompl_rolling.kinematics.rolling import RollingState, roll_path, roll_polyline
from ompl_rolling.verification import body_of, roll_rigid_body, verify_trajectory

POLYLINE = [[0.2, 0.09], [1.9, 0.07], [-2.6, 0.11], [-0.4, 0.05]]


def tilted_start(surface, seed):
    """A resting orientation tilted away from the axis ends, contact at (0.1, -0.2)."""
    tilt = Rotation.from_rotvec(np.random.default_rng(seed).normal(size=3) * 0.5).as_matrix()
    u, x, psi = contact_state(surface, tilt, [0.1, -0.2])
    return RollingState.of(u, x, psi)


#: The issue asks for 1e-7 of the object size; both integrations reach about 1e-12, so
#: the test holds them to 1e-10 to notice a regression long before it matters.
AGREEMENT = 1e-10


@pytest.mark.parametrize("seed", [0, 1])
def test_contact_equations_match_rigid_body_rolling(surface, seed):
    state = tilted_start(surface, seed)
    path = roll_polyline(surface, state, POLYLINE)
    R, t = path.poses()
    body = body_of(surface)
    reference = roll_rigid_body(body, R[0], t[0], POLYLINE, samples_per_metre=1000)
    scale = surface.size
    assert rotation_angle(R[-1], reference.final_R) < AGREEMENT
    np.testing.assert_allclose(t[-1], reference.final_t, atol=AGREEMENT * scale)
    np.testing.assert_allclose(path.x[-1], reference.contact[-1], atol=AGREEMENT * scale)
    # Every segment end agrees too, not only the last.
    ends = np.searchsorted(reference.s, path.s[path.segment_ends] - 1e-12)
    np.testing.assert_allclose(t[path.segment_ends], reference.t[ends], atol=AGREEMENT * scale)


@pytest.mark.parametrize("axes", [(0.09, 0.12, 0.06), (0.06, 0.09, 0.12)])
def test_charts_with_poles_on_y_or_z_roll_correctly(axes):
    surface = Ellipsoid(axes)
    state = tilted_start(surface, 4)
    path = roll_polyline(surface, state, POLYLINE)
    R, t = path.poses()
    reference = roll_rigid_body(body_of(surface), R[0], t[0], POLYLINE)
    assert rotation_angle(R[-1], reference.final_R) < AGREEMENT
    np.testing.assert_allclose(t[-1], reference.final_t, atol=AGREEMENT * surface.size)
    assert verify_trajectory(body_of(surface), R, t, path.x).ok


def test_arcs_pass_the_verifier(triaxial):
    """Curved plane paths (circular arcs, up to 1/κ = 1 cm) are rolled without slip or spin."""
    state = tilted_start(triaxial, 5)
    path = roll_path(triaxial, state, [[0.3, 0.05, 12.0], [0.9, 0.04, -100.0], [-2.0, 0.03, 0.0]])
    R, t = path.poses()
    report = verify_trajectory(body_of(triaxial), R, t, path.x)
    assert report.ok, report.summary()


def test_a_strongly_curved_body_is_sampled_densely_enough():
    """A flat disc-like ellipsoid rolled over its rim (radius of curvature 2 mm): the default
    sampling bounds the rotation per step, and the verifier passes the exact rolling."""
    disc = Ellipsoid((0.2, 0.2, 0.02))
    u0 = disc.support_chart([0.0, 1.0, -1.0])
    path = roll_polyline(disc, RollingState.of(u0, [0.0, 0.0], 0.0), [[0.4, 0.05], [2.0, 0.03]])
    R, t = path.poses()
    report = verify_trajectory(body_of(disc), R, t, path.x)
    assert report.ok, report.summary()
    reference = roll_rigid_body(body_of(disc), R[0], t[0], [[0.4, 0.05], [2.0, 0.03]])
    assert rotation_angle(R[-1], reference.final_R) < 1e-9


def test_verifier_passes_both_rollings(surface):
    state = tilted_start(surface, 2)
    path = roll_polyline(surface, state, POLYLINE)  # samples every size/200
    R, t = path.poses()
    body = body_of(surface)
    ours = verify_trajectory(body, R, t, path.x)
    assert ours.ok, ours.summary()
    reference = roll_rigid_body(body, R[0], t[0], POLYLINE, samples_per_metre=1000)
    theirs = verify_trajectory(body, reference.R, reference.t, reference.contact)
    assert theirs.ok, theirs.summary()


def test_verifier_rejects_a_slipping_contact_equation_path(spheroid):
    """A plausible bug, ψ integrated with the wrong sign of T_o, is caught from the poses alone."""
    state = tilted_start(spheroid, 3)
    path = roll_polyline(spheroid, state, POLYLINE, max_step=1e-3)
    psi_wrong = 2 * path.psi[0] - path.psi  # mirror the holonomy
    from ompl_rolling.kinematics.pose import state_to_pose
    R, t = state_to_pose(spheroid, path.u, path.x, psi_wrong)
    report = verify_trajectory(body_of(spheroid), R, t, path.x)
    assert not report.ok
    assert not report["no_slip"].passed or not report["no_spin"].passed, report.summary()
    assert math.isfinite(report["no_slip"].value)
