"""A user's own surface named in a task file (``shape: parametric``), and the other ways of
giving an orientation (axis and angle, yaw; quaternions a little off unit length)."""

from __future__ import annotations

import json
import math
import shutil
import warnings

import numpy as np
import pytest

from conftest import ROOT
from ompl_rolling.cli import main as cli_main
from ompl_rolling.errors import InputWarning
from ompl_rolling.geometry.surface import ParametricSurface
from ompl_rolling.kinematics.pose import quaternion_to_matrix, rotation_angle
from ompl_rolling.task import TaskError, load_task, parse_task

#: The goal is where rolling 0.18 m straight at heading 0.6 rad leaves the egg (8 digits): one
#: maneuver, found at once. What is tested here is a user's module through the command line; the
#: search on a user's chart is the custom-surface example's (tests/test_examples_and_cli.py).
EGG_TASK = """\
object: {shape: parametric, module: egg.py, function: egg, parameters: {radius: 0.06, half_length: 0.08}}
workspace: {bounds: {x: [-0.5, 0.5], y: [-0.5, 0.5]}}
start: {orientation: {axis: [0, 1, 0], angle: 1.5707963}, contact: [0.0, 0.0]}
goal: {orientation: [-0.41343487, 0.66522009, -0.38480059, -0.48834655], contact: [0.14856041, 0.10163565]}
planner: {global: RRTConnect, time: 30.0, seed: 1}
"""


@pytest.fixture
def egg_task(tmp_path):
    folder = tmp_path / "tasks"
    folder.mkdir()
    shutil.copy(ROOT / "configs/egg.py", folder / "egg.py")
    (folder / "egg.yaml").write_text(EGG_TASK)
    return folder / "egg.yaml"


def test_the_egg_task_of_configs_loads():
    task = load_task(ROOT / "configs/egg.yaml")
    assert isinstance(task.surface, ParametricSurface)
    assert task.surface.description["function"] == "egg"


def test_plan_verify_animate_and_bench_a_users_surface(tmp_path, egg_task, capsys):
    out = tmp_path / "egg.json"
    assert cli_main(["plan", str(egg_task), "--out", str(out), "--no-figure", "--quiet"]) == 0
    recorded = json.loads(out.read_text())["object"]
    assert recorded["shape"] == "parametric" and recorded["module"] == "egg.py" and recorded["function"] == "egg"
    assert recorded["parameters"] == {"radius": 0.06, "half_length": 0.08} and len(recorded["sha256"]) == 64
    assert cli_main(["verify", str(out), "--task", str(egg_task), "--quiet"]) == 0
    assert cli_main(["animate", str(out), "--task", str(egg_task), "-o", str(tmp_path / "egg.png")]) == 0
    # Without its task the object cannot be drawn (no code is run from a trajectory file's say-so).
    capsys.readouterr()
    assert cli_main(["animate", str(out), "-o", str(tmp_path / "x.png")]) == 2
    assert "parametric: egg of egg.py" in capsys.readouterr().err
    # An edited module is another object: its old trajectories are refused, not checked as its.
    module = egg_task.parent / "egg.py"
    module.write_text(module.read_text() + "\n# edited\n")
    assert cli_main(["verify", str(out), "--task", str(egg_task), "--quiet"]) == 2
    assert "made for another object" in capsys.readouterr().err
    module.write_text(module.read_text().replace("\n# edited\n", ""))
    assert cli_main(["bench", str(egg_task), "--out", str(tmp_path / "bench"), "--runs", "1",
                     "--planners", "LocalLocal-pair", "--quiet"]) == 0
    assert "| egg | LocalLocal-pair | 1/1 |" in (tmp_path / "bench/report.md").read_text()


@pytest.mark.parametrize("edit,field,reason", [
    ({"module": "../egg.py"}, "object.module", "expected a file in the task's folder"),
    ({"module": "/etc/passwd.py"}, "object.module", "expected a file in the task's folder"),
    ({"module": "missing.py"}, "object.module", "no such file"),
    ({"module": "egg.txt"}, "object.module", "expected the name of a Python file"),
    ({"function": "omelette"}, "object.function", "egg.py has no function of that name"),
    ({"function": "not a name"}, "object.function", "expected the name of a function"),
    ({"parameters": {"radius": -1.0}}, "object.function", "calling it raised ValueError: radius must be a positive"),
    ({"parameters": {"yolk": 1.0}}, "object.function", "calling it raised TypeError"),
    ({"parameters": [1, 2]}, "object.parameters", "expected a mapping of keyword arguments"),
    ({"function": "not_a_surface"}, "object.function", "expected it to return a Surface"),
    ({"module": "broken.py"}, "object.module", "importing it raised ZeroDivisionError"),
])
def test_a_bad_users_surface_is_refused_in_one_line(tmp_path, edit, field, reason):
    shutil.copy(ROOT / "configs/egg.py", tmp_path / "egg.py")
    (tmp_path / "egg.py").write_text((tmp_path / "egg.py").read_text() + "\n\ndef not_a_surface():\n    return 42\n")
    (tmp_path / "broken.py").write_text("x = 1 / 0\n")
    (tmp_path / "egg.txt").write_text("")
    obj = {"shape": "parametric", "module": "egg.py", "function": "egg", **edit}
    mapping = {"object": obj, "workspace": {"bounds": {"x": [-1, 1], "y": [-1, 1]}},
               "start": {"orientation": [0, 0, 0, 1], "contact": [0, 0]},
               "goal": {"orientation": [0, 0, 0, 1], "contact": [0.1, 0]}}
    with pytest.raises(TaskError) as info:
        parse_task(mapping, base_dir=tmp_path / "sub" if edit.get("module") == "../egg.py" else tmp_path)
    message = str(info.value)
    assert info.value.field == field and reason in message and "\n" not in message


BALL = {"object": {"shape": "sphere", "radius": 0.1}, "workspace": {"bounds": {"x": [-1, 1], "y": [-1, 1]}},
        "goal": {"orientation": [0, 0, 0, 1], "contact": [0.3, 0.0]}}


def start_rotation(orientation):
    return parse_task({**BALL, "start": {"orientation": orientation, "contact": [0.0, 0.0]}}).start_pose[0]


def test_orientations_as_axis_and_angle_or_yaw_are_the_quaternions_rotations():
    half = math.sqrt(0.5)
    quarter_about_z = quaternion_to_matrix([0, 0, half, half])
    assert rotation_angle(start_rotation({"yaw": math.pi / 2}), quarter_about_z) < 1e-12
    assert rotation_angle(start_rotation({"axis": [0, 0, 2], "angle": math.pi / 2}), quarter_about_z) < 1e-12
    tilted = start_rotation({"axis": [1, 1, 0], "angle": 0.3})
    np.testing.assert_allclose(tilted @ np.array([1.0, 1.0, 0.0]), [1.0, 1.0, 0.0], atol=1e-12)  # its axis stays
    assert rotation_angle(tilted, np.eye(3)) == pytest.approx(0.3)


@pytest.mark.parametrize("orientation,field,reason", [
    ({"axis": [0, 0, 0], "angle": 1.0}, "start.orientation.axis", "expected a non-zero axis"),
    ({"axis": [0, 0, 1]}, "start.orientation.angle", "missing required field"),
    ({"yaw": "north"}, "start.orientation.yaw", "expected a number"),
    ({"yaw": 1.0, "pitch": 2.0}, "start.orientation.pitch", "unknown key"),
    ("up", "start.orientation", "expected a quaternion [x, y, z, w], {axis: [x, y, z], angle: a} or {yaw: a}"),
    ([0, 0, 0.68, 0.9], "start.orientation", "expected a unit quaternion [x, y, z, w] (its length is 1.128"),
])
def test_a_bad_orientation_names_its_field(orientation, field, reason):
    with pytest.raises(TaskError) as info:
        start_rotation(orientation)
    assert info.value.field == field and reason in str(info.value)


def test_a_quaternion_slightly_off_unit_length_is_normalised_with_a_warning(tmp_path, capsys):
    four_decimals = [0, 0, 0.7071, 0.7071]  # length 0.99999041
    with pytest.warns(InputWarning, match=r"start.orientation: a quaternion of length 0.99999041, normalised"):
        R = start_rotation(four_decimals)
    assert rotation_angle(R, quaternion_to_matrix([0, 0, math.sqrt(0.5), math.sqrt(0.5)])) < 1e-12
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # eight digits: no warning
        start_rotation([0, 0, 0.70710678, 0.70710678])
    # The command line prints it as one line.
    task = tmp_path / "ball.yaml"
    task.write_text("object: {shape: sphere, radius: 0.1}\nworkspace: {bounds: {x: [-1, 1], y: [-1, 1]}}\n"
                    "start: {orientation: [0, 0, 0.7071, 0.7071], contact: [0, 0]}\n"
                    "goal: {orientation: [0, 0, 0.7071068, 0.7071068], contact: [0.3, 0]}\n")
    assert cli_main(["plan", str(task), "--out", str(tmp_path / "x.json"), "--no-figure", "--quiet"]) == 0
    err = capsys.readouterr().err
    assert f"ompl-rolling: warning: {task}: start.orientation: a quaternion of length 0.99999041" in err
    assert len([line for line in err.splitlines() if "warning" in line]) == 1


def test_a_module_is_run_as_a_module_and_recorded_by_its_plain_path(tmp_path):
    """A dataclass with postponed annotations needs its module in sys.modules while it runs;
    ``./egg.py`` and ``egg.py`` are one file, recorded alike."""
    (tmp_path / "shapes").mkdir()
    (tmp_path / "shapes/ball.py").write_text(
        "from __future__ import annotations\nfrom dataclasses import dataclass\n"
        "from ompl_rolling.geometry.surface import Sphere\n\n"
        "@dataclass\nclass Size:\n    radius: float\n\n"
        "def ball(radius: float = 0.1) -> Sphere:\n    return Sphere(Size(radius).radius)\n")
    descriptions = []
    for spelling in ("./shapes/ball.py", "shapes/ball.py", "shapes/../shapes/ball.py"):
        task = parse_task({**BALL, "object": {"shape": "parametric", "module": spelling, "function": "ball"},
                           "start": {"orientation": (0, 0, 0, 1), "contact": [0.0, 0.0]}}, base_dir=tmp_path)
        descriptions.append(task.surface.description)
    assert descriptions[0]["module"] == "shapes/ball.py" and descriptions[0] == descriptions[1] == descriptions[2]


def test_a_module_reached_through_a_link_out_of_the_folder_is_refused(tmp_path):
    outside = tmp_path / "elsewhere"
    outside.mkdir()
    shutil.copy(ROOT / "configs/egg.py", outside / "egg.py")
    folder = tmp_path / "task"
    folder.mkdir()
    (folder / "egg.py").symlink_to(outside / "egg.py")
    (folder / "lib").symlink_to(outside, target_is_directory=True)
    for module in ("egg.py", "lib/egg.py"):
        with pytest.raises(TaskError, match="expected a file in the task's folder"):
            parse_task({**BALL, "object": {"shape": "parametric", "module": module, "function": "egg"},
                        "start": {"orientation": [0, 0, 0, 1], "contact": [0.0, 0.0]}}, base_dir=folder)


def test_a_sweep_knows_its_tasks_by_the_files_they_name_too(egg_task):
    """bench --resume refuses a sweep whose task changed: editing the user's module changes it."""
    from ompl_rolling.benchmark.journal import _digest

    before = _digest(str(egg_task))
    assert _digest(str(egg_task)) == before
    module = egg_task.parent / "egg.py"
    module.write_text(module.read_text() + "\n# edited\n")
    assert _digest(str(egg_task)) != before
