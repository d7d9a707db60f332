"""The rolling object among obstacles: distances, collision tests and certified motions.

FCL (python-fcl) supplies the broadphase (``DynamicAABBTreeCollisionManager``
instances of the static obstacles), the intersection tests, and the signed distances of
penetrating pairs; for a body that is not an ellipsoid (a hull), for each nearby box or cylinder a
distance with its nearest points. Added here:

- **Half-spaces** in closed form, ``offset − max_body n·y`` from the body's support
  function: exact and signed. (python-fcl 0.7.0.11 segfaults on any ``distance``
  query involving ``fcl.Halfspace``, and its AABB is unbounded anyway.)
- **A rigorous lower bound on every distance.** GJK on curved shapes stops early and
  *over*-estimates: ellipsoid distances were measured up to 1e-4 m too large. A
  clearance used to certify a motion must never be too large, so each distance is a
  separating-plane bound: for any unit ``n``,
  ``min_{b ∈ obstacle} n·b − max_{a ∈ body} n·a ≤ dist(body, obstacle)``, at FCL's
  nearest-point direction refined by an ascent over directions (an ellipsoid's distances to
  half-spaces, boxes and cylinders: one kernel for many poses, the ascent from the body
  centre's direction, restarted until it settles; FCL where it does not or the body touches,
  about 1 % of free poses). Measured against
  independent minimisations: exact (to round-off) for a sphere against every obstacle
  kind and for an ellipsoid against half-spaces and meshes; for an ellipsoid against
  boxes and cylinders never more than 1e-6 m below the true distance (median 3e-14 m).
- **Mesh distances** from a compiled triangle kernel (FCL's ellipsoid–mesh distance
  took 0.3 ms for 1280 triangles), with its own culling; closed meshes are solids.

The body's geometry is exact for spheres and ellipsoids (``fcl.Sphere``,
``fcl.Ellipsoid``); any other surface is the convex hull of chart samples,
enlarged in the bounds by the sampling gap ``hull_margin``.

FCL's continuous collision is not used: it does not support ellipsoids. A motion is
certified instead from clearances (:meth:`World.certify`). The bounds and the body's
collision model are compiled kernels of their own (:mod:`.distance_bounds`); this module is
the FCL glue and the questions the planners ask of the free space:

- the clearance of a pose, :meth:`World.distance` (per obstacle: :meth:`World.obstacle_distances`);
- the clearance of a sampled motion, its poses and the swept space between them, with a
  clearance to keep: :meth:`World.certify_motion` (a loop's, a connection's, a whole plan's);
- the plane bounds of the contact, :meth:`World.first_contact_outside`, and the room under
  the ceilings, :meth:`World.height_limit`.

The planners build on these: the largest loops that fit at a place
(:func:`~ompl_rolling.planning.steering.fitting_loop_size`) and the roomiest place along a
route (:mod:`ompl_rolling.planning.route`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import fcl
import numpy as np

from ..errors import InvalidInputError
from ..geometry.surface import Surface
from .distance_bounds import (BOX, CYLINDER, ELLIPSOID, ball_distances, body_model, convex_lower_bound,
                              halfspace_distances, halfspace_min, inside_mesh, mesh_lower_bound, pose_distances)
from .obstacles import Box, Cylinder, HalfSpace, Mesh, real, vector

__all__ = ["Certification", "PlaneBounds", "World"]



# --------------------------------------------------------------------------- plane bounds

@dataclass(frozen=True)
class PlaneBounds:
    """Rectangle ``x[0] ≤ x ≤ x[1]``, ``y[0] ≤ y ≤ y[1]`` for the contact point on the plane (m)."""

    x: tuple[float, float]
    y: tuple[float, float]

    def __post_init__(self):
        for axis in ("x", "y"):
            lo, hi = vector(axis, getattr(self, axis), 2)
            if not lo < hi:
                raise InvalidInputError(axis, [lo, hi], "expected [lo, hi] with lo < hi")
            object.__setattr__(self, axis, (lo, hi))

    def contains(self, xy) -> bool:
        """Whether the plane point xy (2,) is inside (boundary included)."""
        x, y = float(xy[0]), float(xy[1])
        return self.x[0] <= x <= self.x[1] and self.y[0] <= y <= self.y[1]


# --------------------------------------------------------------------------- certification

@dataclass(frozen=True)
class Certification:
    """Outcome of :meth:`World.certify`.

    Attributes
    ----------
    ok : every sample is collision free and every motion between consecutive samples
        is certified.
    first_bad : index of the first sample in collision, or of the first step
        ``i → i+1`` that could not be certified; None when ``ok``.
    min_distance : smallest distance bound (m) among the samples evaluated (the
        adaptive method skips samples inside certified runs).
    reason : one line for messages.
    clearance : lower bound (m) on the clearance over the whole motion when ``ok``
        (what the certified runs prove: at least the clearance asked for), else nan.
    queries : distance queries made.
    """

    ok: bool
    first_bad: int | None
    min_distance: float
    reason: str
    clearance: float = math.nan
    queries: int = 0


# --------------------------------------------------------------------------- the world

@dataclass(frozen=True)
class _Entry:
    """One obstacle as the queries see it."""

    spec: object
    name: str
    kind: str
    fcl_object: object | None  # None for half-spaces
    params: np.ndarray | None = None  # packed box/cylinder parameters (kernels)
    triangles: np.ndarray | None = None  # (m, 3, 3) mesh triangles
    centres: np.ndarray | None = None
    radii: np.ndarray | None = None
    box: tuple | None = None  # mesh AABB (lo, hi), for the inside test of closed meshes


class World:
    """The rolling object's surroundings: obstacles, and bounds for the plane contact point.

    Parameters
    ----------
    surface : Surface
        The rolling object (body frame).
    obstacles : sequence of Box, HalfSpace, Cylinder, Mesh
        Static obstacles, world frame. The floor ``z = 0`` is not one.
    bounds : PlaneBounds, optional
        Region for the contact point; None for the whole plane.

    Attributes
    ----------
    names : tuple of str, the obstacles' names, e.g. ``"obstacles[2] (box)"`` for unnamed ones.
    bounding_radius : float, largest distance (m) of a body point from the body origin:
        a rotation by θ moves no body point farther than ``θ · bounding_radius``.
    checks : int, pose queries (distance or collision tests of one pose) made since
        construction or :meth:`reset_counter`.

    Notes
    -----
    Poses ``(R, t)`` map body to world, ``y = R q + t``. Obstacles are static: they
    are registered once in the broadphase; only the body's transform changes per
    query, so the broadphase can never be stale. For the same reason a world is not
    thread-safe: give each thread its own.
    """

    def __init__(self, surface: Surface, obstacles=(), bounds: PlaneBounds | None = None):
        if bounds is not None and not isinstance(bounds, PlaneBounds):
            raise InvalidInputError("bounds", bounds, "expected a PlaneBounds or None")
        self.surface = surface
        self.bounds = bounds
        self._body = body_model(surface)
        self.bounding_radius = self._body.bounding_radius
        self.checks = 0
        self.obstacles = tuple(obstacles)
        # FCL hands callbacks fresh wrappers of the objects; their geometry (the Python
        # object kept as FCL user data) identifies the obstacle: id(geometry) → index.
        self._geoms: dict[int, int] = {}
        self._entries = tuple(self._entry(i, spec) for i, spec in enumerate(self.obstacles))
        self.names = tuple(e.name for e in self._entries)

        halfspaces = [i for i, e in enumerate(self._entries) if e.kind == "halfspace"]
        self._hs_index = np.array(halfspaces, dtype=np.int64)
        self._hs_normals = np.array([self.obstacles[i].unit_normal for i in halfspaces]).reshape(-1, 3)
        self._hs_offsets = np.array([self.obstacles[i].unit_offset for i in halfspaces], dtype=float)
        self._meshes = [i for i, e in enumerate(self._entries) if e.kind == "mesh"]
        self._mesh_lo = np.array([self._entries[i].box[0] for i in self._meshes]).reshape(-1, 3)
        self._mesh_hi = np.array([self._entries[i].box[1] for i in self._meshes]).reshape(-1, 3)

        self._body_geom = self._body.geometry
        self._body_obj = fcl.CollisionObject(self._body_geom, fcl.Transform())
        # A ball's distances are closed forms of its centre, for many poses at once.
        axes = self._body.axes
        self._ball = (self._body.kind == ELLIPSOID and axes[0] == axes[1] == axes[2] and not self._meshes)
        boxes = [(k, e.params) for k, e in enumerate(self._entries) if e.kind == "box"]
        cylinders = [(k, e.params) for k, e in enumerate(self._entries) if e.kind == "cylinder"]
        box_params = np.array([p for _, p in boxes]).reshape(-1, 15)
        cylinder_params = np.array([p for _, p in cylinders]).reshape(-1, 8)
        contiguous = np.ascontiguousarray
        self._ball_boxes = (np.array([k for k, _ in boxes], dtype=np.int64), contiguous(box_params[:, :3]),
                            contiguous(box_params[:, 3:12].reshape(-1, 3, 3)), contiguous(box_params[:, 12:15]))
        self._ball_cylinders = (np.array([k for k, _ in cylinders], dtype=np.int64), contiguous(cylinder_params[:, :3]),
                                contiguous(cylinder_params[:, 3:6]), contiguous(cylinder_params[:, 6]),
                                contiguous(cylinder_params[:, 7]))
        # An exact body's distances to half-spaces, boxes and cylinders come from one kernel
        # for many poses (FCL's broadphase and its callbacks cost ~50 µs a pose); FCL only
        # where a piece's bound is ≤ 0 (its signed distance) or does not settle, and for hull bodies.
        convex = [e for e in self._entries if e.kind in ("box", "cylinder")]
        self._convex_types = np.array([BOX if e.kind == "box" else CYLINDER for e in convex], dtype=np.int64)
        self._convex_params = np.zeros((len(convex), 15))
        for row, e in zip(self._convex_params, convex):
            row[:len(e.params)] = e.params
        # Two broadphases: collision tests see every FCL object; distances see boxes and
        # cylinders only. FCL's ellipsoid–mesh distance is slow (0.3 ms for 1280
        # triangles) and only a distance call tells a callback which obstacle it got,
        # so mesh distances come from the triangle kernel, after an AABB prefilter.
        self._manager = self._broadphase([e.fcl_object for e in self._entries if e.fcl_object is not None])
        self._distance_manager = self._broadphase([e.fcl_object for e in self._entries
                                                   if e.kind in ("box", "cylinder")])
        # Signed distances give penetration depths for primitive pairs.
        self._dreq = fcl.DistanceRequest(enable_nearest_points=True, enable_signed_distance=True)
        self._moving_nearer = np.array([not (isinstance(spec, HalfSpace) and abs(spec.unit_normal[2]) > 1.0 - 1e-12)
                                        for spec in self.obstacles], dtype=bool)
        self._query_best = math.inf
        self._query_error: BaseException | None = None

    # -- construction -------------------------------------------------------------
    @staticmethod
    def _broadphase(objects):
        if not objects:
            return None
        manager = fcl.DynamicAABBTreeCollisionManager()
        manager.registerObjects(objects)
        manager.setup()
        return manager

    def _entry(self, i: int, spec) -> _Entry:
        if not isinstance(spec, (Box, HalfSpace, Cylinder, Mesh)):
            raise InvalidInputError(f"obstacles[{i}]", type(spec).__name__,
                                    "expected a Box, HalfSpace, Cylinder or Mesh")
        name = spec.name or f"obstacles[{i}] ({spec.kind})"
        if isinstance(spec, HalfSpace):
            return _Entry(spec, name, spec.kind, None)
        if isinstance(spec, Box):
            geom = fcl.Box(*spec.size)
            obj = fcl.CollisionObject(geom, fcl.Transform(spec.rotation, np.array(spec.center)))
            params = np.concatenate([spec.center, spec.rotation.ravel(), 0.5 * np.array(spec.size)])
            entry = _Entry(spec, name, spec.kind, obj, params=params)
        elif isinstance(spec, Cylinder):
            geom = fcl.Cylinder(spec.radius, spec.height)
            obj = fcl.CollisionObject(geom, fcl.Transform(spec.rotation, np.array(spec.center)))
            params = np.concatenate([spec.center, spec.axis_vector, [spec.radius, 0.5 * spec.height]])
            entry = _Entry(spec, name, spec.kind, obj, params=params)
        else:
            geom = fcl.BVHModel()
            geom.beginModel(len(spec.vertices), len(spec.faces))
            geom.addSubModel(spec.vertices, spec.faces)
            geom.endModel()
            obj = fcl.CollisionObject(geom, fcl.Transform())
            tris = np.ascontiguousarray(spec.vertices[spec.faces])
            centres = tris.mean(axis=1)
            radii = np.linalg.norm(tris - centres[:, None, :], axis=2).max(axis=1)
            entry = _Entry(spec, name, spec.kind, obj, triangles=tris, centres=np.ascontiguousarray(centres),
                           radii=radii, box=(spec.vertices.min(axis=0), spec.vertices.max(axis=0)))
        self._geoms[id(geom)] = i  # the collision object holds a reference: the id stays valid
        return entry

    # -- inputs ---------------------------------------------------------------------
    @staticmethod
    def _pose_arrays(R, t) -> tuple[np.ndarray, np.ndarray]:
        """R, t as contiguous float arrays of shapes (3, 3), (3,) (not yet checked finite)."""
        R = np.ascontiguousarray(R, dtype=float)
        t = np.ascontiguousarray(t, dtype=float)
        if R.shape != (3, 3) or t.shape != (3,):
            raise InvalidInputError("pose", (R.shape, t.shape), "expected R of shape (3, 3) and t of shape (3,)")
        return R, t

    @classmethod
    def _pose(cls, R, t) -> tuple[np.ndarray, np.ndarray]:
        R, t = cls._pose_arrays(R, t)
        if not (np.all(np.isfinite(R)) and np.all(np.isfinite(t))):
            raise InvalidInputError("pose", [R.tolist(), t.tolist()], "non-finite values")
        return R, t

    def _kernel_body(self):
        b = self._body
        return b.kind, b.axes, b.hull, b.hull_margin

    # -- single pairs -----------------------------------------------------------------
    def _pair_value(self, k: int, d_fcl: float, p_body, p_obs, R, t, enough: float = math.inf) -> float:
        """Distance bound for box or cylinder k from FCL's answer: ≤ 0 iff in contact (or unresolved).

        Refinement stops once the bound reaches ``enough`` (a nearer obstacle is known)."""
        e = self._entries[k]
        if d_fcl <= 0.0:
            return min(float(d_fcl), 0.0)
        b = self._body
        n = np.asarray(p_obs, dtype=float) - np.asarray(p_body, dtype=float)
        lb = float(convex_lower_bound(b.kind, b.axes, b.hull, b.hull_margin, R, t,
                                       BOX if e.kind == "box" else CYLINDER, e.params, n[None, :], enough,
                                       np.empty(3))[0])
        return 0.0 if math.isnan(lb) else min(float(d_fcl), lb)  # nan: unresolved, so not free

    def _mesh_value(self, k: int, R, t, enough: float = math.inf) -> float:
        """Distance bound for mesh k: ≤ 0 in contact, negative inside a closed mesh."""
        e = self._entries[k]
        b = self._body
        lb = float(mesh_lower_bound(b.kind, b.axes, b.hull, b.hull_margin, R, t, e.triangles, e.centres, e.radii,
                                     enough))
        if math.isnan(lb):
            return 0.0
        if lb > 0.0 and e.spec.watertight and inside_mesh(t, e.triangles, e.box[0], e.box[1]):
            return -lb  # wholly inside the solid: touching no triangle, still a collision
        return lb

    def _fcl_pair(self, o1, o2) -> tuple[int, float, np.ndarray, np.ndarray]:
        res = fcl.DistanceResult()
        d = fcl.distance(o1, o2, self._dreq, res)
        body_first = res.o1 is self._body_geom
        k = self._geoms[id(res.o2 if body_first else res.o1)]
        p1, p2 = res.nearest_points
        return k, d, (p1 if body_first else p2), (p2 if body_first else p1)

    def _distance_callback(self, o1, o2, _data):
        # python-fcl ignores exceptions raised here (noexcept): keep them for the caller.
        try:
            k, d, p_body, p_obs = self._fcl_pair(o1, o2)
            value = self._pair_value(k, d, p_body, p_obs, self._query_R, self._query_t, self._query_best)
        except BaseException as exc:  # noqa: BLE001 - re-raised by the caller
            self._query_error = exc
            return True, -math.inf
        if value < self._query_best:
            self._query_best = value
        return self._query_best <= 0.0, self._query_best

    def _set_body(self, R, t) -> None:
        self._body_obj.setTransform(fcl.Transform(R, t))

    def _raise_query_error(self) -> None:
        if self._query_error is not None:
            exc, self._query_error = self._query_error, None
            raise exc

    # -- queries ------------------------------------------------------------------------
    def distance(self, R, t) -> float:
        """Lower bound (m) on the distance between the body at pose (R, t) and the obstacles.

        Parameters
        ----------
        R : (3, 3) rotation, body to world.
        t : (3,) translation, metres.

        Returns
        -------
        float
            ``≤ 0`` in contact or penetration (for half-spaces and primitive pairs a
            penetration depth, for meshes some value ≤ 0), ``+inf`` without obstacles.
            Never larger than the true distance: safe to certify motions with.
        """
        if self._body.exact and not self._ball:  # the kernel checks the pose is finite
            R, t = self._pose_arrays(R, t)
            return float(self._exact_body_distances(R[None], t[None])[0])
        R, t = self._pose(R, t)
        if self._ball:
            return float(self._ball_distances(t[None])[0])
        self.checks += 1
        return self._fcl_distance(R, t)

    def _fcl_distance(self, R, t) -> float:
        """:meth:`distance` by FCL's broadphase, each box or cylinder pair refined by a bound."""
        best = math.inf
        if self._hs_offsets.size:
            best = halfspace_min(*self._kernel_body(), R, t, self._hs_normals, self._hs_offsets)[0]
            if best <= 0.0:
                return float(best)
        if self._distance_manager is not None:
            self._query_R, self._query_t = R, t
            self._query_best = best
            self._set_body(R, t)
            self._distance_manager.distance(self._body_obj, None, self._distance_callback)
            self._raise_query_error()
            best = self._query_best
        return self._with_meshes(best, R, t)

    def _with_meshes(self, best: float, R, t) -> float:
        """The least of ``best`` (the other obstacles' bound) and the meshes' bounds at pose (R, t)."""
        if self._meshes and best > 0.0:
            # Nearest mesh first, stop when no nearer.
            gap = self._mesh_gaps(t)
            for j in np.argsort(gap):
                if gap[j] >= best:
                    break
                best = min(best, self._mesh_value(self._meshes[j], R, t, best))
                if best <= 0.0:
                    break
        return float(best)

    def _mesh_gaps(self, t) -> np.ndarray:
        """Lower bounds (..., meshes) on the distance to each mesh of the body centred at t (..., 3):
        its bounding sphere's distance from the mesh's AABB."""
        t = np.asarray(t)[..., None, :]
        outside = np.maximum(np.maximum(self._mesh_lo - t, t - self._mesh_hi), 0.0)
        return np.linalg.norm(outside, axis=-1) - self.bounding_radius

    def _exact_body_distances(self, R, t) -> np.ndarray:
        """:meth:`distance` of an exact body at each pose, R (N, 3, 3), t (N, 3), checked: (N,)."""
        b = self._body
        d, resolved = pose_distances(b.kind, b.axes, b.hull, b.hull_margin, b.bounding_radius, R, t,
                                     self._hs_normals, self._hs_offsets, self._convex_types, self._convex_params)
        self.checks += int(np.count_nonzero(~np.isnan(d)))  # (nan: a pose not finite, refused below)
        for i in np.flatnonzero(~resolved):
            d[i] = self._fcl_distance(*self._pose(R[i], t[i]))
        if self._meshes:  # (the prefilter of _with_meshes for all poses at once: most are far)
            for i in np.flatnonzero(resolved & (self._mesh_gaps(t).min(axis=-1) < d)):
                d[i] = self._with_meshes(d[i], R[i], t[i])
        return d

    def distances(self, R, t) -> np.ndarray:
        """:meth:`distance` of each pose: R (N, 3, 3), t (N, 3) → (N,)."""
        R = np.asarray(R, dtype=float)
        t = np.asarray(t, dtype=float)
        if R.ndim != 3 or R.shape[1:] != (3, 3) or t.shape != (R.shape[0], 3):
            raise InvalidInputError("poses", (R.shape, t.shape), "expected R (N, 3, 3) and t (N, 3)")
        if np.all(np.isfinite(R)) and np.all(np.isfinite(t)):
            if self._ball:
                return self._ball_distances(t)
            if self._body.exact:
                return self._exact_body_distances(np.ascontiguousarray(R), np.ascontiguousarray(t))
        return np.array([self.distance(R[i], t[i]) for i in range(R.shape[0])])

    def _ball_distances(self, centres: np.ndarray) -> np.ndarray:
        """:meth:`distance` of a ball (the body, centred on its origin) at centres (N, 3):
        the least of :meth:`_ball_obstacle_distances`; +inf without obstacles."""
        self.checks += len(centres)
        return np.min(self._ball_obstacle_distances(centres), axis=1, initial=np.inf)

    def _ball_obstacle_distances(self, centres: np.ndarray) -> np.ndarray:
        """Signed distances (N, n_obstacles) of a ball at centres (N, 3) to each obstacle (a
        half-space, box or cylinder; the ball has no mesh obstacles): the centre's distance
        to it (minus its depth inside) less the radius (:func:`.distance_bounds.ball_distances`)."""
        return ball_distances(float(self._body.axes[0]), np.ascontiguousarray(centres, dtype=float),
                              len(self._entries), self._hs_index, self._hs_normals, self._hs_offsets,
                              *self._ball_boxes, *self._ball_cylinders)

    def obstacle_distances(self, R, t) -> np.ndarray:
        """Distance bound to each obstacle separately (m), (n_obstacles,); no broadphase."""
        R, t = self._pose(R, t)
        self.checks += 1
        if self._ball:
            return self._ball_obstacle_distances(t[None])[0]
        out = np.empty(len(self._entries))
        out[self._hs_index] = halfspace_distances(*self._kernel_body(), R, t, self._hs_normals, self._hs_offsets)
        self._set_body(R, t)
        for k, e in enumerate(self._entries):
            if e.kind == "mesh":
                out[k] = self._mesh_value(k, R, t)
            elif e.kind != "halfspace":
                kk, d, p_body, p_obs = self._fcl_pair(self._body_obj, e.fcl_object)
                out[k] = self._pair_value(kk, d, p_body, p_obs, R, t)
        return out

    def clearance_and_room(self, R, t) -> tuple[float, float]:
        """(clearance, room) of the body at pose (R, t), in metres: its distance bound from
        every obstacle, and from those a horizontal move can come nearer to (all but the
        horizontal half-spaces, ceilings and floors, whose distance no horizontal move
        changes). ``inf`` where there is no such obstacle."""
        if not self.obstacles:
            return math.inf, math.inf
        d = self.obstacle_distances(R, t)
        return float(d.min()), float(np.min(d[self._moving_nearer], initial=math.inf))

    def in_collision(self, R, t) -> bool:
        """Whether the body at pose (R, t) touches or penetrates an obstacle.

        For spheres and ellipsoids, FCL's intersection test (and the exact half-space
        test); it may call a pose free that lies within the distance bound's slack
        (about 1e-6 m) of contact, where :meth:`distance` already returns ≤ 0.
        For hull bodies, ``distance(R, t) ≤ 0``.
        """
        if not self._body.exact:
            return self.distance(R, t) <= 0.0
        R, t = self._pose(R, t)
        self.checks += 1
        if self._hs_offsets.size and halfspace_min(*self._kernel_body(), R, t, self._hs_normals,
                                                    self._hs_offsets)[0] <= 0.0:
            return True
        if self._manager is None:
            return False
        self._set_body(R, t)
        data = fcl.CollisionData()
        self._manager.collide(self._body_obj, data, fcl.defaultCollisionCallback)
        if data.result.is_collision:
            return True
        for k in self._meshes:  # a body wholly inside a closed mesh touches no triangle
            e = self._entries[k]
            if e.spec.watertight and inside_mesh(t, e.triangles, e.box[0], e.box[1]):
                return True
        return False

    def colliding_obstacles(self, R, t) -> list[str]:
        """Names of the obstacles the body at pose (R, t) touches (distance bound ≤ 0)."""
        return [self.names[k] for k in np.flatnonzero(self.obstacle_distances(R, t) <= 0.0)]

    def contains_contact(self, xy) -> bool:
        """Whether the plane contact point xy (2,) is inside the bounds (always, without bounds)."""
        return True if self.bounds is None else self.bounds.contains(xy)

    def reset_counter(self) -> None:
        self.checks = 0

    # -- ceilings -----------------------------------------------------------------------
    def lowest_ceiling(self) -> tuple[int, float] | None:
        """(obstacle index, height in m) of the lowest horizontal ceiling, or None.

        Only half-spaces with a normal straight up count: they cover the whole plane.
        """
        found = [(spec.ceiling_height, i) for i, spec in enumerate(self.obstacles)
                 if isinstance(spec, HalfSpace) and spec.ceiling_height is not None]
        if not found:
            return None
        height, i = min(found)
        return i, height

    def height_limit(self) -> float:
        """Height (m) of the lowest horizontal ceiling; ``inf`` without one."""
        low = self.lowest_ceiling()
        return math.inf if low is None else low[1]

    @property
    def min_body_height(self) -> float:
        """Smallest height of the resting body over orientations (m): 2 × smallest semi-axis
        for ellipsoids; the hull's smallest facet width otherwise."""
        return self._body.min_height

    def fits_under_ceilings(self) -> bool:
        """Whether some resting orientation clears the lowest horizontal ceiling (touching does not)."""
        return self._body.min_height < self.height_limit()

    # -- motions ------------------------------------------------------------------------
    def motion_bounds(self, R, t) -> np.ndarray:
        """Largest displacement (m) of any body point over each step between poses, (N-1,).

        ``|t_{i+1} − t_i| + θ_i · bounding_radius`` with θ_i the angle of ``R_{i+1} R_iᵀ``:
        the bound for the motion that interpolates the two poses (rotation about the
        body origin, by the shortest angle, and translation).
        """
        R = np.asarray(R, dtype=float)
        t = np.asarray(t, dtype=float)
        if len(R) < 2:
            return np.zeros(0)
        # ‖R_{i+1} − R_i‖_F = 2√2 sin(θ_i/2): no cancellation at small angles, and ~20×
        # faster than converting to rotation vectors (it dominated certify's cost).
        # The relative pad covers round-off (and non-orthogonality up to 1e-12).
        chord = np.linalg.norm(np.diff(R, axis=0).reshape(-1, 9), axis=1) / (2.0 * math.sqrt(2.0))
        theta = 2.0 * np.arcsin(np.minimum(chord * (1.0 + 1e-12), 1.0))
        return np.linalg.norm(np.diff(t, axis=0), axis=1) + theta * self.bounding_radius

    def first_contact_outside(self, contacts) -> int | None:
        """Index of the first plane contact of (N, 2) outside the bounds (boundary included
        inside), or None."""
        if self.bounds is None:
            return None
        x = np.asarray(contacts, dtype=float)
        b = self.bounds
        outside = np.flatnonzero((x[:, 0] < b.x[0]) | (x[:, 0] > b.x[1]) | (x[:, 1] < b.y[0]) | (x[:, 1] > b.y[1]))
        return int(outside[0]) if outside.size else None

    def certify_motion(self, contacts, R, t, *, clearance: float = 0.0) -> Certification:
        """:meth:`certify` for a rolled motion whose plane contacts (N, 2) must also stay inside
        the bounds (checked first: a motion that leaves them is refused without a query)."""
        k = self.first_contact_outside(contacts)
        if k is not None:
            return Certification(False, k, math.nan, f"the contact leaves the workspace bounds at sample {k}, "
                                                     f"{np.round(np.asarray(contacts)[k], 4).tolist()}")
        return self.certify(R, t, clearance=clearance)

    def certify(self, R, t, *, adaptive: bool = True, clearance: float = 0.0) -> Certification:
        """Certify a sampled motion collision free, optionally with a clearance to keep.

        A step ``i → i+1`` is certified when ``d_i + d_{i+1} > m_i + 2c`` (``d`` the
        distance bounds, ``m_i`` the :meth:`motion_bounds`, ``c`` the clearance): at any
        moment of the step every body point has moved less than ``d_i − c`` from pose i
        or less than ``d_{i+1} − c`` from pose i+1, so it stays farther than ``c`` from
        the obstacles. The same holds for a run ``i → j`` with the summed bound
        ``m_i + … + m_{j-1}``, which certifies the run's samples and steps at once.

        Parameters
        ----------
        R : (N, 3, 3) rotations, t : (N, 3) translations (m), the samples in order.
        adaptive : bool
            True: bisect from the whole motion, evaluating distances only at run ends
            where a run is not certified (with exact distances, the same verdicts as
            the per-step rule, from far fewer queries). False: every sample, per step.
        clearance : float
            Distance (m) the body must keep from every obstacle throughout, ≥ 0. Ask
            for it here rather than comparing the result's ``clearance`` afterwards:
            that is only the bound the runs needed, far below the true clearance on
            long runs, while here the runs are refined until they prove it.

        Returns
        -------
        Certification
        """
        R = np.asarray(R, dtype=float)
        t = np.asarray(t, dtype=float)
        if R.ndim != 3 or R.shape[1:] != (3, 3) or t.shape != (R.shape[0], 3) or len(R) == 0:
            raise InvalidInputError("poses", (R.shape, t.shape), "expected R (N, 3, 3) and t (N, 3), N ≥ 1")
        keep = real("clearance", clearance, nonnegative=True)
        n = len(R)
        cum = np.concatenate([[0.0], np.cumsum(self.motion_bounds(R, t))])
        d = np.full(n, np.nan)

        def dist(i: int) -> float:
            if np.isnan(d[i]):
                d[i] = self.distance(R[i], t[i])
            return d[i]

        def result(ok, bad, reason, bound=math.nan):
            evaluated = d[~np.isnan(d)]
            return Certification(ok, bad, float(evaluated.min()) if evaluated.size else math.inf, reason,
                                 bound, int(evaluated.size))

        def too_close(i):
            if d[i] <= 0.0:
                names = ", ".join(self.colliding_obstacles(R[i], t[i])) or "an obstacle"
                return result(False, i, f"sample {i} in collision with {names} (distance {d[i]:.3g} m)")
            nearest = self.names[int(np.argmin(self.obstacle_distances(R[i], t[i])))]
            return result(False, i, f"sample {i} within {d[i]:.3g} m of {nearest}, closer than the clearance "
                                    f"{keep:.3g} m to keep")

        def uncertified(i):
            return result(False, i, f"step {i}→{i + 1} not certified: clearances {d[i]:.3g} + {d[i + 1]:.3g} m do "
                                    f"not exceed the motion bound {cum[i + 1] - cum[i]:.3g} m"
                                    + (f" + 2 × {keep:.3g} m" if keep else "") + " (sample more densely)")

        # Failures are reported in order along the motion: sample 0, then for each step
        # i → i+1 its end sample (too close) or the step itself (not certified).
        proven = math.inf
        if dist(0) <= keep:
            return too_close(0)
        if not adaptive:
            for i in range(n - 1):
                if dist(i + 1) <= keep:
                    return too_close(i + 1)
                slack = d[i] + d[i + 1] - (cum[i + 1] - cum[i])
                if not slack > 2.0 * keep:
                    return uncertified(i)
                proven = min(proven, 0.5 * slack)
        elif n > 1:
            stack = [(0, n - 1)]
            while stack:  # depth first, left half first: the first failure found is the earliest
                i, j = stack.pop()  # d[i] > keep is known here
                slack = d[i] + dist(j) - (cum[j] - cum[i])
                if d[j] > keep and slack > 2.0 * keep:
                    proven = min(proven, 0.5 * slack)
                    continue
                if j == i + 1:
                    return too_close(j) if d[j] <= keep else uncertified(i)
                mid = (i + j) // 2
                stack.append((mid, j))
                stack.append((i, mid))
        if n == 1:
            proven = float(d[0])
        return result(True, None, f"{n} samples certified collision free with {int(np.sum(~np.isnan(d)))} "
                                  f"distance queries (clearance ≥ {proven:.3g} m)", float(proven))

