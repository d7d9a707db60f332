"""Families of loops for Steps 2 and 3: closed rolling paths based at one point, by size.

A family builds the loop ``family.loop(surface, base, psi, theta, rho)``: based at the chart
point ``base``, rolled from state angle ψ, its first plane heading θ, its size ρ (metres).
Both families here enclose a region that grows like ρ², so their holonomy Δψ grows like ρ²
and the translation of a rotation-free pair like ρ³ (what the planner's root finds assume);
the larger the loop, the more it buys per metre rolled.

- :class:`QuadrilateralLoops`: the paper's geodesic quadrilateral R(θ, ρ) (§4), with its
  closed-form action (eq. 11, 12).
- :class:`LobeLoops`: a loop that encloses a sector of the geodesic disc of radius ρ: out
  along a geodesic, along the geodesic circle (a plane arc), back along a geodesic. An arc
  encloses more curvature per metre than corners do. Its action is measured by rolling it
  (no closed form).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import NumericalFailure
from ..geometry.development import develop, plane_heading
from ..geometry.geodesics import log_map
from ..geometry.surface import Surface
from .loops import Loop
from .quadrilateral import QuadrilateralError, geodesic_quadrilateral

__all__ = ["FAMILIES", "LobeLoops", "LoopConstructionError", "QuadrilateralLoops", "loop_family"]


class LoopConstructionError(NumericalFailure):
    """The family has no loop of that size there (past its range, or out of the chart)."""


class QuadrilateralLoops:
    """The paper's geodesic quadrilaterals R(θ, ρ)."""

    name = "quadrilateral"

    def loop(self, surface: Surface, base, psi: float, theta: float, rho: float) -> Loop:
        try:
            return Loop.from_quadrilateral(surface, geodesic_quadrilateral(surface, base, psi, theta, rho))
        except QuadrilateralError as exc:
            raise LoopConstructionError(str(exc)) from exc

    def largest(self, surface: Surface, base) -> float:
        """A size (m) past which the family's loops do not exist at ``base`` (a bound for searches)."""
        return 0.5 * math.pi / math.sqrt(max(float(surface.gaussian_curvature(base)), 1e-12))


class LobeLoops:
    """Lobes: loops that enclose a sector of the geodesic disc of radius ρ around the base.

    The geodesic out along θ for ρ, a quarter turn, an arc along the geodesic circle of
    radius ρ for the angle ``sweep``, a quarter turn and the geodesic back (the logarithm
    map, so that the loop closes exactly on any surface). The arc's plane curvature and
    length are those of the geodesic circle where the first geodesic ends: with the Jacobi
    field ``J'' = −K J`` (J(0) = 0, J'(0) = 1) along that geodesic, curvature ``J'/J`` and
    length ``sweep × J`` (exact around the pole of a surface of revolution, where the arc is
    a parallel). Among sectors from the base, a sweep of about 2π/3 translates a
    rotation-free pair the most per metre rolled when the loops' size is bounded (by a
    ceiling's limit on the tilt, say): on the paper's spheroid at its pole, 9 % at a 42°
    tilt, against 5 % for the quadrilaterals reaching the same tilt.
    """

    name = "lobe"

    def __init__(self, sweep: float = 2.0 * math.pi / 3.0):
        self.sweep = float(sweep)

    def loop(self, surface: Surface, base, psi: float, theta: float, rho: float) -> Loop:
        base = np.asarray(base, dtype=float)

        def fail(reason):
            return LoopConstructionError(f"no lobe of size {rho:.4g} m at u = {np.round(base, 6).tolist()}: {reason}")
        try:
            # The geodesic out in equal parts (not the integrator's own steps): the lobe must
            # depend smoothly on ρ, to round-off, for the planner's root finds.
            parts = np.full(_JACOBI_PARTS, rho / _JACOBI_PARTS)
            out = develop(surface, base, 0.0, (0.0, 0.0), np.full(_JACOBI_PARTS, theta + psi), parts)
            j, dj = _jacobi_field(out.s, surface.gaussian_curvature(out.u))
            if not (j > 0.0 and dj > 0.0):
                raise fail("the geodesic circle of that radius no longer grows (past the disc's widest)")
            arc = [theta + 0.5 * math.pi, self.sweep * j, dj / j]
            pieces = np.array([[theta, rho, 0.0], arc])
            dev = develop(surface, base, psi, (0.0, 0.0), pieces[:, 0], pieces[:, 1], pieces[:, 2])
            back = log_map(surface, dev.final_u, base)
            segments = np.vstack([pieces, [plane_heading(back.direction, dev.final_psi), back.length, 0.0]])
            loop = develop(surface, base, psi, (0.0, 0.0), segments[:, 0], segments[:, 1], segments[:, 2])
        except NumericalFailure as exc:
            raise fail(str(exc)) from exc
        segments[:, 0] = np.remainder(segments[:, 0] + math.pi, 2 * math.pi) - math.pi
        return Loop(surface, base, psi, segments, loop.final_x.copy(), math.remainder(loop.final_psi - psi, 2 * math.pi))

    def largest(self, surface: Surface, base) -> float:
        return 0.5 * math.pi / math.sqrt(max(float(surface.gaussian_curvature(base)), 1e-12))


#: Equal parts of the lobe's first geodesic at whose ends the Jacobi field samples K.
_JACOBI_PARTS = 32


def _jacobi_field(s: np.ndarray, curvature: np.ndarray) -> tuple[float, float]:
    """(J, J') at the end of a geodesic sampled at arc lengths ``s`` with Gaussian curvature
    ``curvature`` there: ``J'' = −K J``, J(0) = 0, J'(0) = 1, by RK4 with K linear in between."""
    j, dj = 0.0, 1.0
    for k in range(len(s) - 1):
        h = float(s[k + 1] - s[k])
        k0, k1 = float(curvature[k]), float(curvature[k + 1])
        km = 0.5 * (k0 + k1)
        a1, b1 = dj, -k0 * j
        a2, b2 = dj + 0.5 * h * b1, -km * (j + 0.5 * h * a1)
        a3, b3 = dj + 0.5 * h * b2, -km * (j + 0.5 * h * a2)
        a4, b4 = dj + h * b3, -k1 * (j + h * a3)
        j += h * (a1 + 2 * a2 + 2 * a3 + a4) / 6
        dj += h * (b1 + 2 * b2 + 2 * b3 + b4) / 6
    return j, dj


FAMILIES = {"quadrilateral": QuadrilateralLoops, "lobe": LobeLoops}


def loop_family(name: str):
    """The loop family of that name (see :data:`FAMILIES`)."""
    return FAMILIES[name]()
