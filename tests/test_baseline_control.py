"""The OMPL control-planner baseline (issue #5): exact propagation, certified motions, and the
same contract as RollingPlanner under SimpleSetup and Benchmark."""

import math

import numpy as np
import pytest
from ompl import geometric as og
from ompl import tools as ot

from ompl_rolling.baselines.control import (CONTROL_PLANNERS, ControlBaselinePlanner, ControlPlannerOptions,
                                            ControlSetup, ControlValidityChecker, certified_prefix, fast_pose,
                                            solve_with_control_planner)
from ompl_rolling.errors import InvalidInputError
from ompl_rolling.geometry.surface import Sphere
from ompl_rolling.kinematics.pose import contact_state, quaternion_to_matrix, state_to_pose
from ompl_rolling.kinematics.rolling import RollingState, dense_sample_spacing, roll_polyline
from ompl_rolling.planning import RollingPlan, RollingProblem, RollingSpace, RollingValidityChecker
from ompl_rolling.planning.space import quiet_ompl
from ompl_rolling.trajectory import MAX_CONTACT_STEP
from ompl_rolling.verification import body_of, verify_trajectory
from ompl_rolling.world import Box, PlaneBounds, World

BALL = Sphere(0.1)
TURNED = [0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4)]  # a quarter turn about z, (x, y, z, w)
BOUNDS = PlaneBounds((-0.5, 0.8), (-0.5, 0.5))


def resting(surface, quaternion, contact):
    return RollingState.of(*contact_state(surface, quaternion_to_matrix(quaternion), contact))


class BallSetup:
    """What a RollingSetup hands the planner (its og.SimpleSetup, SpaceInformation, space and
    problem) for the ball from (0, 0) to (0.3, 0) turned, built directly: RollingSetup also
    compiles the local planner's kernels, some 15 s these tests do not need."""

    def __init__(self, obstacles=()):
        quiet_ompl("LOG_ERROR")
        self.world = World(BALL, list(obstacles), BOUNDS)
        self.rolling_space = RollingSpace(BALL, BOUNDS)
        self.simple_setup = og.SimpleSetup(self.rolling_space.space)
        self.si = self.simple_setup.getSpaceInformation()
        self.validity = RollingValidityChecker(self.si, self.rolling_space, self.world)
        self.simple_setup.setStateValidityChecker(self.validity)
        self.problem = RollingProblem(BALL, self.world, resting(BALL, [0, 0, 0, 1], [0.0, 0.0]),
                                      resting(BALL, TURNED, [0.3, 0.0]))
        s, g = self.si.allocState(), self.si.allocState()
        self.rolling_space.write(s, self.problem.start)
        self.rolling_space.write(g, self.problem.goal)
        self.simple_setup.setStartAndGoalStates(s, g, 1e-9)


@pytest.fixture(scope="module")
def free_ball():
    return BallSetup()


def check_motion(plan, setup):
    """The plan is a rolling motion from the start (resting, no slip, no spin), densely sampled,
    certified collision free, with the errors and counts it reports."""
    problem, world = setup.problem, setup.world
    assert isinstance(plan, RollingPlan) and plan.status in ("exact", "approximate")
    assert plan.final_error == problem.errors(plan.final_state)
    exact = (plan.final_error["position"] <= problem.position_tolerance
             and plan.final_error["orientation"] <= problem.orientation_tolerance)
    assert (plan.status == "exact") == exact
    assert plan.stats["maneuvers"] == len(plan.segments) and plan.stats["local_plans"] == 0
    R, t = plan.poses()
    start_pose = (state_to_pose(BALL, problem.start.u, problem.start.x, problem.start.psi)[0], problem.start.x)
    report = verify_trajectory(body_of(plan.surface), R, t, plan.x, start=start_pose, obstacles=world)
    assert report.ok, report.summary()
    assert world.certify(R, t).ok
    assert np.all(world.distances(R, t) > 0)
    spacing = min(dense_sample_spacing(plan.surface), MAX_CONTACT_STEP)
    assert np.max(np.linalg.norm(np.diff(plan.x, axis=0), axis=1), initial=0.0) <= spacing * (1 + 1e-9)
    replay = roll_polyline(plan.surface, problem.start, plan.segments) if len(plan.segments) else None
    if replay is not None:
        np.testing.assert_allclose(replay.x[-1], plan.x[-1], atol=1e-9)
        assert plan.stats["rolled_length"] == pytest.approx(plan.segments[:, 1].sum())


# --------------------------------------------------------------------------- propagation

def test_propagation_is_exact_rolling(spheroid):
    """Propagating controls in place, as OMPL does, ends where rolling the same polyline does,
    and that end is the physical end of a rolling motion from the start."""
    world = World(spheroid, [], PlaneBounds((-1, 1), (-1, 1)))
    space = RollingSpace(spheroid, world.bounds)
    inner = ControlSetup(space, world, ControlPlannerOptions())
    start = RollingState(spheroid.support_chart(np.array([0.2, 0.1, -1.0])), np.array([0.1, -0.2]), 0.4)
    state, control = inner.si.allocState(), inner.si.allocControl()
    space.write(state, start)
    segments = []
    for vx, vy, seconds in [(0.2, 0.05, 0.35), (-0.1, 0.25, 0.2), (0.0, -0.3, 0.5), (0.5, 0.5, 0.1)]:
        control[0], control[1] = vx, vy
        inner.propagator(state, control, seconds, state)
        segments.append(inner.propagator.segment(vx, vy, seconds))
    assert segments[-1][1] == pytest.approx(0.3 * 0.1)  # the corner of the control box: clamped to max_speed
    end = space.read(state)
    rolled = roll_polyline(spheroid, start, segments, max_step=1e-3)
    np.testing.assert_allclose(spheroid.domain.difference(end.u, rolled.u[-1]), 0.0, atol=1e-12)
    np.testing.assert_allclose(end.x, rolled.x[-1], atol=1e-12)
    assert math.remainder(end.psi - rolled.psi[-1], 2 * math.pi) == pytest.approx(0.0, abs=1e-12)

    R, t = rolled.poses()
    R_end = state_to_pose(spheroid, end.u, end.x, end.psi)[0]
    report = verify_trajectory(body_of(spheroid), R, t, rolled.x, start=(R[0], start.x), goal=(R_end, end.x),
                               position_tolerance=1e-9, orientation_tolerance=1e-9)
    assert report.ok, report.summary()

    # OMPL's own multi-step propagation: 7 steps of 0.05 s roll one straight segment.
    space.write(state, start)
    control[0], control[1] = 0.2, -0.1
    result = inner.si.allocState()
    inner.si.propagate(state, control, 7, result)
    one = roll_polyline(spheroid, start, [inner.propagator.segment(0.2, -0.1, 0.35)])
    np.testing.assert_allclose(space.read(result).x, one.x[-1], atol=1e-12)


def test_leaving_the_chart_makes_an_invalid_state_not_an_error():
    """A motion may cross the chart's pole (in the atlas's other charts), but one that ends at it
    has no state in the planning space: an invalid state, not an error."""
    world = World(BALL, [], BOUNDS)
    space = RollingSpace(BALL, BOUNDS)
    inner = ControlSetup(space, world, ControlPlannerOptions())
    near_pole = RollingState(np.array([0.1, 0.0]), np.zeros(2), 0.0)  # 0.1 rad from the pole
    state, result, control = inner.si.allocState(), inner.si.allocState(), inner.si.allocControl()
    space.write(state, near_pole)
    valid = []
    for k in range(8):
        control[0], control[1] = 0.2 * math.cos(k * math.pi / 4), 0.2 * math.sin(k * math.pi / 4)
        inner.propagator(state, control, 0.05, result)  # 1 cm: 0.1 rad on the ball, to the pole or past it
        valid.append(inner.validity.isValid(result))
        assert inner.si.propagateWhileValid(state, control, 3, result) == (3 if valid[-1] else 0)
    failures = inner.propagator.failures  # not in the assert: pytest's repr of OMPL objects crashes
    assert failures > 0 and not all(valid) and any(valid)


def test_fast_validity_matches_the_package_pose(triaxial):
    rng = np.random.default_rng(3)
    world = World(triaxial, [Box((0.2, 0.0, 0.1), (0.1, 0.1, 0.2), 0.3)], PlaneBounds((-1, 1), (-1, 1)))
    space = RollingSpace(triaxial, world.bounds)
    checker = ControlValidityChecker(ControlSetup(space, world, ControlPlannerOptions()).si, space, world)
    lo, hi = np.array(triaxial.domain.lower), np.array(triaxial.domain.upper)
    for _ in range(20):
        p = RollingState(rng.uniform(lo + 0.1, hi - 0.1), rng.uniform(-0.5, 0.5, 2), rng.uniform(-math.pi, math.pi))
        R, t = fast_pose(triaxial, p)
        R0, t0 = state_to_pose(triaxial, p.u, p.x, p.psi)
        np.testing.assert_allclose(R, R0, atol=1e-15)
        np.testing.assert_allclose(t, t0, atol=1e-15)
        assert checker.distance_of(p) == pytest.approx(world.distance(R0, t0), abs=1e-14)


# --------------------------------------------------------------------------- planning

@pytest.mark.parametrize("name", CONTROL_PLANNERS)
def test_every_control_planner_returns_a_verified_rolling_motion(name, free_ball):
    plan = solve_with_control_planner(free_ball, ControlPlannerOptions(planner=name), time_limit=1.0, seed=5)
    check_motion(plan, free_ball)
    assert len(plan.segments) >= 1
    stats = plan.stats
    assert stats["global_planner"] == f"control:{name}" and stats["propagations"] > 100
    assert stats["collision_checks"] > 0 and 0.9 < stats["planning_time"] < 5.0
    assert stats["uncertified_segments_dropped"] == 0  # free space: nothing to drop
    assert plan.status == "approximate" and plan.reason  # a tolerance of 1 mm and 1 mrad is out of reach


def test_motion_past_a_box_never_collides():
    """A wall between start and goal; coarse propagation steps (5 cm) check little of the motion."""
    setup = BallSetup([Box((0.15, 0.0, 0.1), (0.04, 0.3, 0.2), 0.0)])
    plan = solve_with_control_planner(setup, ControlPlannerOptions(planner="RRT", propagation_step=0.25,
                                                                   max_control_duration=4), time_limit=1.5, seed=2)
    check_motion(plan, setup)
    assert plan.stats["uncertified_segments_dropped"] >= 0


def test_uncertified_segments_are_cut_off():
    """Rolling along y keeps the ball's contact on its chart's equator; along x it reaches a
    pole of the chart after a quarter turn (0.157 m): a segment may roll over it (through another
    chart of the atlas), not end there."""
    world = World(BALL, [Box((0.0, 0.36, 0.1), (0.4, 0.02, 0.2), 0.0)], BOUNDS)
    start = resting(BALL, [0, 0, 0, 1], [0.0, 0.0])
    north = math.pi / 2
    segments = np.array([[north, 0.1], [north, 0.1], [north, 0.3], [0.0, 0.1]])  # the third one hits the wall
    path, kept, densified = certified_prefix(BALL, world, start, segments, 5e-4)
    assert kept == 2 and densified == 0
    np.testing.assert_allclose(path.x[-1], [0.0, 0.2], atol=1e-12)
    np.testing.assert_array_equal(path.segment_ends, [200, 400])
    assert world.certify(*path.poses()).ok
    path, kept, _ = certified_prefix(BALL, world, start, segments[2:], 5e-4)
    assert kept == 0 and len(path.s) == 1
    to_pole = [[0.0, 0.1], [0.0, 0.1 * math.pi / 2 - 0.1]]
    path, kept, _ = certified_prefix(BALL, world, start, to_pole, 5e-4)
    assert kept == 1 and path.s[-1] == pytest.approx(0.1)
    path, kept, _ = certified_prefix(BALL, world, start, [[0.0, 0.1], [0.0, 0.1]], 5e-4)  # over the pole
    assert kept == 2 and path.s[-1] == pytest.approx(0.2) and world.certify(*path.poses()).ok
    assert set(path.chart.tolist()) > {0}


def test_same_seed_same_plan(free_ball):
    """Stopping after a number of propagations (not at a time) makes a seeded run repeatable."""
    def run(name, seed):
        options = ControlPlannerOptions(planner=name, max_propagations=1500)
        return solve_with_control_planner(free_ball, options, time_limit=30.0, seed=seed)

    for name in CONTROL_PLANNERS:
        a, b, c = run(name, 7), run(name, 7), run(name, 8)
        assert a.stats["propagations"] == b.stats["propagations"] < 1600
        np.testing.assert_array_equal(a.segments, b.segments)
        np.testing.assert_array_equal(a.x, b.x)
        assert a.final_error == b.final_error
        assert not np.array_equal(a.x[-1], c.x[-1])


@pytest.mark.parametrize("kwargs, field", [
    ({"planner": "SST"}, "planner"),
    ({"planner": "SyclopRRT"}, "planner"),
    ({"max_speed": 0.0}, "max_speed"),
    ({"max_speed": -0.2}, "max_speed"),
    ({"max_speed": math.nan}, "max_speed"),
    ({"max_speed": True}, "max_speed"),
    ({"propagation_step": 0}, "propagation_step"),
    ({"propagation_step": math.inf}, "propagation_step"),
    ({"min_control_duration": 0}, "min_control_duration"),
    ({"max_control_duration": 2.5}, "max_control_duration"),
    ({"min_control_duration": 5, "max_control_duration": 2}, "max_control_duration"),
    ({"clearance": -0.01}, "clearance"),
    ({"goal_threshold": 0.0}, "goal_threshold"),
    ({"max_propagations": 0}, "max_propagations"),
])
def test_bad_options_name_the_field(kwargs, field):
    with pytest.raises(InvalidInputError) as err:
        ControlPlannerOptions(**kwargs)
    assert err.value.field == field
    if field == "planner":
        assert "available: RRT, KPIECE1, EST" in str(err.value)


def test_bad_time_is_refused(free_ball):
    with pytest.raises(InvalidInputError, match="time"):
        solve_with_control_planner(free_ball, time_limit=0.0)


def test_under_simple_setup_and_benchmark(tmp_path, monkeypatch, free_ball):
    monkeypatch.chdir(tmp_path)  # the Benchmark writes a console log into the working folder
    setup = free_ball
    ss = setup.simple_setup
    planner = ControlBaselinePlanner(setup.si, setup.rolling_space, setup.problem, ControlPlannerOptions("KPIECE1"))
    ss.clear()  # the solutions of earlier tests
    ss.setPlanner(planner)
    assert ss.solve(1.0) and ss.haveSolutionPath() and not ss.haveExactSolutionPath()
    # Every sample, but those of other charts than the space's (near its poles: see _OmplPath.add).
    ours = int(np.count_nonzero(planner.result.charts == setup.rolling_space.surface.chart_index))
    assert len(ss.getSolutionPath().getStates()) == ours > 100
    benchmark = ot.Benchmark(ss, "ball-control")
    benchmark.addPlanner(ControlBaselinePlanner(setup.si, setup.rolling_space, setup.problem,
                                                ControlPlannerOptions("EST")))
    benchmark.benchmark(ot.Request(1.0, 4096.0, 1))
    log = tmp_path / "benchmark.log"
    benchmark.saveResultsToFile(str(log))
    text = log.read_text()
    assert "ControlEST" in text
    assert "1 runs" in text, text[:2000]
