"""State ↔ pose conversions (docs/method.md §1)."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from ompl_rolling.errors import InvalidInputError
from ompl_rolling.kinematics.pose import (contact_state, matrix_to_quaternion, pose_to_state,
                                          quaternion_to_matrix, resting_translation, rotation_angle,
                                          state_to_pose)

from conftest import random_interior_points


def random_states(surface, n, seed):
    rng = np.random.default_rng(seed)
    u = random_interior_points(surface, n, rng, margin=0.1)
    x = rng.uniform(-2, 2, (n, 2))
    psi = rng.uniform(-math.pi, math.pi, n)
    return u, x, psi


def test_pose_properties(surface):
    u, x, psi = random_states(surface, 100, 20)
    R, t = state_to_pose(surface, u, x, psi)
    np.testing.assert_allclose(R @ R.swapaxes(-1, -2), np.broadcast_to(np.eye(3), R.shape), atol=1e-14)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-14)
    f = surface.forms(u)
    # The outward normal at the contact points down; the contact point sits at (x, 0).
    np.testing.assert_allclose(np.einsum("nij,nj->ni", R, f.frame[..., 2]), np.broadcast_to([0, 0, -1], (100, 3)), atol=1e-14)
    world = np.einsum("nij,nj->ni", R, f.point) + t
    np.testing.assert_allclose(world[:, :2], x, atol=1e-14)
    np.testing.assert_allclose(world[:, 2], 0.0, atol=1e-15)


def test_state_pose_round_trip(surface):
    u, x, psi = random_states(surface, 200, 21)
    R, t = state_to_pose(surface, u, x, psi)
    u2, x2, psi2 = pose_to_state(surface, R, t)
    np.testing.assert_allclose(u2, u, atol=1e-12)
    np.testing.assert_allclose(x2, x, atol=1e-12)
    np.testing.assert_allclose(np.angle(np.exp(1j * (psi2 - psi))), 0.0, atol=1e-12)


def test_resting_orientation_to_state(spheroid):
    """A user's orientation + contact gives a resting pose whose lowest point is that contact."""
    rng = np.random.default_rng(22)
    R = Rotation.random(50, random_state=23).as_matrix()
    contact = rng.uniform(-1, 1, (50, 2))
    u, x, psi = contact_state(spheroid, R, contact)
    R2, t2 = state_to_pose(spheroid, u, x, psi)
    np.testing.assert_allclose(R2, R, atol=1e-12)
    t = resting_translation(spheroid, R, contact)
    np.testing.assert_allclose(t, t2, atol=1e-15)
    # Independent check: the lowest point of the ellipsoid y = R q + t is at height 0 over `contact`.
    D = np.diag(np.square((0.15, 0.15, 0.10)))
    n = -R[:, 2, :]
    support = np.einsum("ij,nj->ni", D, n) / np.sqrt(np.einsum("ni,ij,nj->n", n, D, n))[:, None]
    lowest = np.einsum("nij,nj->ni", R, support) + t
    np.testing.assert_allclose(lowest, np.column_stack([contact, np.zeros(50)]), atol=1e-14)


def test_quaternions():
    q = np.array([0, 0, math.sin(0.5), math.cos(0.5)])
    R = quaternion_to_matrix(q)
    np.testing.assert_allclose(R, Rotation.from_rotvec([0, 0, 1.0]).as_matrix(), atol=1e-15)
    np.testing.assert_allclose(matrix_to_quaternion(R), q, atol=1e-15)
    np.testing.assert_allclose(quaternion_to_matrix(2 * q), R, atol=1e-15)
    assert rotation_angle(np.eye(3), R) == pytest.approx(1.0, abs=1e-15)
    with pytest.raises(InvalidInputError, match=r"goal.orientation: quaternion of zero length"):
        quaternion_to_matrix([0, 0, 0, 0], field="goal.orientation")
    with pytest.raises(InvalidInputError, match=r"start.orientation: expected a finite quaternion"):
        quaternion_to_matrix([0, 0, float("nan"), 1], field="start.orientation")


def test_pose_off_the_plane_is_rejected(spheroid):
    u, x, psi = random_states(spheroid, 3, 24)
    R, t = state_to_pose(spheroid, u, x, psi)
    t[1, 2] += 0.05
    with pytest.raises(InvalidInputError, match=r"t: the body's lowest point is 0.05 m off the plane"):
        pose_to_state(spheroid, R, t)
