"""What the pictures share: reading the trajectory, the scene, the body's model, drawing helpers."""

from __future__ import annotations

import math
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InvalidInputError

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
    time: np.ndarray | None = None  # the samples' times (s), when timed

    def motion_times(self) -> np.ndarray:
        """The time of every sample (s) for playing the motion: its own when timed (``plan``
        times its files), else the rolled length at the default execution limits' top speed."""
        if self.time is not None:
            return self.time - self.time[0]
        from ..kinematics.timing import DEFAULT_EXECUTION_LIMITS
        return (self.s - self.s[0]) / DEFAULT_EXECUTION_LIMITS.max_speed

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
    from ..trajectory import TrajectoryData, object_description, read_trajectory, surface_from_description

    if isinstance(trajectory, _Traj):
        return trajectory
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
                     trajectory.final_error, trajectory.stats, trajectory.object, trajectory.source,
                     time=trajectory.time)
    if hasattr(trajectory, "poses") and hasattr(trajectory, "x") and hasattr(trajectory, "s"):
        R, t = trajectory.poses()
        stats = dict(getattr(trajectory, "stats", {}) or {})
        stats.setdefault("rolled_length", float(trajectory.s[-1] - trajectory.s[0]))
        surface = getattr(trajectory, "surface", None)
        return _Traj(np.asarray(trajectory.s, float), np.asarray(R, float), np.asarray(t, float),
                     np.asarray(trajectory.x, float), getattr(trajectory, "status", None),
                     dict(getattr(trajectory, "final_error", {}) or {}), stats,
                     object_description(surface) if surface is not None else {}, "", surface,
                     time=getattr(trajectory, "t", None))
    raise InvalidInputError("trajectory", type(trajectory).__name__,
                            "expected a TrajectoryData, a trajectory file's path, a RolledPath or a RollingPlan")


def _surface_of(task, traj: _Traj):
    if task is not None:
        return task.surface
    if traj.surface is not None:
        return traj.surface
    from ..trajectory import surface_from_description

    obj = traj.object
    surface = surface_from_description(obj)
    if surface is not None:
        return surface
    raise InvalidInputError("task", None, f"needed to draw this object ({_described(obj)}): "
                                          "give the task it was planned for")


def _described(obj: dict) -> str:
    if obj.get("shape") == "parametric" and "module" in obj:
        return f"parametric: {obj.get('function')} of {obj.get('module')}"
    return obj.get("shape", "unknown shape")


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
    from ..errors import OmplRollingError
    from ..kinematics.pose import state_to_pose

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
    if traj.time is not None and len(traj.time):
        parts.append(f"executes in {float(traj.time[-1] - traj.time[0]):.3g} s")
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
    from ..world import Box, Cylinder, Mesh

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

    from ..world import HalfSpace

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
