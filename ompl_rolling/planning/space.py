"""The OMPL state space of rolling, ``M = R² × R² × SO(2)``, and its validity checker.

This module and :mod:`.planner` are the only places that touch OMPL. A state is
``(u, x, ψ)``: chart coordinates of the contact on the object, the contact point on
the plane and the angle between the Gauss frames.
"""

from __future__ import annotations

import math
import numpy as np
from ompl import base as ob
from ompl import util as ou

from ..geometry.surface import Surface
from ..kinematics.pose import state_to_pose
from ..kinematics.rolling import RollingState


def quiet_ompl(level: str = "LOG_WARN") -> None:
    """Set OMPL's console log level (``LOG_NONE``, ``LOG_ERROR``, ``LOG_WARN``, ``LOG_INFO``)."""
    ou.setLogLevel(getattr(ou.LogLevel, level))


def seed_ompl(seed: int) -> None:
    """Seed OMPL's random number generators for the planners created from now on.

    OMPL complains (but complies) when re-seeded after its first use in a process;
    planners and samplers are created anew for every solve, so the seed holds. OMPL
    takes no seed 0 (it turns the first into 1 and ignores later ones, so that the
    stream goes on unseeded): 0 is passed as 1.
    """
    previous = ou.getLogLevel()
    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    try:
        ou.RNG.setSeed(int(seed) or 1)
    finally:
        ou.setLogLevel(previous)


def wrap_angle(psi):
    """ψ (scalar or array) in [-π, π), OMPL's range for SO(2)."""
    if isinstance(psi, float):  # the propagator's case: per call, numpy's overhead would dominate
        psi = math.remainder(psi, 2 * math.pi)
        return psi - 2 * math.pi if psi >= math.pi else psi
    psi = np.asarray(psi, dtype=float)
    psi = psi - 2 * math.pi * np.round(psi / (2 * math.pi))  # math.remainder: exact inside the range
    return np.where(psi >= math.pi, psi - 2 * math.pi, psi)


class RollingSpace:
    """``R²(u) × R²(x) × SO(2)(ψ)`` with bounds and physical weights.

    Distances are in metres: chart coordinates and ψ are weighted by the object's
    size (a radian of either moves a body point by about that much), the plane
    contact by 1. The periodic chart coordinate is bounded to its period; the
    global planner's interpolation does not wrap it (the holonomic path only guides
    the exact local planner, which takes the shorter way round).
    """

    def __init__(self, surface: Surface, bounds):
        """``bounds``: the workspace's plane bounds, with ``x = (lo, hi)`` and ``y = (lo, hi)``."""
        self.surface = surface
        self.bounds = bounds
        dom = surface.domain
        chart = ob.RealVectorStateSpace(2)
        chart_bounds = ob.RealVectorBounds(2)
        for c in range(2):
            chart_bounds.setLow(c, float(dom.lower[c]))
            chart_bounds.setHigh(c, float(dom.upper[c]))
        chart.setBounds(chart_bounds)
        plane = ob.RealVectorStateSpace(2)
        plane_bounds = ob.RealVectorBounds(2)
        for c, (lo, hi) in enumerate((bounds.x, bounds.y)):
            plane_bounds.setLow(c, float(lo))
            plane_bounds.setHigh(c, float(hi))
        plane.setBounds(plane_bounds)
        self.space = ob.CompoundStateSpace()
        self.space.addSubspace(chart, surface.size)
        self.space.addSubspace(plane, 1.0)
        self.space.addSubspace(ob.SO2StateSpace(), surface.size)
        self.space.setup()  # copyFromReals needs the value locations that setup computes
        # Keep the subspaces and bounds alive as long as the compound space.
        self._parts = (chart, chart_bounds, plane, plane_bounds)
        self._value = self.space.getValueAddressAtIndex
        #: ``set_values(state, values)``: set an OMPL state from exactly five floats
        #: (u₁, u₂, x₁, x₂, ψ), u in the chart domain and ψ in [-π, π), unchecked (OMPL's
        #: own call, without a Python frame: it is called per sample).
        self.set_values = self.space.copyFromReals

    # States are read and written by value index (u₁, u₂, x₁, x₂, ψ), never through the
    # substate objects ``state[i]``: nanobind hands out the live Python object registered
    # at a C++ address, and a wrapper of a freed state that something still holds (a
    # profiler's frame, as Dask's worker profiler does) makes ``state[2]`` come back as a
    # CompoundState. The top-level state is only passed back to C++, whatever its type.
    # (``copyToReals`` would not do for reading: its binding fills a copy of the list.)
    def values(self, state) -> tuple[float, float, float, float, float]:
        """(u₁, u₂, x₁, x₂, ψ) of an OMPL state."""
        value = self._value
        return value(state, 0), value(state, 1), value(state, 2), value(state, 3), value(state, 4)

    def read(self, state) -> RollingState:
        """The (u, x, ψ) of an OMPL state, copied into numpy (OMPL states may dangle later)."""
        u1, u2, x1, x2, psi = self.values(state)
        return RollingState(np.array([u1, u2]), np.array([x1, x2]), psi)

    def write(self, state, p: RollingState) -> None:
        """Set an OMPL state from (u, x, ψ); u wrapped into the chart domain, ψ into [-π, π)."""
        u = self.surface.domain.wrap(p.u)
        self.set_values(state, [float(u[0]), float(u[1]), float(p.x[0]), float(p.x[1]), float(wrap_angle(p.psi))])


class RollingValidityChecker(ob.StateValidityChecker):
    """A state is valid when its contact is in the chart domain and the plane bounds and
    the body keeps at least ``clearance`` from every obstacle (metres).

    The clearance margin makes the holonomic path run inside a free tube, which the
    local-local steering needs (paper §2); each local motion is certified separately.
    """

    def __init__(self, si, rolling_space: RollingSpace, world, clearance: float = 0.0):
        super().__init__(si)
        self.si = si  # stored, not captured in a closure: avoids a reference cycle in nanobind
        self.rolling_space = rolling_space
        self.world = world
        self.clearance_margin = float(clearance)

    def isValid(self, state) -> bool:
        return self.distance_of(self.rolling_space.read(state)) > self.clearance_margin

    def clearance(self, state) -> float:
        return float(self.distance_of(self.rolling_space.read(state)))

    def distance_of(self, p: RollingState) -> float:
        """Clearance of the body at state p, or -inf if p is outside the domain or bounds."""
        surface = self.rolling_space.surface
        if not surface.domain.contains_point(p.u) or not self.world.contains_contact(p.x):
            return -math.inf
        R, t = state_to_pose(surface, p.u, p.x, p.psi)
        return float(self.world.distance(R, t))
