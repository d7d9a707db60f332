"""Planning among obstacles: the paper's corridor and other tasks, under SimpleSetup and Benchmark."""

import math

import numpy as np
import pytest
from ompl import tools as ot

from ompl_rolling.geometry.surface import Ellipsoid, Sphere
from ompl_rolling.kinematics.pose import contact_state, quaternion_to_matrix, state_to_pose
from ompl_rolling.kinematics.rolling import RollingState
from ompl_rolling.planning import RollingSetup
from ompl_rolling.verification import body_of, verify_trajectory
from ompl_rolling.world import Box, HalfSpace, PlaneBounds, World

QUARTER_TURN = [0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4)]  # about z, (x, y, z, w)


def resting(surface, quaternion, contact):
    return RollingState.of(*contact_state(surface, quaternion_to_matrix(quaternion), contact))


def check(plan, world, tolerance=1e-3):
    assert plan.status == "exact", (plan.final_error, plan.reason)
    assert plan.final_error["position"] <= tolerance and plan.final_error["orientation"] <= tolerance
    R, t = plan.poses()
    report = verify_trajectory(body_of(plan.surface), R, t, plan.x, obstacles=world)
    assert report.ok, report.summary()
    assert np.all(world.distances(R, t) > 0), "a sample in collision"


@pytest.fixture(scope="module")
def corridor():
    spheroid = Ellipsoid((0.15, 0.15, 0.10))
    world = World(spheroid, [HalfSpace((0, 0, 1), 0.25), HalfSpace((0, 1, 0), 0.275), HalfSpace((0, -1, 0), 0.275)],
                  PlaneBounds((-0.3, 1.5), (-0.275, 0.275)))
    return spheroid, world


def test_the_papers_corridor(corridor):
    """Ellipsoid 30 × 30 × 20 cm, corridor 55 cm wide and 25 cm high, 1 m down it turned by 90°."""
    spheroid, world = corridor
    setup = RollingSetup(spheroid, world)
    setup.set_start_and_goal(resting(spheroid, [0, 0, 0, 1], [0.0, 0.0]), resting(spheroid, QUARTER_TURN, [1.0, 0.0]))
    setup.set_planner("RRTstar", neighbourhood=0.16, global_time=2.0)
    plan = setup.solve(time=120.0, seed=1)
    check(plan, world)
    # Under the ceiling the contact normal stays within ~42° of the short axis (docs/method.md).
    normals = spheroid.forms(plan.u).frame[..., 2]
    assert np.min(np.abs(normals[:, 2])) > 0.742
    assert plan.stats["rolled_length"] > 5.0  # the object can only advance by loops


def test_sphere_among_boxes():
    ball = Sphere(0.1)
    boxes = [Box((0.5, 0.3, 0.25), (0.2, 0.3, 0.5), 0.0), Box((0.5, -0.5, 0.25), (0.2, 0.3, 0.5), 0.3)]
    world = World(ball, boxes, PlaneBounds((-0.3, 1.2), (-0.7, 0.7)))
    setup = RollingSetup(ball, world)
    setup.set_start_and_goal(resting(ball, [0, 0, 0, 1], [0.0, 0.0]),
                             resting(ball, [0.3, 0.2, 0.4, 0.843], [1.0, 0.1]))
    setup.set_planner("RRTConnect", global_time=0.5)
    assert (setup.as_task().planner.time, setup.as_task().planner.seed) == (10.0, 0)  # solve's defaults
    plan = setup.solve(time=60.0, seed=2)
    check(plan, world)
    task = setup.as_task()  # the problem as a task: what the verifier and the pictures take
    assert (task.planner.global_planner, task.planner.time, task.planner.seed) == ("RRTConnect", 60.0, 2)
    assert setup.verify(plan).ok


def test_triaxial_ellipsoid_changes_its_resting_face():
    """From resting on its shortest axis to resting on its middle one, past a box."""
    body = Ellipsoid((0.12, 0.09, 0.06))
    world = World(body, [Box((0.3, 0.3, 0.2), (0.15, 0.15, 0.4), 0.0)], PlaneBounds((-0.4, 0.8), (-0.4, 0.6)))
    on_side = [math.sin(math.pi / 4), 0.0, 0.0, math.cos(math.pi / 4)]  # body y axis down
    setup = RollingSetup(body, world)
    setup.set_start_and_goal(resting(body, [0, 0, 0, 1], [0.0, 0.0]), resting(body, on_side, [0.5, 0.1]))
    setup.set_planner("RRTstar", global_time=1.0)
    plan = setup.solve(time=60.0, seed=3)
    check(plan, world)
    np.testing.assert_allclose(body.forms(plan.u[-1]).frame[..., 2], [0.0, -1.0, 0.0], atol=1e-6)


def test_rolling_planner_under_simple_setup_and_benchmark(tmp_path, monkeypatch, corridor):
    monkeypatch.chdir(tmp_path)  # the Benchmark writes a console log into the working folder
    spheroid, world = corridor
    setup = RollingSetup(spheroid, world)
    setup.set_start_and_goal(resting(spheroid, [0, 0, 0, 1], [0.0, 0.0]), resting(spheroid, QUARTER_TURN, [0.2, 0.0]))
    setup.set_planner("RRTConnect", neighbourhood=0.16, global_time=0.5)
    ss = setup.simple_setup
    planner = setup.make_planner()
    ss.setPlanner(planner)
    assert ss.solve(60.0) and ss.haveExactSolutionPath()
    states = ss.getSolutionPath().getStates()
    assert len(states) == len(planner.result.s) > 1000
    assert planner.result.status == "exact"
    benchmark = ot.Benchmark(ss, "corridor-short")
    benchmark.addPlanner(setup.make_planner())
    request = ot.Request(60.0, 4096.0, 2)
    request.simplify = False  # OMPL would shortcut the rolled path as if it were holonomic (the runner does the same)
    benchmark.benchmark(request)
    log = tmp_path / "benchmark.log"
    benchmark.saveResultsToFile(str(log))
    text = log.read_text()
    assert "RollingLocalLocal" in text
    assert "2 runs" in text, text[:2000]


@pytest.mark.parametrize("name", ["corridor_l_shaped", "corridor_low_passage", "corridor_pillars"])
def test_the_shipped_corridor_variants_solve(name):
    """The task files users start from: a 90° turn, a 22 cm low passage, pillars to weave between."""
    from pathlib import Path

    from ompl_rolling.task import load_task

    task = load_task(Path(__file__).resolve().parents[1] / "configs" / f"{name}.yaml")
    check(RollingSetup.from_task(task).solve(time=task.planner.time, seed=task.planner.seed), task.world)


@pytest.mark.parametrize("name", ["free_sphere_11", "free_sphere_15"])
def test_a_goal_contact_near_the_charts_pole(name):
    """The ball's goal contact is 0.16 or 0.32 rad from a pole of its first chart: the task is
    planned in another chart of its atlas, which has it deep inside; without the direct
    connection, the route or the steering get there exactly, and the shortening makes the plan
    short."""
    from pathlib import Path

    from ompl_rolling.task import load_task

    task = load_task(Path(__file__).resolve().parents[1] / "configs" / "bench" / "free_space" / f"{name}.yaml")
    first = task.surface.atlas[0]
    goal_u = first.support_chart(-task.goal_pose[0][2])  # the goal contact in the first chart
    lower, upper = first.domain.lower[0], first.domain.upper[0]
    assert min(goal_u[0] - lower, upper - goal_u[0]) < 0.35  # rad: the goal contact is near its pole
    assert task.surface is not first
    setup = RollingSetup.from_task(task)
    setup.set_planner("RRTConnect", direct=False)
    plan = setup.solve(time=60.0, seed=task.planner.seed)  # RRTConnect: the first γ found
    check(plan, task.world)
    assert "direct" not in plan.stats and plan.stats["rolled_length"] < 2.0


@pytest.fixture(scope="module")
def blocked():
    """A ball whose straight way to the goal is blocked by a box: the global planner is needed."""
    ball = Sphere(0.1)
    world = World(ball, [Box((0.3, 0.0, 0.25), (0.1, 0.3, 0.5), 0.0)], PlaneBounds((-0.5, 1.0), (-0.7, 0.7)))
    return ball, world, resting(ball, [0, 0, 0, 1], [0.0, 0.0]), resting(ball, QUARTER_TURN, [0.6, 0.0])


@pytest.mark.parametrize("name", ["RRTstar", "RRTConnect", "RRT", "PRM", "PRMstar"])
def test_global_planners_by_name(name, blocked):
    ball, world, start, goal = blocked
    setup = RollingSetup(ball, world)
    setup.set_start_and_goal(start, goal)
    setup.set_planner(name, direct=False)
    plan = setup.solve(time=30.0, seed=4)
    assert plan.stats["global_planner"] == plan.stats["global_planner_used"] == name
    check(plan, world)


def test_the_global_planner_runs_only_where_the_straight_segment_is_blocked(blocked):
    ball, world, start, goal = blocked
    free = World(ball, [], world.bounds)
    setup = RollingSetup(ball, free)
    setup.set_start_and_goal(start, goal)
    setup.set_planner("RRTstar", direct=False)
    plan = setup.solve(time=30.0, seed=4)
    check(plan, free)
    assert plan.stats["global_planner_used"] == "straight segment"
    setup.set_planner("RRTstar")
    plan = setup.solve(time=30.0, seed=4)
    check(plan, free)
    assert plan.stats["global_planner_used"] == "none" and plan.stats["direct"]["found"]
    assert plan.stats["direct"]["stopped_by"] == "connection found"
    assert plan.stats["global_time"] == 0.0
    # Without a global time RRT* stops at its first exact γ: well inside its limit.
    setup = RollingSetup(ball, world)
    setup.set_start_and_goal(start, goal)
    setup.set_planner("RRTstar", direct=False)
    plan = setup.solve(time=30.0, seed=4)
    check(plan, world)
    assert plan.stats["global_planner_used"] == "RRTstar" and plan.stats["global_time"] < 1.0
    assert plan.stats["route"]["stopped_by"] == "route found"  # a ball rolls along γ's route


def test_unknown_global_planner_is_named():
    from ompl_rolling.errors import InvalidInputError

    spheroid = Ellipsoid((0.15, 0.15, 0.10))
    setup = RollingSetup(spheroid, World(spheroid, [], PlaneBounds((-1, 1), (-1, 1))))
    setup.set_start_and_goal(resting(spheroid, [0, 0, 0, 1], [0.0, 0.0]), resting(spheroid, [0, 0, 0, 1], [0.1, 0.0]))
    setup.set_planner("BITstar")  # bound, but its informed sampler cannot sample this space
    with pytest.raises(InvalidInputError, match=r"planner.global: unknown planner; available: RRTstar"):
        setup.solve(time=1.0)


def test_setup_works_for_any_long_axis_and_near_obstacles():
    """The longest axis along z (the chart's poles at the resting points of other objects), and a
    start nearer an obstacle than the path's clearance margin: the margin shrinks to fit."""
    tall = Ellipsoid((0.08, 0.11, 0.15))
    world = World(tall, [Box((0.3, 0.0, 0.2), (0.1, 0.4, 0.4), 0.0)], PlaneBounds((-0.5, 1.0), (-0.5, 0.5)))
    setup = RollingSetup(tall, world)
    lying = [math.sin(math.pi / 4), 0.0, 0.0, math.cos(math.pi / 4)]  # body z horizontal, body y down
    start = resting(tall, lying, [0.14, 0.0])
    setup.set_start_and_goal(start, resting(tall, lying, [-0.2, 0.0]))
    clearance = setup.validity.distance_of(start)
    assert 0 < clearance < 0.25 * 1.5 * 0.08
    assert setup.validity.clearance_margin == pytest.approx(0.5 * clearance)


def test_the_roomy_path_goes_round_by_the_wide_gap_and_turns_in_the_open():
    """A wall with a narrow gap on the straight line and a wide one farther off: γ for loop
    steering takes the wide gap (loops translate ∝ ρ³, so a narrow place costs far more rolling),
    holds the start's orientation up to one place, the goal's after it, and turns where the
    body has as much room as the cost counts anywhere (a body size)."""
    from ompl_rolling.planning.roomy_path import roomy_path
    ball = Sphere(0.1)
    wall = [Box(center=(0.0, y, 0.25), size=(0.1, h, 0.5)) for y, h in ((-0.7, 0.6), (0.0, 0.56), (0.8, 0.4))]
    world = World(ball, wall, PlaneBounds((-1, 1), (-1, 1)))  # gaps: y in (-0.4, -0.28) and (0.28, 0.6)
    start = RollingState.of(*contact_state(ball, np.eye(3), (-0.5, -0.34)))
    goal = RollingState.of(*contact_state(ball, quaternion_to_matrix([0, 0, 0.7071068, 0.7071068]), (0.5, -0.34)))
    gamma = roomy_path(ball, world, start, goal, margin=0.01)
    x = np.array([p.x for p in gamma])
    crossing = x[np.argmin(np.abs(x[:, 0]))]
    assert 0.28 + 0.1 < crossing[1] < 0.6 - 0.1  # through the wide gap, with room on both sides
    same = [np.allclose(p.u, start.u) and math.isclose(p.psi, start.psi) for p in gamma]
    turned = [np.allclose(p.u, goal.u) and math.isclose(p.psi, goal.psi) for p in gamma]
    first_turned = turned.index(True)
    assert all(same[:same.index(False)]) and all(turned[first_turned:])
    turning = gamma[same.index(False):first_turned]
    assert turning and all(np.array_equal(p.x, turning[0].x) for p in turning)  # in place
    R, t = state_to_pose(ball, turning[0].u, turning[0].x, turning[0].psi)
    assert world.clearance_and_room(R, t)[1] >= ball.size  # as much room as the cost counts anywhere
