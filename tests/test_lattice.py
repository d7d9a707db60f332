"""The translation lattice of Step 3: exact closest vectors, covering radius, ordering."""

import numpy as np
import pytest

from ompl_rolling.errors import InvalidInputError
from ompl_rolling.local.lattice import (closest_lattice_vector, covering_radius, interleaved_order,
                                        reduce_basis)


def brute_force_closest(basis, target, span=300):
    a, b = np.meshgrid(np.arange(-span, span + 1), np.arange(-span, span + 1), indexing="ij")
    points = a[..., None] * basis[0] + b[..., None] * basis[1]
    return float(np.min(np.linalg.norm(points - target, axis=-1)))


def test_reduction_is_unimodular_and_reduced():
    rng = np.random.default_rng(30)
    for _ in range(200):
        basis = rng.normal(size=(2, 2))
        basis[1] += rng.integers(-20, 20) * basis[0]  # a badly skewed basis of the same lattice
        reduced, U = reduce_basis(basis)
        assert abs(round(np.linalg.det(U))) == 1
        np.testing.assert_allclose(reduced, U @ basis, atol=1e-9 * np.abs(basis).max())
        a, b = reduced
        assert a @ a <= b @ b * (1 + 1e-12)
        assert abs(a @ b) <= 0.5 * (a @ a) * (1 + 1e-12)


def test_closest_vector_is_exact():
    rng = np.random.default_rng(31)
    for _ in range(60):
        # A well-shaped lattice (angle ≥ 30°) given by a skewed basis.
        angle = rng.uniform(np.pi / 6, 5 * np.pi / 6)
        first = rng.uniform(0.5, 1.5) * 1e-3 * np.array([1.0, 0.0])
        basis = np.array([first, rng.uniform(0.5, 2) * 1e-3 * np.array([np.cos(angle), np.sin(angle)])])
        basis[1] += rng.integers(-6, 6) * basis[0]
        target = rng.normal(size=2) * 5e-3
        sol = closest_lattice_vector(basis, target)
        assert sol.error == pytest.approx(brute_force_closest(basis, target), abs=1e-15)
        np.testing.assert_allclose(sol.point, sol.coefficients @ basis, atol=1e-15)
        assert sol.coefficients.dtype.kind == "i" and sol.count == np.abs(sol.coefficients).sum()


def test_covering_radius_bounds_every_error():
    rng = np.random.default_rng(32)
    for _ in range(10):
        basis = rng.normal(size=(2, 2))
        radius = covering_radius(basis)
        errors = [closest_lattice_vector(basis, t).error for t in rng.uniform(-3, 3, (400, 2))]
        assert max(errors) <= radius * (1 + 1e-12)
        assert max(errors) > 0.8 * radius  # the bound is tight, not a loose overestimate
    assert covering_radius([[1.0, 0.0], [0.0, 1.0]]) == pytest.approx(np.sqrt(0.5), rel=1e-14)


def test_interleaved_order_stays_near_the_line():
    basis = np.array([[1.0, 0.0], [0.0, 1.0]])
    coefficients = np.array([7, -3])
    order = interleaved_order(coefficients)
    assert sorted(order) == sorted([(0, 1)] * 7 + [(1, -1)] * 3)
    total = coefficients @ basis
    partial = np.cumsum([sign * basis[i] for i, sign in order], axis=0)
    direction = total / np.linalg.norm(total)
    off_line = np.abs(partial[:, 0] * direction[1] - partial[:, 1] * direction[0])
    assert off_line.max() <= 1.0
    assert interleaved_order([0, 0]) == []


def test_bad_bases_are_rejected():
    with pytest.raises(InvalidInputError, match="parallel"):
        reduce_basis([[1.0, 2.0], [2.0, 4.0]])
    with pytest.raises(InvalidInputError, match="target"):
        closest_lattice_vector([[1.0, 0.0], [0.0, 1.0]], [np.nan, 0.0])
