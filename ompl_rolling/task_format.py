"""The task file's format in one place: every section, its keys (required or optional), what
each value is and means.

The parser (:mod:`ompl_rolling.task`) takes every section's keys from here, and
:func:`json_schema` writes the whole as a JSON Schema (``ompl-rolling schema``) for editors
to complete and check task files. The schema states the structure and the kinds of values
(numbers and their signs and ranges, lists and their lengths, names from a fixed set); the
parser also checks what a schema cannot: the geometry (start and goal free and inside the
bounds, the object under every ceiling), files (meshes, a user's surface module), sizes
below a micrometre, ordered bounds. Its errors name the field and the value in one line.
"""

from __future__ import annotations

from dataclasses import dataclass

from .local.families import FAMILIES
from .local.planner import MODES, QUANTA
from .world.obstacles import LIMIT

SCHEMA_ID = "urn:ompl_rolling:task-schema:1"  # a name, not an address


@dataclass(frozen=True)
class Key:
    """A key of a section: its name, its value's JSON Schema, whether it is required."""

    name: str
    schema: dict
    required: bool = False
    description: str = ""


@dataclass(frozen=True)
class Section:
    """A mapping of the task file: its keys, in order."""

    keys: tuple[Key, ...]
    description: str = ""

    @property
    def required(self) -> tuple[str, ...]:
        return tuple(k.name for k in self.keys if k.required)

    @property
    def optional(self) -> tuple[str, ...]:
        return tuple(k.name for k in self.keys if not k.required)

    def schema(self) -> dict:
        out = {"type": "object", "properties": {k.name: {**k.schema, **({"description": k.description}
                                                                        if k.description else {})}
                                                for k in self.keys},
               "additionalProperties": False}
        if self.required:
            out["required"] = list(self.required)
        if self.description:
            out["description"] = self.description
        return out


# -- values -----------------------------------------------------------------------------

def number(*, positive: bool = False, default=None) -> dict:
    """A finite number of magnitude at most LIMIT (the parser's bound on what is typed in)."""
    out = {"type": "number", "minimum": -LIMIT, "maximum": LIMIT}
    if positive:
        out = {"type": "number", "exclusiveMinimum": 0, "maximum": LIMIT}
    return out if default is None else {**out, "default": default}


def vector(n: int, *, positive: bool = False) -> dict:
    return {"type": "array", "items": number(positive=positive), "minItems": n, "maxItems": n}


def const(value) -> dict:
    return {"const": value}


def one_of(*values) -> dict:
    return {"enum": list(values)}


def boolean(default: bool) -> dict:
    return {"type": "boolean", "default": default}


def string() -> dict:
    return {"type": "string", "minLength": 1}


def any_of(*sections: Section) -> dict:
    return {"oneOf": [s.schema() for s in sections]}


# -- sections ---------------------------------------------------------------------------

SPHERE = Section((Key("shape", const("sphere"), True), Key("radius", number(positive=True), True, "m")),
                 "A ball")
ELLIPSOID = Section((Key("shape", const("ellipsoid"), True),
                     Key("semi_axes", vector(3, positive=True), True, "m, along body x, y, z")),
                    "An ellipsoid (triaxial or of revolution)")
PARAMETRIC = Section((Key("shape", const("parametric"), True),
                      Key("module", {"type": "string", "pattern": r"\.py$"}, True,
                          "a Python file in the task's folder (loading the task runs it)"),
                      Key("function", {"type": "string", "pattern": r"^[A-Za-z_][A-Za-z0-9_]*$"}, True,
                          "the function of the module that returns the surface"),
                      Key("parameters", {"type": "object", "default": {}}, False,
                          "keyword arguments of the function")),
                     "A user's surface, made by a function of a Python file beside the task")
OBJECTS = {"sphere": SPHERE, "ellipsoid": ELLIPSOID, "parametric": PARAMETRIC}

BOUNDS = Section((Key("x", vector(2), True, "[lo, hi], m"), Key("y", vector(2), True, "[lo, hi], m")),
                 "Where the contact point may be on the plane")
_NAME = Key("name", string(), False, "named in messages and pictures")
BOX = Section((Key("type", const("box"), True), Key("center", vector(3), True, "m"),
               Key("size", vector(3, positive=True), True, "full side lengths, m"),
               Key("yaw", number(default=0.0), False, "rad, about the vertical"), _NAME))
HALFSPACE = Section((Key("type", const("halfspace"), True), Key("normal", vector(3), True),
                     Key("offset", number(), True, "forbidden where normal · p > offset"), _NAME))
CYLINDER = Section((Key("type", const("cylinder"), True), Key("center", vector(3), True, "m"),
                    Key("radius", number(positive=True), True, "m"), Key("height", number(positive=True), True, "m"),
                    Key("axis", vector(3), False, "default vertical"),
                    Key("tilt", number(), False, "rad from the vertical (with yaw: its azimuth)"),
                    Key("yaw", number(), False, "rad"), _NAME))
# An axis, or a tilt and yaw: not both (the parser lets zero tilt and yaw pass with an axis).
CYLINDER_SCHEMA = {**CYLINDER.schema(), "not": {"anyOf": [{"required": ["axis", "tilt"]}, {"required": ["axis", "yaw"]}]}}
MESH = Section((Key("type", const("mesh"), True),
                Key("file", string(), True, "a mesh file (STL, OBJ, ...), relative to the task's folder"),
                Key("position", vector(3), False, "m"), Key("yaw", number(default=0.0), False, "rad"),
                Key("scale", number(positive=True, default=1.0), False), _NAME))
OBSTACLES = {"box": BOX, "halfspace": HALFSPACE, "cylinder": CYLINDER, "mesh": MESH}
WORKSPACE = Section((Key("bounds", BOUNDS.schema(), True),
                     Key("obstacles", {"type": "array", "items": {"oneOf": [
                         CYLINDER_SCHEMA if section is CYLINDER else section.schema() for section in OBSTACLES.values()]},
                         "default": []}, False,
                         "the floor z = 0 is not one")))

AXIS_ANGLE = Section((Key("axis", vector(3), True), Key("angle", number(), True, "rad")), "A rotation about an axis")
YAW = Section((Key("yaw", number(), True, "rad"),), "A turn about the vertical")
QUATERNION = {**vector(4), "description": "[x, y, z, w], of unit length (within 1e-4)"}
POSE = Section((Key("orientation", {"oneOf": [QUATERNION, AXIS_ANGLE.schema(), YAW.schema()]}, True,
                    "body to world"),
                Key("contact", vector(2), True, "the lowest point's place on the plane, m")),
               "The body resting on the plane")
CHART_STATE = Section((Key("u", vector(2), True, "chart point of the contact on the body"),
                       Key("x", vector(2), True, "contact on the plane, m"), Key("psi", number(), True, "rad")),
                      "A state of the planner's space")
STATE = {"oneOf": [POSE.schema(), CHART_STATE.schema()]}

TOLERANCE = Section((Key("position", number(positive=True, default=1e-3), False, "m"),
                     Key("orientation", number(positive=True, default=1e-3), False, "rad")))
EXECUTION = Section((Key("max_speed", number(positive=True), True, "contact speed, m/s"),
                     Key("max_accel", number(positive=True), True, "contact acceleration, m/s²"),
                     Key("max_angular_speed", number(positive=True), False, "rad/s"),
                     Key("max_angular_accel", number(positive=True), False, "rad/s²")),
                    "The robot's limits, for the plan's timing")
LOCAL = Section((Key("mode", {**one_of(*MODES), "default": MODES[0]}), Key("quanta", {**one_of(*QUANTA),
                                                                                    "default": QUANTA[0]}),
                 Key("neighbourhood", number(positive=True), False, "m"),
                 Key("loops", {**one_of(*FAMILIES), "default": "lobe"}),
                 Key("size_loops", boolean(True))))


PLANNER = Section((Key("global", {**string(), "default": "RRTstar"}, False,
                       "OMPL's geometric planner for the holonomic path"),
                   Key("time", number(positive=True, default=10.0), False, "s"),
                   Key("seed", {"type": "integer", "minimum": 0, "maximum": 2**64 - 1, "default": 0}),
                   Key("local", LOCAL.schema()), Key("max_step", number(positive=True), False, "m"),
                   Key("direct", boolean(True)), Key("route", boolean(True)), Key("optimize", boolean(True))))

TASK = Section((Key("object", any_of(*OBJECTS.values()), True, "the rolling object"),
                Key("workspace", WORKSPACE.schema(), True),
                Key("start", STATE, True), Key("goal", STATE, True),
                Key("tolerance", TOLERANCE.schema()), Key("planner", PLANNER.schema()),
                Key("execution", EXECUTION.schema())),
               "A rolling task for ompl_rolling: an object, a workspace, a start and a goal")


def json_schema() -> dict:
    """The task format as a JSON Schema (draft 2020-12); ``planner.global`` lists the
    planners of this OMPL build."""
    from .planning.planner import available_global_planners  # compiles nothing

    schema = {"$schema": "https://json-schema.org/draft/2020-12/schema", "$id": SCHEMA_ID,
              "title": "ompl_rolling task", **TASK.schema()}
    schema["properties"]["planner"]["properties"]["global"]["enum"] = available_global_planners()
    return schema
