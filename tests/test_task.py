"""Task files: the documented format, defaults, and a clear one-line error for every bad input."""

import copy
import math

import numpy as np
import pytest
import trimesh
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ompl_rolling.errors import InputWarning
from ompl_rolling.geometry.surface import Ellipsoid, Sphere
from ompl_rolling.kinematics.pose import matrix_to_quaternion, quaternion_to_matrix, state_to_pose
from ompl_rolling.task import PlannerOptions, Task, TaskError, Tolerance, load_task, parse_task

#: The example of issue 4, verbatim.
EXAMPLE = """\
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}    # or {shape: sphere, radius: 0.1}
workspace:
  bounds: {x: [-0.3, 1.5], y: [-0.275, 0.275]}                # region for the plane contact point
  obstacles:
    - {type: halfspace, normal: [0, 0, 1], offset: 0.25}      # ceiling at 25 cm
    - {type: box, center: [0.6, 0.2, 0.1], size: [0.2, 0.2, 0.2], yaw: 0.0}
    - {type: mesh, file: rock.stl, position: [0.3, 0.0, 0.0], yaw: 0.5}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}      # quaternion x,y,z,w (body to world)
goal:  {orientation: [0, 0, 0.7071068, 0.7071068], contact: [1.0, 0.0]}
tolerance: {position: 1.0e-3, orientation: 1.0e-3}            # metres, radians
planner: {global: RRTstar, time: 10.0, seed: 1}
"""

#: The bottom of the paper's spheroid in its chart (poles on the body x axis).
BOTTOM = (math.pi / 2, -math.pi / 2)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    folder = tmp_path_factory.mktemp("task")
    trimesh.creation.icosphere(2, 0.05).export(folder / "rock.stl")  # half buried at (0.3, 0, 0)
    (folder / "task.yaml").write_text(EXAMPLE)
    return folder


@pytest.fixture
def base():
    """The example as a mapping, without the mesh (so it needs no folder)."""
    task = yaml.safe_load(EXAMPLE)
    del task["workspace"]["obstacles"][2]
    return task


def test_the_issue_example_loads(folder):
    task = load_task(folder / "task.yaml")
    assert isinstance(task, Task) and task.source == str(folder / "task.yaml")
    assert isinstance(task.surface, Ellipsoid) and task.surface.semi_axes == (0.15, 0.15, 0.10)
    assert task.world.names == ("obstacles[0] (halfspace)", "obstacles[1] (box)", "obstacles[2] (mesh)")
    assert task.world.bounds.x == (-0.3, 1.5) and task.world.bounds.y == (-0.275, 0.275)
    assert task.world.height_limit() == pytest.approx(0.25)
    rock = task.world.obstacles[2]
    assert rock.file == str(folder / "rock.stl")  # resolved against the task file's folder
    np.testing.assert_allclose(rock.vertices.mean(axis=0), [0.3, 0.0, 0.0], atol=1e-3)
    np.testing.assert_allclose(task.start.u, BOTTOM, atol=1e-12)
    np.testing.assert_array_equal(task.start.x, [0.0, 0.0])
    np.testing.assert_allclose(task.goal.x, [1.0, 0.0])
    R, contact = task.goal_pose
    np.testing.assert_allclose(R, quaternion_to_matrix([0, 0, 0.7071068, 0.7071068]), atol=1e-15)
    np.testing.assert_array_equal(contact, [1.0, 0.0])
    # The states reproduce the poses: same orientation, resting on z = 0 at the contact.
    for state, (R, contact) in ((task.start, task.start_pose), (task.goal, task.goal_pose)):
        R_state, t = state_to_pose(task.surface, state.u, state.x, state.psi)
        np.testing.assert_allclose(R_state, R, atol=1e-12)
        np.testing.assert_allclose(t, [contact[0], contact[1], 0.10], atol=1e-12)
    assert task.tolerance == Tolerance(1e-3, 1e-3)
    assert task.planner.global_planner == "RRTstar" and task.planner.time == 10.0 and task.planner.seed == 1


def test_defaults(base):
    for key in ("tolerance", "planner"):
        del base[key]
    del base["workspace"]["obstacles"]
    base["object"] = {"shape": "sphere", "radius": 0.1}
    task = parse_task(base)
    assert isinstance(task.surface, Sphere) and task.source == "<mapping>"
    assert task.world.obstacles == ()
    assert task.tolerance == Tolerance(position=1e-3, orientation=1e-3)
    p = task.planner
    assert isinstance(p, PlannerOptions)
    assert (p.global_planner, p.time, p.seed, p.max_step) == ("RRTstar", 10.0, 0, None)
    # Default neighbourhood: 1.5 × the smallest semi-axis (local.planner.default_neighbourhood).
    assert (p.local.mode, p.local.quanta, p.local.neighbourhood) == ("tuned", "pair", pytest.approx(0.15))


def test_planner_options(base):
    base["planner"] = {"global": "PRMstar", "time": 2.5, "seed": 7, "max_step": 0.002,
                       "local": {"mode": "paper", "quanta": "commutator", "neighbourhood": 0.03}}
    p = parse_task(base).planner
    assert (p.global_planner, p.time, p.seed, p.max_step) == ("PRMstar", 2.5, 7, 0.002)
    assert (p.local.mode, p.local.quanta, p.local.neighbourhood) == ("paper", "commutator", 0.03)
    assert parse_task(base | {"planner": {"local": {}}}).planner.local.neighbourhood == pytest.approx(0.15)


def test_chart_state_start_equals_the_physical_one(base):
    """The same pose given as a chart state and as an orientation with a contact."""
    psi = 0.7
    base["start"] = {"u": list(BOTTOM), "x": [0.1, -0.05], "psi": psi}
    chart = parse_task(base)
    R, t = state_to_pose(chart.surface, np.array(BOTTOM), np.array([0.1, -0.05]), psi)
    np.testing.assert_allclose(chart.start_pose[0], R, atol=1e-15)
    np.testing.assert_array_equal(chart.start_pose[1], [0.1, -0.05])
    base["start"] = {"orientation": matrix_to_quaternion(R).tolist(), "contact": [0.1, -0.05]}
    physical = parse_task(base)
    np.testing.assert_allclose(physical.start.u, chart.start.u, atol=1e-12)
    np.testing.assert_allclose(physical.start.x, chart.start.x, atol=1e-15)
    assert math.remainder(physical.start.psi - chart.start.psi, 2 * math.pi) == pytest.approx(0.0, abs=1e-12)


def test_yaml_conveniences(tmp_path):
    """``1e-3`` is a number (YAML 1.1 would read a string); a quaternion's length may differ
    from 1 by rounding (1e-4), but one of another length is refused (see test_bad_tasks):
    normalising it could plan to another orientation than the one meant."""
    text = EXAMPLE.replace("{type: mesh, file: rock.stl, position: [0.3, 0.0, 0.0], yaw: 0.5}",
                           "{type: cylinder, center: [0.9, -0.2, 0.1], radius: 0.02, height: 0.2, name: post}")
    text = text.replace("position: 1.0e-3", "position: 2e-3").replace("[0, 0, 0, 1]", "[0, 0, 0, 1.00005]")
    (tmp_path / "t.yaml").write_text(text)
    with pytest.warns(InputWarning, match="start.orientation: a quaternion of length 1.00005, normalised"):
        task = load_task(tmp_path / "t.yaml")
    assert task.tolerance.position == 2e-3
    np.testing.assert_allclose(task.start_pose[0], np.eye(3), atol=1e-15)
    assert task.world.names[2] == "post"


# --------------------------------------------------------------------------- bad input

def _set(path, value):
    """A mutation that sets the value at a dotted path ('a.b[1].c'); value DELETE removes it."""
    def mutate(task):
        keys = []
        for part in path.split("."):
            name, _, rest = part.partition("[")
            keys.append(name)
            keys += [int(i) for i in rest.rstrip("]").split("][")] if rest else []
        node = task
        for k in keys[:-1]:
            node = node[k]
        if value is DELETE:
            del node[keys[-1]]
        else:
            node[keys[-1]] = copy.deepcopy(value)
        return task
    return mutate


def _chain(*mutations):
    def mutate(task):
        for m in mutations:
            task = m(task)
        return task
    return mutate


DELETE = object()
BOX = "workspace.obstacles[1]"

#: (mutation of the base task, fragments the message must contain: field path and value)
BAD_MAPPINGS = [
    # unknown keys, at every level
    (_set("colour", "red"), ["colour: unknown key", "'red'"]),
    (_set("object.colour", "red"), ["object.colour: unknown key"]),
    (_set("workspace.floor", 0.0), ["workspace.floor: unknown key"]),
    (_set("workspace.bounds.z", [0, 1]), ["workspace.bounds.z: unknown key", "[0, 1]"]),
    (_set(f"{BOX}.colour", "red"), [f"{BOX}.colour: unknown key"]),
    (_set("start.position", [0, 0, 0]), ["start.position: unknown key"]),
    (_set("tolerance.angle", 0.1), ["tolerance.angle: unknown key"]),
    (_set("planner.algorithm", "RRT"), ["planner.algorithm: unknown key"]),
    (_set("planner.local", {"size": 1}), ["planner.local.size: unknown key"]),
    (_set("start", {"u": [1.0, 2.0], "x": [0, 0], "psi": 0, "orientation": [0, 0, 0, 1]}),
     ["start: mixes a physical pose (orientation, contact) and a chart state (u, x, psi)"]),
    # missing fields
    (_set("object", DELETE), ["object: missing required field", "'workspace'"]),
    (_set("goal", DELETE), ["goal: missing required field"]),
    (_set("workspace.bounds", DELETE), ["workspace.bounds: missing required field"]),
    (_set("start.contact", DELETE),
     ["start.contact: missing required field; the keys given are (got ['orientation'])"]),
    (_set("goal", {"u": [1.0, 2.0], "x": [0, 0]}), ["goal.psi: missing required field"]),
    (_set(f"{BOX}.size", DELETE), [f"{BOX}.size: missing required field"]),
    (_set("object", {"radius": 0.1}), ["object.shape: missing required field"]),
    # wrong types and shapes
    (_set("object", "sphere"), ["object: expected a mapping", "'sphere'"]),
    (_set("object.shape", "cube"), ["object.shape: expected sphere, ellipsoid or parametric", "'cube'"]),
    (_set("object", {"shape": "sphere", "radius": "0.1"}), ["object.radius: expected a number", "'0.1'"]),
    (_set("object.semi_axes", [0.15, 0.15]), ["object.semi_axes: expected a list of 3 numbers", "[0.15, 0.15]"]),
    (_set("object.semi_axes", [0.15, "a", 0.1]), ["object.semi_axes", "'a'"]),
    (_set(f"{BOX}.yaw", True), [f"{BOX}.yaw: expected a number", "True"]),
    (_set("workspace.obstacles", {"type": "box"}), ["workspace.obstacles: expected a list"]),
    (_set("workspace.obstacles[0]", "ceiling"), ["workspace.obstacles[0]: expected a mapping", "'ceiling'"]),
    (_set("workspace.obstacles[0].type", "sphere"), ["workspace.obstacles[0].type: expected one of", "'sphere'"]),
    (_set("workspace.bounds.y", 0.3), ["workspace.bounds.y: expected a list of 2 numbers", "0.3"]),
    (_set("start.orientation", [0, 0, 1]), ["start.orientation: expected a list of 4 numbers", "[0, 0, 1]"]),
    (_set("start.psi", 0.0), ["start: mixes a physical pose", "'psi': 0.0"]),
    (_set("goal", {"u": [1.0, 2.0], "x": [0, 0], "psi": "east"}), ["goal.psi: expected a number", "'east'"]),
    (_set(f"{BOX}.name", 3), [f"{BOX}.name: expected a non-empty string", "3"]),
    # NaN, infinities, absurd magnitudes
    (_set("object", {"shape": "sphere", "radius": math.nan}), ["object.radius: expected a finite number", "nan"]),
    (_set("start.contact", [math.inf, 0.0]), ["start.contact: expected a list of 2 finite numbers", "inf"]),
    (_set(f"{BOX}.center", [0.6, math.nan, 0.1]), [f"{BOX}.center", "nan"]),
    (_set(f"{BOX}.center", [1e9, 0.0, 0.1]), [f"{BOX}.center: expected magnitudes of at most 1e+06", "1000000000.0"]),
    # sizes, tolerances, bounds, quaternions
    (_set("object", {"shape": "sphere", "radius": -0.1}), ["object.radius: expected a positive number", "-0.1"]),
    (_set("object.semi_axes", [0.15, 0.0, 0.1]), ["object.semi_axes: expected 3 positive numbers", "[0.15, 0.0, 0.1]"]),
    (_set("object.semi_axes", [0.15, 1e-9, 0.1]), ["object.semi_axes: expected sizes of at least 1e-06 m", "1e-09"]),
    (_set(f"{BOX}.size", [0.2, -0.2, 0.2]), [f"{BOX}.size: expected 3 positive numbers", "[0.2, -0.2, 0.2]"]),
    (_set("workspace.obstacles[0].normal", [0, 0, 0]), ["workspace.obstacles[0].normal: expected a non-zero",
                                                          "[0.0, 0.0, 0.0]"]),
    (_set("workspace.obstacles[1]", {"type": "cylinder", "center": [0.9, 0, 0.1], "radius": 0.0, "height": 0.1}),
     ["workspace.obstacles[1].radius: expected a positive number", "0.0"]),
    (_set("workspace.obstacles[1]", {"type": "cylinder", "center": [0.9, 0, 0.1], "radius": 0.1, "height": 0.1,
                                     "axis": [0, 0, 1], "tilt": 0.2}), ["workspace.obstacles[1].axis: give either"]),
    (_set("goal.orientation", [0, 0, 0, 0]), ["goal.orientation: expected a unit quaternion", "(its length is 0)",
                                              "[0, 0, 0, 0]"]),
    (_set("tolerance.position", 0.0), ["tolerance.position: expected a positive number", "0.0"]),
    (_set("tolerance.orientation", -1e-3), ["tolerance.orientation: expected a positive number", "-0.001"]),
    (_set("workspace.bounds.x", [1.5, -0.3]), ["workspace.bounds.x: expected [lo, hi] with lo < hi", "[1.5, -0.3]"]),
    (_set("workspace.bounds.y", [0.2, 0.2]), ["workspace.bounds.y: expected [lo, hi] with lo < hi", "[0.2, 0.2]"]),
    # planner
    (_set("planner.global", ""), ["planner.global: expected the name of an OMPL geometric planner", "''"]),
    (_set("planner.global", 5), ["planner.global", "5"]),
    (_set("planner.time", 0), ["planner.time: expected a positive number", "0"]),
    (_set("planner.seed", -1), ["planner.seed: expected a non-negative integer", "-1"]),
    (_set("planner.seed", 1.5), ["planner.seed: expected a non-negative integer", "1.5"]),
    (_set("planner.local", {"mode": "fast"}), ["planner.local.mode: expected one of tuned, paper", "'fast'"]),
    (_set("planner.local", {"quanta": "triple"}), ["planner.local.quanta: expected one of pair, commutator"]),
    (_set("planner.local", {"neighbourhood": -0.1}), ["planner.local.neighbourhood: expected a positive number"]),
    (_set("planner.max_step", 0.0), ["planner.max_step: expected a positive number"]),
]


def _check_error(err: TaskError, fragments):
    message = str(err)
    assert isinstance(err, ValueError)
    assert "\n" not in message and len(message) < 400
    for fragment in fragments:
        assert fragment in message, f"{fragment!r} not in {message!r}"


@pytest.mark.parametrize("mutate, fragments", BAD_MAPPINGS, ids=[f[0].split(":")[0] for _, f in BAD_MAPPINGS])
def test_bad_mappings(base, mutate, fragments):
    with pytest.raises(TaskError) as err:
        parse_task(mutate(base))
    _check_error(err.value, ["<mapping>: "] + fragments)


BAD_FILES = [
    ("", ["task: empty file"]),
    ("# only a comment\n", ["task: empty file"]),
    ("- 1\n- 2\n", ["task: expected a mapping", "[1, 2]"]),
    ("object: {shape: sphere, radius: 0.1\nworkspace: {}\n", ["yaml: malformed YAML at line 2, column"]),
    ("object: {shape: sphere}\n  bad indent: 1\n", ["yaml: malformed YAML at line 2, column 3", "bad indent: 1"]),
    ("object: {shape: sphere, radius: 0.1}\nobject: {shape: sphere, radius: 0.2}\n",
     ["yaml: malformed YAML at line 2, column 1: duplicate key 'object'"]),
    ("\tobject: 1\n", ["yaml: malformed YAML at line 1, column 1"]),
    (EXAMPLE.replace("file: rock.stl", "file: missing.stl"),
     ["workspace.obstacles[2].file: no such file", "missing.stl"]),
    ("object: shape: sphere\n", ["yaml: malformed YAML at line 1, column 14: mapping values are not allowed here",
                                 "object: shape: sphere"]),
]


@pytest.mark.parametrize("text, fragments", BAD_FILES,
                         ids=[f"{i}-{f[0].split(':')[0]}" for i, (_, f) in enumerate(BAD_FILES)])
def test_bad_files(folder, text, fragments):
    path = folder / "bad.yaml"
    path.write_text(text)
    with pytest.raises(TaskError) as err:
        load_task(path)
    _check_error(err.value, [str(path)] + fragments)


def test_missing_and_unreadable_task_files(tmp_path):
    with pytest.raises(TaskError, match="task: no such file") as err:
        load_task(tmp_path / "nope.yaml")
    _check_error(err.value, ["nope.yaml"])
    (tmp_path / "latin1.yaml").write_bytes("object: {shape: sph\xe8re}\n".encode("latin-1"))
    with pytest.raises(TaskError, match="cannot read the file"):
        load_task(tmp_path / "latin1.yaml")
    with pytest.raises(TaskError, match="cannot read the file"):
        load_task(tmp_path)  # a folder


# --------------------------------------------------------------------------- impossible tasks

IMPOSSIBLE = [
    # in collision, naming the obstacle
    (_set("start.contact", [0.6, 0.2]), ["start: start pose in collision with obstacles[1] (box)"]),
    (_chain(_set(f"{BOX}.name", "crate"), _set("goal.contact", [0.55, 0.1])),
     ["goal: goal pose in collision with crate"]),
    (_set("start.orientation", [0.7071068, 0, 0, 0.7071068]),  # on its side: 0.30 m under a 0.25 m ceiling
     ["start: start pose in collision with obstacles[0] (halfspace)"]),
    # taller than the ceiling in every orientation (2 × 0.10 m ≥ 0.20 m)
    (_set("workspace.obstacles[0].offset", 0.2),
     ["workspace.obstacles[0]: the object is at least 0.2 m tall in every orientation", "under this ceiling at 0.2 m"]),
    # outside the bounds
    (_set("goal.contact", [1.6, 0.0]),
     ["goal.contact: contact outside the workspace bounds x in [-0.3, 1.5]", "[1.6, 0.0]"]),
    (_set("start", {"u": list(BOTTOM), "x": [0.0, -0.3], "psi": 0.0}),
     ["start.x: contact outside the workspace bounds", "[0.0, -0.3]"]),
    # outside the chart's domain (a resting contact there is planned in another chart: test_anywhere)
    (_set("start", {"u": [0.0, 0.0], "x": [0.0, 0.0], "psi": 0.0}),
     ["start.u: contact outside the chart domain", "[0.0, 0.0]"]),
]


@pytest.mark.parametrize("mutate, fragments", IMPOSSIBLE, ids=[f[0].split(":")[0] for _, f in IMPOSSIBLE])
def test_impossible_tasks_are_refused(base, mutate, fragments):
    with pytest.raises(TaskError) as err:
        parse_task(mutate(base))
    _check_error(err.value, fragments)


def test_error_values_are_shortened():
    err = TaskError("workspace.obstacles", list(range(1000)), "expected something", "t.yaml")
    assert len(str(err)) < 260 and "\n" not in str(err) and str(err).startswith("t.yaml: workspace.obstacles: ")
    assert "\n" not in str(TaskError("f", "a\nb", "line one\nline two"))


# --------------------------------------------------------------------------- property

def _paths(node, prefix=()):
    if prefix:
        yield prefix
    children = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for k, v in children:
        yield from _paths(v, prefix + (k,))


_LEAVES = st.one_of(st.none(), st.booleans(), st.integers(-10**20, 10**20), st.floats(), st.text(max_size=4),
                    st.lists(st.floats(-2, 2), max_size=5), st.lists(st.integers(-3, 3), max_size=5),
                    st.dictionaries(st.sampled_from(["x", "u", "psi", "type", "shape"]), st.floats(-1, 1), max_size=2))
_BASE = yaml.safe_load(EXAMPLE)
del _BASE["workspace"]["obstacles"][2]


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.lists(st.tuples(st.sampled_from(list(_paths(_BASE))), _LEAVES), min_size=1, max_size=3))
def test_any_edit_loads_or_gives_a_task_error(edits):
    """Replacing values anywhere by anything: a Task or a one-line TaskError, nothing else."""
    task = copy.deepcopy(_BASE)
    for path, value in edits:
        node = task
        try:
            for k in path[:-1]:
                node = node[k]
            node[path[-1]] = value
        except (KeyError, IndexError, TypeError):
            pass  # an earlier edit replaced a parent
    try:
        assert isinstance(parse_task(task), Task)
    except TaskError as err:
        assert "\n" not in str(err)


def test_the_shipped_task_files_load():
    from pathlib import Path

    configs = sorted((Path(__file__).resolve().parents[1] / "configs").glob("*.yaml"))
    assert len(configs) >= 4
    for path in configs:
        task = load_task(path)
        assert task.world.bounds is not None and task.planner.time > 0, path
