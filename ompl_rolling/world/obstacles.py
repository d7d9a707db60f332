"""Obstacle specifications: boxes, half-spaces, cylinders and triangle meshes (world frame, metres).

Specs are plain frozen values, validated on construction with
:class:`~ompl_rolling.errors.InvalidInputError` naming the field and the value
received; :class:`~ompl_rolling.world.collision.World` turns them into FCL
geometry. The floor ``z = 0`` that the object rolls on is not an obstacle.

Each spec has an optional ``name`` used in messages; the world names unnamed
obstacles by their position, e.g. ``"obstacles[2] (box)"``.

The small validators at the top (:func:`real`, :func:`vector`, ...) are shared
with the task-file loader, so a field is checked in one place whatever the entry
point.
"""

from __future__ import annotations

import math
import numbers
import os
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from ..errors import InvalidInputError

__all__ = ["Box", "Cylinder", "HalfSpace", "Mesh", "Obstacle", "real", "vector"]


# --------------------------------------------------------------------------- validators

#: Largest magnitude accepted for any number (metres, radians): far beyond any real
#: scene, and small enough that squares and sums in the distance code stay finite.
LIMIT = 1e6

def _plain(value):
    """Value as a message shows it: nested lists instead of arrays (their repr can span lines)."""
    return value.tolist() if isinstance(value, np.ndarray) else value


#: What :func:`_as_float` returns for a number too large for a float (an integer of
#: 400 digits): finite, and beyond :data:`LIMIT`.
_TOO_LARGE = float(2 * LIMIT)


def _as_float(value: numbers.Real) -> float:
    """``float(value)``, or :data:`_TOO_LARGE` when it overflows (a huge ``int`` or ``Fraction``)."""
    try:
        return float(value)
    except OverflowError:
        return _TOO_LARGE


def real(field_name: str, value, *, positive: bool = False, nonnegative: bool = False) -> float:
    """A finite real number (bools rejected: YAML turns ``yes`` into True)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InvalidInputError(field_name, _plain(value), "expected a number")
    v = _as_float(value)
    if not math.isfinite(v):
        raise InvalidInputError(field_name, value, "expected a finite number")
    if abs(v) > LIMIT:
        raise InvalidInputError(field_name, value, f"expected a magnitude of at most {LIMIT:g}")
    if positive and not v > 0:
        raise InvalidInputError(field_name, value, "expected a positive number")
    if nonnegative and not v >= 0:
        raise InvalidInputError(field_name, value, "expected a non-negative number")
    return v


def vector(field_name: str, value, n: int, *, positive: bool = False) -> tuple[float, ...]:
    """A sequence of ``n`` finite real numbers, as a tuple of floats."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise InvalidInputError(field_name, _plain(value), f"expected a list of {n} numbers")
    out = []
    for v in value:
        if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(f := _as_float(v)):
            raise InvalidInputError(field_name, list(value), f"expected a list of {n} finite numbers")
        if abs(f) > LIMIT:
            raise InvalidInputError(field_name, list(value), f"expected magnitudes of at most {LIMIT:g}")
        if positive and not f > 0:
            raise InvalidInputError(field_name, list(value), f"expected {n} positive numbers")
        out.append(f)
    return tuple(out)


def direction(field_name: str, value) -> tuple[float, float, float]:
    """A non-zero 3-vector (not normalised)."""
    v = vector(field_name, value, 3)
    if math.hypot(*v) < 1e-12:
        raise InvalidInputError(field_name, list(v), "expected a non-zero direction")
    return v


def _name(value) -> str | None:
    if value is not None and (not isinstance(value, str) or not value.strip()):
        raise InvalidInputError("name", _plain(value), "expected a non-empty string")
    return value


def yaw_matrix(yaw: float) -> np.ndarray:
    """Rotation (3, 3) by ``yaw`` radians about the world z axis."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


# --------------------------------------------------------------------------- specs

@dataclass(frozen=True)
class Box:
    """Box with centre ``center`` (3,), full side lengths ``size`` (3,) and a rotation
    ``yaw`` (radians) about the vertical through its centre."""

    center: tuple[float, float, float]
    size: tuple[float, float, float]
    yaw: float = 0.0
    name: str | None = None
    kind: ClassVar[str] = "box"

    def __post_init__(self):
        object.__setattr__(self, "center", vector("center", self.center, 3))
        object.__setattr__(self, "size", vector("size", self.size, 3, positive=True))
        object.__setattr__(self, "yaw", real("yaw", self.yaw))
        object.__setattr__(self, "name", _name(self.name))

    @property
    def rotation(self) -> np.ndarray:
        """Box frame to world (3, 3)."""
        return yaw_matrix(self.yaw)


@dataclass(frozen=True)
class HalfSpace:
    """A wall or ceiling: the solid where ``normal · p > offset`` is forbidden.

    A ceiling at 25 cm is ``HalfSpace(normal=(0, 0, 1), offset=0.25)``; a wall
    beyond ``y = 0.275`` is ``HalfSpace((0, 1, 0), 0.275)``. ``normal`` need not
    be a unit vector (the condition is scaled by ``|normal|``).
    """

    normal: tuple[float, float, float]
    offset: float
    name: str | None = None
    kind: ClassVar[str] = "halfspace"

    def __post_init__(self):
        object.__setattr__(self, "normal", direction("normal", self.normal))
        object.__setattr__(self, "offset", real("offset", self.offset))
        object.__setattr__(self, "name", _name(self.name))

    @property
    def unit_normal(self) -> np.ndarray:
        n = np.array(self.normal)
        return n / np.linalg.norm(n)

    @property
    def unit_offset(self) -> float:
        """Offset for the unit normal: forbidden where ``unit_normal · p > unit_offset``."""
        return self.offset / float(np.linalg.norm(self.normal))

    @property
    def ceiling_height(self) -> float | None:
        """Height of a horizontal ceiling (normal straight up), else None."""
        n = self.unit_normal
        return self.unit_offset if n[2] > 1.0 - 1e-12 else None


@dataclass(frozen=True)
class Cylinder:
    """Solid cylinder: centre ``center`` (3,), ``radius``, full ``height`` along its axis.

    The axis is vertical by default; give either ``axis`` (a 3-vector) or ``tilt``
    (radians from the vertical) towards the azimuth ``yaw`` (radians from world x).
    """

    center: tuple[float, float, float]
    radius: float
    height: float
    axis: tuple[float, float, float] | None = None
    tilt: float = 0.0
    yaw: float = 0.0
    name: str | None = None
    kind: ClassVar[str] = "cylinder"

    def __post_init__(self):
        object.__setattr__(self, "center", vector("center", self.center, 3))
        object.__setattr__(self, "radius", real("radius", self.radius, positive=True))
        object.__setattr__(self, "height", real("height", self.height, positive=True))
        object.__setattr__(self, "tilt", real("tilt", self.tilt))
        object.__setattr__(self, "yaw", real("yaw", self.yaw))
        if self.axis is not None:
            object.__setattr__(self, "axis", direction("axis", self.axis))
            if self.tilt != 0.0 or self.yaw != 0.0:
                raise InvalidInputError("axis", list(self.axis), "give either axis or tilt/yaw, not both")
        object.__setattr__(self, "name", _name(self.name))

    @property
    def axis_vector(self) -> np.ndarray:
        """Unit axis (3,)."""
        if self.axis is not None:
            a = np.array(self.axis)
            return a / np.linalg.norm(a)
        st = math.sin(self.tilt)
        return np.array([st * math.cos(self.yaw), st * math.sin(self.yaw), math.cos(self.tilt)])

    @property
    def rotation(self) -> np.ndarray:
        """A rotation (3, 3) taking the local z axis (FCL's cylinder axis) to :attr:`axis_vector`."""
        a = self.axis_vector
        helper = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        x = np.cross(helper, a)
        x /= np.linalg.norm(x)
        return np.column_stack([x, np.cross(a, x), a])


@dataclass(frozen=True)
class Mesh:
    """Triangle mesh read with trimesh from ``file`` (any format trimesh reads: STL, OBJ, PLY, ...).

    The file's vertices are scaled by ``scale``, rotated by ``yaw`` (radians) about
    the vertical and moved by ``position`` (3,): ``p = position + Rz(yaw) · scale · v``.
    A closed (watertight) mesh is a solid: a body entirely inside it is in collision.
    """

    file: str
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    yaw: float = 0.0
    scale: float = 1.0
    name: str | None = None
    kind: ClassVar[str] = "mesh"
    vertices: np.ndarray = field(init=False, repr=False, compare=False)  # (n, 3), world frame
    faces: np.ndarray = field(init=False, repr=False, compare=False)  # (m, 3) int32
    watertight: bool = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        if not isinstance(self.file, (str, os.PathLike)) or not str(self.file):
            raise InvalidInputError("file", _plain(self.file), "expected a file path")
        object.__setattr__(self, "file", os.fspath(self.file))
        object.__setattr__(self, "position", vector("position", self.position, 3))
        object.__setattr__(self, "yaw", real("yaw", self.yaw))
        object.__setattr__(self, "scale", real("scale", self.scale, positive=True))
        object.__setattr__(self, "name", _name(self.name))
        mesh = _read_mesh(self.file)
        v = np.asarray(mesh.vertices, dtype=float) * self.scale
        v = v @ yaw_matrix(self.yaw).T + np.array(self.position)
        object.__setattr__(self, "vertices", np.ascontiguousarray(v))
        object.__setattr__(self, "faces", np.ascontiguousarray(mesh.faces, dtype=np.int32))
        object.__setattr__(self, "watertight", bool(mesh.is_watertight))


def _read_mesh(path: str):
    import trimesh  # imported here: only mesh obstacles need it

    if not os.path.isfile(path):
        raise InvalidInputError("file", path, "no such file")
    try:
        mesh = trimesh.load(path, force="mesh")
    except Exception as exc:  # trimesh raises many kinds; the message is what matters
        first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        raise InvalidInputError("file", path, f"cannot read a mesh from it ({first})") from None
    faces = np.asarray(getattr(mesh, "faces", np.empty((0, 3))))
    vertices = np.asarray(getattr(mesh, "vertices", np.empty((0, 3))), dtype=float)
    if faces.ndim != 2 or faces.shape[0] == 0:
        raise InvalidInputError("file", path, "the mesh has no triangles")
    if not np.all(np.isfinite(vertices)):
        raise InvalidInputError("file", path, "the mesh has non-finite vertices")
    return mesh


#: Any obstacle spec.
Obstacle = Box | HalfSpace | Cylinder | Mesh
