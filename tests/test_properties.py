"""Property tests (hypothesis): the task loader on random documents, the local planner on random
nearby problems.

(a) Random *valid* tasks (sphere or ellipsoid, bounds, start and goal as random unit quaternions
    or chart states with contacts inside the bounds, boxes, cylinders and walls placed clear of
    them) load, the same through a YAML file; random *mutations* of them (a value replaced by a
    wrong one, a key deleted, a key added) give a Task or a one-line TaskError naming its field,
    never another exception. (tests/test_task.py replaces values of one fixed task; these
    documents vary in every part and are also deleted from and added to.)
(b) The local-local planner between random nearby states of a sphere and the paper's spheroid,
    tolerances in [1e-4, 1e-2]: a plan within the tolerance whose rigid-body poses pass the
    first-principles verifier, or LocalPlanningFailed / NumericalFailure, nothing else.

Hypothesis and function-scoped fixtures do not mix, so the objects are module-level.
Defects found by these strategies have example-based tests in tests/test_bad_tasks.py (strict
xfails while they are open); the strategies stay clear of open ones so that a new defect stands
out. (Integers beyond what a float holds, ``type_radius_huge_integer``, once an OverflowError,
are drawn now.)
"""

from __future__ import annotations

import atexit
import copy
import math
import os
import shutil
import tempfile
import zlib

import numpy as np
import yaml
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from ompl_rolling.errors import NumericalFailure
from ompl_rolling.geometry.geodesics import exp_map
from ompl_rolling.geometry.surface import Ellipsoid, Sphere
from ompl_rolling.kinematics.pose import contact_state, state_to_pose
from ompl_rolling.kinematics.rolling import RollingState
from ompl_rolling.local.planner import LocalLocalPlanner, LocalPlan, LocalPlanningFailed, LocalTolerance
from ompl_rolling.task import Task, TaskError, load_task, parse_task
from ompl_rolling.verification import body_of, verify_trajectory

#: Modest example counts: the whole file runs in well under 90 s (after ~10 s of numba compilation).
LOADER = settings(max_examples=100, deadline=None, suppress_health_check=list(HealthCheck))
MUTATIONS = settings(max_examples=300, deadline=None, suppress_health_check=list(HealthCheck))
PLANNER = settings(max_examples=25, deadline=None, suppress_health_check=list(HealthCheck))

FOLDER = tempfile.mkdtemp(prefix="ompl_rolling_properties_")  # module-level: no tmp_path with hypothesis
atexit.register(shutil.rmtree, FOLDER, ignore_errors=True)


def finite(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


# --------------------------------------------------------------------------- (a) task documents

@st.composite
def unit_quaternions(draw):
    q = draw(st.lists(finite(-1, 1), min_size=4, max_size=4))
    norm = math.sqrt(sum(v * v for v in q))
    assume(norm > 0.05)
    return [v / norm for v in q]


@st.composite
def valid_tasks(draw):
    """A task that must load (but for a resting contact within 0.02 rad of a pole of the chart,
    which a random orientation may rarely hit, and hypothesis finds)."""
    if draw(st.booleans()):
        r = draw(finite(0.02, 0.4))
        obj, axes = {"shape": "sphere", "radius": r}, (r, r, r)
    else:
        axes = tuple(draw(finite(0.02, 0.4)) for _ in range(3))
        obj = {"shape": "ellipsoid", "semi_axes": list(axes)}
    reach = 2.0 * max(axes)  # every body point is within this distance of its contact point
    x0, y0 = draw(finite(-3, 1)), draw(finite(-3, 1))
    w, h = draw(finite(0.3, 3)), draw(finite(0.3, 3))
    bounds = {"x": [x0, x0 + w], "y": [y0, y0 + h]}

    def contact():
        return [draw(finite(x0, x0 + w)), draw(finite(y0, y0 + h))]

    def state():
        if draw(st.booleans()):
            return {"orientation": draw(unit_quaternions()), "contact": contact()}
        return {"u": [draw(finite(0.1, math.pi - 0.1)), draw(finite(-math.pi, math.pi))], "x": contact(),
                "psi": draw(finite(-10, 10))}

    start, goal = state(), state()
    contacts = [np.array(start.get("contact", start.get("x"))), np.array(goal.get("contact", goal.get("x")))]
    obstacles = []
    for i in range(draw(st.integers(0, 4))):
        kind = draw(st.sampled_from(["box", "cylinder", "wall", "ceiling"]))
        if kind in ("box", "cylinder"):
            if kind == "box":
                size = [draw(finite(0.02, 0.4)) for _ in range(3)]
                half = 0.5 * math.hypot(size[0], size[1])
            else:
                radius, height = draw(finite(0.01, 0.2)), draw(finite(0.02, 1.0))
                half = radius
            angle, extra = draw(finite(-math.pi, math.pi)), draw(finite(0.01, 1.0))
            centre = contacts[0] + (reach + half + extra) * np.array([math.cos(angle), math.sin(angle)])
            if np.linalg.norm(centre - contacts[1]) < reach + half + 0.01:
                continue  # would touch the goal
            z = draw(finite(-0.2, 0.6))
            if kind == "box":
                obstacle = {"type": "box", "center": [*centre.tolist(), z], "size": size,
                            "yaw": draw(finite(-math.pi, math.pi))}
            else:
                obstacle = {"type": "cylinder", "center": [*centre.tolist(), z], "radius": radius, "height": height}
        elif kind == "wall":  # vertical, beyond both contacts
            angle = draw(finite(-math.pi, math.pi))
            normal = [math.cos(angle), math.sin(angle), 0.0]
            offset = max(float(np.dot(normal[:2], c)) for c in contacts) + reach + draw(finite(0.01, 1.0))
            obstacle = {"type": "halfspace", "normal": normal, "offset": offset}
        else:  # a ceiling above the object in every orientation
            obstacle = {"type": "halfspace", "normal": [0, 0, 1], "offset": reach + draw(finite(0.01, 1.0))}
        if draw(st.booleans()):
            obstacle["name"] = f"thing {i}"
        obstacles.append(obstacle)
    doc = {"object": obj, "workspace": {"bounds": bounds}, "start": start, "goal": goal}
    if obstacles or draw(st.booleans()):
        doc["workspace"]["obstacles"] = obstacles
    if draw(st.booleans()):
        keys = draw(st.sets(st.sampled_from(["position", "orientation"])))
        doc["tolerance"] = {k: draw(finite(1e-6, 0.1)) for k in sorted(keys)}
    if draw(st.booleans()):
        planner = {}
        if draw(st.booleans()):
            planner["global"] = draw(st.sampled_from(["RRTstar", "RRTConnect", "RRT", "PRM", "PRMstar"]))
        if draw(st.booleans()):
            planner["time"] = draw(finite(0.01, 100))
        if draw(st.booleans()):
            planner["seed"] = draw(st.integers(0, 2**64 - 1))  # OMPL's range
        if draw(st.booleans()):
            planner["local"] = {"mode": draw(st.sampled_from(["tuned", "paper"])),
                                "quanta": draw(st.sampled_from(["pair", "commutator"])),
                                "neighbourhood": draw(finite(0.01, 0.5))}
        if draw(st.booleans()):
            planner["max_step"] = draw(finite(1e-4, 0.01))
        doc["planner"] = planner
    return doc


#: Wrong (or merely different) values of every kind, integers beyond what a float holds included.
ANY_VALUE = st.one_of(
    st.none(), st.booleans(), st.integers(-10**30, 10**30), st.integers(-10**400, 10**400),
    st.sampled_from([2**64 - 1, 2**64, -10**400]), st.floats(), finite(-1e7, 1e7), st.text(max_size=6),
    st.sampled_from(["sphere", "ellipsoid", "box", "mesh", "halfspace", "cylinder", "RRTstar", "tuned", "pair",
                     "1e-3", "", "nan", "none.stl"]),
    st.lists(st.floats(), max_size=5), st.lists(finite(-2, 2), min_size=2, max_size=4),
    st.lists(st.one_of(st.none(), st.booleans(), st.text(max_size=3), st.integers(-5, 5)), max_size=4),
    st.dictionaries(st.text(max_size=4), st.floats(-1, 1), max_size=2), st.just([]), st.just({}),
    st.just([[0.0, 1.0], [0.0, 1.0]]), st.just({"x": [0, 1], "y": [0, 1]}),
)

#: Keys that exist somewhere in a task (so an added key may be plausible but misplaced), and others.
KEYS = st.one_of(st.sampled_from(["object", "workspace", "start", "goal", "tolerance", "planner", "shape", "radius",
                                  "semi_axes", "bounds", "obstacles", "x", "y", "u", "psi", "orientation", "contact",
                                  "position", "type", "center", "size", "yaw", "normal", "offset", "axis", "tilt",
                                  "height", "name", "file", "scale", "global", "time", "seed", "local", "mode",
                                  "quanta", "neighbourhood", "max_step"]),
                 st.text(max_size=8), st.integers(-3, 3), st.none())


def node_paths(node, prefix=()):
    """Paths to every node below the root (keys and list indices)."""
    children = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for k, v in children:
        yield prefix + (k,)
        yield from node_paths(v, prefix + (k,))


def containers(node, prefix=()):
    """Paths to every mapping (the root included)."""
    if isinstance(node, dict):
        yield prefix
    children = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for k, v in children:
        yield from containers(v, prefix + (k,))


def at(doc, path):
    for k in path:
        doc = doc[k]
    return doc


def pick(draw, items, doc):
    """One of ``items``. Hypothesis favours index 0 (here always the ``object`` section), so the
    items are first put in an order that depends on the document: reproducible, and as good
    as random across documents."""
    salt = repr(doc).encode()
    ordered = sorted(items, key=lambda item: zlib.crc32(repr(item).encode() + salt))
    return ordered[draw(st.integers(0, len(items) - 1))]


def leaf_paths(doc):
    return [p for p in node_paths(doc) if not isinstance(at(doc, p), (dict, list)) or not at(doc, p)]


@st.composite
def mutated_tasks(draw):
    """A valid task with 1–3 edits: a leaf (mostly) or any node replaced by any value, a number
    perturbed, a key or list item deleted, a key added to any mapping. Paths are picked by :func:`pick`."""
    doc = copy.deepcopy(draw(valid_tasks()))
    edits = []
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["replace leaf", "replace leaf", "perturb", "perturb", "replace node", "delete",
                                     "add"]))
        if kind == "perturb":  # a number moved a little: often still valid, or an impossible task
            numbers = [p for p in leaf_paths(doc) if type(at(doc, p)) in (int, float)]
            if not numbers:
                continue
            path = pick(draw, numbers, doc)
            parent = at(doc, path[:-1])
            parent[path[-1]] = parent[path[-1]] * draw(finite(-2, 2)) + draw(finite(-0.5, 0.5))
            edits.append(("perturb", path, parent[path[-1]]))
            continue
        if kind == "add":
            path = pick(draw, list(containers(doc)), doc)
            key, value = draw(KEYS), copy.deepcopy(draw(ANY_VALUE))  # st.just gives one shared object
            at(doc, path)[key] = value
            edits.append(("add", path, key, value))
            continue
        paths = leaf_paths(doc) if kind == "replace leaf" else list(node_paths(doc))
        if not paths:
            break
        path = pick(draw, paths, doc)
        parent = at(doc, path[:-1])
        if kind == "delete":
            del parent[path[-1]]
            edits.append(("delete", path))
        else:
            value = copy.deepcopy(draw(ANY_VALUE))
            parent[path[-1]] = value
            edits.append((kind, path, value))
    return doc, edits


def _write(text: str) -> str:
    fd, path = tempfile.mkstemp(suffix=".yaml", dir=FOLDER)
    with os.fdopen(fd, "w", encoding="utf-8") as fh:
        fh.write(text)
    return path


def check_task_error(err: TaskError, source: str):
    message = str(err)
    assert isinstance(err, ValueError)
    assert "\n" not in message and len(message) < 500, message
    assert message.startswith(f"{source}: "), message
    assert f"{err.field}: " in message, message  # the message names its field


@LOADER
@given(valid_tasks())
def test_valid_random_tasks_load_and_the_yaml_file_gives_the_same_task(doc):
    try:
        task = parse_task(copy.deepcopy(doc))
    except TaskError as err:
        # Only a resting contact at a pole of the chart may be refused, and that for a sphere too:
        # its chart has poles at the ends of the body x axis, so a ball turned with x down is refused.
        assert "resting contact outside the chart domain" in str(err), str(err)
        event("refused: resting at a chart pole")
        return
    assert isinstance(task, Task)
    for name, state, (R, contact) in (("start", task.start, task.start_pose), ("goal", task.goal, task.goal_pose)):
        given_contact = doc[name].get("contact", doc[name].get("x"))
        np.testing.assert_allclose(contact, given_contact, rtol=0, atol=1e-12)
        np.testing.assert_allclose(state.x, given_contact, rtol=0, atol=1e-9)
        R_state, t = state_to_pose(task.surface, state.u, state.x, state.psi)
        np.testing.assert_allclose(R_state, R, atol=1e-9)
        # Resting on z = 0: the centre is at the support height h(Rᵀ e3) = |A Rᵀ e3| of the ellipsoid.
        axes = np.array(getattr(task.surface, "semi_axes", None) or [task.surface.radius] * 3)
        assert abs(t[2] - float(np.linalg.norm(axes * R[2]))) < 1e-9
    assert len(task.world.obstacles) == len(doc["workspace"].get("obstacles", []))
    # The same document written as YAML and read back.
    path = _write(yaml.safe_dump(doc))
    again = load_task(path)
    np.testing.assert_allclose(again.start_pose[0], task.start_pose[0], atol=1e-12)
    np.testing.assert_allclose(again.goal_pose[1], task.goal_pose[1], atol=1e-12)
    assert again.tolerance == task.tolerance and again.planner == task.planner
    assert again.world.names == task.world.names


@MUTATIONS
@given(mutated_tasks())
def test_mutated_tasks_give_a_task_or_a_one_line_task_error(mutated):
    doc, edits = mutated
    for route in ("mapping", "yaml"):
        if route == "mapping":
            source, load = "<mapping>", lambda: parse_task(copy.deepcopy(doc))
        else:
            try:
                text = yaml.safe_dump(doc, allow_unicode=True)
            except yaml.YAMLError:
                continue
            source = _write(text)
            load = lambda: load_task(source)  # noqa: E731
        try:
            result = load()
        except TaskError as err:
            check_task_error(err, source)
            event(f"{route}: TaskError on {err.field.split('[')[0].split('.')[0]}")
        else:
            assert isinstance(result, Task), (route, edits)
            event(f"{route}: loaded")


# --------------------------------------------------------------------------- (b) local planner

SURFACES = {"sphere": Sphere(0.1), "spheroid": Ellipsoid((0.15, 0.15, 0.10))}
#: Smallest radius of curvature (m): how much orientation a contact error on the body is worth.
CURVATURE_RADIUS = {"sphere": 0.1, "spheroid": 0.10**2 / 0.15}
#: Paper mode's count grows like 1/ε: a lower bound than the default 20 000 keeps an example
#: below a few seconds (beyond it the planner refuses before rolling, which is also tested).
PLANNERS = {(s, mode, quanta): LocalLocalPlanner(SURFACES[s], neighbourhood=0.1, mode=mode, quanta=quanta,
                                                 max_maneuvers=20_000 if mode == "tuned" else 3_000)
            for s in SURFACES for mode in ("tuned", "paper") for quanta in ("pair", "commutator")}

log_tolerance = st.floats(-4, -2).map(lambda e: 10.0 ** e)


@st.composite
def local_problems(draw):
    name = draw(st.sampled_from(sorted(SURFACES)))
    surface = SURFACES[name]
    tilt = Rotation.from_rotvec(draw(st.lists(finite(-0.5, 0.5), min_size=3, max_size=3))).as_matrix()
    u0, x0, psi0 = contact_state(surface, tilt, np.array(draw(st.lists(finite(-1, 1), min_size=2, max_size=2))))
    start = RollingState.of(u0, x0, psi0)
    if draw(st.integers(0, 9)) == 0:
        goal = start  # nothing to do
    else:
        step = draw(finite(0.0, 0.03))
        ug = exp_map(surface, u0, draw(finite(-math.pi, math.pi)), step).end if step > 0 else u0
        dx = np.array(draw(st.lists(finite(-0.02, 0.02), min_size=2, max_size=2)))
        goal = RollingState.of(ug, x0 + dx, psi0 + draw(finite(-0.3, 0.3)))
    mode = draw(st.sampled_from(["tuned", "tuned", "paper"]))
    quanta = draw(st.sampled_from(["pair", "pair", "pair", "commutator"]))
    tolerance = LocalTolerance(u=draw(log_tolerance), x=draw(log_tolerance), psi=draw(log_tolerance))
    return name, mode, quanta, start, goal, tolerance


@PLANNER
@given(local_problems())
def test_local_plans_are_within_tolerance_and_verified_or_fail_cleanly(problem):
    name, mode, quanta, start, goal, tolerance = problem
    surface = SURFACES[name]
    try:
        plan = PLANNERS[name, mode, quanta].plan(start, goal, tolerance)
    except (LocalPlanningFailed, NumericalFailure) as exc:
        assert str(exc) and "\n" not in str(exc).strip()
        event(f"failed: {type(exc).__name__}")
        return
    assert isinstance(plan, LocalPlan)
    assert plan.within_tolerance, plan.errors
    assert plan.maneuvers <= plan.predicted_maneuvers
    np.testing.assert_allclose(plan.path.x[0], start.x, atol=1e-12)
    R, t = plan.path.poses()
    start_pose = (state_to_pose(surface, start.u, start.x, start.psi)[0], start.x)
    goal_pose = (state_to_pose(surface, goal.u, goal.x, goal.psi)[0], goal.x)
    report = verify_trajectory(body_of(surface), R, t, plan.path.x, start=start_pose, goal=goal_pose,
                               position_tolerance=tolerance.x + 1e-9,
                               orientation_tolerance=tolerance.psi + tolerance.u / CURVATURE_RADIUS[name] + 1e-9)
    assert report.ok, report.summary()
    event(f"planned: {mode}")
