"""Integer combinations of two plane translations: the lattice of Step 3 (paper eq. 7).

Pure-translation loops compose by adding their translations, so the reachable
translations are the lattice ``{α1 v̂1 + α2 v̂2 : α ∈ Z²}``. The closest lattice
vector to a wanted translation is found exactly in 2-D: reduce the basis
(Lagrange–Gauss), round the coordinates (Babai), and search the neighbouring
cells. The number of quanta ``|α1| + |α2|`` is known before anything is rolled.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError


@dataclass(frozen=True)
class LatticeSolution:
    """Closest lattice vector ``coefficients @ basis`` to a target.

    Attributes
    ----------
    coefficients : (2,) integers α for the *given* basis rows v̂1, v̂2.
    point : (2,) the lattice vector, metres.
    error : distance from the target, metres.
    """

    coefficients: np.ndarray
    point: np.ndarray
    error: float

    @property
    def count(self) -> int:
        """Number of quanta to apply: |α1| + |α2|."""
        return int(np.sum(np.abs(self.coefficients)))


def reduce_basis(basis) -> tuple[np.ndarray, np.ndarray]:
    """Lagrange–Gauss reduction of a 2-D basis (rows).

    Returns ``(reduced, U)`` with integer unimodular ``U`` and ``reduced = U @ basis``,
    ``|r1| ≤ |r2|`` and ``|r1·r2| ≤ |r1|²/2`` (so the angle is within 60°–120°).
    """
    B = np.array(basis, dtype=float)
    if B.shape != (2, 2) or not np.all(np.isfinite(B)):
        raise InvalidInputError("basis", np.asarray(basis).tolist(), "expected two finite 2-D vectors")
    area = abs(B[0, 0] * B[1, 1] - B[0, 1] * B[1, 0])
    if not area > 1e-12 * (B[0] @ B[0] + B[1] @ B[1]):
        raise InvalidInputError("basis", B.tolist(), "the two translations are (nearly) parallel")
    U = np.eye(2, dtype=np.int64)
    for _ in range(200):
        if B[0] @ B[0] > B[1] @ B[1]:
            B, U = B[::-1].copy(), U[::-1].copy()
        k = round((B[0] @ B[1]) / (B[0] @ B[0]))
        if k == 0:
            return B, U
        B[1] -= k * B[0]
        U[1] -= k * U[0]
    raise AssertionError("Lagrange–Gauss reduction did not terminate")  # it always does


def closest_lattice_vector(basis, target) -> LatticeSolution:
    """The lattice vector closest to ``target`` (2,), exactly.

    For a reduced basis the closest vector lies within two cells of Babai's
    rounding in each coordinate; all 25 candidates are compared.
    """
    target = np.asarray(target, dtype=float)
    if target.shape != (2,) or not np.all(np.isfinite(target)):
        raise InvalidInputError("target", np.asarray(target).tolist(), "expected a finite 2-D vector")
    reduced, U = reduce_basis(basis)
    coords = np.linalg.solve(reduced.T, target)
    base = np.round(coords).astype(np.int64)
    best = None
    for d1 in range(-2, 3):
        for d2 in range(-2, 3):
            c = base + (d1, d2)
            err = float(np.linalg.norm(c @ reduced - target))
            if best is None or err < best[0] - 1e-15 * (1 + err):
                best = (err, c)
    err, c = best
    coefficients = c @ U  # back to the caller's basis: c·(U B) = (c U)·B
    return LatticeSolution(coefficients, coefficients @ np.asarray(basis, dtype=float), err)


def covering_radius(basis) -> float:
    """Largest distance of any plane point from the lattice (circumradius of the
    Delaunay triangle of the reduced basis)."""
    reduced, _ = reduce_basis(basis)
    a, b = reduced
    # With an angle between 60° and 120°, the triangle (0, a, b) or (0, a, -b) is acute:
    # take the one whose third side is the shorter diagonal.
    c = b if np.linalg.norm(a - b) <= np.linalg.norm(a + b) else -b
    la, lc, lac = np.linalg.norm(a), np.linalg.norm(c), np.linalg.norm(a - c)
    twice_area = abs(a[0] * c[1] - a[1] * c[0])
    return float(la * lc * lac / (2 * twice_area))


def interleaved_order(coefficients) -> list[tuple[int, int]]:
    """Order in which to apply ``|α1|`` copies of quantum 0 and ``|α2|`` of quantum 1
    (as (index, sign) pairs) so that partial sums stay near the straight line to the
    total: Bresenham-style interleaving keeps the excursion within one quantum of it.
    """
    counts = [abs(int(a)) for a in coefficients]
    signs = [1 if a >= 0 else -1 for a in coefficients]
    total = sum(counts)
    order, done = [], [0, 0]
    for step in range(1, total + 1):
        # Apply the quantum that is furthest behind its share of the first `step` moves.
        lag = [counts[i] * step / total - done[i] if done[i] < counts[i] else -math.inf for i in range(2)]
        i = int(np.argmax(lag))
        order.append((i, signs[i]))
        done[i] += 1
    return order
