"""Rigid-body pose of the rolling object from its contact state, and back (docs/method.md §1).

A pose ``(R, t)`` maps body coordinates to world: ``y = R q + t``. With the Gauss
frame ``F = [x_o y_o z_o]`` at the contact ``u`` and
``W = [[cos ψ, -sin ψ, 0], [-sin ψ, -cos ψ, 0], [0, 0, -1]]``:
``R = W Fᵀ`` and ``t = (x1, x2, 0) - R f(u)``.
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInputError
from ..geometry.surface import Surface
from ..rotations import matrix_from_quaternion, quaternion_from_matrix
from ..rotations import rotation_angle as rotation_angle_of


def plane_frame(psi) -> np.ndarray:
    """W(ψ) (..., 3, 3): maps the Gauss frame at the contact to the world (z_o to -e3)."""
    psi = np.asarray(psi, dtype=float)
    c, s = np.cos(psi), np.sin(psi)
    W = np.zeros(psi.shape + (3, 3))
    W[..., 0, 0] = c
    W[..., 0, 1] = -s
    W[..., 1, 0] = -s
    W[..., 1, 1] = -c
    W[..., 2, 2] = -1.0
    return W


def state_to_pose(surface: Surface, u, x, psi, chart=None) -> tuple[np.ndarray, np.ndarray]:
    """Poses (R (..., 3, 3), t (..., 3)) of states with u (..., 2), x (..., 2), psi (...); ``chart``
    (...,) is the index in ``surface.atlas`` of each state's chart (default: all of ``surface``)."""
    point, frame = point_and_frame(surface, u, chart)
    R = plane_frame(psi) @ np.swapaxes(frame, -1, -2)
    x = np.asarray(x, dtype=float)
    plane_point = np.concatenate([x, np.zeros(x.shape[:-1] + (1,))], axis=-1)
    t = plane_point - np.einsum("...ij,...j->...i", R, point)
    return R, t


def contact_points(surface: Surface, u, chart=None) -> np.ndarray:
    """Body points (..., 3) of the contacts u (..., 2) of the charts ``chart`` (as in :func:`state_to_pose`)."""
    return point_and_frame(surface, u, chart)[0]


def point_and_frame(surface: Surface, u, chart=None) -> tuple[np.ndarray, np.ndarray]:
    """Body points (..., 3) and Gauss frames (..., 3, 3) at u (..., 2) of the charts ``chart``
    (as in :func:`state_to_pose`)."""
    u = np.asarray(u, dtype=float)
    if chart is None or np.all(np.asarray(chart) == surface.chart_index):
        forms = surface.forms(u)
        return forms.point, forms.frame
    chart = np.broadcast_to(np.asarray(chart), u.shape[:-1])
    point, frame = np.empty(u.shape[:-1] + (3,)), np.empty(u.shape[:-1] + (3, 3))
    for k in np.unique(chart):
        rows = chart == k
        forms = surface.atlas[int(k)].forms(u[rows])
        point[rows], frame[rows] = forms.point, forms.frame
    return point, frame


def contact_state(surface: Surface, R, contact) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """State (u, x, ψ) of the body with orientation R (..., 3, 3) resting on the plane
    with its lowest point at the plane point ``contact`` (..., 2).

    The contact on the body is its support point in the downward direction
    ``Rᵀ(-e3)``; ψ follows from ``R x_o = (cos ψ, -sin ψ, 0)``.
    """
    R = np.asarray(R, dtype=float)
    down = -R[..., 2, :]  # Rᵀ(-e3): the third row of R, negated
    u = surface.support_chart(down)
    x_world = np.einsum("...ij,...j->...i", R, surface.frame(u)[..., :, 0])
    psi = np.arctan2(-x_world[..., 1], x_world[..., 0])
    return u, np.array(contact, dtype=float), psi


def pose_to_state(surface: Surface, R, t, *, rest_tolerance: float | None = None
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """State (u, x, ψ) of a resting pose; x is the world position of the body's lowest point.

    Raises :class:`InvalidInputError` if the lowest point is not on the plane within
    ``rest_tolerance`` (default 1e-9 × size): such a pose is not a rolling state.
    """
    u, _, psi = contact_state(surface, R, np.zeros(np.shape(R)[:-2] + (2,)))
    lowest = np.einsum("...ij,...j->...i", R, surface.point(u)) + np.asarray(t, dtype=float)
    limit = 1e-9 * surface.size if rest_tolerance is None else rest_tolerance
    height = np.abs(lowest[..., 2])
    if np.any(height > limit):
        raise InvalidInputError("t", np.round(np.asarray(t), 9).tolist(),
                                f"the body's lowest point is {float(height.max()):.3g} m off the plane")
    return u, lowest[..., :2], psi


def resting_translation(surface: Surface, R, contact) -> np.ndarray:
    """Translation t that puts the body with orientation R on the plane, touching it at ``contact``."""
    u, x, psi = contact_state(surface, R, contact)
    return state_to_pose(surface, u, x, psi)[1]


#: How far from 1 the length of a given quaternion may be: components written with four
#: decimals pass (each off by at most 5e-5, the length by at most 1e-4); a quaternion meant as another rotation
#: than its normalisation does not. Lengths further from 1 than UNIT_QUATERNION_SILENT are
#: normalised with an :class:`~ompl_rolling.errors.InputWarning`.
UNIT_QUATERNION_TOLERANCE = 1e-4
#: Round-off of quaternions written with eight or more digits: normalised silently.
UNIT_QUATERNION_SILENT = 1e-6


def quaternion_to_matrix(q, field: str = "orientation") -> np.ndarray:
    """Rotation matrix of a quaternion (x, y, z, w), body to world; it is normalised."""
    q = np.asarray(q, dtype=float)
    if q.shape[-1:] != (4,) or not np.all(np.isfinite(q)):
        raise InvalidInputError(field, np.asarray(q).tolist(), "expected a finite quaternion [x, y, z, w]")
    norm = np.linalg.norm(q, axis=-1)
    if np.any(norm < 1e-9):
        raise InvalidInputError(field, q.tolist(), "quaternion of zero length")
    return matrix_from_quaternion(q)


def matrix_to_quaternion(R) -> np.ndarray:
    """Quaternion (x, y, z, w) with w ≥ 0 of rotation matrices R (..., 3, 3)."""
    return quaternion_from_matrix(R)


def rotation_angle(R_a, R_b) -> np.ndarray:
    """Angle (radians) of the rotation R_aᵀ R_b, robust near 0 and π."""
    rel = np.swapaxes(np.asarray(R_a), -1, -2) @ np.asarray(R_b)
    return rotation_angle_of(rel)
