"""Bad task files (tests/data/bad_tasks/*.yaml), each bad in one way, through the API and the CLI.

For every file: ``load_task`` raises :class:`TaskError` (a ``ValueError``) with a one-line
message naming the file, the field path and the value as printed; and ``ompl-rolling plan``
exits 2 with one line on stderr, no traceback and no trajectory written. A test makes sure
every file in the folder is in the table. Then bad command-line values for ``plan`` and
``verify``.

(tests/test_task.py checks the same rules on edited mappings and inline texts; the files
here are different cases, and they also go through the command line.)

Entries marked ``bug=...`` are known defects of the package, kept as strict xfails so
they turn into failures the day they are fixed (then remove the mark).
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from conftest import free_ball_task, run_concurrently
from ompl_rolling.cli import main as cli_main
from ompl_rolling.task import TaskError, load_task

ROOT = Path(__file__).resolve().parents[1]
FOLDER = Path(__file__).resolve().parent / "data" / "bad_tasks"


@dataclass(frozen=True)
class Bad:
    fragments: tuple[str, ...]  # must all be in the message (field path, reason, value as printed)
    bug: str | None = None  # a known defect: the checks are strict xfails
    hang: bool = False  # may hang: run in a subprocess with a timeout
    api_only: bool = False  # the bug is in load_task only: the CLI already refuses the file properly


def bad(*fragments, bug=None, hang=False, api_only=False):
    return Bad(tuple(fragments), bug, hang, api_only)


#: file name → what its error message must contain.
TABLE = {
    # ---- malformed YAML, not a mapping
    "yaml_tab_indent.yaml": bad("yaml: malformed YAML at line 4, column 1", r"'\t'",
                                "(got 'bounds: {x: [-1, 1], y: [-1, 1]}')"),
    "yaml_unclosed_bracket.yaml": bad("yaml: malformed YAML at line 4, column 33",
                                      "(got 'bounds: {x: [-1, 1, y: [-1, 1]}')"),
    "yaml_duplicate_nested_key.yaml": bad("yaml: malformed YAML at line 2, column 38: duplicate key 'radius'",
                                          "(got 'object: {shape: sphere, radius: 0.1, radius: 0.2}')"),
    # PyYAML's context names where the quote opened (the problem is at the end of the file).
    "yaml_unclosed_quote.yaml": bad("yaml: malformed YAML", "quoted scalar", "at line 2, column 17",
                                    "(got 'object: {shape: \"sphere, radius: 0.1}')"),
    "yaml_control_character.yaml": bad("yaml: malformed YAML at line 2", "#x0007", "(got 'object: {shape: sphere"),
    "yaml_deeply_nested.yaml": bad("yaml: malformed YAML at line 7", "nest"),
    # A 775-byte alias bomb (10**9 strings): refused while composing, before anything is built or printed.
    "yaml_alias_bomb.yaml": bad("yaml: malformed YAML at line 2", "aliases expand", hang=True),
    "not_a_mapping_scalar.yaml": bad("task: expected a mapping", "(got 'just some text')"),
    "not_a_mapping_list_of_tasks.yaml": bad("task: expected a mapping", "(got [{'object': {'shape': 'sphere'"),
    # ---- unknown keys at every level
    "unknown_key_top.yaml": bad("goals: unknown key (expected: object, workspace, start, goal, tolerance, planner, execution)",
                                "'contact': [0.5, 0.0]"),
    "unknown_key_object.yaml": bad("object.radius: unknown key (expected: shape, semi_axes)", "(got 0.1)"),
    "unknown_key_workspace.yaml": bad("workspace.obstacle: unknown key (expected: bounds, obstacles)",
                                      "(got [{'type': 'box'"),
    "unknown_key_bounds.yaml": bad("workspace.bounds.X: unknown key (expected: x, y)", "(got [-1, 1])"),
    "unknown_key_obstacle.yaml": bad("workspace.obstacles[1].size: unknown key", "(got [0.1, 0.1, 0.2])"),
    "unknown_key_start.yaml": bad("start.quaternion: unknown key (expected: orientation, contact)",
                                  "(got [0, 0, 0, 1])"),
    "unknown_key_tolerance.yaml": bad("tolerance.angle: unknown key (expected: position, orientation)",
                                      "(got 0.001)"),
    "unknown_key_planner.yaml": bad("planner.timeout: unknown key", "(got 5.0)"),
    "unknown_key_planner_local.yaml": bad("planner.local.neighborhood: unknown key "
                                          "(expected: mode, quanta, neighbourhood, loops, size_loops)", "(got 0.16)"),
    # ---- missing required fields
    "missing_workspace.yaml": bad("workspace: missing required field", "(got ['goal', 'object', 'start'])"),
    "missing_start.yaml": bad("start: missing required field", "(got ['goal', 'object', 'workspace'])"),
    "missing_bounds_y.yaml": bad("workspace.bounds.y: missing required field", "(got ['x'])"),
    "missing_sphere_radius.yaml": bad("object.radius: missing required field", "(got ['shape'])"),
    "missing_obstacle_type.yaml": bad("workspace.obstacles[0].type: missing required field",
                                      "(got ['center', 'size'])"),
    "missing_cylinder_height.yaml": bad("workspace.obstacles[0].height: missing required field",
                                        "(got ['center', 'radius', 'type'])"),
    "missing_halfspace_offset.yaml": bad("workspace.obstacles[0].offset: missing required field",
                                         "(got ['normal', 'type'])"),
    "missing_goal_contact.yaml": bad("goal.contact: missing required field", "(got ['orientation'])"),
    # ---- wrong types
    "type_radius_with_unit.yaml": bad("object.radius: expected a number", "(got '10 cm')"),
    "type_radius_huge_integer.yaml": bad("object.radius: expected a magnitude of at most 1e+06", "(got 1000000"),
    "type_bounds_list.yaml": bad("workspace.bounds: expected a mapping with keys x, y", "(got [[-1, 1], [-1, 1]])"),
    "type_workspace_list.yaml": bad("workspace: expected a mapping with keys bounds", "(got [{'bounds':"),
    "type_time_bool.yaml": bad("planner.time: expected a number", "(got True)"),
    "type_tolerance_string.yaml": bad("tolerance: expected a mapping", "(got 'tight')"),
    "type_contact_mapping.yaml": bad("start.contact: expected a list of 2 numbers", "(got {'x': 0.0, 'y': 0.0})"),
    "type_semi_axes_bool.yaml": bad("object.semi_axes: expected a list of 3 finite numbers", "(got [0.15, True, 0.1])"),
    "type_halfspace_offset_list.yaml": bad("workspace.obstacles[0].offset: expected a number", "(got [0.5])"),
    "type_mesh_file_list.yaml": bad("workspace.obstacles[0].file: expected a file path", "(got ['rock.stl'])"),
    # ---- NaN and infinities
    "nan_semi_axis.yaml": bad("object.semi_axes: expected a list of 3 finite numbers", "(got [0.15, nan, 0.1])"),
    "nan_quaternion.yaml": bad("goal.orientation: expected a list of 4 finite numbers", "(got [0, 0, nan, 1])"),
    "nan_box_yaw.yaml": bad("workspace.obstacles[0].yaw: expected a finite number", "(got nan)"),
    "inf_bounds.yaml": bad("workspace.bounds.x: expected a list of 2 finite numbers", "(got [-inf, 1])"),
    "inf_planner_time.yaml": bad("planner.time: expected a finite number", "(got inf)"),
    "inf_tolerance.yaml": bad("tolerance.position: expected a finite number", "(got inf)"),
    # ---- sizes: negative, zero, tiny
    "size_sphere_radius_zero.yaml": bad("object.radius: expected a positive number", "(got 0)"),
    "size_sphere_tiny.yaml": bad("object.radius: expected sizes of at least 1e-06 m", "(got [1e-07])"),
    "size_semi_axis_negative.yaml": bad("object.semi_axes: expected 3 positive numbers", "(got [0.15, 0.15, -0.1])"),
    "size_box_zero.yaml": bad("workspace.obstacles[0].size: expected 3 positive numbers", "(got [0.2, 0.2, 0])"),
    "size_cylinder_radius_negative.yaml": bad("workspace.obstacles[0].radius: expected a positive number",
                                              "(got -0.05)"),
    "size_cylinder_height_zero.yaml": bad("workspace.obstacles[1].height: expected a positive number", "(got 0.0)"),
    "size_mesh_scale_zero.yaml": bad("workspace.obstacles[0].scale: expected a positive number", "(got 0)"),
    # ---- quaternions, tolerances, bounds
    "quaternion_zero_start.yaml": bad("start.orientation: expected a unit quaternion [x, y, z, w] (its length is 0)",
                                      "(got [0.0, 0.0, 0.0, 0.0])"),
    "quaternion_not_unit_goal.yaml": bad("goal.orientation: expected a unit quaternion [x, y, z, w] (its length is 1.12801)",
                                         "(got [0, 0, 0.68, 0.9])"),
    "tolerance_position_zero.yaml": bad("tolerance.position: expected a positive number", "(got 0)"),
    "tolerance_orientation_negative.yaml": bad("tolerance.orientation: expected a positive number", "(got -0.5)"),
    "bounds_x_reversed.yaml": bad("workspace.bounds.x: expected [lo, hi] with lo < hi", "(got [1.0, -1.0])"),
    "bounds_y_empty.yaml": bad("workspace.bounds.y: expected [lo, hi] with lo < hi", "(got [0.0, 0.0])"),
    # ---- planner
    "planner_unknown_name.yaml": bad("planner.global: unknown planner; available: ", "'RRTsharp'"),
    "planner_time_negative.yaml": bad("planner.time: expected a positive number", "(got -5)"),
    "planner_seed_string.yaml": bad("planner.seed: expected a non-negative integer", "(got 'random')"),
    "planner_seed_negative.yaml": bad("planner.seed: expected a non-negative integer", "(got -7)"),
    "planner_seed_too_large.yaml": bad("planner.seed: expected a non-negative integer below 2**64",
                                       "18446744073709551616"),
    "planner_local_mode_bad.yaml": bad("planner.local.mode: expected one of tuned, paper", "(got 'exact')"),
    # ---- unknown shape or obstacle type, mesh files
    "unknown_shape.yaml": bad("object.shape: expected sphere, ellipsoid or parametric", "(got 'cone')"),
    # The unknown shape is the root cause, not its keys ({shape: cube, size: 0.2}).
    "unknown_shape_with_its_own_keys.yaml": bad("object.shape: expected sphere, ellipsoid or parametric", "'cube'"),
    "unknown_obstacle_type.yaml": bad("workspace.obstacles[1].type: expected one of box, halfspace, cylinder, mesh",
                                      "(got 'wall')"),
    "mesh_missing_file.yaml": bad("workspace.obstacles[0].file: no such file",
                                  # resolved against the task file's folder, not the working directory
                                  f"{os.sep}bad_tasks{os.sep}meshes{os.sep}no_such_rock.stl'"),
    "mesh_file_not_a_mesh.yaml": bad("workspace.obstacles[0].file: ", f"{os.sep}bad_tasks{os.sep}.'"),
    # ---- physically impossible
    "impossible_start_in_box.yaml": bad("start: start pose in collision with crate", "'contact': [0.0, 0.0]"),
    "impossible_goal_in_cylinder.yaml": bad("goal: goal pose in collision with obstacles[1] (cylinder)",
                                            "'contact': [0.3, 0.0]"),
    "impossible_goal_in_wall.yaml": bad("goal: goal pose in collision with north wall", "'contact': [0.0, 0.45]"),
    "impossible_too_tall_for_ceiling.yaml": bad(
        "workspace.obstacles[0]: the object is at least 0.2 m tall in every orientation",
        "under this ceiling at 0.15 m", "'offset': 0.15"),
    "impossible_goal_outside_bounds.yaml": bad(
        "goal.contact: contact outside the workspace bounds x in [-1.0, 1.0], y in [-1.0, 1.0]", "(got [1.25, 0.0])"),
    "impossible_chart_u_outside_domain.yaml": bad("goal.u: contact outside the chart domain", "(got [0.01, 1.0])"),
}

#: Seconds a hanging case may take in its subprocess (import ~2 s; a fixed loader is instant).
HANG_TIMEOUT = 20.0


def _param(name, kind):
    entry = TABLE[name]
    buggy = entry.bug and not (entry.api_only and kind == "cli")
    marks = [pytest.mark.xfail(strict=True, reason=f"bug: {entry.bug}")] if buggy else []
    return pytest.param(name, entry, marks=marks, id=f"{kind}-{name[:-5]}")


def check_message(message: str, path: Path, entry: Bad):
    assert "\n" not in message.strip(), f"not one line: {message!r}"
    assert len(message) < 500, message
    assert str(path) in message, f"the file is not named: {message!r}"
    for fragment in entry.fragments:
        assert fragment in message, f"{fragment!r} not in {message!r}"


_LOAD_IN_CHILD = """
import sys
from ompl_rolling.task import TaskError, load_task
try:
    load_task(sys.argv[1])
except TaskError as err:
    print(err)
    sys.exit(0)
sys.exit(7)  # loaded
"""


def test_every_file_in_the_folder_is_in_the_table():
    files = {p.name for p in FOLDER.iterdir()}
    assert files - set(TABLE) == set(), "untested files: add them to TABLE"
    assert set(TABLE) - files == set(), "TABLE names files that do not exist"
    assert len(files) >= 40


QUICK = sorted(n for n in TABLE if not TABLE[n].hang)
HANGING = sorted(n for n in TABLE if TABLE[n].hang)


def check_cli_result(code, err, path, out, entry):
    lines = [line for line in err.splitlines() if "leaked" not in line]  # nanobind's exit notices
    assert "Traceback" not in err
    assert code == 2, err
    assert len(lines) == 1 and lines[0].startswith("ompl-rolling: error: "), lines
    check_message(lines[0], path, entry)
    assert not out.exists() and not list(out.parent.iterdir()), "something was written"


@pytest.mark.parametrize("name, entry", [_param(n, "api") for n in QUICK])
def test_load_task_refuses_with_one_line_naming_field_and_value(name, entry):
    path = FOLDER / name
    with pytest.raises(TaskError) as err:
        load_task(str(path))
    assert isinstance(err.value, ValueError)
    check_message(str(err.value), path, entry)


@pytest.mark.parametrize("name, entry", [_param(n, "cli") for n in QUICK])
def test_cli_plan_exits_2_with_one_line_and_writes_nothing(name, entry, tmp_path, capsys):
    path = FOLDER / name
    out = tmp_path / "x.json"
    code = cli_main(["plan", str(path), "--out", str(out)])
    check_cli_result(code, capsys.readouterr().err, path, out, entry)


@pytest.mark.parametrize("name, entry", [_param(n, "api+cli") for n in HANGING])
def test_files_that_may_hang_are_refused_quickly(name, entry, tmp_path):
    """The same two checks, in two concurrent subprocesses that are killed after HANG_TIMEOUT."""
    path = FOLDER / name
    out = tmp_path / "x.json"
    (code, stdout, stderr), cli = run_concurrently(
        [[sys.executable, "-c", _LOAD_IN_CHILD, str(path)],
         [sys.executable, "-m", "ompl_rolling.cli", "plan", str(path), "--out", str(out)]], ROOT, HANG_TIMEOUT)
    assert code == 0, stderr[-2000:]
    check_message(stdout.strip(), path, entry)
    check_cli_result(cli[0], cli[2], path, out, entry)


def test_a_large_object_is_not_refused_for_a_default_it_did_not_give(tmp_path):
    """A sphere of radius 8e5 m (numbers up to 1e6 are allowed): its default neighbourhood,
    1.5 x the radius, is beyond the limit on numbers given, and must not be refused for it."""
    path = tmp_path / "big.yaml"
    path.write_text("object: {shape: sphere, radius: 800000}\n"
                    "workspace: {bounds: {x: [-1.0e6, 1.0e6], y: [-1.0e6, 1.0e6]}}\n"
                    "start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}\n"
                    "goal: {orientation: [0, 0, 0, 1], contact: [1000.0, 0.0]}\n")
    try:
        task = load_task(path)
    except TaskError as err:
        assert "neighbourhood" not in str(err), str(err)
    else:
        assert task.planner.local.neighbourhood == 1.5 * 800000


# --------------------------------------------------------------------------- command-line values

GOOD_TASK = free_ball_task([0.05, 0.0], (0, 0, 0, 1), time=5.0)


@pytest.fixture
def good_task(tmp_path):
    path = tmp_path / "good.yaml"
    path.write_text(GOOD_TASK)
    return path


def one_error_line(capsys):
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if "leaked" not in line]
    assert "Traceback" not in err
    assert len(lines) == 1 and lines[0].startswith("ompl-rolling: error: "), lines
    return lines[0]


class SetupBuilt(AssertionError):
    pass


@pytest.fixture
def no_setup(monkeypatch):
    """Building a RollingSetup (which compiles the numerical kernels, ~10 s in a fresh process)
    fails the test: bad command-line values must be refused before that."""
    from ompl_rolling.planning import RollingSetup

    def refuse(self, *args, **kwargs):
        raise SetupBuilt("a RollingSetup was built before the command-line values were checked")
    monkeypatch.setattr(RollingSetup, "__init__", refuse)


BAD_OPTIONS = [
    pytest.param(["--time", "-1"], ["--time", "-1"], id="time -1"),
    pytest.param(["--time", "nan"], ["--time", "nan"], id="time nan"),
    pytest.param(["--time", "0"], ["--time", "0"], id="time 0"),
    pytest.param(["--seed", "-3"], ["--seed", "-3"], id="seed -3"),
    pytest.param(["--seed", str(2**64)], ["--seed", str(2**64)], id="seed 2**64"),
]


@pytest.mark.parametrize("options, fragments", BAD_OPTIONS)
def test_cli_bad_time_or_seed_is_refused_in_one_line_before_any_setup(options, fragments, good_task, tmp_path,
                                                                      capsys, no_setup):
    out = tmp_path / "x.json"
    assert cli_main(["plan", str(good_task), "--out", str(out)] + options) == 2
    line = one_error_line(capsys)
    for fragment in fragments:
        assert fragment in line, line
    assert not out.exists()


@pytest.mark.parametrize("value", ["-1", "nan", "inf"])
def test_cli_bad_time_exits_2_with_one_line_when_quiet(value, good_task, tmp_path, capsys):
    """What works today (with --quiet, so the 'planning ...' line is not printed): exit 2, one line."""
    out = tmp_path / "x.json"
    assert cli_main(["plan", str(good_task), "--out", str(out), "--time", value, "--quiet"]) == 2
    line = one_error_line(capsys)
    assert "time" in line and value in line, line
    assert not out.exists()


def test_cli_time_that_is_not_a_number_is_a_usage_error(good_task, tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_:
        cli_main(["plan", str(good_task), "--out", str(tmp_path / "x.json"), "--time", "soon"])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and "argument --time: invalid float value: 'soon'" in err.splitlines()[-1]


def test_cli_nonexistent_task_file(tmp_path, capsys):
    missing = tmp_path / "nope.yaml"
    assert cli_main(["plan", str(missing), "--out", str(tmp_path / "x.json")]) == 2
    line = one_error_line(capsys)
    assert "task: no such file" in line and str(missing) in line
    assert not (tmp_path / "x.json").exists()
    assert cli_main(["verify", str(tmp_path / "t.json"), "--task", str(missing)]) == 2
    assert "trajectory: no such file" in one_error_line(capsys)  # checked first: it is the quicker


def test_cli_task_file_that_is_a_folder(tmp_path, capsys):
    assert cli_main(["plan", str(tmp_path), "--out", str(tmp_path / "x.json")]) == 2
    assert "cannot read the file" in one_error_line(capsys)


@pytest.mark.parametrize("content", ["", "not json {", '{"samples": "abc"}', '{"format": "x"}',
                                     '{"samples": [{"s": 0, "position": [0, 0, 0.1], "quaternion": [0, 0, 0, 0], '
                                     '"contact": [0, 0]}]}', b"\xff\xfe garbage", "[" * 100_000 + "]" * 100_000,
                                     '{"format": "ompl_rolling/trajectory-1", "samples": [{"s": 1' + "0" * 400 + '}]}'],
                         ids=["empty", "not-json", "samples-string", "no-samples", "zero-quaternion", "not-utf8",
                              "nested-too-deeply", "huge-integer"])
def test_cli_verify_unreadable_trajectory(content, good_task, tmp_path, capsys):
    trajectory = tmp_path / "t.json"
    trajectory.write_bytes(content if isinstance(content, bytes) else content.encode())
    assert cli_main(["verify", str(trajectory), "--task", str(good_task)]) == 2
    line = one_error_line(capsys)
    assert line.startswith("ompl-rolling: error: trajectory: ") and str(trajectory) in line, line


def test_cli_verify_nonexistent_trajectory(good_task, tmp_path, capsys):
    missing = tmp_path / "none.json"
    assert cli_main(["verify", str(missing), "--task", str(good_task)]) == 2
    line = one_error_line(capsys)
    assert "trajectory" in line and str(missing) in line, line


class TaskLoaded(AssertionError):
    pass


def test_cli_verify_reports_a_missing_trajectory_before_loading_the_task(good_task, tmp_path, capsys,
                                                                         monkeypatch):
    import ompl_rolling.task

    def refuse(*args, **kwargs):
        raise TaskLoaded("the task was loaded before the trajectory file was found missing")
    monkeypatch.setattr(ompl_rolling.task, "load_task", refuse)
    missing = tmp_path / "none.json"
    assert cli_main(["verify", str(missing), "--task", str(good_task)]) == 2
    assert str(missing) in one_error_line(capsys)


@pytest.mark.parametrize("where", ["a folder", "under a file"])
def test_cli_unusable_out_path_is_refused_before_planning(where, good_task, tmp_path, capsys, no_setup):
    out = tmp_path if where == "a folder" else good_task / "x.json"
    assert cli_main(["plan", str(good_task), "--out", str(out)]) == 2
    line = one_error_line(capsys)
    assert "out" in line and str(out) in line, line
