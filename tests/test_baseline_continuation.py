"""The continuation (Newton) local steering baseline of issue #5: exact local plans checked
by the independent rigid-body roller and verifier, failures as LocalPlanningFailed, and the
baseline in place of Steps 1–3 inside steer_along and RollingSetup."""

import math

import numpy as np
import pytest

from ompl_rolling.baselines.continuation import ContinuationPlanner, LocalPlanningAborted, fourier_basis
from ompl_rolling.errors import InvalidInputError
from ompl_rolling.kinematics.pose import contact_state, quaternion_to_matrix
from ompl_rolling.kinematics.rolling import RollingState
from ompl_rolling.local.planner import LocalPlanningFailed, LocalTolerance
from ompl_rolling.planning import RollingSetup
from ompl_rolling.planning.steering import SteeringOptions, steer_along
from ompl_rolling.verification import body_of, verify_trajectory
from ompl_rolling.world import PlaneBounds, World

from conftest import bottom_of
from test_local_planner import check_plan_independently, local_problem

QUARTER_TURN = [0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4)]  # about z, (x, y, z, w)


def resting(surface, quaternion, contact):
    return RollingState.of(*contact_state(surface, quaternion_to_matrix(quaternion), contact))


def test_fourier_basis_displacement_is_the_constant_term():
    B = fourier_basis(16, 3)
    assert B.shape == (32, 14)
    D = B.reshape(16, 2, 14).sum(axis=0)  # total displacement per coefficient
    np.testing.assert_allclose(D[:, :2], np.eye(2), atol=1e-15)
    np.testing.assert_allclose(D[:, 2:], 0.0, atol=1e-15)  # Fourier terms close up


@pytest.mark.parametrize("name", ["sphere", "spheroid"])
def test_random_local_problems_are_exact_and_roll_without_slip_or_spin(name, request):
    surface = request.getfixturevalue(name)
    tolerance = LocalTolerance(u=1e-6, x=1e-4, psi=1e-4)
    planner = ContinuationPlanner(surface, neighbourhood=1.5 * min(surface.semi_axes))
    rng = np.random.default_rng(50)
    for _ in range(3):
        start, goal = local_problem(surface, rng)
        plan = planner.plan(start, goal, tolerance)
        assert plan.within_tolerance, plan.errors
        # Newton is polished far inside the tolerance (1e-9 × size).
        assert plan.errors["x"] < 1e-8 and plan.errors["psi"] < 1e-8 and plan.errors["u"] < 1e-8, plan.errors
        assert plan.maneuvers == plan.predicted_maneuvers == 1
        assert plan.rolled_length <= planner.length_bound
        plane, body = planner.excursion_bounds(start, goal)
        assert plan.excursion["x"] <= plane and plan.excursion["u"] <= body
        assert plan.steps["iterations"] >= 1 and plan.steps["tau"][-1] == 1.0
        # The model's final state is the rolled one (same polyline, same integrator).
        assert np.linalg.norm(plan.predicted.x - plan.final.x) < 1e-9
        check_plan_independently(surface, plan, tolerance)


def test_orientation_changes_the_initial_path(spheroid):
    start, goal = local_problem(spheroid, np.random.default_rng(51))
    plans = [ContinuationPlanner(spheroid, neighbourhood=0.15, orientation=turn).plan(start, goal)
             for turn in (0.0, math.pi / 2)]
    assert all(p.within_tolerance for p in plans)
    assert not np.allclose(plans[0].segments, plans[1].segments)


def test_start_equals_goal(spheroid):
    state = RollingState.of(bottom_of(spheroid), [0.2, 0.1], 0.3)
    plan = ContinuationPlanner(spheroid).plan(state, state)
    assert plan.maneuvers == 0 and plan.rolled_length == 0 and plan.within_tolerance


def test_far_or_unreachable_goals_raise_local_planning_failed(spheroid):
    start = RollingState.of(bottom_of(spheroid), [0.0, 0.0], 0.0)
    planner = ContinuationPlanner(spheroid, neighbourhood=0.15)
    # Far outside the neighbourhood on the plane: refused before any rolling.
    with pytest.raises(LocalPlanningFailed, match="beyond the length bound"):
        planner.plan(start, RollingState.of(start.u, [5.0, 0.0], 0.0))
    # A half turn of ψ on the spot with a 2 cm neighbourhood: the loop it needs encloses
    # about π/K ≈ 0.16 m² (Gauss–Bonnet); no such path stays within 2 cm.
    tight = ContinuationPlanner(spheroid, neighbourhood=0.02)
    with pytest.raises(LocalPlanningFailed, match="continuation"):
        tight.plan(start, RollingState.of(start.u, [0.0, 0.0], 3.0))
    # A translation far beyond what a path of at most 5 cm can produce.
    short = ContinuationPlanner(spheroid, neighbourhood=0.15, max_length=0.05)
    with pytest.raises(LocalPlanningFailed):
        short.plan(start, RollingState.of(start.u, [0.03, 0.0], 0.5))


def test_should_stop_aborts(sphere):
    start, goal = local_problem(sphere, np.random.default_rng(52))
    with pytest.raises(LocalPlanningAborted):
        ContinuationPlanner(sphere, neighbourhood=0.15).plan(start, goal, should_stop=lambda: True)


def test_bad_parameters(sphere):
    with pytest.raises(InvalidInputError, match="neighbourhood"):
        ContinuationPlanner(sphere, neighbourhood=-1.0)
    with pytest.raises(InvalidInputError, match="segments"):
        ContinuationPlanner(sphere, segments=6, modes=3)
    with pytest.raises(InvalidInputError, match="loop_mode"):
        ContinuationPlanner(sphere, modes=2, loop_mode=3)
    with pytest.raises(InvalidInputError, match=r"local_method: expected one of"):
        SteeringOptions(neighbourhood=0.1, local_method="newton")


def test_steer_along_a_straight_path_in_free_space(sphere):
    world = World(sphere, [], PlaneBounds((-1.0, 1.0), (-1.0, 1.0)))
    start = resting(sphere, [0, 0, 0, 1], [0.0, 0.0])
    goal = RollingState(start.u.copy(), np.array([0.1, 0.0]), start.psi)
    gamma = [RollingState(start.u.copy(), np.array([s, 0.0]), start.psi) for s in np.linspace(0.0, 0.1, 11)]
    tolerance = LocalTolerance(u=1e-4, x=5e-4, psi=5e-4)
    outcome = steer_along(sphere, world, gamma, start, goal, tolerance,
                          SteeringOptions(neighbourhood=0.15, local_method="continuation"))
    assert outcome.finished, outcome.reason
    assert outcome.plans and all(p.steps.get("modes") == 3 for p in outcome.plans)  # the baseline's plans
    final = outcome.reached
    assert np.linalg.norm(final.x - goal.x) <= tolerance.x
    assert abs(math.remainder(final.psi - goal.psi, 2 * math.pi)) <= tolerance.psi
    for plan in outcome.plans:
        R, t = plan.path.poses()
        report = verify_trajectory(body_of(sphere), R, t, plan.path.x, obstacles=world)
        assert report.ok, report.summary()


def test_rolling_setup_with_the_continuation_baseline(sphere):
    """The ball in free space, 0.3 m and a quarter turn: exact with the baseline as the local step."""
    world = World(sphere, [], PlaneBounds((-1.0, 1.0), (-1.0, 1.0)))
    setup = RollingSetup(sphere, world)
    setup.set_start_and_goal(resting(sphere, [0, 0, 0, 1], [0.0, 0.0]), resting(sphere, QUARTER_TURN, [0.3, 0.0]))
    setup.set_planner("RRTConnect", global_time=0.5, local_method="continuation")
    assert setup.options.steering.local_method == "continuation"
    plan = setup.solve(time=30.0, seed=1)
    assert plan.status == "exact", (plan.final_error, plan.reason)
    assert plan.final_error["position"] <= 1e-3 and plan.final_error["orientation"] <= 1e-3
    assert plan.stats["planning_time"] < 15.0
    R, t = plan.poses()
    report = verify_trajectory(body_of(sphere), R, t, plan.x, obstacles=world)
    assert report.ok, report.summary()


def test_the_continuation_steering_takes_rejected_plans_in_clutter():
    """Among boxes some continuation plans collide: they are rejected and retried (a crash
    once), and what is kept is real rolling, free of the boxes."""
    from pathlib import Path

    from ompl_rolling.task import load_task

    task = load_task(Path(__file__).resolve().parents[1] / "configs" / "bench" / "clutter" / "ball_boxes.yaml")
    setup = RollingSetup.from_task(task)
    setup.set_planner("RRTConnect", global_time=0.5, local_method="continuation", direct=False, route=False,
                      optimize=False, size_loops=False)
    plan = setup.solve(time=8.0, seed=1)
    assert plan.stats["rejected_local_plans"]["collision"] > 0, plan.stats["rejected_local_plans"]
    assert len(plan.s) > 1
    R, t = plan.poses()
    report = verify_trajectory(body_of(plan.surface), R, t, plan.x, obstacles=task.world)
    assert all(c.passed for c in report.checks if not c.name.startswith("goal")), report.summary()
