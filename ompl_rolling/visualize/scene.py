"""The 3-D scene of a plan: glTF binary (``.glb``)."""

from __future__ import annotations

import json
import math
import struct
from pathlib import Path

import numpy as np

from ..errors import InvalidInputError
from ..kinematics.pose import matrix_to_quaternion
from ..trajectory import write_bytes_atomic
from ._common import (_as_traj, _BodyModel, _CEILING, _check_suffix, _cmap, _decimate, _FLOOR, _GOAL, _instants,
                      _OBSTACLE, _PALE_BODY, _scene, SCENE_SUFFIXES, _title, _WALL)


def _rgba(colour, alpha: float = 1.0) -> list[int]:
    from matplotlib.colors import to_rgba

    r, g, b, _ = to_rgba(colour)
    return [round(255 * r), round(255 * g), round(255 * b), round(255 * alpha)]


def _material(colour, alpha: float = 1.0, metallic: float = 0.0, roughness: float = 0.8):
    import trimesh
    from trimesh.visual.material import PBRMaterial

    material = PBRMaterial(baseColorFactor=_rgba(colour, alpha), metallicFactor=metallic,
                           roughnessFactor=roughness, alphaMode="BLEND" if alpha < 1 else "OPAQUE",
                           doubleSided=alpha < 1)
    return trimesh.visual.TextureVisuals(material=material)


def _polytope(planes: list[tuple[np.ndarray, float]]):
    """Convex mesh of ``{p : n · p ≤ d for every (n, d)}`` (bounded), or None when empty."""
    import trimesh
    from scipy.optimize import linprog
    from scipy.spatial import HalfspaceIntersection, QhullError

    A = np.array([n for n, _ in planes], float)
    b = np.array([d for _, d in planes], float)
    norms = np.linalg.norm(A, axis=1)
    # Chebyshev centre: the deepest interior point.
    res = linprog(np.r_[0, 0, 0, -1], A_ub=np.column_stack([A, norms]), b_ub=b,
                  bounds=[(None, None)] * 3 + [(0, None)])
    if not res.success or res.x[3] < 1e-9:
        return None
    try:
        corners = HalfspaceIntersection(np.column_stack([A, -b]), res.x[:3]).intersections
    except QhullError:
        return None
    return trimesh.convex.convex_hull(corners)


def _tube(points: np.ndarray, up: np.ndarray, radius: float, sides: int = 6):
    """A thin tube (trimesh) along a polyline (n, 3); ``up`` (n, 3) orients its cross-sections."""
    import trimesh

    n = len(points)
    tangent = np.gradient(points, axis=0)
    tangent /= np.maximum(np.linalg.norm(tangent, axis=1, keepdims=True), 1e-15)
    b1 = np.cross(tangent, up)
    b1 /= np.maximum(np.linalg.norm(b1, axis=1, keepdims=True), 1e-15)
    b2 = np.cross(b1, tangent)
    phi = np.linspace(0, 2 * math.pi, sides, endpoint=False)
    rings = points[:, None, :] + radius * (np.cos(phi)[None, :, None] * b1[:, None, :]
                                           + np.sin(phi)[None, :, None] * b2[:, None, :])
    vertices = rings.reshape(-1, 3)
    i = np.arange(n - 1)[:, None] * sides
    j = np.arange(sides)[None, :]
    a, b_, c, d = i + j, i + (j + 1) % sides, i + sides + j, i + sides + (j + 1) % sides
    # Segment by segment (2 × sides triangles each), so that a prefix of the faces is a prefix of the tube.
    faces = np.concatenate([np.stack([a, b_, d], -1), np.stack([a, d, c], -1)], axis=1).reshape(-1, 3)
    return trimesh.Trimesh(vertices, faces, process=False)


def _pose_matrix(R, t) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = t
    return T


def _add_animation(glb: bytes, node_name: str, times, translations, quaternions) -> bytes:
    """``glb`` with a glTF animation ``rolling`` of the node ``node_name``: its translation
    and rotation (quaternions x, y, z, w) at ``times`` (s), linearly interpolated.

    trimesh writes no animations: the keyframes are appended to the binary chunk as three
    float32 accessors, and the node's ``matrix`` becomes translation and rotation (glTF
    animates only those)."""
    magic, version, _ = struct.unpack_from("<4sII", glb, 0)
    json_length, json_type = struct.unpack_from("<I4s", glb, 12)
    if magic != b"glTF" or version != 2 or json_type != b"JSON":  # pragma: no cover - trimesh's own output
        raise ValueError("not a glTF 2 binary")
    document = json.loads(glb[20:20 + json_length])
    rest = glb[20 + json_length:]
    binary = b""
    if rest:
        bin_length, bin_type = struct.unpack_from("<I4s", rest, 0)
        if bin_type != b"BIN\0":  # pragma: no cover - trimesh's own output
            raise ValueError("a GLB whose second chunk is not its binary one")
        binary = rest[8:8 + bin_length]
    arrays = [np.asarray(times, dtype="<f4"), np.asarray(translations, dtype="<f4"),
              np.asarray(quaternions, dtype="<f4")]
    document.setdefault("bufferViews", [])
    first_accessor = len(document.setdefault("accessors", []))
    for array, kind in zip(arrays, ("SCALAR", "VEC3", "VEC4")):
        binary += b"\0" * (-len(binary) % 4)
        document["bufferViews"].append({"buffer": 0, "byteOffset": len(binary), "byteLength": array.nbytes})
        accessor = {"bufferView": len(document["bufferViews"]) - 1, "componentType": 5126, "count": len(array),
                    "type": kind}
        if kind == "SCALAR":  # an animation's input needs its range
            accessor.update(min=[float(array.min())], max=[float(array.max())])
        document["accessors"].append(accessor)
        binary += array.tobytes()
    binary += b"\0" * (-len(binary) % 4)
    if len(document.get("buffers", [])) > 1:  # pragma: no cover - trimesh writes one
        raise ValueError("a GLB with more than one buffer")
    document["buffers"] = [{"byteLength": len(binary)}]
    node = next(i for i, n in enumerate(document["nodes"]) if n.get("name") == node_name)
    document["nodes"][node].pop("matrix", None)
    document["nodes"][node].update(translation=arrays[1][0].tolist(), rotation=arrays[2][0].tolist())
    document.setdefault("animations", []).append({
        "name": "rolling",
        "samplers": [{"input": first_accessor, "output": first_accessor + k, "interpolation": "LINEAR"}
                     for k in (1, 2)],
        "channels": [{"sampler": 0, "target": {"node": node, "path": "translation"}},
                     {"sampler": 1, "target": {"node": node, "path": "rotation"}}]})
    text = json.dumps(document, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    total = 12 + 8 + len(text) + 8 + len(binary)
    return (struct.pack("<4sII", b"glTF", 2, total) + struct.pack("<I4s", len(text), b"JSON") + text
            + struct.pack("<I4s", len(binary), b"BIN\0") + binary)


#: The nodes and geometries of the scene other than the obstacles (and the snapshots body_NN).
_SCENE_NODES = {"world", "z_up", "floor", "body", "body_snapshot", "goal", "trace_plane", "trace_object"}

#: glTF is y-up: the root node turns the package's z-up world into it.
_Z_UP_TO_Y_UP = np.array([[1.0, 0, 0, 0], [0, 0, 1, 0], [0, -1, 0, 0], [0, 0, 0, 1]])


def export_glb(task, trajectory, path, *, frames: int = 12, trace_points: int = 6000,
               keyframes: int = 4000) -> Path:
    """Write a 3-D scene of the plan as glTF binary (``.glb``), atomically.

    Nodes (all under the root ``z_up``, which turns the z-up world into glTF's y-up; world
    metres below it):

    - ``floor``: a thin slab under ``z = 0`` covering the view;
    - ``obstacles[i] (kind)`` (or the obstacle's name): boxes, cylinders and meshes as they are;
      half-spaces as slabs 1 cm thick on their forbidden side, clipped to the view (walls and
      ceilings half transparent);
    - ``body``: the body (coloured quadrants show its rotation), at the start pose and moved by
      the glTF animation ``rolling``: its translation and rotation at up to ``keyframes``
      samples, evenly spread in rolled length, at the samples' times (a timed trajectory's
      ``t``; else the rolled length at 0.1 m/s), interpolated linearly (rotations by slerp);
    - ``body_00`` … : the body, pale and transparent, at ``frames`` poses along the path,
      evenly spread in rolled length (one mesh, ``body_snapshot``, shared; none for 0);
    - ``goal``: the goal pose, transparent (when the task is given);
    - ``trace_plane``: the contact trace on the plane, a thin tube (at most ``trace_points``
      points); ``trace_object``: the contact trace on the object's surface, a child of
      ``body`` (it moves with it).

    Geometries: ``floor``, one per obstacle, ``body``, ``body_snapshot`` (when ``frames``),
    ``goal`` (with a task), ``trace_plane``, ``trace_object``. ``trimesh.load(path)`` reads it back as a Scene.
    """
    path = _check_suffix(path, SCENE_SUFFIXES, "a 3-D scene")
    data, _ = scene_glb(task, trajectory, frames=frames, trace_points=trace_points, keyframes=keyframes)
    return write_bytes_atomic(data, path)


def scene_glb(task, trajectory, *, frames: int = 12, trace_points: int = 6000,
              keyframes: int = 4000) -> tuple[bytes, dict]:
    """The scene of :func:`export_glb` as bytes, and what a player needs besides:
    ``{"trace_s": rolled length at each point of the traces, "key_s", "key_t": rolled length
    and time of each keyframe, "rolled_length": m, "duration": s, "timed": bool, "title": the
    summary's title line}``."""
    import trimesh

    from ..world import Box, Cylinder, HalfSpace, Mesh

    for name, value, least in (("frames", frames, 0), ("keyframes", keyframes, 2)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < least:
            raise InvalidInputError(name, value, f"expected an integer ≥ {least}")
    traj = _as_traj(trajectory, task)
    scene = _scene(task, traj)
    body = scene.body
    size = body.size

    out = trimesh.Scene(base_frame="world")
    out.graph.update(frame_from="world", frame_to="z_up", matrix=_Z_UP_TO_Y_UP)

    def add(geometry, name, node=None, transform=None):
        out.add_geometry(geometry, geom_name=name, node_name=node or name, parent_node_name="z_up",
                         transform=np.eye(4) if transform is None else transform)

    (x0, x1), (y0, y1) = scene.xlim, scene.ylim
    thick = 0.01 * max(x1 - x0, y1 - y0)
    # Walls up to the lowest ceiling (and it on them), else a little above the scene's tallest things.
    ztop = scene.ceilings[0] + thick if scene.ceilings else max(scene.zlim[1], 1.5 * max(2 * size, 1e-3))
    floor = trimesh.creation.box(extents=[x1 - x0, y1 - y0, thick],
                                 transform=trimesh.transformations.translation_matrix(
                                     [(x0 + x1) / 2, (y0 + y1) / 2, -thick / 2]))
    floor.visual = _material(_FLOOR)
    add(floor, "floor")

    view_box = [(np.array([1.0, 0, 0]), x1), (np.array([-1.0, 0, 0]), -x0), (np.array([0, 1.0, 0]), y1),
                (np.array([0, -1.0, 0]), -y0), (np.array([0, 0, 1.0]), ztop), (np.array([0, 0, -1.0]), 0.0)]
    world = task.world if task is not None else None
    for i, spec in enumerate(scene.obstacles):
        name = world.names[i] if world is not None else f"obstacles[{i}] ({spec.kind})"
        if name in _SCENE_NODES or name.startswith("body_"):  # the scene's own names stay its own
            name = f"{name} (obstacles[{i}])"
        if isinstance(spec, HalfSpace):
            n, d = spec.unit_normal, spec.unit_offset
            mesh = _polytope(view_box + [(-n, -d), (n, d + thick)])
            if mesh is None:
                continue
            ceiling = n[2] > 0.5
            mesh.visual = _material(_CEILING if ceiling else _WALL, alpha=0.35 if ceiling else 0.5)
        elif isinstance(spec, Box):
            mesh = trimesh.creation.box(extents=spec.size, transform=_pose_matrix(spec.rotation, spec.center))
            mesh.visual = _material(_OBSTACLE)
        elif isinstance(spec, Cylinder):
            mesh = trimesh.creation.cylinder(radius=spec.radius, height=spec.height, sections=64,
                                             transform=_pose_matrix(spec.rotation, spec.center))
            mesh.visual = _material(_OBSTACLE)
        elif isinstance(spec, Mesh):
            mesh = trimesh.Trimesh(spec.vertices, spec.faces, process=False)
            mesh.visual = _material(_OBSTACLE)
        else:  # pragma: no cover - World accepts no other kind
            continue
        add(mesh, name)

    # The body: one mesh (smoother than the pictures'), coloured quadrants, at several poses.
    fine = _BodyModel(scene.surface, subdivisions=4)
    body_mesh = trimesh.Trimesh(fine.vertices, fine.faces, process=False)
    body_mesh.visual.face_colors = np.column_stack([np.round(255 * fine.quadrant_colours),
                                                    np.full(len(fine.faces), 255)]).astype(np.uint8)
    add(body_mesh, "body", transform=_pose_matrix(traj.R[0], traj.t[0]))  # the moving one: see _add_animation
    snapshot = body_mesh.copy()
    snapshot.visual = _material(_PALE_BODY, alpha=0.35)
    for j, k in enumerate(_instants(traj.s, frames) if frames else []):
        if j == 0:
            add(snapshot, "body_snapshot", node="body_00", transform=_pose_matrix(traj.R[k], traj.t[k]))
        else:  # more instances of the same mesh
            out.graph.update(frame_from="z_up", frame_to=f"body_{j:02d}", matrix=_pose_matrix(traj.R[k], traj.t[k]),
                             geometry="body_snapshot")
    if scene.goal_pose is not None:
        ghost = body_mesh.copy()
        ghost.visual = _material(_GOAL, alpha=0.3)
        add(ghost, "goal", transform=_pose_matrix(*scene.goal_pose))

    # Traces: tubes. On the plane, just above the floor; on the object, a child of the moving body.
    step = max(float(traj.s[-1] - traj.s[0]) / max(trace_points - 1, 1), (x1 - x0) / 20000, 1e-9)
    keep = _decimate(traj.s, step)
    radius = max(size / 120, 1e-5)
    if len(keep) >= 2:
        plane = np.column_stack([traj.contact[keep], np.full(len(keep), radius)])
        tube = _tube(plane, np.tile([0.0, 0.0, 1.0], (len(keep), 1)), radius)
        colours = _cmap()(np.interp(traj.s[keep], [traj.s[0], max(traj.s[-1], traj.s[0] + 1e-12)], [0, 1]))
        tube.visual.vertex_colors = np.repeat(np.round(255 * colours).astype(np.uint8), 6, axis=0)
        add(tube, "trace_plane")
        q, normals = traj.body_contacts()
        on_body = q[keep] + 0.6 * radius * normals[keep]
        tube = _tube(on_body, normals[keep], 0.6 * radius)
        tube.visual.vertex_colors = np.repeat(np.round(255 * colours).astype(np.uint8), 6, axis=0)
        out.add_geometry(tube, geom_name="trace_object", node_name="trace_object", parent_node_name="body")

    times = traj.motion_times()
    keys = _decimate(traj.s, max(float(traj.s[-1] - traj.s[0]) / max(keyframes - 1, 1), 1e-12))
    key_times = times[keys].astype(np.float32)
    keys = keys[key_times > np.maximum.accumulate(np.concatenate([[-np.inf], key_times[:-1]]))]  # glTF: rising
    quaternions = matrix_to_quaternion(traj.R[keys])
    # q and −q are one rotation: each keyframe takes the sign nearer the one before, so that
    # every viewer interpolates the short way.
    turned = np.einsum("ij,ij->i", quaternions[1:], quaternions[:-1]) < 0
    quaternions[1:] *= np.cumprod(np.where(turned, -1.0, 1.0))[:, None]
    data = _add_animation(out.export(file_type="glb"), "body", times[keys], traj.t[keys], quaternions)
    return data, {"trace_s": traj.s[keep].tolist() if len(keep) >= 2 else [], "key_s": traj.s[keys].tolist(),
                  "key_t": times[keys].tolist(), "rolled_length": float(traj.s[-1] - traj.s[0]),
                  "duration": float(times[-1]), "timed": traj.time is not None, "title": _title(scene)}
