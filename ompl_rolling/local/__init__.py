"""The local planner's building blocks: geodesic quadrilaterals and the loop group (paper §3–§4)."""

from .loops import Loop, commutator, compose
from .quadrilateral import Quadrilateral, QuadrilateralError, geodesic_quadrilateral

__all__ = ["Loop", "Quadrilateral", "QuadrilateralError", "commutator", "compose", "geodesic_quadrilateral"]
