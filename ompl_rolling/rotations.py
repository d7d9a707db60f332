"""Rotations: quaternions, the SO(3) logarithm and exponential, rotation angles.

Written here in numpy (rather than with scipy's ``Rotation``, whose import brings in all of
``scipy.spatial``: a quarter of a second of every start). Quaternions at the package's
interfaces are (x, y, z, w) with w ≥ 0, as in task and trajectory files.
"""

from __future__ import annotations

import numpy as np

def _quaternion_from_matrix(R: np.ndarray) -> np.ndarray:
    """Unit quaternions (..., 4) as (w, x, y, z), w ≥ 0, from rotations (..., 3, 3).

    Shepperd's method: divide by the largest of the four candidate pivots,
    which keeps full precision for every angle including π.
    """
    m = R
    m00, m11, m22 = m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]
    tr = m00 + m11 + m22
    piv = np.stack([1.0 + tr, 1.0 + m00 - m11 - m22, 1.0 - m00 + m11 - m22, 1.0 - m00 - m11 + m22], -1)
    k = np.argmax(piv, axis=-1)
    a = 0.5 * np.sqrt(np.maximum(np.take_along_axis(piv, k[..., None], -1)[..., 0], 0.0))
    f = 0.25 / a
    d21, d02, d10 = m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]
    s01, s02, s12 = m[..., 0, 1] + m[..., 1, 0], m[..., 0, 2] + m[..., 2, 0], m[..., 1, 2] + m[..., 2, 1]
    cand = np.stack(
        [
            np.stack([a, d21 * f, d02 * f, d10 * f], -1),
            np.stack([d21 * f, a, s01 * f, s02 * f], -1),
            np.stack([d02 * f, s01 * f, a, s12 * f], -1),
            np.stack([d10 * f, s02 * f, s12 * f, a], -1),
        ],
        -2,
    )
    q = np.take_along_axis(cand, k[..., None, None], -2)[..., 0, :]
    q = q * np.where(q[..., :1] < 0.0, -1.0, 1.0)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def rotation_log(R: np.ndarray) -> np.ndarray:
    """Rotation vector of rotation matrices (the SO(3) logarithm).

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (..., 3)
        Axis times angle, angle in [0, π] (rad). Accurate to ~1e-16 absolute
        for small angles.
    """
    q = _quaternion_from_matrix(np.asarray(R, dtype=float))
    w, v = q[..., 0], q[..., 1:]
    nv = np.linalg.norm(v, axis=-1)
    angle = 2.0 * np.arctan2(nv, w)
    small = nv < 1e-8
    # angle / |v| → 2/w (1 + O(|v|²)) as |v| → 0; w ≈ 1 there.
    scale = np.where(small, 2.0 / np.where(small, w, 1.0), angle / np.where(small, 1.0, nv))
    return v * scale[..., None]


def rotation_exp(r: np.ndarray) -> np.ndarray:
    """Rotation matrices from rotation vectors (Rodrigues).

    Parameters
    ----------
    r : array_like, shape (..., 3)
        Axis times angle (rad).

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    r = np.asarray(r, dtype=float)
    th = np.linalg.norm(r, axis=-1)[..., None, None]
    k = np.zeros(r.shape[:-1] + (3, 3))
    k[..., 0, 1], k[..., 0, 2], k[..., 1, 2] = -r[..., 2], r[..., 1], -r[..., 0]
    k = k - np.swapaxes(k, -1, -2)
    small = th < 1e-6
    ths = np.where(small, 1.0, th)
    # Series below 1e-6 rad: the closed forms lose digits to cancellation there.
    a = np.where(small, 1.0 - th**2 / 6.0, np.sin(ths) / ths)
    b = np.where(small, 0.5 - th**2 / 24.0, (1.0 - np.cos(ths)) / ths**2)
    return np.eye(3) + a * k + b * (k @ k)


def rotation_angle(R: np.ndarray) -> np.ndarray:
    """Rotation angle(s) in [0, π] (rad) of rotation matrices (..., 3, 3)."""
    return np.linalg.norm(rotation_log(R), axis=-1)


def matrix_from_quaternion(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) of quaternions (..., 4) as (x, y, z, w), normalised here."""
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def quaternion_from_matrix(R: np.ndarray) -> np.ndarray:
    """Quaternions (..., 4) as (x, y, z, w), w ≥ 0, of rotation matrices (..., 3, 3)."""
    return np.roll(_quaternion_from_matrix(np.asarray(R, dtype=float)), -1, axis=-1)
