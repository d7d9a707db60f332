"""The JSON Schema of task files (``ompl-rolling schema``), made from the format's one
definition (ompl_rolling.task_format) that the parser takes its keys from."""

from __future__ import annotations

import contextlib
import io
import json

import jsonschema
import pytest
import yaml

from conftest import ROOT
from ompl_rolling.cli import main as cli_main
from ompl_rolling.planning.planner import available_global_planners
from ompl_rolling.task import TaskError, load_task

BAD = sorted((ROOT / "tests/data/bad_tasks").glob("*.yaml"))
#: Bad files only the parser can refuse: the task's geometry, files, ordered bounds, NaN (no
#: JSON number, and no schema bound refuses it), unit quaternions, sizes below a micrometre.
PARSER_ONLY = {"bounds_x_reversed", "bounds_y_empty", "impossible_chart_u_outside_domain", "impossible_goal_in_cylinder",
               "impossible_goal_in_wall", "impossible_goal_outside_bounds",
               "impossible_start_in_box", "impossible_too_tall_for_ceiling", "mesh_file_not_a_mesh",
               "mesh_missing_file", "nan_box_yaw", "nan_quaternion", "nan_semi_axis", "quaternion_not_unit_goal",
               "quaternion_zero_start", "size_sphere_tiny"}


@pytest.fixture(scope="module")
def validator(tmp_path_factory):
    out = tmp_path_factory.mktemp("schema") / "task.schema.json"
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        assert cli_main(["schema"]) == 0
    out.write_text(printed.getvalue())
    schema = json.loads(out.read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    assert schema["properties"]["planner"]["properties"]["global"]["enum"] == available_global_planners()
    return jsonschema.Draft202012Validator(schema)


def test_every_task_of_the_project_is_valid(validator):
    tasks = sorted(ROOT.glob("configs/**/*.yaml"))
    assert len(tasks) > 40
    for path in tasks:
        errors = [e.message for e in validator.iter_errors(yaml.safe_load(path.read_text()))]
        assert not errors, (path, errors)


@pytest.mark.parametrize("path", [p for p in BAD if not p.stem.startswith("yaml_")], ids=lambda p: p.stem)
def test_the_schema_refuses_every_bad_file_but_what_only_the_parser_can_check(validator, path):
    with pytest.raises(TaskError):
        load_task(path)  # the parser refuses them all, in one line (test_bad_tasks)
    refused = any(True for _ in validator.iter_errors(yaml.safe_load(path.read_text())))
    assert refused == (path.stem not in PARSER_ONLY)


def test_the_schema_names_the_keys_the_parser_takes(validator, tmp_path):
    """A key the schema allows is one the parser takes, and one it does not is an unknown key to both."""
    text = (ROOT / "configs/bench/free_space/free_sphere_00.yaml").read_text()
    extra = {"execution: {max_speed: 0.2, max_accel: 1.0, max_angular_speed: 3.0}": True,
             "execution: {max_speed: 0.2, max_accel: 1.0, max_jerk: 3.0}": False,
             "planner: {global: RRTConnect, local: {loops: lobe, size_loops: false}, max_step: 0.002}": True,
             "planner: {global: RRTConnect, local: {lobes: 2}}": False}
    for line, accepted in extra.items():
        task = tmp_path / "t.yaml"
        task.write_text("\n".join(x for x in text.splitlines() if not x.startswith("planner")) + "\n" + line + "\n")
        assert (not list(validator.iter_errors(yaml.safe_load(task.read_text())))) == accepted, line
        if accepted:
            load_task(task)
        else:
            with pytest.raises(TaskError, match="unknown key"):
                load_task(task)
