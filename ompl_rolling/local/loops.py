"""Closed rolling paths based at one surface point, as elements of a group (paper §3).

A loop is a plane polyline that, rolled from a contact state ``(base, x, ψ_ref)``,
brings the contact on the body back to ``base``. Its action ``Ξ = (v, Δψ)`` is the
translation of the plane contact and the change of ψ. Started at ``ψ_ref + δ``
instead, the body path is the same and its plane trace is rotated by ``−δ``
(``R_{ψ+δ} = Rot(−δ) R_ψ``, docs/method.md §2–§3), so the loop's headings shift by ``−δ``
and ``v`` turns by ``e^{−iδ}``. Hence the group law, in complex notation,

    Ξ(l2 ∘ l1) = (v1 + v2 e^{−iΔψ1},  Δψ1 + Δψ2)        (l1 first, then l2)
    Ξ(l⁻¹)     = (−v e^{+iΔψ},  −Δψ)

with every ``v`` expressed for a start at the same ψ. (The paper writes ``e^{+iΔψ1}``,
which holds for the yaw angle ``−ψ``, not for ψ.)

The loop's segments are concrete, so any composite can be rolled and its predicted
``Ξ`` checked against the contact equations or the rigid-body verifier. Δψ is an angle:
the continuous ψ of a rolled loop that encircles a singularity of the chart's Gauss frame
(a chart pole) differs from it by whole turns.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError
from ..geometry.surface import Surface
from ..kinematics.plane_paths import plane_pieces, reversed_path
from .quadrilateral import Quadrilateral

__all__ = ["Loop", "commutator", "compose"]

#: Loops compose only at the same base point; chart coordinates of bases built from
#: one point are bitwise equal, so this only has to absorb wrapping round-off.
_BASE_TOLERANCE = 1e-9


@dataclass(frozen=True, eq=False)
class Loop:
    """A closed rolling path based at ``base``, with its predicted action.

    Attributes
    ----------
    surface : Surface
        The rolling object.
    base : (2,)
        Chart coordinates of the base point.
    psi_ref : float
        State angle ψ (radians) for which ``segments`` and ``v`` hold.
    segments : (n, 2) or (n, 3)
        Plane polyline rows ``(heading rad, length m)``, or pieces with a curvature (1/m) for
        loops with arcs, rolled from ``(base, x, psi_ref)``.
    v : (2,)
        Predicted translation of the plane contact for that start, metres.
    dpsi : float
        Predicted change of ψ, radians (independent of the start).
    """

    surface: Surface
    base: np.ndarray
    psi_ref: float
    segments: np.ndarray
    v: np.ndarray
    dpsi: float

    def __post_init__(self):
        base = np.array(self.base, dtype=float)
        seg = np.array(self.segments, dtype=float)
        if seg.size == 0:
            seg = seg.reshape(0, 2)
        v = np.array(self.v, dtype=float)
        if base.shape != (2,) or not np.all(np.isfinite(base)):
            raise InvalidInputError("base", base.tolist(), "expected two finite chart coordinates")
        if seg.ndim != 2 or seg.shape[1] not in (2, 3) or not np.all(np.isfinite(seg)) or np.any(seg[:, 1] < 0):
            raise InvalidInputError("segments", seg.tolist(),
                                    "expected finite rows (heading, length[, curvature]) with lengths >= 0")
        if v.shape != (2,) or not np.all(np.isfinite(v)):
            raise InvalidInputError("v", v.tolist(), "expected a finite plane vector (2,)")
        for name in ("psi_ref", "dpsi"):
            if not np.isfinite(getattr(self, name)):
                raise InvalidInputError(name, getattr(self, name), "expected a finite angle")
        for name, value in (("base", base), ("segments", seg), ("v", v)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        object.__setattr__(self, "psi_ref", float(self.psi_ref))
        object.__setattr__(self, "dpsi", float(self.dpsi))

    # -- construction ----------------------------------------------------------
    @classmethod
    def from_quadrilateral(cls, surface: Surface, quadrilateral: Quadrilateral) -> "Loop":
        """The loop of a geodesic quadrilateral, valid at the ψ it was built for."""
        q = quadrilateral
        return cls(surface, q.u_base, q.psi, q.segments, q.v, q.dpsi)

    @classmethod
    def identity(cls, surface: Surface, base, psi_ref: float = 0.0) -> "Loop":
        """The empty loop at ``base``: no segments, ``Ξ = (0, 0)``."""
        return cls(surface, base, psi_ref, np.empty((0, 2)), np.zeros(2), 0.0)

    # -- the action ----------------------------------------------------------------
    @property
    def xi(self) -> tuple[np.ndarray, float]:
        """Predicted ``Ξ = (v (2,) metres, Δψ radians)`` for a start at ``psi_ref``."""
        return self.v.copy(), self.dpsi

    def xi_at(self, psi: float) -> tuple[np.ndarray, float]:
        """Predicted ``Ξ`` for a start at ψ (radians): ``v`` turned by ``e^{−i(ψ − ψ_ref)}``."""
        return _as_vector(_as_complex(self.v) * np.exp(-1j * (psi - self.psi_ref))), self.dpsi

    def segments_at(self, psi: float) -> np.ndarray:
        """The loop's rows (n, 2) or (n, 3) (see ``segments``) rolling it from ψ (radians).

        Headings are shifted by ``−(ψ − ψ_ref)`` and wrapped to (−π, π].
        """
        if not np.isfinite(psi):
            raise InvalidInputError("psi", psi, "expected a finite angle")
        seg = np.array(self.segments)
        seg[:, 0] = _wrap(seg[:, 0] - (psi - self.psi_ref))
        return seg

    @property
    def length(self) -> float:
        """Total length rolled on the plane, metres."""
        return float(np.sum(self.segments[:, 1]))

    # -- group operations ----------------------------------------------------------
    def inverse(self) -> "Loop":
        """The same body path run backwards: ``Ξ = (−v e^{+iΔψ}, −Δψ)`` at the same ``psi_ref``.

        Reversed, the path starts where this one ends, at ``ψ_ref + Δψ``: its segments
        are these in reverse order with headings + π, valid at that ψ; expressed at
        ``psi_ref`` they turn by ``+Δψ``.
        """
        seg = reversed_path(self.segments) if self.segments.shape[1] == 3 else self.segments[::-1] + [math.pi, 0.0]
        seg[:, 0] = _wrap(seg[:, 0] + self.dpsi)
        v = -_as_complex(self.v) * np.exp(1j * self.dpsi)
        return Loop(self.surface, self.base, self.psi_ref, seg, _as_vector(v), -self.dpsi)

    def power(self, n: int) -> "Loop":
        """This loop repeated ``n`` times (``n < 0``: the inverse repeated; 0: the identity).

        ``Ξ(lⁿ) = (v Σ_{k<n} e^{−ikΔψ}, nΔψ)``.
        """
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
            raise InvalidInputError("n", n, "expected an integer")
        if n < 0:
            return self.inverse().power(-n)
        if n == 0:
            return Loop.identity(self.surface, self.base, self.psi_ref)
        starts = self.psi_ref + self.dpsi * np.arange(n)
        seg = np.concatenate([self.segments_at(p) for p in starts])  # the same width throughout
        v = _as_complex(self.v) * np.sum(np.exp(-1j * self.dpsi * np.arange(n)))
        return Loop(self.surface, self.base, self.psi_ref, seg, _as_vector(v), n * self.dpsi)

    def __matmul__(self, first: "Loop") -> "Loop":
        """``l2 @ l1`` is ``l2 ∘ l1``: ``l1`` first (:func:`compose`)."""
        if not isinstance(first, Loop):
            return NotImplemented
        return compose(self, first)


def compose(*loops: Loop) -> Loop:
    """The concatenation ``loops[0] ∘ loops[1] ∘ … ∘ loops[-1]``: the LAST one is rolled first.

    Returned at the ``psi_ref`` of the first loop rolled (``loops[-1]``). Each later loop
    starts at that ψ plus the Δψ gained so far, so its trace is rotated accordingly:
    ``Ξ(l2 ∘ l1) = (v1 + v2 e^{−iΔψ1}, Δψ1 + Δψ2)``.

    Raises
    ------
    InvalidInputError : no loops, loops of different surfaces, or at different base points.
    """
    if not loops:
        raise InvalidInputError("loops", loops, "expected at least one loop")
    order = loops[::-1]  # rolling order
    first = order[0]
    for k, loop in enumerate(order):
        if not isinstance(loop, Loop):
            raise InvalidInputError("loops", type(loop).__name__, "expected Loop objects")
        if loop.surface is not first.surface:
            raise InvalidInputError("loops", loop.surface, f"loops of different surfaces ({first.surface})")
        gap = first.surface.domain.difference(loop.base, first.base)
        if np.max(np.abs(gap)) > _BASE_TOLERANCE:
            raise InvalidInputError("loops", loop.base.tolist(),
                                    f"based at a different point than {first.base.tolist()}")
    psi = first.psi_ref
    v = 0j
    pieces = []
    arcs = any(loop.segments.shape[1] == 3 for loop in order)
    for loop in order:
        v += _as_complex(loop.xi_at(psi)[0])
        pieces.append(plane_pieces(loop.segments_at(psi)) if arcs else loop.segments_at(psi))
        psi += loop.dpsi
    # fsum: Δψ of a commutator is exactly 0, not a round-off residue.
    dpsi = math.fsum(loop.dpsi for loop in order)
    return Loop(first.surface, first.base, first.psi_ref, np.concatenate(pieces), _as_vector(v), dpsi)


def commutator(l1: Loop, l2: Loop) -> Loop:
    """``[l1, l2] = l1⁻¹ ∘ l2⁻¹ ∘ l1 ∘ l2`` (paper §3): ``l2`` first, then ``l1``, ``l2⁻¹``, ``l1⁻¹``.

    Its Δψ is exactly 0 and, for loops of size ρ translating ``O(ρ³)`` with
    ``Δψ = O(ρ²)``, its translation ``(v2 − v1)(1 − e^{−iΔψ})`` (equal Δψ) is ``O(ρ⁵)``.
    """
    return compose(l1.inverse(), l2.inverse(), l1, l2)


def _as_complex(v: np.ndarray) -> complex:
    return complex(v[0], v[1])


def _as_vector(z: complex) -> np.ndarray:
    return np.array([z.real, z.imag])


def _wrap(angles: np.ndarray) -> np.ndarray:
    """Angles in (−π, π]."""
    a = np.remainder(np.asarray(angles, dtype=float) + math.pi, 2 * math.pi) - math.pi
    return np.where(a <= -math.pi, a + 2 * math.pi, a)
