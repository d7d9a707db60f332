"""A user's own object for task files: an egg, given by its chart (see configs/egg.yaml).

A task names it as ``object: {shape: parametric, module: egg.py, function: egg, parameters:
{...}}``: the package imports this file (from the task's folder only) and calls ``egg(**parameters)``.
"""

import math

from ompl_rolling.geometry.surface import ChartDomain, ParametricSurface


def egg(radius: float = 0.09, half_length: float = 0.12, asymmetry: float = 0.2) -> ParametricSurface:
    """An egg about its body z axis: ``radius`` of its widest circle (m), ``half_length`` from the
    centre to either end (m), ``asymmetry`` fattening the top half (0: an ellipsoid of revolution;
    keep it below ~0.3 for a convex egg).

    The chart: u1 ∈ (0, π) from the top end to the bottom one, u2 round the axis; the ends, where
    it is singular, are left out of its domain (0.02 rad around each)."""
    for name, value in (("radius", radius), ("half_length", half_length)):
        if not (isinstance(value, (int, float)) and value > 0):
            raise ValueError(f"{name} must be a positive length in metres, not {value!r}")

    def chart(u1, u2):  # oriented so that d/du1 × d/du2 points outwards
        r = radius * math.sin(u1) * (1.0 + asymmetry * math.cos(u1))
        return (r * math.cos(u2), r * math.sin(u2), half_length * math.cos(u1))

    return ParametricSurface(chart, ChartDomain((0.02, -math.pi), (math.pi - 0.02, math.pi), (False, True)),
                             name="egg")
