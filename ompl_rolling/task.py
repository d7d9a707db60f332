"""Planning tasks from YAML files.

Format (unknown keys are an error at every level)::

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

Units: metres and radians. Numbers must be finite and at most 1e6 in magnitude;
the object's sizes at least 1e-6 m.

``object``
    ``{shape: sphere, radius}`` or ``{shape: ellipsoid, semi_axes: [a, b, c]}`` (along body x, y, z),
    or a user's surface: ``{shape: parametric, module: egg.py, function: egg, parameters: {...}}``,
    the surface (a :class:`~ompl_rolling.geometry.surface.ParametricSurface`, say) that the
    function returns when called with the parameters as keyword arguments (default none). The
    module is a Python file in the task's folder (or below it; nothing outside is loaded).
    Loading the task **runs that file's code**: load only tasks whose modules you trust.
    Trajectory files record the module, the function, the parameters and the file's SHA-256.
``workspace.bounds`` (required)
    ``{x: [lo, hi], y: [lo, hi]}``, lo < hi: where the contact point may be.
``workspace.obstacles`` (default ``[]``)
    Each has a ``type`` and an optional ``name`` (default ``"obstacles[i] (type)"``):

    - ``box``: ``center``, ``size`` (full side lengths), ``yaw`` (default 0);
    - ``halfspace``: ``normal``, ``offset``: forbidden where ``normal · p > offset``;
    - ``cylinder``: ``center``, ``radius``, ``height``, and ``axis`` (default vertical) or
      ``tilt`` (from the vertical) with ``yaw`` (its azimuth);
    - ``mesh``: ``file`` (relative paths resolve against the task file's folder),
      ``position`` (default origin), ``yaw`` (default 0), ``scale`` (default 1).

    The floor ``z = 0`` is not an obstacle.
``start``, ``goal`` (required)
    Physical: ``{orientation: [x, y, z, w], contact: [x, y]}``: the body with that
    orientation resting on ``z = 0``, its lowest point at ``contact``. The orientation
    (body to world) is a unit quaternion (a length within 1e-4 of 1 is normalised, with a
    warning beyond 1e-6; further is an error), an axis and angle ``{axis: [x, y, z], angle:
    rad}``, or a turn about the vertical ``{yaw: rad}``. Or a chart
    state ``{u: [u1, u2], x: [x1, x2], psi: ψ}``.
``execution`` (optional)
    What the robot executing the plan can do, for the plan's timing: ``max_speed`` (m/s)
    and ``max_accel`` (m/s²) of the contact point, and optionally ``max_angular_speed``
    (rad/s) and ``max_angular_accel`` (rad/s²) of the body; all > 0. Default:
    :data:`~ompl_rolling.kinematics.timing.DEFAULT_EXECUTION_LIMITS`.
``tolerance`` (default ``{position: 1.0e-3, orientation: 1.0e-3}``)
    Position error: distance of the final from the goal contact point; orientation
    error: angle of ``R_finalᵀ R_goal``. Both > 0.
``planner`` (optional)
    ``global`` (default ``RRTstar``): an OMPL geometric planner's name, one of
    :func:`~ompl_rolling.planning.planner.available_global_planners`; ``time``
    (default 10.0 s, > 0); ``seed`` (default 0, an integer in [0, 2**64 − 1], OMPL's range);
    ``local: {mode, quanta, neighbourhood, loops, size_loops}`` (defaults ``tuned``, ``pair``,
    :func:`~ompl_rolling.local.planner.default_neighbourhood`, 1.5 × the smallest
    semi-axis (a default is not held to the 1e6 limit on numbers given), ``lobe`` (or
    ``quadrilateral``), ``true``: loops sized by the free space); ``max_step``
    (default none: the planner's choice), metres; ``direct``, ``route``, ``optimize``
    (booleans, default ``true``: look for a direct connection first; roll along the global
    path's route turning where there is room; shorten the first exact plan).

Bad input raises :class:`TaskError` (a ``ValueError``) with a one-line message naming
the field by its path (``goal.orientation``, ``workspace.obstacles[1].size``) and the
value received (shortened: :func:`~ompl_rolling.errors.short_repr`). Malformed YAML is
reported on the field ``yaml`` with its line and column; so are documents nested more
than 100 levels deep or whose aliases expand to more than 100 000 values. Tasks that
cannot be solved are refused at load time, with the reason: start or goal in
collision (naming the obstacle), an object taller than a horizontal ceiling in every
orientation, a start or goal contact outside the bounds or outside the chart's domain.
"""

from __future__ import annotations

import hashlib
import numbers
import os
import re
import warnings
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np
import yaml

from . import task_format as fmt
from .errors import ChartDomainError, InputWarning, InvalidInputError, NumericalFailure, short_repr
from .geometry.atlas import deepest_chart
from .geometry.surface import Ellipsoid, Sphere, Surface
from .kinematics.pose import (UNIT_QUATERNION_SILENT, UNIT_QUATERNION_TOLERANCE, contact_state, quaternion_to_matrix,
                              state_to_pose)
from .kinematics.rolling import RollingState
from .kinematics.timing import ExecutionLimits
from .local.families import FAMILIES
from .local.planner import MODES, QUANTA, default_neighbourhood
from .rotations import rotation_exp
from .world import Box, Cylinder, HalfSpace, Mesh, PlaneBounds, World
from .world.obstacles import real, vector

__all__ = ["LocalOptions", "PlannerOptions", "Task", "TaskError", "Tolerance", "load_task", "parse_task"]

DEFAULT_TOLERANCE = 1e-3  # metres and radians
DEFAULT_GLOBAL_PLANNER = "RRTstar"
DEFAULT_TIME = 10.0  # seconds
DEFAULT_SEED = 0  # the same plans as seed 1 (see planning.space.seed_ompl)
MIN_OBJECT_SIZE = 1e-6  # metres
MAX_SEED = 2**64 - 1  # OMPL's seeds are 64-bit unsigned (ou.RNG.setSeed)
MAX_YAML_DEPTH = 100  # levels of nesting; a task needs about 6
MAX_YAML_VALUES = 100_000  # values in the document once aliases are expanded; a task needs about 100


class TaskError(InvalidInputError):
    """A task file or mapping is unusable; the message is one line:
    ``SOURCE: FIELD.PATH: reason (got VALUE)``."""

    def __init__(self, field: str, value, reason: str, source: str | None = None):
        super().__init__(field, value, reason)
        self.source = source
        message = f"{field}: {reason} (got {short_repr(_plain(value))})"
        if source is not None:
            message = f"{source}: {message}"
        self.args = (" ".join(message.splitlines()),)


class Tolerance(NamedTuple):
    """Goal tolerances: ``position`` (m, between contact points), ``orientation`` (rad)."""

    position: float = DEFAULT_TOLERANCE
    orientation: float = DEFAULT_TOLERANCE


@dataclass(frozen=True)
class LocalOptions:
    """Options of the local-local planner (see :class:`ompl_rolling.local.planner.LocalLocalPlanner`)."""

    mode: str
    quanta: str
    neighbourhood: float  # metres
    loops: str = "lobe"
    size_loops: bool = True


@dataclass(frozen=True)
class PlannerOptions:
    """The ``planner`` section, defaults filled in."""

    global_planner: str
    time: float  # seconds
    seed: int
    local: LocalOptions
    max_step: float | None  # metres; None: the planner's choice
    direct: bool = True  # look for a direct connection first
    route: bool = True  # roll along γ's route, turning where there is room, before steering
    optimize: bool = True  # shorten the first exact plan


@dataclass(frozen=True, eq=False)
class Task:
    """A loaded, checked task.

    Attributes
    ----------
    surface : the rolling object, as the chart of its atlas that start and goal are states of
        (its first, unless a physical start or goal rests near the edge of that one's domain:
        then the chart that has both deepest inside: :func:`~ompl_rolling.geometry.atlas.deepest_chart`).
    world : obstacles and bounds.
    start, goal : RollingState.
    start_pose, goal_pose : (R (3, 3) body to world, contact (2,) on the plane, m).
    tolerance : Tolerance.
    planner : PlannerOptions.
    source : the file's path, or ``"<mapping>"``.
    execution : the ``execution`` section's limits, or None (the default ones).
    """

    surface: Surface
    world: World
    start: RollingState
    goal: RollingState
    start_pose: tuple[np.ndarray, np.ndarray]
    goal_pose: tuple[np.ndarray, np.ndarray]
    tolerance: Tolerance
    planner: PlannerOptions
    source: str
    execution: ExecutionLimits | None = None  # the robot's limits the plan is timed with

    def verify(self, R, t, contact):
        """First-principles check of a sampled trajectory (R (N,3,3), t (N,3), contact (N,2))
        for this task: rolling, obstacles, and start and goal within the tolerance."""
        from .verification import body_of, verify_trajectory
        return verify_trajectory(body_of(self.surface), R, t, contact, start=self.start_pose,
                                 goal=self.goal_pose, position_tolerance=self.tolerance.position,
                                 orientation_tolerance=self.tolerance.orientation, obstacles=self.world)


# --------------------------------------------------------------------------- YAML

class _Loader(yaml.SafeLoader):
    """Safe loader that rejects duplicate keys and reads ``1e-3`` as a number.

    (YAML 1.1 floats need a dot, so PyYAML reads ``1e-3`` as a string: not what
    anyone writing a tolerance means.)

    It also refuses, as a :class:`yaml.MarkedYAMLError` with the place, documents
    nested more than :data:`MAX_YAML_DEPTH` levels (PyYAML would exhaust Python's
    recursion), documents whose aliases expand to more than :data:`MAX_YAML_VALUES`
    values or refer to themselves (an alias bomb: 700 bytes that expand to 10**9
    strings), and scalars Python cannot convert (an integer of 5000 digits, a date
    such as 2024-13-01)."""

    _depth = 0

    def compose_node(self, parent, index):
        if self._depth >= MAX_YAML_DEPTH:
            raise yaml.composer.ComposerError(None, None, f"nested too deeply (more than {MAX_YAML_DEPTH} levels)",
                                              self.peek_event().start_mark)
        self._depth += 1
        try:
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def compose_document(self):
        node = super().compose_document()
        _check_expansion(node)
        return node

    def construct_object(self, node, deep=False):
        try:
            return super().construct_object(node, deep=deep)
        except (ValueError, OverflowError) as exc:  # int(), datetime() on a scalar that matched their pattern
            detail = " ".join(str(exc).split(";")[0].split())
            if len(detail) > 100:
                detail = detail[:95] + " ..."
            raise yaml.constructor.ConstructorError(
                None, None, f"cannot read the value here ({type(exc).__name__}: {detail})", node.start_mark) from None


def _children(node) -> list:
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    if isinstance(node, yaml.SequenceNode):
        return node.value
    return []


def _check_expansion(root) -> None:
    """Refuse a node graph (aliases shared, not copied) that expands to more than
    MAX_YAML_VALUES values or MAX_YAML_DEPTH levels, or that contains itself. Iterative,
    each node visited once: linear in the size of the text."""
    size, depth, open_ = {}, {}, set()
    stack = [(root, False)]
    while stack:
        node, done = stack.pop()
        if done:
            open_.discard(node)
            children = _children(node)
            size[node] = 1 + sum(size[c] for c in children)
            depth[node] = 1 + max((depth[c] for c in children), default=0)
            if size[node] > MAX_YAML_VALUES:
                raise yaml.composer.ComposerError(
                    None, None, f"aliases expand this value to {size[node]} values (at most {MAX_YAML_VALUES})",
                    node.start_mark)
            if depth[node] > MAX_YAML_DEPTH:
                raise yaml.composer.ComposerError(
                    None, None, f"aliases nest this value too deeply (more than {MAX_YAML_DEPTH} levels)",
                    node.start_mark)
            continue
        if node in size:
            continue
        open_.add(node)
        stack.append((node, True))
        for child in _children(node):
            if child in open_:
                raise yaml.composer.ComposerError(None, None, "an alias refers to a value that contains it",
                                                  node.start_mark)
            if child not in size:
                stack.append((child, False))


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float", re.compile(r"^[-+]?[0-9][0-9_]*(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"))


def _construct_mapping(loader, node, deep=False):
    loader.flatten_mapping(node)
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        try:
            duplicate = key in seen
            seen.add(key)
        except TypeError:  # unhashable: construct_mapping reports it
            break
        if duplicate:
            raise yaml.constructor.ConstructorError(None, None, f"duplicate key {key!r}", key_node.start_mark)
    return loader.construct_mapping(node, deep=deep)


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def load_task(path) -> Task:
    """Read and check a task file (YAML); see the module docstring for the format.

    Raises
    ------
    TaskError
        For a missing or unreadable file, malformed YAML (with line and column), and
        every error :func:`parse_task` reports.
    """
    source = os.fspath(path)
    try:
        with open(source, encoding="utf-8") as fh:
            text = fh.read()
    except FileNotFoundError:
        raise TaskError("task", source, "no such file", source) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise TaskError("task", source, f"cannot read the file ({type(exc).__name__}: {exc})", source) from None
    loader = None
    try:
        loader = _Loader(text)  # its reader checks the characters at once
        data = loader.get_single_data()
    except yaml.MarkedYAMLError as exc:
        raise _yaml_error(text, exc.problem_mark, exc.problem, exc.context_mark, exc.context, source) from None
    except yaml.reader.ReaderError as exc:  # a character YAML does not allow: a position, no mark
        line, column = _line_column(text, exc.position)
        character = exc.character if isinstance(exc.character, int) else ord(exc.character)
        raise _yaml_error(text, yaml.Mark(source, exc.position, line, column, None, None),
                          f"unacceptable character #x{character:04x}: {exc.reason}", None, None, source) from None
    except yaml.YAMLError as exc:
        raise TaskError("yaml", None, f"malformed YAML: {exc}", source) from None
    except RecursionError:  # MAX_YAML_DEPTH comes first, unless the caller's stack leaves little room
        raise _yaml_error(text, loader.get_mark() if loader is not None else None,
                          "nested too deeply for the YAML parser", None, None, source) from None
    finally:
        if loader is not None:
            loader.dispose()
    if data is None:
        raise TaskError("task", source, "empty file: expected a mapping with object, workspace, start and goal",
                        source)
    return parse_task(data, base_dir=os.path.dirname(os.path.abspath(source)), source=source)


def _line_column(text: str, position: int) -> tuple[int, int]:
    """0-based line and column of a character index."""
    line = text.count("\n", 0, position)
    return line, position - (text.rfind("\n", 0, position) + 1)


def _yaml_error(text: str, mark, problem, context_mark, context, source) -> TaskError:
    """A TaskError on ``yaml``: the place (line and column, 1-based), PyYAML's context with its
    own place (``while scanning a quoted scalar at line 2, column 16``: where an unclosed quote
    opened), the problem; the value shown is the line, or the context's line if the problem's
    is blank (the end of the file)."""
    mark = mark or context_mark
    problem = problem or context or "malformed YAML"
    if context == problem:
        context = None
    if mark is None:
        return TaskError("yaml", None, f"malformed YAML: {problem}", source)
    lines = text.splitlines()

    def line_at(m):
        return lines[m.line].strip() if m is not None and m.line < len(lines) else ""

    where = f"line {mark.line + 1}, column {mark.column + 1}"
    if context:
        if context_mark is not None and (context_mark.line, context_mark.column) != (mark.line, mark.column):
            context = f"{context} at line {context_mark.line + 1}, column {context_mark.column + 1}"
        problem = f"{context}: {problem}"
    shown = line_at(mark) or line_at(context_mark)
    return TaskError("yaml", shown, f"malformed YAML at {where}: {problem}", source)


# --------------------------------------------------------------------------- parsing

def parse_task(mapping, base_dir=None, source: str = "<mapping>") -> Task:
    """Check a task given as a mapping (the parsed YAML) and build it.

    Parameters
    ----------
    mapping : dict
        The task, as in the module docstring.
    base_dir : path, optional
        Folder that relative mesh paths resolve against (default: the working directory).
    source : str
        Named in error messages.

    Raises
    ------
    TaskError
        Bad input or an impossible task; the message names the field path and value.
    """
    p = _Parser(source, base_dir)
    top = p.mapping("", mapping, required=fmt.TASK.required, optional=fmt.TASK.optional)
    surface = p.surface(top["object"])
    # The cheap sections before the obstacles, start and goal (whose checks compile numba kernels).
    planner = p.planner(top.get("planner", {}), surface)
    tolerance = p.tolerance(top.get("tolerance", {}))
    execution = p.execution(top["execution"]) if "execution" in top else None
    workspace = p.mapping("workspace", top["workspace"], required=fmt.WORKSPACE.required,
                          optional=fmt.WORKSPACE.optional)
    bounds = p.bounds(workspace["bounds"])
    raw_obstacles = workspace.get("obstacles", [])
    if not isinstance(raw_obstacles, list):
        raise p.error("workspace.obstacles", raw_obstacles, "expected a list of obstacles")
    obstacles = [p.obstacle(f"workspace.obstacles[{i}]", raw) for i, raw in enumerate(raw_obstacles)]
    world = World(surface, obstacles, bounds)

    surface = p.planning_chart(surface, top["start"], top["goal"])
    start, start_pose, start_field = p.state("start", top["start"], surface)
    goal, goal_pose, goal_field = p.state("goal", top["goal"], surface)

    # Impossible tasks, refused before any planning.
    if not world.fits_under_ceilings():
        i, height = world.lowest_ceiling()
        raise p.error(f"workspace.obstacles[{i}]", raw_obstacles[i],
                      f"the object is at least {world.min_body_height:.4g} m tall in every orientation and cannot "
                      f"pass under this ceiling at {height:.4g} m")
    for name, state, pose, contact_field, raw in (("start", start, start_pose, start_field, top["start"]),
                                                  ("goal", goal, goal_pose, goal_field, top["goal"])):
        if not world.contains_contact(pose[1]):
            raise p.error(contact_field, pose[1], f"contact outside the workspace bounds "
                                                  f"x in {list(bounds.x)}, y in {list(bounds.y)}")
        R, t = state_to_pose(surface, state.u, state.x, state.psi)
        hits = world.colliding_obstacles(R, t)
        if hits:
            raise p.error(name, raw, f"{name} pose in collision with {', '.join(hits)}")
    return Task(surface, world, start, goal, start_pose, goal_pose, tolerance, planner, source, execution)


class _UserCodeError(Exception):
    def __init__(self, field: str, reason: str):
        super().__init__(reason)
        self.field, self.reason = field, reason


#: Surfaces made by user modules, by (file, its SHA-256, function, parameters): a task loaded
#: again (each run of a benchmark) reuses the surface instead of compiling its chart again.
_USER_SURFACES: dict = {}


def _user_surface(path: Path, module_name: str, function: str, parameters: dict) -> Surface:
    """``function(**parameters)`` of the Python file ``path`` (named ``module_name`` in the
    task), with its description; the file is read once, and what is hashed is what runs."""
    import importlib.util
    import sys

    source = path.read_bytes()
    digest = hashlib.sha256(source).hexdigest()
    key = (str(path), module_name, digest, function, repr(sorted(parameters.items())))
    if key in _USER_SURFACES:
        return _USER_SURFACES[key]

    def why(exc: BaseException) -> str:
        text = " ".join(str(exc).split())
        return f"{type(exc).__name__}: {text}" if text else type(exc).__name__

    # A name of its own per file and content, in sys.modules while it runs and after (dataclasses,
    # pickling and typing look the module up there).
    name = "ompl_rolling_user_" + hashlib.sha256(f"{path}\0{digest}".encode()).hexdigest()[:16]
    module = sys.modules.get(name)
    if module is None:
        module = importlib.util.module_from_spec(importlib.util.spec_from_file_location(name, path))
        sys.modules[name] = module
        try:
            exec(compile(source, str(path), "exec"), module.__dict__)
        except Exception as exc:  # noqa: BLE001 - the user's code: any failure is a bad task
            del sys.modules[name]
            raise _UserCodeError("object.module", f"importing it raised {why(exc)}") from None
    make = getattr(module, function, None)
    if not callable(make):
        raise _UserCodeError("object.function", f"{path.name} has no function of that name")
    try:
        surface = make(**parameters)
    except InvalidInputError as exc:
        raise _UserCodeError("object.parameters", f"{function} refused them: {exc}") from None
    except Exception as exc:  # noqa: BLE001
        raise _UserCodeError("object.function", f"calling it raised {why(exc)}") from None
    if not isinstance(surface, Surface):
        raise _UserCodeError("object.function", f"expected it to return a Surface (a ParametricSurface, Sphere or "
                                                f"Ellipsoid), not {type(surface).__name__}")
    for chart in surface.atlas:  # (a task may be planned in any chart of the atlas)
        chart.description = {"shape": "parametric", "module": module_name, "function": function,
                             "parameters": parameters, "sha256": digest}
    _USER_SURFACES[key] = surface
    return surface


def _plain(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, tuple):
        return list(value)
    return value


def _join(prefix: str, field: str) -> str:
    return f"{prefix}.{field}" if prefix else field


def _key_name(key) -> str:
    """A mapping key as a field path shows it: as is if it is a plain string, else its
    (escaped, one-line) repr: ``'\\x1e'``, ``''``, ``' x'``."""
    if isinstance(key, str) and key and key.isprintable() and key.strip() == key and len(key) <= 40:
        return key
    return short_repr(key)


class _Parser:
    """Section parsers; every error goes through :meth:`error`, naming the full field path."""

    def __init__(self, source: str, base_dir):
        self.source = source
        self.base_dir = os.fspath(base_dir) if base_dir is not None else os.getcwd()

    def error(self, field: str, value, reason: str) -> TaskError:
        return TaskError(field, value, reason, self.source)

    @contextmanager
    def under(self, prefix: str):
        """Re-raise the package's validation errors with the field path prefixed."""
        try:
            yield
        except TaskError:
            raise
        except InvalidInputError as err:
            raise self.error(_join(prefix, err.field), err.value, err.reason) from None

    def mapping(self, path: str, value, required=(), optional=()) -> dict:
        where = path or "task"
        if not isinstance(value, dict):
            raise self.error(where, value, "expected a mapping" + (f" with keys {', '.join(required)}"
                                                                   if required else ""))
        for key in value:
            if key not in required and key not in optional:
                allowed = ", ".join(list(required) + list(optional))
                raise self.error(_join(path, _key_name(key)), value[key], f"unknown key (expected: {allowed})")
        for key in required:
            if key not in value:
                raise self.error(_join(path, key), sorted(map(str, value)),
                                 "missing required field; the keys given are")
        return value

    # -- sections ---------------------------------------------------------------------
    _SHAPES = tuple(fmt.OBJECTS)
    _SHAPE_CHOICE = f"expected {', '.join(_SHAPES[:-1])} or {_SHAPES[-1]}"

    def surface(self, raw) -> Surface:
        if isinstance(raw, dict) and "shape" in raw and not (isinstance(raw["shape"], str)
                                                             and raw["shape"] in self._SHAPES):
            # The shape first: the keys of an unknown shape ({shape: cube, size: 0.2}) are not the error.
            raise self.error("object.shape", raw["shape"], self._SHAPE_CHOICE)
        if isinstance(raw, dict) and raw.get("shape") == "parametric":
            m = self.mapping("object", raw, required=fmt.PARAMETRIC.required, optional=fmt.PARAMETRIC.optional)
            return self.user_surface(m["module"], m["function"], m.get("parameters", {}))
        if isinstance(raw, dict) and raw.get("shape") == "sphere":
            m = self.mapping("object", raw, required=fmt.SPHERE.required)
            radius = self.num("object.radius", m["radius"], positive=True)
            self.not_tiny("object.radius", radius, [radius])
            with self.under("object"):
                return Sphere(radius)
        if isinstance(raw, dict) and raw.get("shape") == "ellipsoid":
            m = self.mapping("object", raw, required=fmt.ELLIPSOID.required)
            with self.under("object"):
                axes = vector("semi_axes", m["semi_axes"], 3, positive=True)
            self.not_tiny("object.semi_axes", min(axes), list(axes))
            with self.under("object"):
                return Ellipsoid(axes)
        m = self.mapping("object", raw, required=("shape",), optional=tuple(dict.fromkeys(  # raises
            k for section in fmt.OBJECTS.values() for k in section.required + section.optional)))
        raise self.error("object.shape", m["shape"], self._SHAPE_CHOICE)

    def user_surface(self, module, function, parameters) -> Surface:
        """The surface ``function(**parameters)`` of a Python file in the task's folder returns
        (running that file's code: see the module docstring)."""
        folder = Path(self.base_dir).resolve()
        if not isinstance(module, str) or not module.endswith(".py"):
            raise self.error("object.module", module, "expected the name of a Python file (.py) in the task's folder")
        path = (folder / module).resolve()
        if not path.is_relative_to(folder):
            raise self.error("object.module", module, f"expected a file in the task's folder {folder} (user code is "
                                                      "loaded from there only)")
        if not path.is_file():
            raise self.error("object.module", module, f"no such file in {folder}")
        if not isinstance(function, str) or not function.isidentifier():
            raise self.error("object.function", function, "expected the name of a function of the module")
        if not isinstance(parameters, dict) or not all(isinstance(k, str) and k.isidentifier() for k in parameters):
            raise self.error("object.parameters", parameters, "expected a mapping of keyword arguments")
        try:  # recorded as a path relative to the task's folder, written plainly (./egg.py: egg.py)
            return _user_surface(path, path.relative_to(folder).as_posix(), function, parameters)
        except _UserCodeError as err:
            raise self.error(err.field, {"module": module, "function": function,
                                         "parameters": parameters}[err.field.split(".")[1]], err.reason) from None

    def bounds(self, raw) -> PlaneBounds:
        m = self.mapping("workspace.bounds", raw, required=fmt.BOUNDS.required)
        with self.under("workspace.bounds"):
            return PlaneBounds(m["x"], m["y"])

    _OBSTACLES = {"box": Box, "halfspace": HalfSpace, "cylinder": Cylinder, "mesh": Mesh}

    def obstacle(self, path: str, raw):
        kind = raw.get("type") if isinstance(raw, dict) else None
        if not isinstance(kind, str) or kind not in self._OBSTACLES:
            m = self.mapping(path, raw, required=("type",), optional=tuple(dict.fromkeys(
                k for section in fmt.OBSTACLES.values() for k in section.required + section.optional)))
            raise self.error(f"{path}.type", m["type"], f"expected one of {', '.join(self._OBSTACLES)}")
        cls, section = self._OBSTACLES[kind], fmt.OBSTACLES[kind]
        m = self.mapping(path, raw, required=section.required, optional=section.optional)
        kwargs = {k: v for k, v in m.items() if k != "type"}
        if kind == "mesh" and isinstance(kwargs["file"], str):
            kwargs["file"] = os.path.join(self.base_dir, os.path.expanduser(kwargs["file"]))
        with self.under(path):
            return cls(**kwargs)

    def planning_chart(self, surface: Surface, *states) -> Surface:
        """The chart of the object's atlas that the task's states are given in: its first for
        chart states (u, x, psi); for physical ones, the :func:`deepest_chart` of their contacts."""
        downs = []
        for name, raw in zip(("start", "goal"), states):
            if not (isinstance(raw, dict) and "orientation" in raw) or any(k in raw for k in fmt.CHART_STATE.required):
                return surface
            with warnings.catch_warnings():  # (said once, when the state is read)
                warnings.simplefilter("ignore", InputWarning)
                downs.append(-self.orientation(f"{name}.orientation", raw["orientation"])[2])
        return deepest_chart(surface, downs)

    def state(self, name: str, raw, surface: Surface):
        """(RollingState, (R, contact), the contact's field path)."""
        chart_keys, pose_keys = fmt.CHART_STATE.required, fmt.POSE.required
        if isinstance(raw, dict) and any(k in raw for k in chart_keys) and any(k in raw for k in pose_keys):
            raise self.error(name, raw, "mixes a physical pose (orientation, contact) and a chart state "
                                        "(u, x, psi): give one of them")
        if isinstance(raw, dict) and any(k in raw for k in chart_keys):
            m = self.mapping(name, raw, required=chart_keys)
            u = np.array(self.vec(f"{name}.u", m["u"], 2))
            x = np.array(self.vec(f"{name}.x", m["x"], 2))
            psi = self.num(f"{name}.psi", m["psi"])
            try:
                surface.check_in_domain(u, field=f"{name}.u")
                R = state_to_pose(surface, u, x, psi)[0]
            except InvalidInputError as err:
                raise self.error(err.field, err.value, f"contact {err.reason}") from None
            return RollingState.of(surface.domain.wrap(u), x, psi), (R, x), f"{name}.x"
        m = self.mapping(name, raw, required=pose_keys)
        R = self.orientation(f"{name}.orientation", m["orientation"])
        contact = np.array(self.vec(f"{name}.contact", m["contact"], 2))
        try:
            u, x, psi = contact_state(surface, R, contact)
        except (ChartDomainError, NumericalFailure) as err:
            reason = err.reason if isinstance(err, InvalidInputError) else str(err)
            raise self.error(name, raw, f"resting contact outside the chart domain: {reason}") from None
        return RollingState.of(u, x, float(psi)), (R, contact), f"{name}.contact"

    def orientation(self, field: str, raw) -> np.ndarray:
        """Rotation matrix (body to world) of a quaternion ``[x, y, z, w]``, an axis and angle
        ``{axis: [x, y, z], angle: rad}`` or a turn about the vertical ``{yaw: rad}``."""
        if isinstance(raw, dict):
            if "yaw" in raw:
                m = self.mapping(field, raw, required=fmt.YAW.required)
                return rotation_exp(np.array([0.0, 0.0, self.num(f"{field}.yaw", m["yaw"])]))
            m = self.mapping(field, raw, required=fmt.AXIS_ANGLE.required)
            axis = np.array(self.vec(f"{field}.axis", m["axis"], 3))
            angle = self.num(f"{field}.angle", m["angle"])
            length = float(np.linalg.norm(axis))
            if not length > 0:
                raise self.error(f"{field}.axis", m["axis"], "expected a non-zero axis")
            return rotation_exp(axis / length * angle)
        if not isinstance(raw, (list, tuple, np.ndarray)):
            raise self.error(field, raw, "expected a quaternion [x, y, z, w], {axis: [x, y, z], angle: a} or {yaw: a}")
        q = np.array(self.vec(field, raw, 4))
        norm = float(np.linalg.norm(q))
        if not abs(norm - 1.0) <= UNIT_QUATERNION_TOLERANCE:  # not normalised: another rotation may be meant
            raise self.error(field, raw, f"expected a unit quaternion [x, y, z, w] (its length is {norm:.6g})")
        if abs(norm - 1.0) > UNIT_QUATERNION_SILENT:
            warnings.warn(InputWarning(f"{self.source}: {field}: a quaternion of length {norm:.9g}, normalised"),
                          stacklevel=2)
        with self.under(""):  # quaternion_to_matrix names the field itself
            return quaternion_to_matrix(q, field=field)

    def tolerance(self, raw) -> Tolerance:
        m = self.mapping("tolerance", raw, optional=fmt.TOLERANCE.optional)
        return Tolerance(*(self.num(f"tolerance.{k}", m.get(k, DEFAULT_TOLERANCE), positive=True)
                           for k in ("position", "orientation")))

    def execution(self, raw) -> ExecutionLimits:
        m = self.mapping("execution", raw, required=fmt.EXECUTION.required, optional=fmt.EXECUTION.optional)
        return ExecutionLimits(**{k: self.num(f"execution.{k}", v, positive=True) for k, v in m.items()})

    def planner(self, raw, surface: Surface) -> PlannerOptions:
        m = self.mapping("planner", raw, optional=fmt.PLANNER.optional)
        from .planning.planner import available_global_planners, unknown_planner_reason  # compiles nothing

        name = m.get("global", DEFAULT_GLOBAL_PLANNER)
        if not isinstance(name, str) or not name.strip():
            raise self.error("planner.global", name, "expected the name of an OMPL geometric planner")
        if name.strip() not in available_global_planners():
            raise self.error("planner.global", name, unknown_planner_reason())
        time = self.num("planner.time", m.get("time", DEFAULT_TIME), positive=True)
        seed = m.get("seed", DEFAULT_SEED)
        if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or not 0 <= seed <= MAX_SEED:
            raise self.error("planner.seed", seed, "expected a non-negative integer below 2**64 (OMPL's seeds "
                                                   "are 64-bit)")
        local = self.mapping("planner.local", m.get("local", {}), optional=fmt.LOCAL.optional)
        mode = local.get("mode", MODES[0])
        if mode not in MODES:
            raise self.error("planner.local.mode", mode, f"expected one of {', '.join(MODES)}")
        quanta = local.get("quanta", QUANTA[0])
        if quanta not in QUANTA:
            raise self.error("planner.local.quanta", quanta, f"expected one of {', '.join(QUANTA)}")
        if "neighbourhood" in local:
            neighbourhood = self.num("planner.local.neighbourhood", local["neighbourhood"], positive=True)
        else:  # derived from the object's size (already checked): not held to the limits on what is typed in
            neighbourhood = float(default_neighbourhood(surface))
        loops = local.get("loops", "lobe")
        if loops not in FAMILIES:
            raise self.error("planner.local.loops", loops, f"expected one of {', '.join(FAMILIES)}")
        max_step = m.get("max_step")
        if max_step is not None:
            max_step = self.num("planner.max_step", max_step, positive=True)
        switches = {key: self.flag(f"planner.{key}", m.get(key, True)) for key in ("direct", "route", "optimize")}
        return PlannerOptions(name.strip(), time, int(seed),
                              LocalOptions(mode, quanta, neighbourhood, loops,
                                           self.flag("planner.local.size_loops", local.get("size_loops", True))),
                              max_step, **switches)

    # -- values -----------------------------------------------------------------------
    def not_tiny(self, field: str, size: float, value) -> None:
        # Curvatures go as 1/size²: below a micrometre they overflow (and no real object is that small).
        if size < MIN_OBJECT_SIZE:
            raise self.error(field, value, f"expected sizes of at least {MIN_OBJECT_SIZE:g} m")

    def flag(self, field: str, value) -> bool:
        if not isinstance(value, bool):
            raise self.error(field, value, "expected true or false")
        return value

    def num(self, field: str, value, positive: bool = False) -> float:
        with self.under(""):
            return real(field, value, positive=positive)

    def vec(self, field: str, value, n: int) -> tuple[float, ...]:
        with self.under(""):
            return vector(field, value, n)
