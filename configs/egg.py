"""A user's own object for task files: an egg, given by its chart (see configs/egg.yaml), or by
an atlas of three charts that leaves out no point of it (configs/egg_end_over_end.yaml).

A task names it as ``object: {shape: parametric, module: egg.py, function: egg, parameters:
{...}}``: the package imports this file (from the task's folder only) and calls ``egg(**parameters)``.
"""

import math

from ompl_rolling.geometry.atlas import join_charts
from ompl_rolling.geometry.surface import ChartDomain, ParametricSurface


def _checked(radius, half_length):
    for name, value in (("radius", radius), ("half_length", half_length)):
        if not (isinstance(value, (int, float)) and value > 0):
            raise ValueError(f"{name} must be a positive length in metres, not {value!r}")


def egg(radius: float = 0.09, half_length: float = 0.12, asymmetry: float = 0.2) -> ParametricSurface:
    """An egg about its body z axis: ``radius`` of its widest circle (m), ``half_length`` from the
    centre to either end (m), ``asymmetry`` fattening the top half (0: an ellipsoid of revolution;
    keep it below ~0.3 for a convex egg).

    The chart: u1 ∈ (0, π) from the top end to the bottom one, u2 round the axis; the ends, where
    it is singular, are left out of its domain (0.02 rad around each)."""
    _checked(radius, half_length)

    def chart(u1, u2):  # oriented so that d/du1 × d/du2 points outwards
        r = radius * math.sin(u1) * (1.0 + asymmetry * math.cos(u1))
        return (r * math.cos(u2), r * math.sin(u2), half_length * math.cos(u1))

    return ParametricSurface(chart, ChartDomain((0.02, -math.pi), (math.pi - 0.02, math.pi), (False, True)),
                             name="egg")


def egg_atlas(radius: float = 0.09, half_length: float = 0.12, asymmetry: float = 0.2):
    """The same egg as :func:`egg`, with a chart round each end besides: the contact may then
    go anywhere on it (over its ends too). Each end's chart is the main chart's u1 (the angle from
    that end) and u2 as polar coordinates of a plane point (p, q) = u1 (cos u2, sin u2), regular
    at the end itself: sin(u1) / u1 and cos(u1) are smooth in p² + q²."""
    _checked(radius, half_length)

    # (Each chart is compiled by numba on its own: it calls nothing but math.)
    def top(p, q):  # u1 = t from the top end (z > 0); outwards: d/dp × d/dq along +z there
        t = math.sqrt(p * p + q * q)
        sin_over_t = math.sin(t) / t if t > 1e-4 else 1.0 - t * t / 6.0
        scale = radius * sin_over_t * (1.0 + asymmetry * math.cos(t))
        return (scale * p, scale * q, half_length * math.cos(t))

    def bottom(p, q):  # u1 = π − t from the bottom end; p and q swapped: outwards is −z there
        t = math.sqrt(p * p + q * q)
        sin_over_t = math.sin(t) / t if t > 1e-4 else 1.0 - t * t / 6.0
        scale = radius * sin_over_t * (1.0 - asymmetry * math.cos(t))
        return (scale * q, scale * p, -half_length * math.cos(t))

    end = ChartDomain((-0.9, -0.9), (0.9, 0.9), (False, False))  # t ≤ 0.9 rad from the end, and more
    return join_charts([egg(radius, half_length, asymmetry), ParametricSurface(top, end, name="egg's top"),
                        ParametricSurface(bottom, end, name="egg's bottom")])
