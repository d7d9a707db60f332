"""Short plans: the lobe loops, the direct connection and the anytime shortening, each
checked against the rigid-body roller or the independent verifier, never against the
contact equations that made them."""

import dataclasses
import math

import numpy as np
import pytest
from ompl import base as ob

from ompl_rolling.geometry.surface import Sphere
from ompl_rolling.kinematics.pose import contact_state, quaternion_to_matrix, rotation_angle
from ompl_rolling.kinematics.rolling import RollingState, roll_path
from ompl_rolling.local.families import LobeLoops
from ompl_rolling.optimize import ConnectionOptions, ShortcutOptions, shortest_connection
from ompl_rolling.planning import RollingSetup
from ompl_rolling.verification import body_of, roll_rigid_body, verify_trajectory
from ompl_rolling.world import Box, PlaneBounds, World

from conftest import bottom_of


def resting(surface, quaternion, contact):
    return RollingState.of(*contact_state(surface, quaternion_to_matrix(quaternion), contact))


def axis_angle(axis, angle):
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    return [*(axis * math.sin(angle / 2)), math.cos(angle / 2)]


# -- lobes ----------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["spheroid", "triaxial"])
@pytest.mark.parametrize("tilted", [False, True])
def test_a_lobe_closes_and_acts_as_the_rigid_body_rolls_it(name, tilted, request):
    """Rolled by the rigid-body roller (poses and the support function, arcs included), a
    lobe brings the contact back to its base point and moves and turns the body by the
    loop's Ξ = (v, Δψ)."""
    surface = request.getfixturevalue(name)
    base = surface.support_chart([0.3, -0.2, -1.0]) if tilted else bottom_of(surface)
    psi = 0.4
    loop = LobeLoops().loop(surface, base, psi, 0.7, 0.3 * min(getattr(surface, "semi_axes", (surface.size,))))
    assert np.any(loop.segments[:, 2] != 0)  # it has an arc
    start = RollingState.of(base, [0.2, -0.1], psi)
    ours = roll_path(surface, start, loop.segments_at(psi))
    R, t = ours.poses()
    assert verify_trajectory(body_of(surface), R, t, ours.x).ok
    reference = roll_rigid_body(body_of(surface), R[0], t[0], loop.segments_at(psi))
    v, dpsi = loop.xi_at(psi)
    # Closed: the body's contact point is the base again, so the pose differs from the
    # start's by a yaw Δψ and a plane translation v alone.
    yaw = reference.final_R @ R[0].T
    assert abs(yaw[2, 2] - 1) < 1e-10 and rotation_angle(reference.final_R, R[0]) == pytest.approx(abs(math.remainder(dpsi, 2 * math.pi)), abs=1e-9)
    assert math.atan2(yaw[1, 0], yaw[0, 0]) == pytest.approx(-dpsi, abs=1e-9) or \
        math.atan2(yaw[1, 0], yaw[0, 0]) == pytest.approx(dpsi, abs=1e-9)
    np.testing.assert_allclose(reference.contact[-1] - reference.contact[0], v, atol=1e-9 * surface.size)
    np.testing.assert_allclose(reference.final_R, R[-1], atol=1e-9)


def test_a_lobe_on_the_ball_turns_it_by_the_area_it_encloses():
    """Gauss–Bonnet on the sphere: a lobe of radius ρ and sweep σ encloses the sector
    σ r² (1 − cos ρ/r) of a geodesic disc, so it turns the ball by σ (1 − cos ρ/r).

    The arc follows the geodesic circle as the lobe's Jacobi field gives it (RK4 on 32
    parts of the radius): the region it encloses is the sector to O((ρ/32)⁴ K²), about
    7e-9 relative at ρ = 0.9 r, 6e-11 at 0.2 r; the loop closes exactly whatever that is."""
    r = 0.1
    ball = Sphere(r)
    family = LobeLoops()
    base = ball.support_chart([0.2, 0.1, -1.0])
    for rho in (0.02, 0.05, 0.09):
        loop = family.loop(ball, base, 0.0, 0.3, rho)
        _, dpsi = loop.xi_at(0.0)
        assert abs(dpsi) == pytest.approx(family.sweep * (1 - math.cos(rho / r)), rel=2e-6 * (rho / r) ** 4)


def test_lobes_turn_more_per_metre_than_quadrilaterals_of_the_same_reach(spheroid):
    """Δψ per metre rolled at the spheroid's resting pole: a lobe of radius ρ against the
    quadrilateral whose far corner is as far from the base (sides ρ/√2), so both tilt the
    normal as much (the limit a ceiling sets). About 1.45× for a disc: area per perimeter."""
    from ompl_rolling.local.families import QuadrilateralLoops
    pole = bottom_of(spheroid)
    for rho in (0.04, 0.08):
        lobe = LobeLoops().loop(spheroid, pole, 0.0, 0.0, rho)
        quad = QuadrilateralLoops().loop(spheroid, pole, 0.0, 0.0, rho / math.sqrt(2))
        per_metre = [abs(loop.xi_at(0.0)[1]) / loop.length for loop in (lobe, quad)]
        assert per_metre[0] > 1.3 * per_metre[1] > 0, per_metre


# -- the direct connection --------------------------------------------------------------

def test_the_direct_connection_is_exact_short_and_collision_free(spheroid):
    """From rest to 0.25 m away, turned 60° about the vertical, beside a box: the connection
    reaches the goal to 1e-9, passes the verifier and keeps out of the box."""
    world = World(spheroid, [Box((0.12, 0.3, 0.1), (0.2, 0.1, 0.2))], PlaneBounds((-0.6, 0.8), (-0.6, 0.6)))
    start = resting(spheroid, [0, 0, 0, 1], [0.0, 0.0])
    goal = resting(spheroid, axis_angle([0, 0, 1], math.pi / 3), [0.25, 0.0])
    found, rolls = shortest_connection(spheroid, world, start, goal, ConnectionOptions(seed=0))
    assert found is not None and 0 < rolls <= ConnectionOptions().max_rolls
    end = found.path.final_state
    assert np.linalg.norm(end.x - goal.x) < 1e-9 and abs(math.remainder(end.psi - goal.psi, 2 * math.pi)) < 1e-9
    R, t = found.path.poses()
    report = verify_trajectory(body_of(spheroid), R, t, found.path.x, obstacles=world)
    assert report.ok, report.summary()
    assert np.all(world.distances(R, t) > 0)
    assert found.length < 3.0  # the first release's local-local steering rolled about 10 m here


# -- the anytime shortening -------------------------------------------------------------

def _ball_setup(threshold=None):
    """A ball 0.32 m away, turned 2 rad about a tilted axis, beside a box; the first plan
    comes from the first release's steering (quadrilaterals, no direct connection) and is
    4.6 m long; the shortening has patience for every window of a half."""
    ball = Sphere(0.1)
    world = World(ball, [Box((0.15, -0.35, 0.1), (0.2, 0.2, 0.2))], PlaneBounds((-0.6, 0.9), (-0.6, 0.6)))
    setup = RollingSetup(ball, world)
    setup.set_start_and_goal(resting(ball, [0, 0, 0, 1], [0.0, 0.0]),
                             resting(ball, axis_angle([0.3, 0.5, 0.8], 2.0), [0.3, 0.1]))
    setup.set_planner("RRTConnect", direct=False, route=False, global_time=0.5, loops="quadrilateral",
                      size_loops=False)
    setup.options = dataclasses.replace(setup.options, shortcut=ShortcutOptions(patience=6))
    if threshold is not None:
        setup.objective.setCostThreshold(ob.Cost(threshold))
    return setup, world


def _first_plan_length(plan) -> float:
    return plan.stats["cost_history"][0]["rolled_length"]


def test_the_shortening_never_lengthens_and_keeps_the_plan_exact_and_certified():
    setup, world = _ball_setup()
    plan = setup.solve(time=60.0, seed=1)
    optimization = plan.stats["optimization"]
    assert optimization["accepted"] >= 1, optimization
    costs = [h["rolled_length"] for h in plan.stats["cost_history"]]
    assert all(b < a for a, b in zip(costs, costs[1:])), costs  # every accepted step shortens
    assert plan.stats["rolled_length"] == pytest.approx(costs[-1], rel=1e-12)
    assert costs[-1] < 0.5 * costs[0]
    assert plan.status == "exact" and plan.final_error["position"] <= 1e-3
    R, t = plan.poses()
    report = verify_trajectory(body_of(plan.surface), R, t, plan.x, obstacles=world)
    assert report.ok, report.summary()
    assert world.certify_motion(plan.x, R, t, clearance=0.0).ok


def test_a_cost_threshold_stops_the_solve():
    """The objective's threshold: met by the first plan, nothing is shortened; met after the
    first shortcut, the planner stops there."""
    setup, _ = _ball_setup(threshold=100.0)
    plan = setup.solve(time=60.0, seed=1)
    assert plan.stats["optimization"]["stopped_by"] == "cost threshold"
    assert plan.stats["optimization"]["attempts"] == 0 and len(plan.stats["cost_history"]) == 1
    first = _first_plan_length(plan)

    threshold = 0.8 * first  # the first shortcut gets far below this
    setup, _ = _ball_setup(threshold=threshold)
    plan = setup.solve(time=60.0, seed=1)
    assert _first_plan_length(plan) == first
    assert plan.stats["optimization"]["stopped_by"] == "cost threshold", plan.stats["optimization"]
    assert plan.stats["optimization"]["accepted"] == 1 and plan.stats["rolled_length"] <= threshold
    assert plan.status == "exact"


# -- the route ----------------------------------------------------------------------------

def test_a_ball_rolls_the_route_through_a_gap_and_turns_where_there_is_room():
    """A ball 1 m through a 32 cm gap in a wall, turned 2 rad about a tilted axis: the route
    (γ's straight line) is rolled as it is, and the turn is done by one connection away from
    the wall; the plan lands on the goal, passes the verifier and keeps out of the wall. (Along
    y: rolled along x from rest, the contact would run into a pole of the sphere's chart.)"""
    from ompl_rolling.kinematics.pose import state_to_pose
    from ompl_rolling.planning.route import plan_along_route, route_pieces
    from ompl_rolling.trajectory import sample_spacing

    ball = Sphere(0.1)
    wall = [Box((side * 0.56, 0.5, 0.15), (0.8, 0.08, 0.3)) for side in (-1, 1)]
    world = World(ball, wall, PlaneBounds((-0.8, 0.8), (-0.4, 1.4)))
    start = resting(ball, [0, 0, 0, 1], [0.0, 0.0])
    goal = resting(ball, axis_angle([0.3, -0.4, 0.6], 2.0), [0.0, 1.0])
    R_goal, _ = state_to_pose(ball, goal.u, goal.x, goal.psi)

    def reached(state):
        R, _ = state_to_pose(ball, state.u, state.x, state.psi)
        return np.linalg.norm(state.x - goal.x) < 1e-6 and rotation_angle(R, R_goal) < 1e-6

    route = route_pieces([[0.0, 0.0], [0.0, 1.0]])
    found, rolls = plan_along_route(ball, world, route, start, goal, reached, ConnectionOptions(seed=0),
                                    keep_clear=0.0, max_step=sample_spacing(ball))
    assert found is not None and rolls > 0
    assert len(found.turns_at) == 1 and abs(found.turns_at[0] - 0.5) > 0.15  # not in the gap
    assert reached(found.path.final_state)
    R, t = found.path.poses()
    report = verify_trajectory(body_of(ball), R, t, found.path.x, obstacles=world)
    assert report.ok, report.summary()
    assert found.path.s[-1] < 3.0  # 1 m of route and one turn (about 2 rad × r plus detours)


def test_an_slsqp_run_that_stands_still_is_ended():
    """SLSQP stuck where its line search fails stays at one iterate for its remaining
    iterations (the corridor's direct search: 100 of them); ten such in a row end the run. A
    run that converges slowly is not ended: near a curved equality constraint (the Maratos
    effect) the full steps' trial points stand still while the shortened steps move the iterate."""
    from scipy.optimize import minimize

    from ompl_rolling.optimize.connection import STALL_ITERATIONS, _Stalled, _StallWatch

    z = np.array([1.0, -2.0, 0.5])
    still = _StallWatch(lambda x: np.zeros(3))
    for _ in range(STALL_ITERATIONS):
        still(z + 1e-13)
    with pytest.raises(_Stalled):
        still(z + 1e-13)
    circle = [{"type": "eq", "fun": lambda x: x[0] ** 2 + x[1] ** 2 - 1.0, "jac": lambda x: 2.0 * x}]
    for c, angle in [(5.0, 3e-4), (20.0, 1e-3), (100.0, 1e-3)]:  # 18, 87 and 200 (all) iterations
        def objective(x, c=c):
            return c * (x[0] ** 2 + x[1] ** 2 - 1.0) - x[0]

        def gradient(x, c=c):
            return np.array([2.0 * c * x[0] - 1.0, 2.0 * c * x[1]])
        runs = [minimize(objective, [math.cos(angle), math.sin(angle)], method="SLSQP", jac=jac, constraints=circle,
                         options={"maxiter": 200, "ftol": 1e-16}) for jac in (gradient, _StallWatch(gradient))]
        assert runs[1].nit == runs[0].nit
        np.testing.assert_array_equal(runs[1].x, runs[0].x)
