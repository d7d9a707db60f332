"""Tasks that need the whole surface, through the poles of an object's first chart (its atlas's
other charts take over there): a ball rolled straight for one revolution, the paper's spheroid
rolled on its rim through a full turn, an egg tumbling end over end between walls closer than
its length, and a start at a pole of the first chart. Each plan is exact and passes the
first-principles verifier; where the contact went is read off the verified poses (the body
point at the plane contact), not off the planner's chart coordinates."""

import math

import numpy as np
import pytest

from conftest import ROOT

from ompl_rolling.geometry._kernels import SWITCH_DEPTH
from ompl_rolling.planning import RollingSetup
from ompl_rolling.task import load_task, parse_task
from ompl_rolling.trajectory import read_trajectory

TASKS = ROOT / "configs" / "anywhere"


def planned(name: str):
    task = load_task(TASKS / f"{name}.yaml")
    setup = RollingSetup.from_task(task)
    plan = setup.solve(time=task.planner.time, seed=task.planner.seed)
    assert plan.status == "exact", plan.summary()
    report = setup.verify(plan)
    assert report.ok, report
    return task, plan


def body_contacts(plan) -> np.ndarray:
    """The body point at the plane contact of every sample, from the poses: Rᵀ((x, 0) − t)."""
    R, t = plan.poses()
    world = np.concatenate([plan.x, np.zeros((len(plan.x), 1))], axis=1)
    return np.einsum("mji,mj->mi", R, world - t)


def closest(points: np.ndarray, target) -> float:
    return float(np.min(np.linalg.norm(points - np.asarray(target, dtype=float), axis=1)))


def test_a_ball_rolls_straight_through_one_revolution():
    task, plan = planned("ball_full_turn")
    r = task.surface.radius
    assert plan.stats["rolled_length"] == pytest.approx(2 * math.pi * r, abs=1e-6)  # the straight line
    assert plan.stats["maneuvers"] == 1 and plan.stats["corners"] == 0
    contacts = body_contacts(plan)
    np.testing.assert_allclose(np.linalg.norm(contacts, axis=1), r, atol=1e-12)
    # A great circle through both poles of the first chart (the ends of body x), in other charts there.
    assert closest(contacts, [r, 0, 0]) < 1e-3 and closest(contacts, [-r, 0, 0]) < 1e-3
    assert len(set(plan.charts.tolist())) > 1


def test_the_spheroid_rolls_on_its_rim_through_a_full_turn():
    task, plan = planned("spheroid_rim_turn")
    a = task.surface.semi_axes[0]
    assert plan.stats["rolled_length"] == pytest.approx(2 * math.pi * a, abs=1e-6)
    contacts = body_contacts(plan)
    assert np.max(np.abs(contacts[:, 2])) < 1e-9  # on the equator all the way: a wheel
    for pole in ([a, 0, 0], [-a, 0, 0]):  # the poles of its first chart are on the equator
        assert closest(contacts, pole) < 1e-3


def test_an_egg_tumbles_end_over_end_between_walls_closer_than_its_length():
    task, plan = planned("egg_tumble")
    a, _, c = task.surface.semi_axes
    assert 2 * c > 0.11 > 2 * a  # longer than the gap between the walls, narrower than it
    contacts = body_contacts(plan)
    assert closest(contacts, [0, 0, c]) < 1e-3 and closest(contacts, [0, 0, -c]) < 1e-3  # over both ends
    assert plan.stats["rolled_length"] < 1.01 * 0.3520316  # one meridian of the egg


def test_a_body_resting_on_a_pole_of_its_first_chart_is_a_task_like_any():
    """A triaxial ellipsoid resting on an end of its longest axis (its first chart's pole) was an
    impossible task; it is planned in a chart of the atlas that has both contacts inside."""
    task = parse_task({"object": {"shape": "ellipsoid", "semi_axes": [0.12, 0.09, 0.06]},
                       "workspace": {"bounds": {"x": [-1, 1], "y": [-1, 1]}},
                       "start": {"orientation": [0, 0, 0, 1], "contact": [0.0, 0.0]},
                       "goal": {"orientation": [0, -0.7071068, 0, 0.7071068], "contact": [0.3, 0.0]}})
    assert task.surface.chart_index != 0
    for state in (task.start, task.goal):
        assert task.surface.domain.depth(state.u) >= SWITCH_DEPTH


def test_a_start_at_a_pole_of_the_first_chart(tmp_path):
    task, plan = planned("spheroid_from_its_pole")
    first = task.surface.atlas[0]
    assert task.surface is not first  # planned in another chart of the atlas
    np.testing.assert_allclose(body_contacts(plan)[0], [0.15, 0.0, 0.0], atol=1e-6)  # (the angle has 8 digits)
    assert first.domain.contains(first.support_chart([0.0, 0.0, -1.0]))  # (the goal rests flat)
    # The trajectory file (each kind) says which chart its u are of, and its poses are theirs.
    from ompl_rolling.kinematics.pose import state_to_pose
    for name in ("pole.json", "pole.npz"):
        data = read_trajectory(plan.save(tmp_path / name))
        np.testing.assert_array_equal(data.chart, plan.charts)
        R, t = state_to_pose(first, data.u, data.contact, data.psi, data.chart)
        np.testing.assert_allclose(R, data.R, atol=1e-12)
        np.testing.assert_allclose(t, data.t, atol=1e-12)


def test_a_users_egg_given_as_an_atlas_tumbles_over_both_ends(tmp_path, capsys):
    """A task file whose module returns an atlas of three user charts (configs/egg.py:
    egg_atlas): the egg rolls end over end through its end charts, and the command line plans and
    verifies it from the trajectory file, whichever chart its samples are of."""
    from ompl_rolling.cli import main as cli_main

    path = ROOT / "configs" / "egg_end_over_end.yaml"
    task = load_task(path)
    assert len(task.surface.atlas) == 3
    setup = RollingSetup.from_task(task)
    plan = setup.solve(time=task.planner.time, seed=task.planner.seed)
    assert plan.status == "exact" and setup.verify(plan).ok, plan.summary()
    assert plan.stats["rolled_length"] == pytest.approx(0.35294124, abs=1e-6)  # one meridian, straight
    assert {1, 2} <= set(plan.charts.tolist())  # through both end charts
    contacts = body_contacts(plan)
    assert closest(contacts, [0, 0, 0.07]) < 1e-3 and closest(contacts, [0, 0, -0.07]) < 1e-3
    out = tmp_path / "egg.json"
    assert cli_main(["plan", str(path), "--out", str(out), "--no-figure", "--quiet"]) == 0
    assert cli_main(["verify", str(out), "--task", str(path), "--quiet"]) == 0
    assert read_trajectory(out).object["function"] == "egg_atlas"
