"""Pictures of rolling plans: a still summary (PNG), an animation (GIF, or MP4 with ffmpeg) and a
3-D scene (glTF binary, ``.glb``).

All functions take the task (:class:`~ompl_rolling.task.Task`, or None: the object is then read
from the trajectory, which works for spheres and ellipsoids, and there are no obstacles) and the
trajectory: a :class:`~ompl_rolling.trajectory.TrajectoryData` (:func:`read_trajectory`), a
trajectory file's path, or a :class:`RolledPath` / :class:`RollingPlan`.

- :func:`summary_figure`, :func:`save_summary`: top view (obstacles, workspace bounds, the contact
  trace on the plane coloured by rolled length, body outlines at several instants, start and
  goal), side view (x–z, with ceilings), the contact trace on the object's surface (two
  orthographic views of the body, in body coordinates: the paper's figure 3), and a title line
  with status, errors, rolled length and maneuvers.
- :func:`animate`: the body rolling in top and side views (coloured quadrants show its
  rotation), the traces growing on the plane and on the object.
- :func:`export_glb`: floor, obstacles, the body at several poses, the goal, and the contact
  traces on the plane and on the object (thin tubes). glTF is y-up: the scene's root node
  ``z_up`` turns the package's z-up world into it; every other node is in world metres.
- :func:`render`: one of the three, chosen by the output's suffix.

Matplotlib is used through :class:`matplotlib.figure.Figure` objects with the Agg canvas (no
pyplot, no global backend state), and imported only when a picture is made. Every file is
written atomically: to a temporary file beside it, then renamed.
"""

from __future__ import annotations

import math
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from .errors import InvalidInputError

__all__ = ["FIGURE_SUFFIXES", "animate", "export_glb", "render", "save_summary", "summary_figure"]

FIGURE_SUFFIXES = (".png", ".svg", ".pdf")
ANIMATION_SUFFIXES = (".gif", ".mp4")
SCENE_SUFFIXES = (".glb",)
DEFAULT_FRAMES = 150

# Colours.
_OBSTACLE = "#8d99a6"
_OBSTACLE_EDGE = "#4a5561"
_OVERHEAD = "#c5ccd4"
_WALL = "#9aa5b1"
_CEILING = "#b7c0c9"
_FLOOR = "#d9d4c7"
_START = "#2ca02c"
_GOAL = "#d62728"
_TRACE_CMAP = "viridis"
_TRACE_RANGE = (0.0, 0.9)  # part of the colour map used (its yellow end is hard to see on white)
#: Quadrants of the body (by the signs of body x and y); the lower half (z < 0) is darker.
_QUADRANTS = {(1, 1): (0.84, 0.19, 0.16), (-1, 1): (0.96, 0.96, 0.94), (-1, -1): (0.16, 0.40, 0.74),
              (1, -1): (0.98, 0.78, 0.20)}
_PALE_BODY = (0.80, 0.85, 0.90)


# --------------------------------------------------------------------------- input

@dataclass(frozen=True, eq=False)
class _Traj:
    """What the pictures need of a trajectory."""

    s: np.ndarray
    R: np.ndarray
    t: np.ndarray
    contact: np.ndarray
    status: str | None
    final_error: dict
    stats: dict
    object: dict
    source: str
    surface: object = None  # when the trajectory knows it (RolledPath, RollingPlan)

    @property
    def rolled_length(self) -> float:
        value = self.stats.get("rolled_length")
        return float(value) if isinstance(value, (int, float)) else float(self.s[-1] - self.s[0])

    def body_contacts(self) -> tuple[np.ndarray, np.ndarray]:
        """Contact points on the body (m, 3) and the outward normals there (m, 3), body frame.

        From the poses alone (no chart): the contact is ``Rᵀ((x, y, 0) − t)`` and the outward
        normal there is the world's −z seen from the body, ``Rᵀ(0, 0, −1)``."""
        world = np.concatenate([self.contact, np.zeros((len(self.s), 1))], axis=1)
        q = np.einsum("mji,mj->mi", self.R, world - self.t)
        return q, -self.R[:, 2, :]


def _as_traj(trajectory, task=None) -> _Traj:
    from .trajectory import TrajectoryData, object_description, read_trajectory, surface_from_description

    if isinstance(trajectory, (str, os.PathLike)):
        trajectory = read_trajectory(trajectory)
    if isinstance(trajectory, TrajectoryData) and trajectory.contact is None:  # made elsewhere: poses only
        surface = task.surface if task is not None else surface_from_description(trajectory.object)
        if surface is None:
            raise InvalidInputError("task", None, "needed to find the contacts of a trajectory of poses alone: "
                                                  "give the task it was made for")
        trajectory = trajectory.with_contacts(surface)
    if isinstance(trajectory, TrajectoryData):
        return _Traj(trajectory.s, trajectory.R, trajectory.t, trajectory.contact, trajectory.status,
                     trajectory.final_error, trajectory.stats, trajectory.object, trajectory.source)
    if hasattr(trajectory, "poses") and hasattr(trajectory, "x") and hasattr(trajectory, "s"):
        R, t = trajectory.poses()
        stats = dict(getattr(trajectory, "stats", {}) or {})
        stats.setdefault("rolled_length", float(trajectory.s[-1] - trajectory.s[0]))
        surface = getattr(trajectory, "surface", None)
        return _Traj(np.asarray(trajectory.s, float), np.asarray(R, float), np.asarray(t, float),
                     np.asarray(trajectory.x, float), getattr(trajectory, "status", None),
                     dict(getattr(trajectory, "final_error", {}) or {}), stats,
                     object_description(surface) if surface is not None else {}, "", surface)
    raise InvalidInputError("trajectory", type(trajectory).__name__,
                            "expected a TrajectoryData, a trajectory file's path, a RolledPath or a RollingPlan")


def _surface_of(task, traj: _Traj):
    if task is not None:
        return task.surface
    if traj.surface is not None:
        return traj.surface
    from .trajectory import surface_from_description

    obj = traj.object
    surface = surface_from_description(obj)
    if surface is not None:
        return surface
    raise InvalidInputError("task", None, f"needed to draw this object ({obj.get('shape', 'unknown shape')}): "
                                          "give the task it was planned for")


def _check_suffix(path, allowed, what: str) -> Path:
    path = Path(path)
    if path.suffix.lower() not in allowed:
        raise InvalidInputError("output", str(path), f"expected {' or '.join(allowed)} for {what}")
    return path


def _temporary_beside(destination: Path) -> Path:
    """A new empty file beside ``destination`` with its suffix (writers pick the format by it),
    readable as a result file is (mkstemp makes it private)."""
    destination.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=destination.name + ".", suffix=".tmp" + destination.suffix,
                               dir=destination.parent)
    umask = os.umask(0)
    os.umask(umask)
    os.fchmod(fd, 0o666 & ~umask)
    os.close(fd)
    return Path(tmp)


# --------------------------------------------------------------------------- helpers

def _decimate(s: np.ndarray, step: float) -> np.ndarray:
    """Indices of samples at least about ``step`` apart in rolled length (first and last kept)."""
    n = len(s)
    if n <= 2 or step <= 0:
        return np.arange(n)
    bins = np.floor((s - s[0]) / step)
    keep = np.flatnonzero(np.diff(bins) > 0) + 1
    return np.unique(np.concatenate([[0], keep, [n - 1]]))


def _trace_step(traj, resolution: float, max_points: int) -> float:
    """Sampling step (m of rolled length) for drawing a trace: ``resolution``, or coarser so
    that at most about ``max_points`` points are drawn."""
    return max(resolution, float(traj.s[-1] - traj.s[0]) / max_points, 1e-9)


def _instants(s: np.ndarray, count: int) -> np.ndarray:
    """``count`` sample indices evenly spread in rolled length, first and last included."""
    count = max(1, min(int(count), len(s)))
    if count == 1:
        return np.array([len(s) - 1])
    if s[-1] <= s[0]:
        return np.unique(np.linspace(0, len(s) - 1, count).round().astype(int))
    targets = np.linspace(s[0], s[-1], count)
    idx = np.clip(np.searchsorted(s, targets), 0, len(s) - 1)
    idx[0], idx[-1] = 0, len(s) - 1
    return idx


def _hull2d(points: np.ndarray) -> np.ndarray:
    """Convex hull polygon (k, 2), counter-clockwise, of 2-D points."""
    from scipy.spatial import ConvexHull, QhullError

    points = np.asarray(points, float)
    try:
        return points[ConvexHull(points).vertices]
    except (QhullError, ValueError):  # degenerate (a segment): its extreme points
        return points[[np.argmin(points[:, 0] + points[:, 1]), np.argmax(points[:, 0] + points[:, 1])]]


def _clip_halfplane(poly: np.ndarray, a: np.ndarray, b: float) -> np.ndarray:
    """Part of the convex polygon (k, 2) where ``a · p ≥ b`` (Sutherland–Hodgman)."""
    out = []
    n = len(poly)
    for i in range(n):
        p, q = poly[i], poly[(i + 1) % n]
        fp, fq = a @ p - b, a @ q - b
        if fp >= 0:
            out.append(p)
        if (fp >= 0) != (fq >= 0):
            out.append(p + (q - p) * (fp / (fp - fq)))
    return np.array(out).reshape(-1, 2)


def _cmap(name=_TRACE_CMAP):
    import matplotlib
    from matplotlib.colors import ListedColormap

    base = matplotlib.colormaps[name]
    return ListedColormap(base(np.linspace(*_TRACE_RANGE, 256)), name=name + "_trimmed")


def _format_length(metres: float) -> str:
    return f"{metres * 100:.1f} cm" if abs(metres) < 1.0 else f"{metres:.3g} m"


# --------------------------------------------------------------------------- views

@dataclass(frozen=True)
class _View:
    """An orthographic view: image axes (rows of P, world or body frame) and the direction
    towards the camera (``right × up``)."""

    P: np.ndarray  # (2, 3)
    camera: np.ndarray  # (3,)

    @staticmethod
    def of(right, up) -> "_View":
        right, up = np.asarray(right, float), np.asarray(up, float)
        return _View(np.stack([right, up]), np.cross(right, up))

    def project(self, points: np.ndarray) -> np.ndarray:
        return points @ self.P.T


TOP = _View.of((1, 0, 0), (0, 1, 0))  # seen from above
SIDE = _View.of((1, 0, 0), (0, 0, 1))  # seen from −y: x to the right, z up


# --------------------------------------------------------------------------- the body

class _BodyModel:
    """Triangle mesh of the rolling object (body frame), its silhouettes and shaded views."""

    def __init__(self, surface, subdivisions: int = 3):
        import trimesh

        axes = getattr(surface, "semi_axes", None)
        if axes is not None:
            self.axes = np.asarray(axes, float)
            mesh = trimesh.creation.icosphere(subdivisions=subdivisions)
            vertices = np.asarray(mesh.vertices) * self.axes
            mesh = trimesh.Trimesh(vertices, np.asarray(mesh.faces), process=False)
        else:
            self.axes = None
            lo, hi = np.asarray(surface.domain.lower, float), np.asarray(surface.domain.upper, float)
            g1 = np.linspace(lo[0], hi[0], 64)
            g2 = np.linspace(lo[1], hi[1], 65)
            margin = 1e-6 * (hi - lo)
            g1 = np.clip(g1, lo[0] + margin[0], hi[0] - margin[0])
            g2 = np.clip(g2, lo[1] + margin[1], hi[1] - margin[1])
            grid = np.stack(np.meshgrid(g1, g2, indexing="ij"), axis=-1).reshape(-1, 2)
            points = np.asarray(surface.point(grid), float)
            mesh = trimesh.convex.convex_hull(points)
        self.mesh = mesh
        self.vertices = np.asarray(mesh.vertices, float)
        self.faces = np.asarray(mesh.faces)
        self.triangles = self.vertices[self.faces]
        self.normals = np.asarray(mesh.face_normals, float)
        self.size = float(np.max(np.linalg.norm(self.vertices, axis=1)))
        centres = self.triangles.mean(axis=1)
        base = np.array([_QUADRANTS[(1 if c[0] >= 0 else -1, 1 if c[1] >= 0 else -1)] for c in centres])
        base[centres[:, 2] < 0] *= 0.82
        self.quadrant_colours = base

    def resting_translation(self, R, contact) -> np.ndarray:
        """t putting the body with orientation R on the plane, its lowest point at ``contact``
        (exact for ellipsoids: their support point; otherwise the lowest mesh vertex, whose
        height is right to a fraction of a millimetre, its position to a few)."""
        R = np.asarray(R, float)
        down = -R[2]  # the world's −z in the body frame
        if self.axes is not None:
            lowest = self.axes ** 2 * down / np.linalg.norm(self.axes * down)
        else:
            lowest = self.vertices[np.argmax(self.vertices @ down)]
        return np.array([contact[0], contact[1], 0.0]) - R @ lowest

    # -- outlines -------------------------------------------------------------------------
    def silhouette(self, R, t, view: _View, n: int = 120) -> np.ndarray:
        """Outline (k, 2) of the body at pose (R, t) in a view: exact for ellipsoids (the
        projected ellipse), the convex hull of the projected mesh otherwise."""
        R, t = np.asarray(R, float), np.asarray(t, float)
        centre = view.project(t)
        if self.axes is not None:
            A = view.P @ R @ np.diag(self.axes)
            values, vectors = np.linalg.eigh(A @ A.T)
            theta = np.linspace(0, 2 * math.pi, n)
            circle = np.stack([np.cos(theta), np.sin(theta)])
            return centre + (vectors @ (np.sqrt(np.maximum(values, 0))[:, None] * circle)).T
        return _hull2d(view.project(self.vertices @ R.T + t))

    def shaded(self, R, t, view: _View, colours=None, light=None):
        """Front faces (k, 3, 2) of the body at pose (R, t) in a view and their shaded colours (k, 3)."""
        R, t = np.asarray(R, float), np.asarray(t, float)
        normals = self.normals @ R.T
        front = normals @ view.camera > 0
        if light is None:
            light = view.camera + 0.45 * view.P[1] - 0.3 * view.P[0]
        light = np.asarray(light, float) / np.linalg.norm(light)
        lambert = 0.42 + 0.58 * np.clip(normals[front] @ light, 0.0, 1.0)
        base = self.quadrant_colours if colours is None else np.broadcast_to(np.asarray(colours, float),
                                                                              self.quadrant_colours.shape)
        polys = view.project(self.triangles[front] @ R.T + t)
        return polys, np.clip(base[front] * lambert[:, None], 0, 1)


    def raster(self, R, t, view: _View, extent, shape, colours=None) -> np.ndarray:
        """Ray-cast image (rows, cols, 4) of an ellipsoid body at pose (R, t) over the view
        rectangle ``extent = (a0, a1, b0, b1)`` sampled at ``shape = (rows, cols)``: smooth
        shading, a highlight, (for the quadrant colours) dark seams between the quadrants, and
        an antialiased edge (alpha from the distance to the exact silhouette)."""
        R, t = np.asarray(R, float), np.asarray(t, float)
        rows, cols = shape
        a = np.linspace(extent[0], extent[1], cols)
        b = np.linspace(extent[2], extent[3], rows)
        pixel = max((extent[1] - extent[0]) / max(cols - 1, 1), (extent[3] - extent[2]) / max(rows - 1, 1))
        inv = 1.0 / self.axes
        right, up, camera = R.T @ view.P[0], R.T @ view.P[1], R.T @ view.camera
        q0 = (a[None, :, None] * right + b[:, None, None] * up) - R.T @ t  # (rows, cols, 3) body frame
        qs, ds = q0 * inv, camera * inv
        A = ds @ ds
        B = 2.0 * (qs @ ds)
        C = np.einsum("...i,...i->...", qs, qs) - 1.0
        disc = B * B - 4.0 * A * C
        lam = (-B + np.sqrt(np.maximum(disc, 0.0))) / (2.0 * A)
        q = q0 + lam[..., None] * camera
        # Coverage: signed distance to the silhouette ellipse {x : (x - c)ᵀ M⁻¹ (x - c) ≤ 1}.
        Pa = view.P @ R @ np.diag(self.axes)
        Minv = np.linalg.inv(Pa @ Pa.T)
        centre = view.P @ t
        d = np.stack(np.broadcast_arrays(a[None, :] - centre[0], b[:, None] - centre[1]), axis=-1)
        g = d @ Minv
        f = np.sqrt(np.maximum(np.einsum("...i,...i->...", d, g), 1e-300))
        grad = np.linalg.norm(g, axis=-1) / f
        alpha = np.clip((1.0 - f) / np.maximum(grad, 1e-300) / pixel + 0.5, 0.0, 1.0)

        normal = q * inv * inv
        normal /= np.maximum(np.linalg.norm(normal, axis=-1, keepdims=True), 1e-300)
        light = camera + 0.45 * up - 0.3 * right
        light /= np.linalg.norm(light)
        half = light + camera
        half /= np.linalg.norm(half)
        diffuse = np.clip(normal @ light, 0.0, 1.0)
        spec = np.clip(normal @ half, 0.0, 1.0) ** 20
        if colours is None:
            table = np.array([[_QUADRANTS[(1, 1)], _QUADRANTS[(-1, 1)]], [_QUADRANTS[(1, -1)], _QUADRANTS[(-1, -1)]]])
            base = table[(q[..., 1] < 0).astype(int), (q[..., 0] < 0).astype(int)]
            base = base * np.where(q[..., 2] < 0, 0.82, 1.0)[..., None]
            nearest = np.min(np.abs(q * inv), axis=-1)
            base = base * (0.45 + 0.55 * np.clip((nearest - 0.008) / 0.012, 0.0, 1.0))[..., None]
        else:
            base = np.broadcast_to(np.asarray(colours, float), q.shape)
        rgb = base * (0.38 + 0.62 * diffuse)[..., None] + 0.12 * spec[..., None]
        return np.concatenate([np.clip(rgb, 0, 1), alpha[..., None]], axis=-1)


class _BodySprite:
    """The body drawn in an axes at a pose: a ray-cast image for ellipsoids (sampled at about
    the screen's resolution), shaded front faces of the mesh otherwise.

    View coordinates ``(a, b)`` are plotted at ``(flip · a · scale, b · scale)``."""

    def __init__(self, ax, body: _BodyModel, view: _View, *, colours=None, scale: float = 1.0, flip: bool = False,
                 zorder: float = 6, pixels: int | None = None):
        from matplotlib.collections import PolyCollection

        self.ax, self.body, self.view, self.colours = ax, body, view, colours
        self.scale, self.flip, self.pixels = scale, -1.0 if flip else 1.0, pixels
        if body.axes is not None:
            self.image = ax.imshow(np.zeros((2, 2, 4)), extent=(0, 1, 0, 1), origin="lower", zorder=zorder,
                                   interpolation="bilinear", aspect="equal")
            self.artists = [self.image]
        else:
            self.polys = PolyCollection([], zorder=zorder, linewidths=0.0, antialiaseds=False)
            ax.add_collection(self.polys)
            self.artists = [self.polys]
        self.outline, = ax.plot([], [], color="0.25", lw=0.6, zorder=zorder + 0.01)
        self.artists.append(self.outline)

    def _resolution(self, width: float, height: float) -> tuple[int, int]:
        if self.pixels is not None:
            per_unit = self.pixels / max(width, height)
        else:
            x0, x1 = self.ax.get_xlim()
            bbox = self.ax.get_window_extent()
            per_unit = bbox.width / abs(x1 - x0) * self.scale
        return (int(np.clip(per_unit * height, 8, 1200)), int(np.clip(per_unit * width, 8, 1200)))

    def set_pose(self, R, t) -> None:
        outline = self.body.silhouette(R, t, self.view)
        lo, hi = outline.min(axis=0), outline.max(axis=0)
        pad = 0.02 * float(np.max(hi - lo))
        lo, hi = lo - pad, hi + pad
        show = np.column_stack([self.flip * outline[:, 0], outline[:, 1]]) * self.scale
        self.outline.set_data(*np.vstack([show, show[:1]]).T)
        if self.body.axes is not None:
            rows, cols = self._resolution(hi[0] - lo[0], hi[1] - lo[1])
            rgba = self.body.raster(R, t, self.view, (lo[0], hi[0], lo[1], hi[1]), (rows, cols), self.colours)
            ext = (self.flip * lo[0] * self.scale, self.flip * hi[0] * self.scale,
                   lo[1] * self.scale, hi[1] * self.scale)
            self.image.set_data(rgba)
            self.image.set_extent(ext)
        else:
            polys, colours = self.body.shaded(R, t, self.view, colours=self.colours)
            polys = polys * self.scale
            polys[..., 0] *= self.flip
            self.polys.set_verts(polys)
            self.polys.set_facecolor(colours)


# --------------------------------------------------------------------------- the scene

@dataclass
class _Scene:
    """Geometry shared by the pictures: limits, heights, the drawable trace."""

    surface: object
    body: _BodyModel
    obstacles: tuple
    bounds: object
    traj: _Traj
    xlim: tuple
    ylim: tuple
    zlim: tuple
    ceilings: list  # heights of horizontal ceilings
    footprints: np.ndarray  # (k, 4) xmin, xmax, ymin, ymax of the body seen from above along the path
    start_pose: tuple | None
    goal_pose: tuple | None
    title: str


def _resting_pose(surface, body: _BodyModel, state, pose) -> tuple[np.ndarray, np.ndarray]:
    """The pose (R, t) of a task's start or goal: exact for ellipsoids (their support point),
    from the chart state for other surfaces (the lowest mesh vertex if that fails)."""
    from .errors import OmplRollingError
    from .kinematics.pose import state_to_pose

    R, contact = np.asarray(pose[0], float), pose[1]
    if body.axes is None:
        try:
            R_state, t_state = state_to_pose(surface, state.u, state.x, state.psi)
            return np.asarray(R_state, float), np.asarray(t_state, float)
        except (OmplRollingError, ValueError, ArithmeticError):
            pass
    return R, body.resting_translation(R, contact)


def _scene(task, traj: _Traj) -> _Scene:
    surface = _surface_of(task, traj)
    body = _BodyModel(surface)
    world = task.world if task is not None else None
    obstacles = tuple(world.obstacles) if world is not None else ()
    bounds = world.bounds if world is not None else None

    # Plane extent: the bounds, the body's footprints and the goal.
    idx = _instants(traj.s, 120)
    boxes = [body.silhouette(traj.R[k], traj.t[k], TOP) for k in idx]
    goal_pose = start_pose = None
    if task is not None:
        start_pose = _resting_pose(surface, body, task.start, task.start_pose)
        goal_pose = _resting_pose(surface, body, task.goal, task.goal_pose)
        boxes += [body.silhouette(*start_pose, TOP), body.silhouette(*goal_pose, TOP)]
    footprints = np.array([[b[:, 0].min(), b[:, 0].max(), b[:, 1].min(), b[:, 1].max()] for b in boxes])
    pts = np.concatenate(boxes + [traj.contact])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    if bounds is not None:
        lo = np.minimum(lo, [bounds.x[0], bounds.y[0]])
        hi = np.maximum(hi, [bounds.x[1], bounds.y[1]])
    pad = max(0.06 * float(np.max(hi - lo)), 0.25 * body.size)
    xlim, ylim = (lo[0] - pad, hi[0] + pad), (lo[1] - pad, hi[1] + pad)

    # Height: the body's, and a ceiling shown if it is not far above it.
    side = np.concatenate([body.silhouette(traj.R[k], traj.t[k], SIDE) for k in idx])
    body_top = float(side[:, 1].max())
    ceilings = sorted(h for h in (getattr(o, "ceiling_height", None) for o in obstacles) if h is not None)
    ztop = 1.3 * body_top
    if ceilings and ceilings[0] < 3 * body_top:  # up to the ceiling (nothing above it matters)
        ztop = max(ztop, ceilings[0] + 0.35 * body_top)
    else:  # bounded obstacles' tops, when not far above the body
        shapes = [_obstacle_shapes(o, SIDE)[0] for o in obstacles]
        tops = [float(np.concatenate(p)[:, 1].max()) for p in shapes if p]
        if tops:
            ztop = max(ztop, min(1.08 * max(tops), 2.2 * body_top))
    zlim = (-0.08 * ztop, ztop)

    # A source in angle brackets ("<mapping>", "<RollingSetup>") names no file: no title from it.
    name = Path(task.source).stem if task is not None and task.source and not task.source.startswith("<") else ""
    if not name and traj.source:
        name = Path(traj.source).parent.name or Path(traj.source).stem
    return _Scene(surface, body, obstacles, bounds, traj, xlim, ylim, zlim, ceilings, footprints, start_pose,
                  goal_pose, name)


def _title(scene: _Scene, max_chars: int = 10**6) -> str:
    """Status, errors, rolled length, maneuvers, ...: one line, or two when longer than ``max_chars``."""
    traj = scene.traj
    parts = []
    head = (scene.title + ": " if scene.title else "") + (traj.status or "trajectory")
    err = traj.final_error
    if "position" in err and "orientation" in err:
        head += (f" (position error {float(err['position']):.2g} m, "
                 f"orientation error {float(err['orientation']):.2g} rad)")
    parts.append(head)
    parts.append(f"rolled {traj.rolled_length:.3g} m")
    if "maneuvers" in traj.stats:
        parts.append(f"{traj.stats['maneuvers']} maneuvers")
    if isinstance(traj.stats.get("planning_time"), (int, float)):
        parts.append(f"planned in {traj.stats['planning_time']:.3g} s")
    net = float(np.linalg.norm(traj.contact[-1] - traj.contact[0]))
    parts.append(f"net displacement {_format_length(net)}")
    line = "  ·  ".join(parts)
    return line if len(line) <= max_chars else parts[0] + "\n" + "  ·  ".join(parts[1:])


def _chars(width_inches: float, fontsize: float) -> int:
    """About how many characters of a DejaVu Sans line fit in a width."""
    return int(width_inches * 72 / (0.56 * fontsize))


def _object_label(surface) -> str:
    radius = getattr(surface, "radius", None)
    if radius is not None:
        return f"sphere, radius {radius * 100:.3g} cm"
    axes = getattr(surface, "semi_axes", None)
    if axes is not None:
        return "ellipsoid, semi-axes " + " × ".join(f"{a * 100:.3g}" for a in axes) + " cm"
    return f"parametric surface {getattr(surface, 'name', '')!r}"


# -- obstacles ----------------------------------------------------------------------------

def _obstacle_shapes(spec, view: _View):
    """Projected polygons of a bounded obstacle and its lowest point's height."""
    from .world import Box, Cylinder, Mesh

    if isinstance(spec, Box):
        half = np.array(spec.size) / 2
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
        points = corners @ spec.rotation.T + np.array(spec.center)
        return [_hull2d(view.project(points))], float(points[:, 2].min())
    if isinstance(spec, Cylinder):
        theta = np.linspace(0, 2 * math.pi, 72, endpoint=False)
        ring = np.stack([spec.radius * np.cos(theta), spec.radius * np.sin(theta)], axis=1)
        local = np.concatenate([np.column_stack([ring, np.full(len(ring), h)])
                                for h in (-spec.height / 2, spec.height / 2)])
        points = local @ spec.rotation.T + np.array(spec.center)
        return [_hull2d(view.project(points))], float(points[:, 2].min())
    if isinstance(spec, Mesh):
        tris = spec.vertices[spec.faces]
        return list(view.project(tris)), float(spec.vertices[:, 2].min())
    return [], math.nan


def _draw_obstacles(ax, scene: _Scene, view: _View, *, top: bool, section_y: float = 0.0) -> dict:
    """Obstacles in a top (section z = 0 for half-spaces) or side view (section y = section_y);
    returns the legend entries drawn."""
    from matplotlib.collections import PolyCollection
    from matplotlib.patches import Polygon

    from .world import HalfSpace

    xlim, vlim = scene.xlim, (scene.ylim if top else scene.zlim)
    big = 10 * max(xlim[1] - xlim[0], vlim[1] - vlim[0])
    rect = np.array([[xlim[0] - big, vlim[0] - big], [xlim[1] + big, vlim[0] - big],
                     [xlim[1] + big, vlim[1] + big], [xlim[0] - big, vlim[1] + big]])
    entries = {}
    for spec in scene.obstacles:
        if isinstance(spec, HalfSpace):
            n, d = spec.unit_normal, spec.unit_offset
            if top:  # at floor level: n_x x + n_y y > d
                a, b = n[:2], d
            else:  # in the plane y = section_y: n_x x + n_z z > d − n_y y
                a, b = n[[0, 2]], d - n[1] * section_y
            if np.linalg.norm(a) < 1e-9:
                continue  # a ceiling in the top view (noted elsewhere), or a wall parallel to the view
            region = _clip_halfplane(rect, a, b)
            if len(region) >= 3:
                is_ceiling = not top and n[2] > 0.5
                colour = _CEILING if is_ceiling else _WALL
                label = "ceiling" if is_ceiling else "wall (half-space)"
                ax.add_patch(Polygon(region, closed=True, facecolor=colour, edgecolor=_OBSTACLE_EDGE, lw=0.8,
                                     hatch="////", zorder=2))
                entries.setdefault(label, dict(facecolor=colour, edgecolor=_OBSTACLE_EDGE, hatch="////"))
            continue
        polys, zmin = _obstacle_shapes(spec, view)
        if not polys:
            continue
        if not top:  # side views leave out what is beside the path (it would hide the body)
            seen = np.concatenate(_obstacle_shapes(spec, TOP)[0])
            x0, x1, y0, y1 = seen[:, 0].min(), seen[:, 0].max(), seen[:, 1].min(), seen[:, 1].max()
            f = scene.footprints
            if not np.any((f[:, 0] < x1) & (f[:, 1] > x0) & (f[:, 2] < y1) & (f[:, 3] > y0)):
                continue
        overhead = top and zmin > 1e-3
        colour = _OVERHEAD if overhead else _OBSTACLE
        # Side views project obstacles at every depth over the body: lighter there.
        alpha = 0.9 if overhead else (1.0 if top else 0.5)
        if len(polys) > 1:  # a mesh: its projected triangles, opaque (they overlap), lighter instead
            from matplotlib.colors import to_rgb
            flat = tuple(alpha * np.array(to_rgb(colour)) + (1 - alpha))
            ax.add_collection(PolyCollection(polys, facecolors=flat, edgecolors=flat, linewidths=0.3, zorder=2))
        else:
            ax.add_patch(Polygon(polys[0], closed=True, facecolor=colour, edgecolor=_OBSTACLE_EDGE, lw=0.8,
                                 hatch="xx" if overhead else None, alpha=alpha, zorder=2))
        label = f"overhead obstacle (from z = {zmin:.2g} m)" if overhead else "obstacle"
        entries.setdefault("overhead obstacle" if overhead else "obstacle",
                           dict(facecolor=colour, edgecolor=_OBSTACLE_EDGE, hatch="xx" if overhead else None,
                                label=label))
    return entries


def _draw_frame(ax, scene: _Scene, view: _View, *, top: bool, section_y: float = 0.0) -> dict:
    """Obstacles, bounds or floor and ceilings, limits and labels of a world view."""
    from matplotlib.patches import Rectangle

    entries = _draw_obstacles(ax, scene, view, top=top, section_y=section_y)
    if top:
        b = scene.bounds
        if b is not None:
            ax.add_patch(Rectangle((b.x[0], b.y[0]), b.x[1] - b.x[0], b.y[1] - b.y[0], fill=False,
                                   edgecolor="0.35", lw=0.9, ls=(0, (5, 3)), zorder=3))
            entries["contact bounds"] = dict(fill=False, edgecolor="0.35", ls=(0, (5, 3)))
        ax.set_ylim(*scene.ylim)
        ax.set_ylabel("y (m)")
    else:
        ax.axhspan(scene.zlim[0], 0.0, facecolor=_FLOOR, edgecolor="#a39b86", hatch="////", lw=0.0, zorder=1)
        ax.axhline(0.0, color="#7d7562", lw=0.8, zorder=1)
        for h in scene.ceilings:
            if h < scene.zlim[1]:
                ax.annotate(f"ceiling z = {h:.3g} m", (1.0, h), xycoords=("axes fraction", "data"),
                            xytext=(-4, 3), textcoords="offset points", ha="right", va="bottom", fontsize=8,
                            color="0.2", zorder=6,
                            bbox=dict(facecolor="white", edgecolor="none", alpha=0.85, pad=1.0))
        ax.set_ylim(*scene.zlim)
        ax.set_ylabel("z (m)")
    ax.set_xlim(*scene.xlim)
    ax.set_xlabel("x (m)")
    ax.set_aspect("equal", adjustable="box")
    ax.set_facecolor("white")
    return entries


class _Trace:
    """A polyline coloured by a value along it (rolled length), as a few dozen single-colour
    lines: far cheaper to draw than one segment per sample. :meth:`show` reveals a prefix."""

    def __init__(self, ax, points2d: np.ndarray, values: np.ndarray, norm, cmap, *, bins: int = 48,
                 visible: np.ndarray | None = None, **line_options):
        points2d = np.array(points2d, float)
        if visible is not None:
            points2d[~visible] = np.nan
        n = len(points2d)
        edges = np.searchsorted(values, np.linspace(values[0], values[-1], bins + 1)[1:-1])
        starts = np.unique(np.concatenate([[0], np.clip(edges, 0, max(n - 1, 0))]))
        ends = np.append(starts[1:] + 1, n)  # one point of overlap: no gaps between bins
        self.points = points2d
        self.starts, self.ends = starts, ends
        self.lines = []
        for a, b in zip(starts, ends):
            colour = cmap(norm(0.5 * (values[a] + values[b - 1])))
            line, = ax.plot(points2d[a:b, 0], points2d[a:b, 1], color=colour, solid_capstyle="round",
                            **line_options)
            self.lines.append(line)
        self._shown = n

    def completed(self, count: int) -> list:
        """The lines whose points are all among the first ``count`` (they no longer change)."""
        return [line for line, b in zip(self.lines, self.ends) if b <= count]

    def show(self, count: int) -> None:
        """Show the first ``count`` points."""
        if count == self._shown:
            return
        for line, a, b in zip(self.lines, self.starts, self.ends):
            m = min(b, count)
            if m - a >= 2:
                line.set_data(self.points[a:m, 0], self.points[a:m, 1])
                line.set_visible(True)
            else:
                line.set_visible(False)
        self._shown = count


# -- the trace on the object --------------------------------------------------------------

_AXES = np.eye(3)
_AXIS_NAMES = "xyz"


def _object_views(normals: np.ndarray) -> list[tuple[_View, str, int, int, bool]]:
    """Two views of the body for its contact trace: from the body axis nearest the mean contact
    normal, and from the perpendicular axis that sees most of the trace. Each is
    (view, title, horizontal axis, vertical axis, horizontal inverted)."""
    mean = normals.mean(axis=0)
    if np.linalg.norm(mean) < 1e-6:
        mean = np.array([0.0, 0.0, -1.0])
    k = int(np.argmax(np.abs(mean)))
    first = np.sign(mean[k]) * _AXES[k]
    candidates = [sgn * _AXES[j] for j in range(3) if j != k for sgn in (1.0, -1.0)]
    visible = [int(np.sum(normals @ c > 0.05)) for c in candidates]
    second = candidates[int(np.argmax(visible))]
    views = []
    for camera in (first, second):
        j = int(np.argmax(np.abs(camera)))
        others = [a for a in range(3) if a != j]
        # The vertical image axis: body z when it is one of them, else the second one.
        w = 2 if 2 in others else others[1]
        h = others[0] if others[0] != w else others[1]
        sign_h = float(np.sign(np.cross(_AXES[h], _AXES[w]) @ camera))
        view = _View(np.stack([sign_h * _AXES[h], _AXES[w]]), camera.copy())
        side = "+" if camera[j] > 0 else "−"
        views.append((view, f"seen from body {side}{_AXIS_NAMES[j]}", h, w, sign_h < 0))
    return views


def _draw_object_view(ax, body: _BodyModel, view: _View, h: int, w: int, inverted: bool, pale: bool = True):
    """The body (pale, shaded) in body coordinates, plotted in cm with true axis values."""
    r = 1.12 * body.size * 100
    ax.set_xlim(r, -r) if inverted else ax.set_xlim(-r, r)
    ax.set_ylim(-r, r)
    ax.set_autoscale_on(False)
    sprite = _BodySprite(ax, body, view, colours=_PALE_BODY if pale else None, scale=100.0, flip=inverted,
                         zorder=1, pixels=500)
    sprite.set_pose(np.eye(3), np.zeros(3))
    r = 1.12 * body.size * 100
    ax.set_xlim(r, -r) if inverted else ax.set_xlim(-r, r)
    ax.set_ylim(-r, r)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(f"body {_AXIS_NAMES[h]} (cm)")
    ax.set_ylabel(f"body {_AXIS_NAMES[w]} (cm)")


# --------------------------------------------------------------------------- summary

def summary_figure(task, trajectory, *, instants: int = 9, width: float = 12.0):
    """A still summary of a plan (a :class:`matplotlib.figure.Figure`, Agg canvas).

    Parameters
    ----------
    task : Task or None
        The task planned (obstacles, bounds, start and goal); None: no obstacles, and the
        object from the trajectory (spheres and ellipsoids).
    trajectory : TrajectoryData, path of a trajectory file, RolledPath or RollingPlan.
    instants : body outlines drawn along the path (evenly spread in rolled length).
    width : figure width, inches.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    traj = _as_traj(trajectory, task)
    scene = _scene(task, traj)
    body = scene.body
    cmap = _cmap()
    norm = Normalize(float(traj.s[0]), float(max(traj.s[-1], traj.s[0] + 1e-12)))

    # Layout: heights from the views' aspect ratios.
    axes_width = 0.86 * width
    ar_top = (scene.ylim[1] - scene.ylim[0]) / (scene.xlim[1] - scene.xlim[0])
    ar_side = (scene.zlim[1] - scene.zlim[0]) / (scene.xlim[1] - scene.xlim[0])
    h_top = float(np.clip(axes_width * ar_top, 2.4, 6.5))
    h_side = float(np.clip(axes_width * ar_side, 1.1, 2.8))
    h_obj = 3.6
    height = h_top + h_side + h_obj + 1.9
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    grid = fig.add_gridspec(3, 3, height_ratios=[h_top, h_side, h_obj], width_ratios=[1, 1, 1.05])
    ax_top = fig.add_subplot(grid[0, :])
    ax_side = fig.add_subplot(grid[1, :])
    ax_obj = [fig.add_subplot(grid[2, 0]), fig.add_subplot(grid[2, 1])]
    ax_info = fig.add_subplot(grid[2, 2])

    # -- top view
    entries = _draw_frame(ax_top, scene, TOP, top=True)
    keep = _decimate(traj.s, _trace_step(traj, (scene.xlim[1] - scene.xlim[0]) / 3000, 60000))
    _Trace(ax_top, traj.contact[keep], traj.s[keep], norm, cmap, lw=0.6, zorder=4)
    idx = _instants(traj.s, instants)
    for k in idx:
        colour = cmap(norm(traj.s[k]))
        for ax, view in ((ax_top, TOP), (ax_side, SIDE)):
            outline = body.silhouette(traj.R[k], traj.t[k], view)
            ax.plot(*np.vstack([outline, outline[:1]]).T, color=colour, lw=1.0, alpha=0.85, zorder=5)
    handles = [Patch(**{"label": label, **style}) for label, style in entries.items()]
    # Start and goal: the body's outline and the contact point.
    marks = [("start", scene.start_pose or (traj.R[0], traj.t[0]), traj.contact[0], _START, "o", "-"),
             ("goal", scene.goal_pose or (traj.R[-1], traj.t[-1]),
              task.goal_pose[1] if task is not None else traj.contact[-1], _GOAL, "*", (0, (4, 2)))]
    for label, pose, point, colour, marker, ls in marks:
        for ax, view in ((ax_top, TOP), (ax_side, SIDE)):
            outline = body.silhouette(*pose, view)
            ax.plot(*np.vstack([outline, outline[:1]]).T, color=colour, lw=2.0, ls=ls, zorder=6)
        ax_top.plot(*point, marker=marker, color=colour, ms=10 if marker == "*" else 7, mec="white", mew=0.8,
                    zorder=8, ls="none")
        handles.append(Line2D([], [], color=colour, lw=2.0, ls=ls, marker=marker, mec="white", ms=8,
                              label=f"{label}: body and contact"))
    handles.append(Line2D([], [], color=cmap(0.55), lw=1.0, label=f"body outline at {len(idx)} instants"))
    handles.append(Line2D([], [], color=cmap(0.3), lw=2.0, label="contact trace (colour: rolled length)"))
    ax_top.set_title("seen from above: contact trace on the plane, body outlines", fontsize=10, loc="left")
    if scene.ceilings:
        ax_top.text(0.995, 0.985, f"ceiling at z = {scene.ceilings[0]:.3g} m (side view)",
                    transform=ax_top.transAxes, ha="right", va="top", fontsize=8, color="0.25",
                    bbox=dict(facecolor="white", edgecolor="none", alpha=0.8, pad=1.5), zorder=9)

    # -- side view
    section_y = float(np.mean(traj.contact[:, 1]))
    side_entries = _draw_frame(ax_side, scene, SIDE, top=False, section_y=section_y)
    for label, style in side_entries.items():
        if label not in entries:
            handles.insert(0, Patch(**{"label": label, **style}))
    ax_side.set_title("side view (x–z): obstacles along the path, projected", fontsize=10, loc="left")

    # -- the trace on the object
    q, normals = traj.body_contacts()
    keep_obj = _decimate(traj.s, _trace_step(traj, body.size / 400, 100000))
    q, normals, s_obj = q[keep_obj], normals[keep_obj], traj.s[keep_obj]
    for ax, (view, title, h, w, inverted) in zip(ax_obj, _object_views(normals)):
        _draw_object_view(ax, body, view, h, w, inverted)
        pts = q[:, [h, w]] * 100
        facing = normals @ view.camera > 0.0
        _Trace(ax, pts, s_obj, norm, cmap, visible=~facing, lw=0.5, alpha=0.2, zorder=3)
        _Trace(ax, pts, s_obj, norm, cmap, visible=facing, lw=0.9, zorder=4)
        for point, normal, colour, marker in ((q[0], normals[0], _START, "o"), (q[-1], normals[-1], _GOAL, "*")):
            if normal @ view.camera > 0:
                ax.plot(point[h] * 100, point[w] * 100, marker=marker, color=colour, mec="white", mew=0.8,
                        ms=10 if marker == "*" else 7, zorder=6)
        ax.set_title(f"contact trace on the object, {title}", fontsize=10, loc="left")
    # -- legend, colour bar, numbers
    ax_info.axis("off")
    ax_info.legend(handles=handles, loc="upper left", fontsize=8, frameon=False, borderaxespad=0.0)
    bar = fig.colorbar(_scalar_mappable(cmap, norm), ax=ax_info, orientation="horizontal", fraction=0.09,
                       pad=0.02, aspect=30)
    bar.set_label("rolled length s (m)", fontsize=9)
    info = [_object_label(scene.surface), f"{len(traj.s):,} samples"]
    if isinstance(traj.stats.get("predicted_maneuvers"), (int, float)):
        info.append(f"predicted maneuvers {traj.stats['predicted_maneuvers']}")
    ax_info.text(0.0, 0.0, "\n".join(info), transform=ax_info.transAxes, fontsize=8, va="bottom", color="0.25")
    fig.suptitle(_title(scene, _chars(width, 11)), fontsize=11)
    return fig


def _scalar_mappable(cmap, norm):
    from matplotlib.cm import ScalarMappable

    mappable = ScalarMappable(norm=norm, cmap=cmap)
    mappable.set_array([])
    return mappable


def save_summary(task, trajectory, path, *, dpi: int = 110, **options) -> Path:
    """Write :func:`summary_figure` to ``path`` (``.png``, ``.svg`` or ``.pdf``), atomically.

    ``options`` go to :func:`summary_figure` (``instants``, ``width``). Returns the path."""
    from .trajectory import save_figure_atomic

    path = _check_suffix(path, FIGURE_SUFFIXES, "a still picture")
    fig = summary_figure(task, trajectory, **options)
    return save_figure_atomic(fig, path, dpi=dpi)


# --------------------------------------------------------------------------- animation

def _frame_count(n_samples: int, fps: float, frames, duration) -> int:
    if frames is not None and duration is not None:
        raise InvalidInputError("frames", frames, "give frames or duration, not both")
    if duration is not None:
        if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0):
            raise InvalidInputError("duration", duration, "expected a positive number of seconds")
        frames = max(2, round(duration * fps))
    elif frames is None:
        frames = DEFAULT_FRAMES
    if isinstance(frames, bool) or not isinstance(frames, (int, np.integer)) or frames < 1:
        raise InvalidInputError("frames", frames, "expected a positive integer")
    return int(min(frames, n_samples))


def animate(task, trajectory, path, *, fps: float = 20, frames: int | None = None, duration: float | None = None,
            dpi: int = 80, width: float = 9.6, progress: Callable[[int, int], None] | None = None) -> Path:
    """Write an animation of the plan: ``.gif`` (Pillow) or ``.mp4`` (needs ffmpeg).

    Top view (obstacles, the contact trace growing on the plane, the body rolling: its
    coloured quadrants show the rotation) and, below, a side view following the body and the
    contact trace growing on the object's surface (body coordinates).

    Parameters
    ----------
    task : Task or None (no obstacles; the object from the trajectory).
    trajectory : TrajectoryData, path of a trajectory file, RolledPath or RollingPlan.
    path : output file, ``.gif`` or ``.mp4``.
    fps : frames per second.
    frames : number of frames (default 150), evenly spread in rolled length, or
    duration : seconds of animation instead (``frames = duration × fps``); not both.
    dpi : pixels per inch; the picture is ``width`` inches wide (default 9.6 in: 768 px at 80 dpi).
    progress : called after each frame as ``progress(frames_done, n_frames)``.

    Returns the path written (atomically: a temporary file beside it, then renamed).

    Raises
    ------
    InvalidInputError
        ``("output", path, ...)`` for another suffix, or for ``.mp4`` without ffmpeg;
        bad ``frames``, ``duration`` or ``fps``.
    """
    import matplotlib.animation as manimation

    path = _check_suffix(path, ANIMATION_SUFFIXES, "an animation")
    mp4 = path.suffix.lower() == ".mp4"
    if mp4 and not manimation.writers.is_available("ffmpeg"):
        raise InvalidInputError("output", str(path), "mp4 needs ffmpeg, which is not installed; write .gif")
    if isinstance(fps, bool) or not isinstance(fps, (int, float)) or not math.isfinite(fps) or fps <= 0:
        raise InvalidInputError("fps", fps, "expected a positive number")
    traj = _as_traj(trajectory, task)
    n_frames = _frame_count(len(traj.s), fps, frames, duration)
    animation = _Animation(task, traj, n_frames, width=width, dpi=dpi)

    tmp = _temporary_beside(path)
    try:
        blit = _Blitter(animation)
        if mp4:
            sink = _Mp4Sink(tmp, fps)
        else:  # one palette for all frames, from the last (the whole trace) and the first
            sink = _GifSink(tmp, fps, [blit.frame(n_frames - 1), blit.frame(0)])
        try:
            for i in range(n_frames):
                sink.add(blit.frame(i))
                if progress is not None:
                    progress(i + 1, n_frames)
        except BaseException:
            sink.abort()
            raise
        sink.finish()
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


class _Blitter:
    """Frames (h, w, 3) uint8 of an :class:`_Animation`. The static background is drawn once;
    the side view is drawn into it again when its window moves, and the traces' bins once
    they are complete; then each frame draws only what still moves, in z order."""

    def __init__(self, animation: "_Animation"):
        self.animation = animation
        fig = animation.fig
        self.moving = sorted(animation.moving, key=lambda a: a.get_zorder())
        for artist in self.moving:
            artist.set_animated(True)
        animation.side.set_visible(False)
        fig.canvas.draw()
        self.base = fig.canvas.copy_from_bbox(fig.bbox)
        animation.side.set_visible(True)
        self.window = None
        self.baked: set = set()
        self.background = None

    def _draw(self, artists) -> None:
        for artist in sorted(artists, key=lambda a: a.get_zorder()):
            self.animation.fig.draw_artist(artist)

    def frame(self, i: int) -> np.ndarray:
        animation = self.animation
        fig, canvas = animation.fig, animation.fig.canvas
        animation.update(i)
        window, done = animation.windows[i], animation.completed()
        if window != self.window or not self.baked <= done:  # (re)build the background
            canvas.restore_region(self.base)
            animation.side.set_xlim(*window)
            fig.draw_artist(animation.side)  # without its moving artists (they are animated)
            self._draw(done)
            self.background = canvas.copy_from_bbox(fig.bbox)
            self.window, self.baked = window, set(done)
        elif done - self.baked:  # bins completed since: into the background
            canvas.restore_region(self.background)
            self._draw(done - self.baked)
            self.background = canvas.copy_from_bbox(fig.bbox)
            self.baked = set(done)
        canvas.restore_region(self.background)
        for artist in self.moving:
            if artist not in self.baked:
                fig.draw_artist(artist)
        return np.array(canvas.buffer_rgba())[..., :3]


class _GifSink:
    """Frames to a GIF with Pillow, as matplotlib's PillowWriter does, but with one palette for all
    frames (made from ``samples``), without dithering: sharper lines, smaller files, fast, and
    one byte per pixel held in memory."""

    def __init__(self, path: Path, fps: float, samples):
        from PIL import Image

        self.path, self.fps, self.images = path, fps, []
        montage = Image.fromarray(np.concatenate(list(samples), axis=0), "RGB")
        self.palette = montage.quantize(colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)

    def add(self, frame: np.ndarray) -> None:
        from PIL import Image

        image = Image.fromarray(frame, "RGB")
        self.images.append(image.quantize(palette=self.palette, dither=Image.Dither.NONE))

    def finish(self) -> None:
        first, rest = self.images[0], self.images[1:]
        durations = [round(1000 / self.fps)] * len(self.images)
        durations[-1] = max(durations[-1], 1500)  # a pause on the last frame before it starts again
        first.save(self.path, format="GIF", save_all=True, append_images=rest, duration=durations, loop=0)

    def abort(self) -> None:
        self.images.clear()


class _Mp4Sink:
    """Frames piped to ffmpeg (the one matplotlib's FFMpegWriter would run, from
    ``rcParams["animation.ffmpeg_path"]``) as raw RGB; H.264 in yuv420p, which plays everywhere
    (it needs even sizes: an odd last row or column is dropped)."""

    def __init__(self, path: Path, fps: float):
        self.path, self.fps, self.process = path, fps, None

    def _start(self, width: int, height: int) -> None:
        import subprocess

        import matplotlib

        command = [matplotlib.rcParams["animation.ffmpeg_path"], "-y", "-loglevel", "error", "-f", "rawvideo",
                   "-pix_fmt", "rgb24", "-s", f"{width}x{height}", "-r", f"{self.fps:g}", "-i", "-",
                   "-c:v", "libx264", "-pix_fmt", "yuv420p", "-f", "mp4", str(self.path)]
        self.process = subprocess.Popen(command, stdin=subprocess.PIPE, stderr=subprocess.PIPE)

    def add(self, frame: np.ndarray) -> None:
        frame = frame[: frame.shape[0] // 2 * 2, : frame.shape[1] // 2 * 2]
        if self.process is None:
            self._start(frame.shape[1], frame.shape[0])
        try:
            self.process.stdin.write(np.ascontiguousarray(frame).tobytes())
        except BrokenPipeError:
            self.finish()  # raises with ffmpeg's message
            raise

    def finish(self) -> None:
        if not self.process.stdin.closed:
            self.process.stdin.close()
        error = self.process.stderr.read().decode(errors="replace").strip()
        if self.process.wait() != 0:
            raise OSError(f"ffmpeg failed: {error.splitlines()[-1] if error else 'no message'}")

    def abort(self) -> None:
        if self.process is not None and self.process.poll() is None:
            self.process.kill()
            self.process.wait()


class _Animation:
    """The animation's figure, what moves in it, and ``update(i)``, which sets frame i.

    Attributes: ``fig``; ``moving``, the artists drawn each frame; ``side``, the side view,
    whose x window (``windows[i]``) follows the body in steps."""

    def __init__(self, task, traj: _Traj, n_frames: int, *, width: float, dpi: int):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.colors import Normalize
        from matplotlib.figure import Figure

        scene = _scene(task, traj)
        body = self.body = scene.body
        self.traj = traj
        cmap = _cmap()
        norm = Normalize(float(traj.s[0]), float(max(traj.s[-1], traj.s[0] + 1e-12)))
        self.frame_idx = _instants(traj.s, n_frames)
        self.n_frames = n_frames

        ar_top = (scene.ylim[1] - scene.ylim[0]) / (scene.xlim[1] - scene.xlim[0])
        h_top = float(np.clip(0.9 * width * ar_top, 2.4, 5.0))
        h_low = 3.0
        height = h_top + h_low + 0.6
        # Even pixel sizes (video encoders need them).
        width = 2 * round(width * dpi / 2) / dpi
        height = 2 * round(height * dpi / 2) / dpi
        fig = self.fig = Figure(figsize=(width, height), dpi=dpi, layout="constrained")
        FigureCanvasAgg(fig)
        grid = fig.add_gridspec(2, 2, height_ratios=[h_top, h_low], width_ratios=[1.45, 1])
        ax_top = fig.add_subplot(grid[0, :])
        ax_side = self.side = fig.add_subplot(grid[1, 0])
        ax_obj = fig.add_subplot(grid[1, 1])
        fig.suptitle(_title(scene, _chars(width, 9.5)), fontsize=9.5)

        # -- static parts
        _draw_frame(ax_top, scene, TOP, top=True)
        ax_top.set_title("seen from above", fontsize=9, loc="left")
        keep = self.keep = _decimate(traj.s, _trace_step(traj, (scene.xlim[1] - scene.xlim[0]) / 1500, 30000))
        plane = traj.contact[keep]
        ax_top.plot(*plane.T, color="0.5", lw=0.4, alpha=0.25, zorder=3)  # the whole plan, faint
        for pose, colour, ls in ((scene.start_pose or (traj.R[0], traj.t[0]), _START, "-"),
                                 (scene.goal_pose or (traj.R[-1], traj.t[-1]), _GOAL, (0, (4, 2)))):
            outline = body.silhouette(*pose, TOP)
            ax_top.plot(*np.vstack([outline, outline[:1]]).T, color=colour, lw=1.5, ls=ls, zorder=4, alpha=0.9)
        goal_point = task.goal_pose[1] if task is not None else traj.contact[-1]
        goal_star, = ax_top.plot(*goal_point, marker="*", color=_GOAL, ms=9, mec="white", mew=0.8, zorder=8)
        self.progress_text = ax_top.text(1.0, 1.012, f"rolled {traj.rolled_length:.3g} m of "
                                                     f"{traj.rolled_length:.3g} m", transform=ax_top.transAxes,
                                         ha="right", va="bottom", fontsize=9)

        section_y = float(np.mean(traj.contact[:, 1]))
        _draw_frame(ax_side, scene, SIDE, top=False, section_y=section_y)
        ax_side.set_title("side view", fontsize=9, loc="left")

        q, normals = traj.body_contacts()
        keep_obj = self.keep_obj = _decimate(traj.s, _trace_step(traj, body.size / 300, 40000))
        view, vtitle, h, w, inverted = _object_views(normals[keep_obj])[0]
        self.object_view, self.h, self.w = view, h, w
        _draw_object_view(ax_obj, body, view, h, w, inverted)
        ax_obj.set_title(f"contact on the object, {vtitle}", fontsize=9, loc="left")
        obj_pts = q[keep_obj][:, [h, w]] * 100
        facing = normals[keep_obj] @ view.camera > 0.0
        self.q, self.normals = q, normals

        # Layout once, with the side view's window (the width its box allows at equal aspect),
        # then frozen: constrained layout would move the axes between frames.
        fig.canvas.draw()
        box = ax_side.get_position(original=True)
        fig_w, fig_h = fig.get_size_inches()
        zspan = scene.zlim[1] - scene.zlim[0]
        full = scene.xlim
        span = min(zspan * (box.width * fig_w) / (box.height * fig_h), full[1] - full[0])
        self.windows = self._windows(full, span)
        ax_side.set_xlim(*self.windows[0])
        fig.canvas.draw()
        fig.set_layout_engine("none")

        # -- moving parts
        self.plane_trace = _Trace(ax_top, plane, traj.s[keep], norm, cmap, bins=32, lw=0.8, zorder=5)
        self.recent_top, = ax_top.plot([], [], color="#ff7f0e", lw=1.6, zorder=7, solid_capstyle="round")
        ax_top.set_autoscale_on(False)
        ax_side.set_autoscale_on(False)
        self.body_top = _BodySprite(ax_top, body, TOP, zorder=6)
        self.contact_dot, = ax_top.plot([], [], "o", color="k", ms=3.5, zorder=9)
        self.body_side = _BodySprite(ax_side, body, SIDE, zorder=6)
        self.back_trace = _Trace(ax_obj, obj_pts, traj.s[keep_obj], norm, cmap, bins=24, visible=~facing, lw=0.5,
                                 alpha=0.2, zorder=3)
        self.front_trace = _Trace(ax_obj, obj_pts, traj.s[keep_obj], norm, cmap, bins=32, visible=facing, lw=1.0,
                                  zorder=4)
        self.recent_obj, = ax_obj.plot([], [], color="#ff7f0e", lw=1.6, zorder=5, solid_capstyle="round")
        self.obj_dot, = ax_obj.plot([], [], "o", color="k", ms=4, zorder=6)
        self.moving = ([self.progress_text, self.recent_top, self.contact_dot, goal_star, self.recent_obj,
                        self.obj_dot] + self.body_top.artists + self.body_side.artists
                       + self.plane_trace.lines + self.front_trace.lines + self.back_trace.lines)

    def _windows(self, full, span: float) -> list[tuple[float, float]]:
        """The side view's x window at each frame: it moves (re-centred on the body) only when
        the body comes near its edges."""
        windows, current = [], None
        for k in self.frame_idx:
            x = float(self.traj.t[k, 0])
            if current is None or not (current[0] + 0.2 * span <= x <= current[1] - 0.2 * span):
                lo = min(max(x - span / 2, full[0]), full[1] - span)
                current = (lo, lo + span)
            windows.append(current)
        return windows

    def completed(self) -> set:
        """The trace lines complete at the frame last set by :meth:`update`."""
        return set(self.plane_trace.completed(self._plane_count)
                   + self.front_trace.completed(self._object_count) + self.back_trace.completed(self._object_count))

    def update(self, i: int) -> None:
        traj = self.traj
        k = int(self.frame_idx[i])
        prev = int(self.frame_idx[i - 1]) if i > 0 else 0
        R, t = traj.R[k], traj.t[k]
        self._plane_count = int(np.searchsorted(self.keep, k, side="right"))
        self.plane_trace.show(self._plane_count)
        recent = traj.contact[prev:k + 1]
        self.recent_top.set_data(recent[:, 0], recent[:, 1])
        self.contact_dot.set_data([traj.contact[k, 0]], [traj.contact[k, 1]])
        self.body_top.set_pose(R, t)
        self.body_side.set_pose(R, t)
        count = self._object_count = int(np.searchsorted(self.keep_obj, k, side="right"))
        self.front_trace.show(count)
        self.back_trace.show(count)
        camera, h, w = self.object_view.camera, self.h, self.w
        seen = self.normals[prev:k + 1] @ camera > 0.0
        recent_q = self.q[prev:k + 1][:, [h, w]] * 100
        recent_q[~seen] = np.nan
        self.recent_obj.set_data(recent_q[:, 0], recent_q[:, 1])
        if self.normals[k] @ camera > 0.0:
            self.obj_dot.set_data([self.q[k, h] * 100], [self.q[k, w] * 100])
        else:
            self.obj_dot.set_data([], [])
        self.progress_text.set_text(f"rolled {float(traj.s[k] - traj.s[0]):.3g} m of {traj.rolled_length:.3g} m"
                                    f"  ·  frame {i + 1}/{self.n_frames}")


# --------------------------------------------------------------------------- 3-D scene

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
    faces = np.concatenate([np.stack([a, b_, d], -1).reshape(-1, 3), np.stack([a, d, c], -1).reshape(-1, 3)])
    return trimesh.Trimesh(vertices, faces, process=False)


def _pose_matrix(R, t) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = t
    return T


#: glTF is y-up: the root node turns the package's z-up world into it.
_Z_UP_TO_Y_UP = np.array([[1.0, 0, 0, 0], [0, 0, 1, 0], [0, -1, 0, 0], [0, 0, 0, 1]])


def export_glb(task, trajectory, path, *, frames: int = 12, trace_points: int = 6000) -> Path:
    """Write a 3-D scene of the plan as glTF binary (``.glb``), atomically.

    Nodes (all under the root ``z_up``, which turns the z-up world into glTF's y-up; world
    metres below it):

    - ``floor``: a thin slab under ``z = 0`` covering the view;
    - ``obstacles[i] (kind)`` (or the obstacle's name): boxes, cylinders and meshes as they are;
      half-spaces as slabs 1 cm thick on their forbidden side, clipped to the view (walls and
      ceilings half transparent);
    - ``body_00`` … : the body at ``frames`` poses along the path, evenly spread in rolled
      length (one mesh, ``body``, shared: coloured quadrants show its rotation);
    - ``goal``: the goal pose, transparent (when the task is given);
    - ``trace_plane``: the contact trace on the plane, a thin tube (at most ``trace_points``
      points); ``trace_object``: the contact trace on the object's surface, drawn on the
      body at its last pose.

    Geometries: ``floor``, one per obstacle, ``body``, ``goal`` (with a task), ``trace_plane``,
    ``trace_object``. ``trimesh.load(path)`` reads it back as a Scene.
    """
    import trimesh

    from .world import Box, Cylinder, HalfSpace, Mesh

    path = _check_suffix(path, SCENE_SUFFIXES, "a 3-D scene")
    if isinstance(frames, bool) or not isinstance(frames, (int, np.integer)) or frames < 1:
        raise InvalidInputError("frames", frames, "expected a positive integer")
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
    for j, k in enumerate(_instants(traj.s, frames)):
        if j == 0:
            add(body_mesh, "body", node="body_00", transform=_pose_matrix(traj.R[k], traj.t[k]))
        else:  # more instances of the same mesh
            out.graph.update(frame_from="z_up", frame_to=f"body_{j:02d}", matrix=_pose_matrix(traj.R[k], traj.t[k]),
                             geometry="body")
    if scene.goal_pose is not None:
        ghost = body_mesh.copy()
        ghost.visual = _material(_GOAL, alpha=0.3)
        add(ghost, "goal", transform=_pose_matrix(*scene.goal_pose))

    # Traces: tubes. On the plane, just above the floor; on the object, on the last pose.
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
        add(tube, "trace_object", transform=_pose_matrix(traj.R[-1], traj.t[-1]))

    data = out.export(file_type="glb")
    tmp = _temporary_beside(path)
    try:
        with open(tmp, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


# --------------------------------------------------------------------------- dispatch

def render(task, trajectory, path, *, progress: Callable[[int, int], None] | None = None, **options) -> Path:
    """Write the picture the suffix of ``path`` asks for: ``.png``/``.svg``/``.pdf`` a summary
    (:func:`save_summary`), ``.gif``/``.mp4`` an animation (:func:`animate`, with ``progress``),
    ``.glb`` a 3-D scene (:func:`export_glb`); ``options`` go to that function."""
    suffix = Path(path).suffix.lower()
    if suffix in FIGURE_SUFFIXES:
        return save_summary(task, trajectory, path, **options)
    if suffix in ANIMATION_SUFFIXES:
        return animate(task, trajectory, path, progress=progress, **options)
    if suffix in SCENE_SUFFIXES:
        return export_glb(task, trajectory, path, **options)
    raise InvalidInputError("output", str(path), "expected " + ", ".join(FIGURE_SUFFIXES + ANIMATION_SUFFIXES
                                                                          + SCENE_SUFFIXES))
