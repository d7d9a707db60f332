"""Anytime shortening of an exact plan by shorter exact connections (shortcuts).

A plan is a plane path of pieces rolled from the start. A *shortcut* replaces the pieces
between two of its piece ends ``i < j`` by the shortest connection found
(:func:`~.connection.shortest_connection`) from the state at end ``i`` to the state at
end ``j``, when that connection is at least ``min_gain`` shorter than what it replaces.
Windows are tried from the whole plan down to ``min_window`` long, halving, each level
sliding by half a window. A replacement is kept only if the whole new plan, rolled densely
from the start, is certified collision-free (with the clearance asked for), stays in the
bounds and still reaches the goal: so the plan never gets longer, never leaves its
tolerance and is never uncertified, whatever happens.

The work is counted in rolls (see :mod:`.connection`), so the same plan and options always
give the same result; ``should_stop`` (a time limit) and ``satisfied`` (a cost threshold)
end it earlier, and it says which of the three did.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np

from ..errors import InvalidInputError, NumericalFailure
from ..geometry.development import develop
from ..geometry.surface import Surface
from ..kinematics.rolling import RolledPath, RollingState
from .connection import ConnectionOptions, certified_roll, shortest_connection
from ..kinematics.plane_paths import path_length, plane_pieces


@dataclass(frozen=True)
class ShortcutOptions:
    """How a plan is shortened.

    Attributes
    ----------
    connection : options of each connection (its ``max_rolls`` caps one attempt).
    max_rolls : work budget of the whole shortening, in rolls.
    min_gain : a replacement must be at least this fraction shorter than what it replaces.
    min_window : shortest window tried (m); default twice the object's size.
    patience : the shortening ends after this many shortcuts in a row were not found.
    keep_clear : clearance (m) every motion must keep from the obstacles.
    """

    connection: ConnectionOptions = ConnectionOptions(candidates=6, starts=2, max_rolls=2500)
    max_rolls: int = 25_000
    min_gain: float = 0.05
    min_window: float | None = None
    patience: int = 4
    keep_clear: float = 0.0

    def __post_init__(self):
        if isinstance(self.max_rolls, bool) or not isinstance(self.max_rolls, int) or self.max_rolls < 0:
            raise InvalidInputError("max_rolls", self.max_rolls, "expected a non-negative integer")
        if not 0 < self.min_gain < 1:
            raise InvalidInputError("min_gain", self.min_gain, "expected a fraction in (0, 1)")


@dataclass
class ShortcutResult:
    """What the shortening gave.

    Attributes
    ----------
    segments : (n, 3) the plan's plane pieces.
    path : the plan rolled densely from the start.
    history : ``(seconds since the start, rolled length m)`` after each improvement, the
        first entry being the plan handed in.
    attempts, accepted : shortcuts tried and kept.
    rolls : work done.
    stopped_by : ``"converged"`` (no window gave a shortcut), ``"patience"`` (``patience``
        windows in a row gave none), ``"work budget"``, ``"time limit"`` or ``"cost threshold"``.
    """

    segments: np.ndarray
    path: RolledPath
    history: list = field(default_factory=list)
    attempts: int = 0
    accepted: int = 0
    rolls: int = 0
    stopped_by: str = "converged"


class _Out(Exception):
    """The budget, the time or the threshold ended the shortening."""


class PlanShortener:
    """Shortens exact plans of one problem (see the module docstring).

    Parameters
    ----------
    surface, world : the object and its surroundings (a :class:`~ompl_rolling.world.World`).
    start : the plan's start state.
    goal : the state the plan must reach; ``reached(state)`` says whether a final state is
        within the problem's tolerance of it.
    options : :class:`ShortcutOptions`.
    max_step : sample spacing (m) of the dense plan.
    """

    def __init__(self, surface: Surface, world, start: RollingState, goal: RollingState,
                 reached: Callable[[RollingState], bool], options: ShortcutOptions = ShortcutOptions(), *,
                 max_step: float):
        self.surface, self.world, self.start, self.goal = surface, world, start, goal
        self.reached, self.options, self.max_step = reached, options, max_step

    def shorten(self, segments, path: RolledPath, *, should_stop: Callable[[], bool] = lambda: False,
                satisfied: Callable[[float], bool] = lambda _length: False,
                on_improvement: Callable[[ShortcutResult], None] | None = None,
                skip_whole: bool = False) -> ShortcutResult:
        """Shorten the plan ``segments`` (its dense roll ``path``, which must be certified and
        reach the goal). ``skip_whole``: do not try to replace the whole plan (it is known
        that no direct connection was found)."""
        started = time.perf_counter()
        options = self.options
        result = ShortcutResult(plane_pieces(segments), path, [(0.0, float(path.s[-1]))])
        min_window = options.min_window if options.min_window is not None else 2.0 * self.surface.size

        failures = 0  # shortcuts not found in a row

        def check():
            if satisfied(path_length(result.segments)):
                result.stopped_by = "cost threshold"
            elif should_stop():
                result.stopped_by = "time limit"
            elif result.rolls >= options.max_rolls:
                result.stopped_by = "work budget"
            elif failures >= options.patience:
                result.stopped_by = "patience"
            else:
                return
            raise _Out

        try:
            improved = True
            while improved:
                improved = False
                for i, j in self._windows(result.segments, min_window, skip_whole):
                    check()
                    if self._try(result, i, j, should_stop):
                        result.history.append((time.perf_counter() - started, float(result.path.s[-1])))
                        if on_improvement is not None:
                            on_improvement(result)
                        failures = 0
                        improved = skip_whole = True  # the plan changed: its windows are new
                        break
                    failures += 1
        except _Out:
            pass
        return result

    # -- windows ---------------------------------------------------------------------
    @staticmethod
    def _windows(pieces: np.ndarray, min_window: float, skip_whole: bool):
        """Piece-end index pairs (i, j), i < j: the whole plan, then windows of half its length,
        a quarter, ... down to ``min_window``, each level sliding by half a window."""
        ends = np.concatenate([[0.0], np.cumsum(pieces[:, 1])])
        total = ends[-1]
        seen = set()
        width = total
        while width >= min_window and width > 0:
            stride = 0.5 * width
            for a in np.arange(0.0, max(total - width, 0.0) + 0.5 * stride, stride):
                i = int(np.searchsorted(ends, a, side="left"))
                j = int(np.searchsorted(ends, min(a + width, total), side="left"))
                i, j = min(i, len(ends) - 1), min(j, len(ends) - 1)
                if j - i >= 2 and (i, j) not in seen and not (skip_whole and (i, j) == (0, len(ends) - 1)):
                    seen.add((i, j))
                    yield i, j
            width *= 0.5

    # -- one shortcut ------------------------------------------------------------------
    def _try(self, result: ShortcutResult, i: int, j: int, should_stop) -> bool:
        """Replace pieces [i, j) by a shorter certified connection if one is found; True if so."""
        pieces = result.segments
        old = float(np.sum(pieces[i:j, 1]))
        states = self._piece_end_states(pieces, (i, j))
        if states is None:
            return False
        a, b = states
        remaining = self.options.max_rolls - result.rolls
        connection_options = replace(self.options.connection, keep_clear=self.options.keep_clear,
                                     max_step=self.max_step, max_length=(1.0 - self.options.min_gain) * old,
                                     max_rolls=max(1, min(self.options.connection.max_rolls, remaining)))
        result.attempts += 1
        found, rolls = shortest_connection(self.surface, self.world, a, b, connection_options,
                                           should_stop=should_stop)
        result.rolls += rolls
        if found is None or found.length > (1.0 - self.options.min_gain) * old:
            return False
        candidate = np.concatenate([pieces[:i], found.segments, pieces[j:]])
        path = self._verified(candidate)
        if path is None:
            return False
        result.segments, result.path = candidate, path
        result.accepted += 1
        return True

    def _piece_end_states(self, pieces: np.ndarray, indices) -> tuple[RollingState, ...] | None:
        """The states at the given piece ends (0: the start), rolled from the start."""
        try:
            dev = develop(self.surface, self.start.u, self.start.psi, self.start.x, pieces[:, 0], pieces[:, 1],
                          pieces[:, 2])
        except NumericalFailure:
            return None
        rows = np.concatenate([[0], dev.segment_ends])
        return tuple(RollingState(dev.u[rows[k]].copy(), dev.x[rows[k]].copy(), float(dev.psi[rows[k]]))
                     for k in indices)

    def _verified(self, pieces: np.ndarray) -> RolledPath | None:
        """The plan rolled densely if it is certified, inside the bounds and reaches the goal."""
        return certified_roll(self.surface, self.world, self.start, pieces, clearance=self.options.keep_clear,
                              max_step=self.max_step, reached=self.reached)
