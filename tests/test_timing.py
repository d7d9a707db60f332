"""Timed trajectories: the fastest execution within speed and acceleration limits.

Closed forms on the sphere (bang-coast-bang profiles, the angular limits as contact limits
through ω = v / r, centripetal acceleration on an arc), then real plans checked by finite
differences of what the file says (times, positions, quaternions), not by the timing's own
equations."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from conftest import ROOT
from ompl_rolling import ExecutionLimits, time_samples
from ompl_rolling.cli import main as cli_main
from ompl_rolling.errors import InvalidInputError
from ompl_rolling.kinematics.timing import corner_lengths
from ompl_rolling.task import TaskError, load_task
from ompl_rolling.trajectory import read_trajectory

R_BALL = 0.05


def rolled_straight(length: float, n: int = 2001):
    """A ball of radius 5 cm rolled straight along x: samples s and orientations."""
    s = np.linspace(0.0, length, n)
    return s, Rotation.from_rotvec(np.outer(s / R_BALL, [0.0, 1.0, 0.0])).as_matrix()


def bang_coast_bang(length: float, speed: float, accel: float) -> float:
    """Least time over ``length`` from rest to rest with |v| ≤ speed, |a| ≤ accel."""
    if length >= speed ** 2 / accel:
        return length / speed + speed / accel
    return 2.0 * math.sqrt(length / accel)


@pytest.mark.parametrize("length,limits,expected", [
    (1.0, ExecutionLimits(0.1, 0.5), bang_coast_bang(1.0, 0.1, 0.5)),
    (0.01, ExecutionLimits(0.1, 0.5), bang_coast_bang(0.01, 0.1, 0.5)),  # never reaches full speed
    # ω = v / r: an angular speed limit W is a contact speed limit W r ...
    (1.0, ExecutionLimits(0.1, 0.5, max_angular_speed=1.0), bang_coast_bang(1.0, 1.0 * R_BALL, 0.5)),
    # ... and an angular acceleration limit α a contact one α r.
    (1.0, ExecutionLimits(0.1, 0.5, max_angular_accel=4.0), bang_coast_bang(1.0, 0.1, 4.0 * R_BALL)),
])
def test_a_straight_roll_of_a_ball_takes_the_closed_form_time(length, limits, expected):
    s, R = rolled_straight(length)
    t = time_samples(s, R, [[0.0, length, 0.0]], limits)
    assert t[0] == 0.0 and np.all(np.diff(t) > 0)
    assert t[-1] == pytest.approx(expected, rel=1e-4)


def test_samples_repeated_by_round_off_share_a_time():
    s, R = rolled_straight(1.0, 1001)
    s_repeated = np.insert(s, 500, s[500] + 1e-14)
    R_repeated = np.insert(R, 500, R[500], axis=0)
    limits = ExecutionLimits(0.1, 0.5, 3.0, 30.0)
    t = time_samples(s_repeated, R_repeated, [[0.0, 1.0, 0.0]], limits)
    assert t[501] - t[500] < 1e-9 and t[-1] == pytest.approx(time_samples(s, R, [[0.0, 1.0, 0.0]], limits)[-1], rel=1e-9)


def rolled_on_a_circle(rho: float, angle: float, n: int):
    """A ball of radius 5 cm rolled on a circle of radius ``rho`` (turning left): samples s and
    orientations, integrating R' = [ω]ₓ R with ω = (−sin h, cos h, 0) / r per metre exactly
    on each step (the rotation axis is horizontal, across the heading h)."""
    s = np.linspace(0.0, rho * angle, n)
    R = np.empty((n, 3, 3))
    R[0] = np.eye(3)
    for k in range(1, n):
        h = 0.5 * (s[k - 1] + s[k]) / rho
        axis = np.array([-math.sin(h), math.cos(h), 0.0])
        R[k] = Rotation.from_rotvec(axis * (s[k] - s[k - 1]) / R_BALL).as_matrix() @ R[k - 1]
    return s, R


def test_an_arc_is_rolled_no_faster_than_its_centripetal_limit():
    """On a circle of radius ρ the contact's acceleration v²/ρ ≤ A caps the speed at √(Aρ),
    below the speed limit here: the time is the cruise time and a little to speed up and
    slow down (ignoring the curvature would give L/V + V/A, less than the cruise time)."""
    rho, angle, accel, speed = 0.5, 6.0, 0.5, 1.0
    s, R = rolled_on_a_circle(rho, angle, 6001)
    length = rho * angle
    t = time_samples(s, R, [[0.0, length, 1.0 / rho]], ExecutionLimits(speed, accel))
    cruise = math.sqrt(accel * rho)
    assert length / speed + speed / accel < length / cruise < t[-1] < length / cruise + 2 * cruise / accel
    mean_speed = np.diff(s) / np.diff(t)
    assert np.max(mean_speed) <= cruise * (1 + 1e-9)


def test_the_limits_hold_between_samples_too():
    """Few samples on an arc: each interval's constant acceleration is checked at both of its
    ends, so the centripetal acceleration at the speed an interval reaches stays within the
    limit. Speeds at the samples are recovered from the times alone (constant acceleration on
    each interval: Δs = (v_k + v_{k+1}) Δt / 2, from rest)."""
    rho, accel = 0.5, 0.5
    for n in (21, 101):
        s, R = rolled_on_a_circle(rho, 2.0, n)
        t = time_samples(s, R, [[0.0, 2.0 * rho, 1.0 / rho]], ExecutionLimits(1.0, accel))
        v = np.zeros(n)
        for k in range(n - 1):
            v[k + 1] = 2 * (s[k + 1] - s[k]) / (t[k + 1] - t[k]) - v[k]
        tangential = np.diff(v) / np.diff(t)
        # At both ends of every interval: |(tangential, v²/ρ)| ≤ A (1e-6: the profile's round-off slack).
        for end in (v[:-1], v[1:]):
            assert np.max(np.hypot(tangential, end ** 2 / rho)) <= accel * (1 + 1e-6), n


def _toppra_profile(grid, Pa, Pb, g, x_max):
    """The same rows solved by the toppra library's TOPP-RA (seidel solver): an oracle."""
    toppra = pytest.importorskip("toppra")
    from toppra.constraint import ConstraintType, DiscretizationType, LinearConstraint
    from toppra.constraint.linear_constraint import canlinear_colloc_to_interpolate

    n, facets = Pa.shape

    class Rows(LinearConstraint):
        def __init__(self):
            super().__init__()
            self.identical = True
            self.discretization_type = DiscretizationType.Interpolation
            self.constraint_type = ConstraintType.CanonicalLinear

        def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
            *ab_c_f_g, xbound, ubound = canlinear_colloc_to_interpolate(
                Pa, Pb, np.zeros((n, facets)), np.eye(facets), g, np.column_stack([np.zeros(n), x_max]), None,
                gridpoints, identical=True)
            return (*ab_c_f_g, ubound, xbound)

    class Path:
        path_interval = np.array([grid[0], grid[-1]])
        dof = 1

    _, sd, _ = toppra.algorithm.TOPPRA([Rows()], Path(), gridpoints=grid, solver_wrapper="seidel"
                                       ).compute_parameterization(0.0, 0.0)
    return 0, sd ** 2


@pytest.mark.parametrize("limits", [ExecutionLimits(0.1, 0.5, 3.0, 30.0), ExecutionLimits(0.3, 0.2),
                                    ExecutionLimits(1.0, 2.0, 4.0, 5.0)])
def test_the_speed_profile_is_toppras(spheroid, monkeypatch, limits):
    """Our TOPP-RA passes against the toppra library's on the same rows: a spheroid rolled
    along arcs of changing curvature (angular rates that change direction and size)."""
    from ompl_rolling.kinematics import timing
    from ompl_rolling.kinematics.rolling import RollingState, roll_path

    from conftest import bottom_of

    pieces = [[0.0, 0.12, 6.0], [0.72, 0.2, -9.0], [-1.08, 0.15, 0.0], [-1.08, 0.1, 14.0]]
    path = roll_path(spheroid, RollingState.of(bottom_of(spheroid), [0.0, 0.0], 0.3), pieces, max_step=0.003)
    R = path.poses()[0]
    ours = time_samples(path.s, R, pieces, limits)
    monkeypatch.setattr(timing, "speed_profile", _toppra_profile)
    theirs = time_samples(path.s, R, pieces, limits)
    assert ours[-1] == pytest.approx(theirs[-1], rel=1e-6)
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-6 * theirs[-1])


def test_the_motion_stops_at_every_corner_and_nowhere_else():
    s, R = rolled_straight(1.0)
    # Two pieces with a heading jump: two rest-to-rest profiles of half the length each.
    limits = ExecutionLimits(0.1, 0.5)
    pieces = [[0.0, 0.5, 0.0], [1.0, 0.5, 0.0]]
    assert list(corner_lengths(pieces)) == [0.5]
    t = time_samples(s, R, pieces, limits)
    assert t[-1] == pytest.approx(2 * bang_coast_bang(0.5, 0.1, 0.5), rel=1e-4)
    # Pieces in one direction (no heading jump): no stop.
    assert corner_lengths([[0.0, 0.5, 0.0], [0.0, 0.5, 0.0]]).size == 0
    t = time_samples(s, R, [[0.0, 0.5, 0.0], [0.0, 0.5, 0.0]], limits)
    assert t[-1] == pytest.approx(bang_coast_bang(1.0, 0.1, 0.5), rel=1e-4)


@pytest.mark.parametrize("field,limits", [("max_speed", (0.0, 1.0)), ("max_accel", (1.0, -1.0)),
                                          ("max_angular_speed", (1.0, 1.0, math.inf))])
def test_bad_limits_are_refused_naming_the_field(field, limits):
    with pytest.raises(InvalidInputError, match=field):
        ExecutionLimits(*limits)


def finite_difference_limits(t, contact, R):
    """(speed, acceleration, angular speed, angular acceleration): the largest of each, from
    differences of the samples alone (interval means; accelerations between interval midpoints)."""
    dt = np.diff(t)
    moving = dt > 0
    velocity = np.diff(contact, axis=0)[moving] / dt[moving, None]
    omega = Rotation.from_matrix(np.einsum("mij,mkj->mik", R[1:], R[:-1])).as_rotvec()[moving] / dt[moving, None]
    mid = (0.5 * (t[:-1] + t[1:]))[moving]
    accel = np.linalg.norm(np.diff(velocity, axis=0), axis=1) / np.diff(mid)
    angular_accel = np.linalg.norm(np.diff(omega, axis=0), axis=1) / np.diff(mid)
    return (np.linalg.norm(velocity, axis=1).max(), accel.max(), np.linalg.norm(omega, axis=1).max(),
            angular_accel.max())


def test_a_planned_spheroid_motion_keeps_every_limit(tmp_path):
    """A plan of the paper's spheroid, timed by the command line with all four limits: its file
    holds the times, and differences of its samples stay within the limits (accelerations to
    1 %, the error of differencing), slowing to a stop at every corner."""
    task = tmp_path / "spheroid.yaml"  # a free-space pair, steered without the shortening: it has a corner
    task.write_text((ROOT / "configs/bench/free_space/free_spheroid_00.yaml").read_text().replace(
        "planner: {global: RRTConnect, time: 4.0, seed: 1}",
        "planner: {global: RRTConnect, time: 20.0, seed: 1, direct: false, optimize: false}"))
    out = tmp_path / "timed.npz"
    limits = {"max_speed": 0.2, "max_accel": 0.4, "max_angular_speed": 1.5, "max_angular_accel": 6.0}
    argv = ["plan", str(task), "--out", str(out), "--no-figure", "--json"]
    for name, value in limits.items():
        argv += ["--" + name.replace("_", "-"), str(value)]
    assert cli_main(argv) == 0
    data = read_trajectory(out)
    assert data.time is not None and data.time[0] == 0.0 and np.all(np.diff(data.time) >= 0)
    assert data.stats["execution_time"] == pytest.approx(data.time[-1])
    assert data.stats["execution_limits"] == limits
    speed, accel, angular_speed, angular_accel = finite_difference_limits(data.time, data.contact, data.R)
    assert speed <= limits["max_speed"] * (1 + 1e-6)
    assert angular_speed <= limits["max_angular_speed"] * (1 + 1e-6)
    assert accel <= limits["max_accel"] * 1.01
    assert angular_accel <= limits["max_angular_accel"] * 1.01
    # Some limit is met somewhere (the profile is not needlessly slow).
    assert max(speed / limits["max_speed"], angular_speed / limits["max_angular_speed"]) > 0.99
    # At a corner the speed is that of one sample spacing's braking: v ≤ √(2 A Δs).
    corners = [int(np.argmin(np.abs(data.s - c))) for c in corner_lengths(data.segments)]
    assert len(corners) > 0
    dt = np.diff(data.time)
    spacing = np.diff(data.s)
    for k in corners:
        for j in (k - 1, k):
            assert spacing[j] / dt[j] <= math.sqrt(2 * limits["max_accel"] * spacing[j]) * 1.01
    # The timed file still verifies.
    assert cli_main(["verify", str(out), "--task", str(task), "--quiet"]) == 0


def test_the_task_file_gives_the_limits_and_the_flags_override_them(tmp_path, capsys):
    text = (ROOT / "configs/bench/free_space/free_sphere_00.yaml").read_text()
    task = tmp_path / "ball.yaml"
    task.write_text(text + "execution: {max_speed: 0.05, max_accel: 0.2}\n")
    assert load_task(task).execution == ExecutionLimits(0.05, 0.2)
    out = tmp_path / "ball.json"
    assert cli_main(["plan", str(task), "--out", str(out), "--no-figure", "--json", "--max-speed", "0.1"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["execution_limits"] == {"max_speed": 0.1, "max_accel": 0.2}
    assert summary["execution_time"] == pytest.approx(read_trajectory(out).time[-1])
    # Default limits when neither gives them, and the summary line says how long it executes.
    assert cli_main(["plan", str(ROOT / "configs/bench/free_space/free_sphere_00.yaml"), "--out", str(out),
                     "--no-figure"]) == 0
    assert "executes in" in capsys.readouterr().out


@pytest.mark.parametrize("section,message", [
    ("execution: {max_speed: 0.1}", "execution.max_accel: missing required field"),
    ("execution: {max_speed: 0.1, max_accel: 0}", "execution.max_accel: expected a positive number"),
    ("execution: {max_speed: 0.1, max_accel: 1, max_jerk: 3}", "execution.max_jerk: unknown key"),
])
def test_a_bad_execution_section_names_its_field(tmp_path, section, message):
    task = tmp_path / "ball.yaml"
    task.write_text((ROOT / "configs/bench/free_space/free_sphere_00.yaml").read_text() + section + "\n")
    with pytest.raises(TaskError, match=message):
        load_task(task)


@pytest.mark.parametrize("flag,value,reason", [
    ("--max-speed", "0", "expected a positive number"), ("--max-accel", "-2", "expected a positive number"),
    ("--max-angular-speed", "nan", "expected a finite number"), ("--max-angular-accel", "inf", "expected a finite number"),
    ("--max-speed", "2e6", "expected a magnitude of at most 1e+06")])
def test_a_bad_limit_flag_exits_2_naming_it_before_planning(tmp_path, capsys, flag, value, reason):
    task = ROOT / "configs/bench/free_space/free_sphere_00.yaml"
    out = tmp_path / "x.json"
    assert cli_main(["plan", str(task), "--out", str(out), flag, value]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"ompl-rolling: error: {flag}: {reason}") and "\n" not in err
    assert not out.exists() and "planning" not in err
