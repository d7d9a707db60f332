"""The local-local planner: random local problems, independent re-rolling, scaling, tolerances."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from ompl_rolling.errors import InvalidInputError
from ompl_rolling.geometry.geodesics import exp_map
from ompl_rolling.kinematics.pose import contact_state, rotation_angle, state_to_pose
from ompl_rolling.kinematics.rolling import RollingState
from ompl_rolling.local.planner import LocalLocalPlanner, LocalPlanningFailed, LocalTolerance
from ompl_rolling.verification import body_of, roll_rigid_body, verify_trajectory

from conftest import bottom_of


def local_problem(surface, rng, scale=1.0):
    """A tilted resting start and a goal nearby: contact moved ≤ 2 cm on the body,
    ≤ 1 cm on the plane, ψ by ≤ 0.1 rad (times ``scale``)."""
    tilt = Rotation.from_rotvec(rng.normal(size=3) * 0.3).as_matrix()
    u0, x0, psi0 = contact_state(surface, tilt, rng.uniform(-0.5, 0.5, 2))
    start = RollingState.of(u0, x0, psi0)
    ug = exp_map(surface, u0, rng.uniform(-math.pi, math.pi), scale * rng.uniform(0.002, 0.02)).end
    xg = x0 + scale * rng.uniform(-0.01, 0.01, 2)
    goal = RollingState.of(ug, xg, psi0 + scale * rng.uniform(-0.1, 0.1))
    return start, goal


def check_plan_independently(surface, plan, tolerance):
    """Re-roll the plan's segments with the rigid-body reference and run the verifier."""
    body = body_of(surface)
    R0, t0 = state_to_pose(surface, plan.start.u, plan.start.x, plan.start.psi)
    # rtol 1e-10 keeps the reference's own error (~1e-10 m) far below the tolerances checked.
    reference = roll_rigid_body(body, R0, t0, plan.segments, rtol=1e-10, atol=1e-12)
    R_goal, t_goal = state_to_pose(surface, plan.goal.u, plan.goal.x, plan.goal.psi)
    # Physical errors of the independently rolled end pose: orientation and contact point.
    assert rotation_angle(reference.final_R, R_goal) <= tolerance.psi + tolerance.u / surface.size
    assert np.linalg.norm(reference.contact[-1] - plan.goal.x) <= tolerance.x + 1e-9
    R, t = plan.path.poses()
    report = verify_trajectory(body, R, t, plan.path.x, goal=(R_goal, plan.goal.x),
                               position_tolerance=tolerance.x, orientation_tolerance=tolerance.psi + 1e-9)
    assert report.ok, report.summary()


@pytest.mark.parametrize("quanta", ["pair", "commutator"])
def test_random_local_problems_tuned(surface, quanta):
    rng = np.random.default_rng(40)
    tolerance = LocalTolerance(u=1e-6, x=1e-4, psi=1e-4)
    planner = LocalLocalPlanner(surface, neighbourhood=0.1, quanta=quanta)
    for _ in range(3 if quanta == "pair" else 2):  # commutator plans are long to re-roll
        start, goal = local_problem(surface, rng)
        plan = planner.plan(start, goal, tolerance)
        assert plan.within_tolerance, plan.errors
        # Tuned mode lands (nearly) exactly, not just within tolerance.
        assert plan.errors["x"] < 1e-9 and plan.errors["psi"] < 1e-10, plan.errors
        assert plan.maneuvers <= plan.predicted_maneuvers
        check_plan_independently(surface, plan, tolerance)


@pytest.mark.parametrize("quanta", ["pair", "commutator"])
def test_local_plans_near_a_pole_of_the_states_chart(triaxial, quanta):
    """Start and goal 0.12 and 0.15 rad from the first chart's pole (inside the band where the
    development goes over to the other charts), on opposite sides of it: the geodesic, the loops
    and the lattice run through the atlas; the plan lands exactly and its segments, re-rolled by
    the rigid-body reference, end at the goal."""
    start = RollingState.of([0.12, 0.3], [0.0, 0.0], 0.2)
    goal = RollingState.of([0.15, 2.5], [0.02, 0.01], 0.5)
    tolerance = LocalTolerance(u=1e-6, x=1e-6, psi=1e-6)
    plan = LocalLocalPlanner(triaxial, neighbourhood=0.1, quanta=quanta).plan(start, goal, tolerance)
    assert plan.within_tolerance, plan.errors
    assert len(np.unique(plan.path.charts)) > 1
    check_plan_independently(triaxial, plan, tolerance)


@pytest.mark.parametrize("quanta", ["pair", "commutator"])
def test_paper_mode_reaches_its_tolerance(spheroid, quanta):
    rng = np.random.default_rng(41)
    tolerance = LocalTolerance(u=1e-6, x=2e-3, psi=2e-3)
    planner = LocalLocalPlanner(spheroid, neighbourhood=0.1, mode="paper", quanta=quanta)
    for _ in range(2):
        start, goal = local_problem(spheroid, rng)
        plan = planner.plan(start, goal, tolerance)
        assert plan.within_tolerance, plan.errors
        assert plan.maneuvers <= plan.predicted_maneuvers
        check_plan_independently(spheroid, plan, tolerance)


def test_local_local_property_excursion_shrinks_with_the_problem(spheroid):
    """As |p_goal − p0| → 0 the trajectory stays in ever smaller neighbourhoods of p0."""
    planner = LocalLocalPlanner(spheroid, neighbourhood=0.1)
    excursions = []
    for scale in (1.0, 0.1, 0.01, 0.001):
        start, goal = local_problem(spheroid, np.random.default_rng(42), scale)
        plan = planner.plan(start, goal, LocalTolerance(u=1e-7, x=1e-7, psi=1e-7))
        assert plan.within_tolerance, (scale, plan.errors)
        excursions.append(max(plan.excursion["u"], plan.excursion["x"]))
    print("excursions", excursions)
    assert all(b < 0.7 * a for a, b in zip(excursions, excursions[1:])), excursions
    # Translation quanta scale as ρ³, so the excursion shrinks like the cube root of the
    # problem size: about 10^(-1/3) ≈ 0.46 per decade.
    assert excursions[-1] < 0.2 * excursions[0]


def test_tuned_count_does_not_grow_as_tolerance_shrinks(spheroid):
    start, goal = local_problem(spheroid, np.random.default_rng(43))
    planner = LocalLocalPlanner(spheroid, neighbourhood=0.1)
    counts = set()
    for eps in (1e-2, 1e-3, 1e-4, 1e-5, 1e-6):
        plan = planner.plan(start, goal, LocalTolerance(u=eps, x=eps, psi=eps))
        assert plan.within_tolerance, (eps, plan.errors)
        counts.add(plan.predicted_maneuvers)
    assert len(counts) == 1, counts


def test_paper_mode_count_grows_and_is_bounded_in_advance(spheroid):
    start, goal = local_problem(spheroid, np.random.default_rng(44))
    planner = LocalLocalPlanner(spheroid, neighbourhood=0.1, mode="paper")
    counts = []
    for eps in (1e-2, 3e-3, 1e-3):
        plan = planner.plan(start, goal, LocalTolerance(u=eps, x=eps, psi=eps))
        assert plan.within_tolerance, (eps, plan.errors)
        assert plan.maneuvers <= plan.predicted_maneuvers
        counts.append(plan.predicted_maneuvers)
    assert counts[0] < counts[1] < counts[2], counts
    # Beyond what the bound allows, planning stops before rolling, with the count it would need.
    with pytest.raises(LocalPlanningFailed, match=r"step 2 needs \d+ maneuvers, more than max_maneuvers = 20000"):
        planner.plan(start, goal, LocalTolerance(u=1e-6, x=1e-6, psi=1e-6))


def test_start_equals_goal(spheroid):
    state = RollingState.of(bottom_of(spheroid), [0.2, 0.1], 0.3)
    plan = LocalLocalPlanner(spheroid).plan(state, state)
    assert plan.maneuvers == 0 and plan.rolled_length == 0 and plan.within_tolerance


def test_bad_parameters():
    from ompl_rolling.geometry.surface import Sphere
    with pytest.raises(InvalidInputError, match=r"tolerance.psi: expected a positive number \(got 0\)"):
        LocalTolerance(psi=0)
    with pytest.raises(InvalidInputError, match="mode"):
        LocalLocalPlanner(Sphere(0.1), mode="fast")
    with pytest.raises(InvalidInputError, match="neighbourhood"):
        LocalLocalPlanner(Sphere(0.1), neighbourhood=-1.0)
