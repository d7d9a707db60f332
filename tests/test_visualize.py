"""Pictures of plans (ompl_rolling.visualize) and reading trajectory files back (read_trajectory).

Small rolled paths (a few hundred samples) keep this file fast; everything is headless (Agg).
"""

import base64
import dataclasses
import html
import json
import math
import re
import shutil
import struct
import subprocess

import numpy as np
import pytest
from PIL import Image

import ompl_rolling as orl
from ompl_rolling import visualize
from ompl_rolling.visualize import _common, animation
from ompl_rolling.visualize import scene as scene_export
from ompl_rolling.errors import InvalidInputError
from ompl_rolling.geometry.surface import ChartDomain, Ellipsoid, ParametricSurface
from ompl_rolling.kinematics.pose import matrix_to_quaternion
from ompl_rolling.task import parse_task
from ompl_rolling.trajectory import TrajectoryData, read_trajectory, trajectory_document, write_json_atomic

# Headings near π/2 roll the body along its y axis, far from the chart's poles (on body x).
SEGMENTS = np.array([[math.pi / 2, 0.08], [math.pi / 2 + 0.8, 0.06], [math.pi / 2 - 0.6, 0.06]])


def _files(folder):
    return sorted(p.name for p in folder.iterdir())


def _roll(surface, start):
    return orl.roll_polyline(surface, start, SEGMENTS)


@pytest.fixture(scope="module")
def ball_scene(tmp_path_factory):
    """A ball among a box, a cylinder, a mesh, a wall and a ceiling; its trajectory file."""
    import trimesh

    folder = tmp_path_factory.mktemp("ball")
    trimesh.creation.box(extents=[0.08, 0.08, 0.12]).export(folder / "rock.stl")
    mapping = {
        "object": {"shape": "sphere", "radius": 0.06},
        "workspace": {"bounds": {"x": [-0.35, 0.4], "y": [-0.2, 0.32]}, "obstacles": [
            {"type": "box", "center": [0.25, -0.1, 0.05], "size": [0.1, 0.08, 0.1], "yaw": 0.4},
            {"type": "cylinder", "center": [-0.27, 0.2, 0.1], "radius": 0.04, "height": 0.2},
            {"type": "mesh", "file": "rock.stl", "position": [0.27, 0.22, 0.06], "yaw": 0.3},
            {"type": "halfspace", "normal": [0, 1, 0], "offset": 0.36},
            {"type": "halfspace", "normal": [0, 0, 1], "offset": 0.3},
            {"type": "box", "center": [0.1, -0.15, 0.25], "size": [0.1, 0.05, 0.05]},  # overhead
        ]},
        "start": {"orientation": [0, 0, 0, 1], "contact": [0.0, 0.0]},
        "goal": {"orientation": [0, 0, 0, 1], "contact": [0.0, 0.1]},  # replaced below
    }
    start_task = parse_task(mapping, base_dir=folder)
    path = _roll(start_task.surface, start_task.start)
    R, _ = path.poses()
    mapping["goal"] = {"orientation": matrix_to_quaternion(R[-1]).tolist(), "contact": path.x[-1].tolist()}
    task = parse_task(mapping, base_dir=folder, source=str(folder / "ball.yaml"))
    document = trajectory_document(path, SEGMENTS, status="exact",
                                   final_error={"position": 1e-12, "orientation": 2e-12},
                                   stats={"rolled_length": float(path.s[-1]), "maneuvers": 3, "planning_time": 0.5})
    traj_file = write_json_atomic(document, folder / "trajectory.json")
    return task, path, traj_file


@pytest.fixture(scope="module")
def ellipsoid_file(tmp_path_factory):
    """A triaxial ellipsoid rolled in free space (no task)."""
    surface = Ellipsoid((0.06, 0.045, 0.03))
    start = orl.RollingState.of(surface.support_chart([0.0, 0.0, -1.0]), [0.0, 0.0], 0.3)
    path = _roll(surface, start)
    document = trajectory_document(path, SEGMENTS, status="approximate")
    return write_json_atomic(document, tmp_path_factory.mktemp("ellipsoid") / "trajectory.json")


def _assert_picture(image, size=None):
    assert image.size[0] > 50 and image.size[1] > 50
    if size is not None:
        assert image.size == size
    colours = image.convert("RGB").getcolors(maxcolors=1 << 20)
    assert colours is not None and len(colours) > 20  # not one colour: there is a picture


# --------------------------------------------------------------------------- read_trajectory

def test_read_trajectory_round_trips_the_document(ball_scene):
    task, path, traj_file = ball_scene
    traj = read_trajectory(traj_file)
    R, t = path.poses()
    assert isinstance(traj, TrajectoryData) and len(traj) == len(path.s)
    np.testing.assert_allclose(traj.R, R, atol=1e-12)
    np.testing.assert_allclose(traj.t, t, atol=1e-15)
    np.testing.assert_allclose(traj.contact, path.x, atol=1e-15)
    np.testing.assert_allclose(traj.u, path.u, atol=1e-15)
    np.testing.assert_allclose(traj.psi, path.psi, atol=1e-15)
    np.testing.assert_allclose(traj.s, path.s, atol=1e-15)
    np.testing.assert_allclose(traj.segments, SEGMENTS, atol=1e-15)
    assert traj.status == "exact" and traj.final_error == {"position": 1e-12, "orientation": 2e-12}
    assert traj.stats["maneuvers"] == 3 and traj.object == {"shape": "sphere", "radius": 0.06}
    assert traj.source == str(traj_file)
    assert traj.poses()[0] is traj.R and traj.x is traj.contact


def test_read_trajectory_keeps_arc_curvatures(tmp_path, ball_scene):
    document = json.loads(ball_scene[2].read_text())
    document["segments"] = [{"heading": 0.1, "length": 0.2}, {"heading": 0.3, "length": 0.1, "curvature": 5.0}]
    (tmp_path / "arcs.json").write_text(json.dumps(document))
    np.testing.assert_array_equal(read_trajectory(tmp_path / "arcs.json").segments, [[0.1, 0.2, 0.0], [0.3, 0.1, 5.0]])


@pytest.mark.parametrize("edit, reason", [
    (None, "no such file"),
    ("{not json", "not valid JSON"),
    ([1, 2], "expected a JSON object"),
    ({"format": "other"}, "not a trajectory file"),
    ({"samples": []}, "no samples"),
    ({"drop": "quaternion"}, "'quaternion'"),
    ({"sample0": {"position": [0.0, 0.0]}}, "'position' must be a list of 3 numbers"),
    ({"sample0": {"psi": float("nan")}}, "'psi' has non-finite values"),
    ({"sample0": {"contact": ["a", 0.0]}}, "'contact' must be a list of 2 numbers"),
    ({"sample0": {"s": [1.0]}}, "'s' must be a number"),
    ({"sample0": {"quaternion": [0.0, 0.0, 0.0, 0.0]}}, "must have length 1: sample 0 has length 0"),
    ({"sample0": {"quaternion": [0.0, 0.0, 0.68, 0.9]}}, "must have length 1: sample 0 has length 1.128"),
    ({"drop": "u"}, "some samples have 'u' and some not"),
    ({"segments": [{"heading": 1.0}]}, "heading and a length"),
    ({"stats": [1]}, "'stats' must be a JSON object"),
])
def test_read_trajectory_refuses_bad_files(tmp_path, ball_scene, edit, reason):
    target = tmp_path / "bad.json"
    if isinstance(edit, str):
        target.write_text(edit)
    elif isinstance(edit, list):
        target.write_text(json.dumps(edit))
    elif isinstance(edit, dict):
        document = json.loads(ball_scene[2].read_text())
        if "drop" in edit:
            del document["samples"][5][edit["drop"]]
        elif "sample0" in edit:
            document["samples"][0].update(edit["sample0"])
        else:
            document.update(edit)
        target.write_text(json.dumps(document))
    with pytest.raises(InvalidInputError, match=reason) as info:
        read_trajectory(target)
    assert info.value.field == "trajectory" and info.value.value == str(target)


# --------------------------------------------------------------------------- geometry helpers

def _area(p):
    return 0.5 * abs(np.dot(p[:, 0], np.roll(p[:, 1], -1)) - np.dot(p[:, 1], np.roll(p[:, 0], -1)))


def test_silhouettes_and_resting_poses_are_exact_for_ellipsoids():
    body = _common._BodyModel(Ellipsoid((0.12, 0.09, 0.06)))
    rng = np.random.default_rng(3)
    R = orl.quaternion_to_matrix(rng.normal(size=4))
    t = np.array([0.3, -0.2, 0.1])
    fine = _common._BodyModel(Ellipsoid((0.12, 0.09, 0.06)), subdivisions=5)
    for view in (_common.TOP, _common.SIDE):
        exact = _common._hull2d(body.silhouette(R, t, view, n=2000))
        sampled = _common._hull2d(view.project(fine.vertices @ R.T + t))
        assert _area(sampled) == pytest.approx(_area(exact), rel=2e-3)
        assert _area(sampled) <= _area(exact) * (1 + 1e-9)  # the mesh is inscribed
    from ompl_rolling.kinematics.pose import resting_translation
    np.testing.assert_allclose(body.resting_translation(R, [0.2, 0.1]),
                               resting_translation(Ellipsoid((0.12, 0.09, 0.06)), R, [0.2, 0.1]), atol=1e-12)


def _ellipsoid_chart(u1, u2):
    return 0.12 * math.cos(u1), 0.09 * math.sin(u1) * math.cos(u2), 0.06 * math.sin(u1) * math.sin(u2)


@pytest.fixture(scope="module")
def parametric():
    """A user surface (the triaxial ellipsoid, as a chart): drawn from its mesh, not exactly."""
    return ParametricSurface(_ellipsoid_chart, ChartDomain((0.02, -math.pi), (math.pi - 0.02, math.pi), (False, True)))


def test_parametric_body_outline_is_the_hull_of_its_samples(parametric):
    body = _common._BodyModel(parametric)
    exact = _common._BodyModel(Ellipsoid((0.12, 0.09, 0.06)))
    assert body.axes is None and body.mesh.is_watertight
    outline = body.silhouette(np.eye(3), np.zeros(3), _common.TOP)
    extent = outline.max(axis=0) - outline.min(axis=0)
    np.testing.assert_allclose(extent, [0.24, 0.18], rtol=2e-3)
    assert _area(outline) == pytest.approx(math.pi * 0.12 * 0.09, rel=5e-3)
    polys, colours = body.shaded(np.eye(3), np.zeros(3), _common.TOP)
    assert len(polys) == len(colours) > 100 and np.all((0 <= colours) & (colours <= 1))
    assert exact.size == pytest.approx(body.size, rel=1e-3)
    R = orl.quaternion_to_matrix([0.3, -0.2, 0.1, 0.9])
    approx, truth = body.resting_translation(R, [0.0, 0.0]), exact.resting_translation(R, [0.0, 0.0])
    assert abs(approx[2] - truth[2]) < 2e-4 and np.linalg.norm(approx[:2] - truth[:2]) < 6e-3


def test_halfplane_clipping():
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    half = _common._clip_halfplane(square, np.array([1.0, 0.0]), 0.25)
    assert half[:, 0].min() == pytest.approx(0.25) and len(half) == 4
    assert len(_common._clip_halfplane(square, np.array([1.0, 0.0]), 2.0)) == 0


# --------------------------------------------------------------------------- still pictures

def test_summary_png(tmp_path, ball_scene):
    task, _, traj_file = ball_scene
    traj = read_trajectory(traj_file)
    figure = visualize.summary_figure(task, traj)
    w, h = figure.get_size_inches()
    out = visualize.save_summary(task, traj, tmp_path / "plan.png", dpi=60)
    assert out == tmp_path / "plan.png" and _files(tmp_path) == ["plan.png"]  # no temporary left
    with Image.open(out) as image:
        _assert_picture(image, (round(w * 60), round(h * 60)))
    title = figure.texts[0].get_text() if figure.texts else figure._suptitle.get_text()
    assert "exact" in title and "3 maneuvers" in title and "rolled" in title


def test_summary_without_a_task_and_from_other_inputs(tmp_path, ellipsoid_file):
    # The object from the trajectory file; a path, a TrajectoryData and a RolledPath all work.
    visualize.save_summary(None, ellipsoid_file, tmp_path / "a.png", dpi=40)
    with Image.open(tmp_path / "a.png") as image:
        _assert_picture(image)
    surface = Ellipsoid((0.06, 0.045, 0.03))
    path = _roll(surface, orl.RollingState.of(surface.support_chart([0.0, 0.0, -1.0]), [0.0, 0.0], 0.0))
    fig = visualize.summary_figure(None, path, instants=3)
    assert len(fig.axes) >= 5
    with pytest.raises(InvalidInputError, match="trajectory"):
        visualize.summary_figure(None, 42)


def test_parametric_object_needs_its_task(tmp_path, ball_scene, parametric):
    task, _, traj_file = ball_scene
    document = json.loads(traj_file.read_text())
    document["object"] = {"shape": "parametric", "name": "blob"}
    (tmp_path / "p.json").write_text(json.dumps(document))
    with pytest.raises(InvalidInputError, match="give the task"):
        visualize.summary_figure(None, tmp_path / "p.json")
    custom = dataclasses.replace(task, surface=parametric)  # any shape will do for the drawing
    visualize.save_summary(custom, tmp_path / "p.json", tmp_path / "p.png", dpi=40)
    visualize.animate(custom, tmp_path / "p.json", tmp_path / "p.gif", frames=3, dpi=30, width=5)
    with Image.open(tmp_path / "p.png") as image:
        _assert_picture(image)
    with Image.open(tmp_path / "p.gif") as image:
        assert image.n_frames == 3


# --------------------------------------------------------------------------- animations

def test_gif(tmp_path, ball_scene):
    task, _, traj_file = ball_scene
    calls = []
    out = visualize.animate(task, traj_file, tmp_path / "plan.gif", frames=6, fps=10, dpi=40, width=6,
                            progress=lambda i, n: calls.append((i, n)))
    assert calls == [(i, 6) for i in range(1, 7)]
    assert _files(tmp_path) == ["plan.gif"]
    with Image.open(out) as image:
        assert image.n_frames == 6 and image.size[0] == 240 and image.size[1] % 2 == 0
        assert image.info["duration"] == 100
        image.seek(0)
        first = np.asarray(image.convert("RGB"))
        _assert_picture(image)
        image.seek(5)
        last = np.asarray(image.convert("RGB"))
    assert np.mean(np.any(first != last, axis=-1)) > 0.002  # the body moved, the trace grew


def test_gif_without_obstacles_and_frame_counts(tmp_path, ellipsoid_file):
    out = visualize.animate(None, ellipsoid_file, tmp_path / "e.gif", duration=0.4, fps=10, dpi=30, width=5)
    with Image.open(out) as image:
        assert image.n_frames == 4
    with pytest.raises(InvalidInputError, match="not both"):
        visualize.animate(None, ellipsoid_file, tmp_path / "x.gif", frames=3, duration=1.0)
    for bad in ({"frames": 0}, {"frames": 2.5}, {"duration": -1.0}, {"fps": 0}):
        with pytest.raises(InvalidInputError):
            visualize.animate(None, ellipsoid_file, tmp_path / "x.gif", **bad)
    assert _files(tmp_path) == ["e.gif"]
    assert animation._frame_count(10, 20, None, None) == 10  # never more frames than samples
    assert animation._frame_count(10**6, 20, None, None) == visualize.DEFAULT_FRAMES


def test_mp4_needs_ffmpeg(tmp_path, ball_scene, monkeypatch):
    import matplotlib.animation

    task, _, traj_file = ball_scene
    monkeypatch.setattr(matplotlib.animation.writers, "is_available", lambda name: False)
    with pytest.raises(InvalidInputError, match="mp4 needs ffmpeg, which is not installed; write .gif") as info:
        visualize.animate(task, traj_file, tmp_path / "plan.mp4")
    assert info.value.field == "output"
    assert _files(tmp_path) == []


FAKE_FFMPEG = """#!{python}
import sys
args = sys.argv[1:]
width, height = map(int, args[args.index("-s") + 1].split("x"))
data = sys.stdin.buffer.read()
if {fail}:
    sys.stderr.write("Unknown encoder 'libx264'\\n")
    sys.exit(1)
assert width % 2 == 0 and height % 2 == 0 and len(data) % (width * height * 3) == 0
open(args[-1], "w").write(f"{{len(data) // (width * height * 3)}} frames {{width}}x{{height}}")
"""


@pytest.mark.parametrize("fail", [False, True])
def test_mp4_pipes_frames_to_ffmpeg(tmp_path, ball_scene, monkeypatch, fail):
    import sys

    import matplotlib
    import matplotlib.animation

    task, _, traj_file = ball_scene
    fake = tmp_path / "bin" / "ffmpeg"
    fake.parent.mkdir()
    fake.write_text(FAKE_FFMPEG.format(python=sys.executable, fail=fail))
    fake.chmod(0o755)
    monkeypatch.setitem(matplotlib.rcParams, "animation.ffmpeg_path", str(fake))
    monkeypatch.setattr(matplotlib.animation.writers, "is_available", lambda name: name == "ffmpeg")
    out = tmp_path / "out" / "plan.mp4"
    if fail:
        with pytest.raises(OSError, match="ffmpeg failed: Unknown encoder"):
            visualize.animate(task, traj_file, out, frames=3, dpi=41, width=5)
        assert _files(out.parent) == []
    else:
        visualize.animate(task, traj_file, out, frames=3, dpi=41, width=5)
        assert _files(out.parent) == ["plan.mp4"]
        frames, size = out.read_text().split(" frames ")
        assert frames == "3" and size.startswith("204x")  # 5 in × 41 dpi = 205 px: cropped to even


def test_mp4_with_ffmpeg(tmp_path, ball_scene):
    import matplotlib.animation

    if not matplotlib.animation.writers.is_available("ffmpeg"):
        pytest.skip("ffmpeg is not installed")
    task, _, traj_file = ball_scene
    out = visualize.animate(task, traj_file, tmp_path / "plan.mp4", frames=4, dpi=40, width=6)
    assert out.stat().st_size > 1000 and _files(tmp_path) == ["plan.mp4"]


def test_unknown_suffixes(tmp_path, ball_scene):
    task, _, traj_file = ball_scene
    calls = [(visualize.save_summary, "a.jpg", "png"), (visualize.animate, "a.avi", ".gif or .mp4"),
             (visualize.export_glb, "a.gltf", ".glb"), (visualize.render, "a.txt", ".png")]
    for function, name, expected in calls:
        with pytest.raises(InvalidInputError, match=expected) as info:
            function(task, traj_file, tmp_path / name)
        assert info.value.field == "output" and info.value.value == str(tmp_path / name)
    assert _files(tmp_path) == []


def test_render_dispatches_by_suffix(tmp_path, ellipsoid_file):
    visualize.render(None, ellipsoid_file, tmp_path / "a.png", dpi=30)
    visualize.render(None, ellipsoid_file, tmp_path / "a.gif", frames=2, dpi=30, width=5)
    visualize.render(None, ellipsoid_file, tmp_path / "a.glb", frames=2)
    assert _files(tmp_path) == ["a.gif", "a.glb", "a.png"]


# --------------------------------------------------------------------------- 3-D scene

def test_glb_reloads_with_the_expected_geometry(tmp_path, ball_scene):
    import trimesh

    task, path, traj_file = ball_scene
    out = visualize.export_glb(task, traj_file, tmp_path / "plan.glb", frames=4)
    assert _files(tmp_path) == ["plan.glb"]
    scene = trimesh.load(out)
    assert isinstance(scene, trimesh.Scene)
    obstacles = set(task.world.names)
    assert set(scene.geometry) == {"floor", "body", "body_snapshot", "goal", "trace_plane",
                                   "trace_object"} | obstacles
    nodes = scene.graph.nodes_geometry
    assert len(nodes) == 1 + len(obstacles) + 1 + 4 + 1 + 2
    assert {"body"} | {f"body_{j:02d}" for j in range(4)} <= set(nodes)
    # Node transforms: glTF's y-up root, then the body's pose (body to world).
    R, t = path.poses()
    T, geometry = scene.graph["body_03"]
    assert geometry == "body_snapshot"
    pose = np.linalg.inv(scene_export._Z_UP_TO_Y_UP) @ T
    np.testing.assert_allclose(pose[:3, :3], R[-1], atol=1e-6)
    np.testing.assert_allclose(pose[:3, 3], t[-1], atol=1e-6)
    # Half-spaces are slabs clipped to the view; the wall lies beyond y = 0.36, the ceiling above 0.3.
    world = lambda name: trimesh.transform_points(  # noqa: E731
        scene.geometry[name].vertices, np.linalg.inv(scene_export._Z_UP_TO_Y_UP) @ scene.graph[name][0])
    wall = world(task.world.names[3])
    ceiling = world(task.world.names[4])
    assert wall[:, 1].min() == pytest.approx(0.36, abs=1e-6) and wall[:, 1].max() < 0.4
    assert ceiling[:, 2].min() == pytest.approx(0.3, abs=1e-6)
    assert wall[:, 2].max() == pytest.approx(ceiling[:, 2].max(), abs=1e-6)  # walls up to the ceiling
    plane = world("trace_plane")
    assert plane[:, 2].min() >= -1e-6 and plane[:, 2].max() < 0.01  # on the floor
    assert len(scene.geometry["goal"].vertices) > 100


def test_glb_without_a_task(tmp_path, ellipsoid_file):
    import trimesh

    scene = trimesh.load(visualize.export_glb(None, ellipsoid_file, tmp_path / "e.glb", frames=3))
    assert set(scene.geometry) == {"floor", "body", "body_snapshot", "trace_plane", "trace_object"}
    assert len(scene.graph.nodes_geometry) == 1 + 1 + 3 + 2
    scene = trimesh.load(visualize.export_glb(None, ellipsoid_file, tmp_path / "e.glb", frames=0))
    assert set(scene.geometry) == {"floor", "body", "trace_plane", "trace_object"}
    for options in ({"frames": -1}, {"keyframes": 1}, {"frames": 2.5}):
        with pytest.raises(InvalidInputError, match=next(iter(options))):
            visualize.export_glb(None, ellipsoid_file, tmp_path / "x.glb", **options)


def read_glb(data: bytes) -> tuple[dict, bytes]:
    """A GLB's JSON document and binary chunk, by the glTF 2.0 container layout."""
    magic, version, length = struct.unpack_from("<4sII", data, 0)
    assert (magic, version, length) == (b"glTF", 2, len(data))
    json_length, json_type = struct.unpack_from("<I4s", data, 12)
    assert json_type == b"JSON"
    bin_length, bin_type = struct.unpack_from("<I4s", data, 20 + json_length)
    assert bin_type == b"BIN\0"
    return json.loads(data[20:20 + json_length]), data[28 + json_length:28 + json_length + bin_length]


def accessor_array(document: dict, binary: bytes, index: int) -> np.ndarray:
    accessor = document["accessors"][index]
    view = document["bufferViews"][accessor["bufferView"]]
    assert accessor["componentType"] == 5126  # float32
    width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}[accessor["type"]]
    start = view.get("byteOffset", 0) + accessor.get("byteOffset", 0)
    return np.frombuffer(binary[start:start + accessor["count"] * width * 4], dtype="<f4").reshape(-1, width)


def animation_keyframes(data: bytes):
    """(times, translations, quaternions) of the GLB's animation ``rolling`` of node ``body``."""
    document, binary = read_glb(data)
    (animation,) = document["animations"]
    assert animation["name"] == "rolling"
    node = next(i for i, n in enumerate(document["nodes"]) if n.get("name") == "body")
    assert "matrix" not in document["nodes"][node]  # an animated node has translation and rotation only
    channels = {c["target"]["path"]: animation["samplers"][c["sampler"]] for c in animation["channels"]
                if c["target"]["node"] == node}
    assert set(channels) == {"translation", "rotation"}
    assert channels["translation"]["input"] == channels["rotation"]["input"]
    assert {c["interpolation"] for c in channels.values()} == {"LINEAR"}
    accessor = document["accessors"][channels["translation"]["input"]]
    times = accessor_array(document, binary, channels["translation"]["input"])[:, 0]
    assert accessor["min"] == [float(times[0])] and accessor["max"] == [float(times[-1])]  # glTF asks for them
    return (times, accessor_array(document, binary, channels["translation"]["output"]),
            accessor_array(document, binary, channels["rotation"]["output"]))


class TimedPath:
    """A rolled path with a time for every sample, as RollingPlan.timed gives: slow at first."""

    def __init__(self, path):
        self.path, self.s, self.x, self.surface = path, path.s, path.x, path.surface
        self.t = 10.0 * np.sqrt(path.s / path.s[-1])

    def poses(self):
        return self.path.poses()


def test_glb_animation_moves_the_body_through_the_timed_poses(ball_scene):
    """Every keyframe is a pose of the trajectory at that sample's own time."""
    task, path, _ = ball_scene
    timed = TimedPath(path)
    data, info = scene_export.scene_glb(task, timed, keyframes=50)
    times, translations, quaternions = animation_keyframes(data)
    assert 10 < len(times) <= 50 and times[0] == 0.0 and np.all(np.diff(times) > 0)
    assert times[-1] == pytest.approx(10.0) and info["duration"] == pytest.approx(10.0) and info["timed"]
    assert "executes in 10 s" in info["title"]
    assert np.all(np.einsum("ij,ij->i", quaternions[1:], quaternions[:-1]) > 0)  # the short way, every viewer
    R, t = path.poses()
    for time, translation, q in zip(times, translations, quaternions):
        k = int(np.argmin(np.abs(timed.t - time)))
        assert abs(timed.t[k] - time) < 1e-5
        np.testing.assert_allclose(translation, t[k], atol=1e-6)
        rotation = orl.quaternion_to_matrix(q.astype(float) / np.linalg.norm(q))
        assert orl.rotation_angle(rotation, R[k]) < 1e-5


def test_an_untimed_trajectory_plays_at_the_default_top_speed(tmp_path, ellipsoid_file):
    times, _, _ = animation_keyframes(visualize.export_glb(None, ellipsoid_file, tmp_path / "e.glb").read_bytes())
    length = read_trajectory(ellipsoid_file).s[-1]
    assert times[-1] == pytest.approx(length / orl.DEFAULT_EXECUTION_LIMITS.max_speed, rel=1e-6)


# --------------------------------------------------------------------------- web page

def page_parts(page: str) -> tuple[dict, dict]:
    """The page's import map (module name → its source text) and its embedded plan."""
    imports = json.loads(re.search(r'<script type="importmap">(.*?)</script>', page, re.S).group(1))["imports"]
    prefix = "data:text/javascript;base64,"
    assert all(url.startswith(prefix) for url in imports.values())  # embedded, never fetched
    modules = {name: base64.b64decode(url[len(prefix):]).decode() for name, url in imports.items()}
    plan = json.loads(re.search(r'<script id="plan" type="application/json">(.*?)</script>', page, re.S).group(1))
    return modules, plan


def test_the_page_embeds_three_js_and_the_animated_scene(tmp_path, ball_scene):
    task, _, traj_file = ball_scene
    out = visualize.render(task, traj_file, tmp_path / "plan.html")
    assert _files(tmp_path) == ["plan.html"]
    page = out.read_text()
    assert not re.search(r"(src|href)\s*=\s*[\"']?(https?:)?//", page)  # nothing from the network
    modules, plan = page_parts(page)
    assert set(modules) == {"three", "three/addons/loaders/GLTFLoader.js", "three/addons/controls/OrbitControls.js",
                            "three/addons/utils/BufferGeometryUtils.js"}
    assert 'const t="160"' in modules["three"]  # three's REVISION: the pinned release
    imported = {target for text in modules.values()  # every import is one the import map resolves
                for target in re.findall(r"^\s*(?:import\b[^'\";]*|\}\s*)from\s*['\"]([^'\"]+)['\"]", text, re.M)}
    assert imported == {"three", "three/addons/utils/BufferGeometryUtils.js"}
    expected, info = scene_export.scene_glb(task, traj_file, frames=0)
    assert base64.b64decode(plan["glb"]) == expected
    assert plan["key_t"] == info["key_t"] and plan["trace_s"] == info["trace_s"]
    assert f"<title>{html.escape(info['title'])}</title>" in page


@pytest.mark.skipif(shutil.which("chromium") is None, reason="chromium is not installed")
def test_the_page_plays_in_a_headless_browser(tmp_path, ball_scene):
    """Chromium (software WebGL) opens the page from its file, three.js's glTF loader parses the
    scene and its animation starts: the page says so in its body's attributes."""
    task, _, traj_file = ball_scene
    out = visualize.export_page(task, traj_file, tmp_path / "plan.html")
    dom = subprocess.run(["chromium", "--headless", "--no-sandbox", "--use-angle=swiftshader",
                          "--enable-unsafe-swiftshader", "--virtual-time-budget=10000", "--dump-dom", out.as_uri()],
                         capture_output=True, text=True, timeout=120).stdout
    body = re.search(r"<body[^>]*>", dom).group(0)
    assert 'data-status="ready"' in body, body
    duration = float(re.search(r'data-duration="([^"]+)"', body).group(1))
    assert duration == pytest.approx(read_trajectory(traj_file).s[-1] / orl.DEFAULT_EXECUTION_LIMITS.max_speed,
                                     rel=1e-5)


def test_an_obstacle_named_like_a_node_of_the_scene_keeps_its_own(tmp_path):
    import trimesh

    task = parse_task({"object": {"shape": "sphere", "radius": 0.05},
                       "workspace": {"bounds": {"x": [-0.3, 0.3], "y": [-0.3, 0.3]}, "obstacles": [
                           {"type": "box", "center": [0.2, 0.2, 0.05], "size": [0.05, 0.05, 0.1], "name": "body"}]},
                       "start": {"orientation": [0, 0, 0, 1], "contact": [0.0, 0.0]},
                       "goal": {"orientation": [0, 0, 0, 1], "contact": [0.0, 0.0]}})
    path = _roll(task.surface, task.start)
    scene = trimesh.load(visualize.export_glb(task, path, tmp_path / "s.glb", frames=0))
    assert "body (obstacles[0])" in scene.geometry and len(scene.geometry["body"].vertices) > 100
    animation_keyframes((tmp_path / "s.glb").read_bytes())  # the body node is still the animated one


def test_no_text_of_the_trajectory_can_break_the_page(tmp_path, ellipsoid_file):
    document = json.loads(ellipsoid_file.read_text())
    document["status"] = "exact<!--<script></script>"
    bad = write_json_atomic(document, tmp_path / "odd.json")
    page = visualize.export_page(None, bad, tmp_path / "odd.html").read_text()
    plan_text = re.search(r'<script id="plan" type="application/json">(.*?)</script>', page, re.S).group(1)
    assert "<" not in plan_text and "exact<!--<script>" in json.loads(plan_text)["title"]
