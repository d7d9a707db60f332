"""The planners compared by ``ompl-rolling bench``, by name.

Every one is an ``ob.Planner`` on the same ``og.SimpleSetup`` (the task's
:class:`~ompl_rolling.planning.RollingSetup`), so ``ompl.tools.Benchmark`` runs them
alike, and every one leaves its :class:`~ompl_rolling.planning.result.RollingPlan`
in ``planner.result``:

- ``LocalLocal-pair``: this package's planner as it comes (direct connection, route,
  loops sized by the free space, pair quanta, anytime shortening);
- ``LocalLocal-quadrilateral``: the first release's planner: the local-local steering alone
  along the global planner's γ (geodesic quadrilaterals of a fixed size, pair quanta; no direct
  connection, route, roomy γ or shortening);
- ``LocalLocal-commutator``: the same with the paper's commutator quanta;
- ``Continuation``: the same iterative scheme with a continuation (Newton) local step
  in place of Steps 1–3 (the baseline of the first release, also without the new stages);
- ``control-RRT``, ``control-KPIECE1``, ...: OMPL's control planners on the rolling
  kinematics (controls: the contact's plane velocity).

The local-local variants use the task's global planner (``planner.global``).
"""

from __future__ import annotations

import dataclasses

from ..errors import InvalidInputError


#: The first release's planner: the steering along the global planner's γ alone, and its loops
#: (``size_loops`` False also keeps its reach along γ: one neighbourhood).
_STEERING_ONLY = dict(direct=False, route=False, roomy_gamma=False, optimize=False)
_FIXED_QUADRILATERALS = dict(loops="quadrilateral", size_loops=False)


def _rolling_planner(name: str, planner: dict | None = None, **steering):
    def make(setup, time: float):
        from ..planning.planner import RollingPlanner, default_global_time
        options = setup.options
        options = dataclasses.replace(options, steering=dataclasses.replace(options.steering, **steering),
                                      global_time_limit=default_global_time(time),
                                      sparse_solution_path=True, **(planner or {}))
        return RollingPlanner(setup.si, setup.rolling_space, setup.problem, options, name=name)
    return make


def _control_planner(kind: str):
    def make(setup, time: float):
        from ..baselines.control import ControlBaselinePlanner, ControlPlannerOptions
        return ControlBaselinePlanner(setup.si, setup.rolling_space, setup.problem,
                                      ControlPlannerOptions(planner=kind, sparse_solution_path=True),
                                      name=f"control-{kind}")
    return make


def _control_planner_names() -> list[str]:
    from ..baselines.control import CONTROL_PLANNERS
    return list(CONTROL_PLANNERS)


def compared_planners() -> dict:
    """Name → factory ``make(setup, time) -> ob.Planner``, in report order."""
    planners = {
        "LocalLocal-pair": _rolling_planner("LocalLocal-pair", quanta="pair"),
        "LocalLocal-quadrilateral": _rolling_planner("LocalLocal-quadrilateral", _STEERING_ONLY, quanta="pair",
                                                     **_FIXED_QUADRILATERALS),
        "LocalLocal-commutator": _rolling_planner("LocalLocal-commutator", _STEERING_ONLY, quanta="commutator",
                                                  **_FIXED_QUADRILATERALS),
        "Continuation": _rolling_planner("Continuation", _STEERING_ONLY, local_method="continuation",
                                         size_loops=False),
    }
    for kind in _control_planner_names():
        planners[f"control-{kind}"] = _control_planner(kind)
    return planners


def check_planner_names(names) -> list[str]:
    """``names`` if every one is a compared planner (else an InvalidInputError naming it)."""
    known = compared_planners()
    for name in names:
        if name not in known:
            raise InvalidInputError("--planners", name, f"unknown planner; available: {', '.join(known)}")
    return list(names)
