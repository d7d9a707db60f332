"""The cost of a rolling plan for OMPL: the length rolled on the plane.

:class:`RolledLengthObjective` is an ``ob.OptimizationObjective``: the cost of a motion
between two states is the distance of their plane contacts, so the cost of a plan's
(dense) OMPL solution path is its rolled length. Set it on the problem definition
(``RollingSetup`` does so by default) with a cost threshold, and the rolling planner stops
shortening its plan as soon as the plan is that short::

    objective = RolledLengthObjective(setup.si, setup.rolling_space, threshold=2.0)  # metres
    setup.simple_setup.setOptimizationObjective(objective)
"""

from __future__ import annotations

import math
from typing import Callable

from ompl import base as ob


class RolledLengthObjective(ob.OptimizationObjective):
    """Rolled length (m): motion cost = plane distance of the two states' contacts.

    ``threshold`` (m): the cost below which a plan satisfies the objective (default: none
    does, so the planner optimizes while its work budget and time last).
    """

    def __init__(self, si, rolling_space, threshold: float | None = None):
        super().__init__(si)
        self.si = si  # stored, not captured in a closure: avoids a reference cycle in nanobind
        self.rolling_space = rolling_space
        self.setCostThreshold(ob.Cost(-math.inf if threshold is None else float(threshold)))

    def stateCost(self, state):
        return ob.Cost(0.0)

    def motionCost(self, a, b):
        _, _, ax, ay, _ = self.rolling_space.values(a)
        _, _, bx, by, _ = self.rolling_space.values(b)
        return ob.Cost(math.hypot(bx - ax, by - ay))


def cost_threshold(pdef) -> Callable[[float], bool]:
    """Whether a rolled length (m) satisfies the problem definition's
    :class:`RolledLengthObjective` (always False without one)."""
    if not pdef.hasOptimizationObjective():
        return lambda _length: False
    objective = pdef.getOptimizationObjective()
    if not isinstance(objective, RolledLengthObjective):
        return lambda _length: False
    return lambda length: bool(objective.isSatisfied(ob.Cost(float(length))))
