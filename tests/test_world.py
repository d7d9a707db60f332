"""World and collision: distances against closed forms, meshes, certified motions."""

import math

import fcl
import numpy as np
import pytest
import trimesh
from scipy.optimize import minimize
from scipy.spatial.transform import Rotation

from ompl_rolling.errors import InvalidInputError
from ompl_rolling.geometry.surface import Ellipsoid, Sphere, Surface
from ompl_rolling.world import Box, Cylinder, HalfSpace, Mesh, PlaneBounds, World

from conftest import PAPER_SPHEROID

I3 = np.eye(3)
#: Body x along world z: the paper's spheroid standing on its side (0.30 m tall).
ON_SIDE = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])


def random_rotations(n, seed):
    return Rotation.random(n, random_state=seed).as_matrix()


def box_distance(p, box: Box) -> float:
    """Euclidean distance of the point p from a (solid) box, 0 inside."""
    local = box.rotation.T @ (np.asarray(p) - box.center)
    return float(np.linalg.norm(np.maximum(np.abs(local) - 0.5 * np.array(box.size), 0.0)))


def cylinder_distance(p, cyl: Cylinder) -> float:
    d = np.asarray(p) - cyl.center
    s = d @ cyl.axis_vector
    radial = np.linalg.norm(d - s * cyl.axis_vector)
    return math.hypot(max(abs(s) - 0.5 * cyl.height, 0.0), max(radial - cyl.radius, 0.0))


def ellipsoid_distance(axes, R, t, point_distance, grid_distances=None, n=60) -> float:
    """Distance of an ellipsoid from a set, independently: minimise the set's point
    distance over the surface (samples on an n × 2n angle grid, then Nelder-Mead from
    the best; ``grid_distances`` evaluates many points at once)."""
    axes = np.asarray(axes)

    def on_surface(angles):
        th, ph = np.asarray(angles)[..., 0], np.asarray(angles)[..., 1]
        q = axes * np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], axis=-1)
        return q @ R.T + t

    grid = np.stack(np.meshgrid(np.linspace(0.01, math.pi - 0.01, n), np.linspace(-math.pi, math.pi, 2 * n)),
                    axis=-1).reshape(-1, 2)
    if grid_distances is None:
        values = [point_distance(on_surface(a)) for a in grid]
    else:
        values = grid_distances(on_surface(grid))
    best = grid[int(np.argmin(values))]
    res = minimize(lambda a: point_distance(on_surface(a)), best, method="Nelder-Mead",
                   options={"xatol": 1e-12, "fatol": 1e-16, "maxiter": 4000})
    return float(min(res.fun, min(values)))


# --------------------------------------------------------------------------- half-spaces

def test_ceiling_clearance_of_the_paper_spheroid(spheroid):
    """Resting flat it is 0.20 m tall: 0.05 m under a 0.25 m ceiling; on its side (0.30 m) it collides."""
    world = World(spheroid, [HalfSpace((0, 0, 1), 0.25)])
    assert abs(world.distance(I3, [0.3, -0.1, 0.10]) - 0.05) < 1e-12
    assert not world.in_collision(I3, [0.3, -0.1, 0.10])
    assert abs(world.distance(ON_SIDE, [0.0, 0.0, 0.15]) - (-0.05)) < 1e-12
    assert world.in_collision(ON_SIDE, [0.0, 0.0, 0.15])
    assert world.colliding_obstacles(ON_SIDE, [0.0, 0.0, 0.15]) == ["obstacles[0] (halfspace)"]
    assert world.height_limit() == pytest.approx(0.25, abs=1e-15)
    assert world.fits_under_ceilings()
    assert not World(spheroid, [HalfSpace((0, 0, 2), 0.4)]).fits_under_ceilings()  # 0.2 m: touching is contact


def test_halfspace_distance_is_exact_for_spheres_and_ellipsoids(sphere, triaxial):
    rng = np.random.default_rng(3)
    for _ in range(50):
        normal = rng.normal(size=3)
        offset = rng.uniform(-0.3, 0.5)
        n = normal / np.linalg.norm(normal)
        spec = HalfSpace(tuple(normal), offset * np.linalg.norm(normal))  # same half-space, unnormalised
        R, t = random_rotations(1, int(rng.integers(1e6)))[0], rng.uniform(-0.2, 0.2, 3)
        expected_sphere = offset - n @ t - 0.1
        assert World(sphere, [spec]).distance(R, t) == pytest.approx(expected_sphere, abs=1e-13)
        m = R.T @ n
        expected_ellipsoid = offset - n @ t - math.sqrt(np.sum((np.array(triaxial.semi_axes) * m) ** 2))
        assert World(triaxial, [spec]).distance(R, t) == pytest.approx(expected_ellipsoid, abs=1e-13)


def test_ceiling_heights_only_from_horizontal_ceilings(spheroid):
    world = World(spheroid, [HalfSpace((0, 0, 1), 0.4), HalfSpace((0, 0.1, 1), 0.22), HalfSpace((0, 1, 0), 0.3),
                             HalfSpace((0, 0, 1), 0.3)])
    assert world.height_limit() == pytest.approx(0.3)
    assert world.lowest_ceiling() == (3, pytest.approx(0.3))
    assert World(spheroid, []).height_limit() == math.inf
    assert World(spheroid, []).lowest_ceiling() is None
    assert World(spheroid).min_body_height == pytest.approx(0.2)


# --------------------------------------------------------------------------- boxes, cylinders

@pytest.mark.parametrize("closed_form", [True, False], ids=["ball's closed form", "FCL"])
def test_sphere_box_distance_closed_form(sphere, closed_form):
    box = Box((0.5, 0.1, 0.1), (0.2, 0.3, 0.2), yaw=0.4)
    world = World(sphere, [box])
    world._ball = closed_form
    rng = np.random.default_rng(4)
    checked = 0
    for R, c in zip(random_rotations(300, 4), rng.uniform([0.0, -0.4, 0.0], [1.0, 0.6, 0.4], (300, 3))):
        d = world.distance(R, c)
        expected = box_distance(c, box) - 0.1
        if expected > 1e-9:
            assert d == pytest.approx(expected, abs=1e-12)
            checked += 1
        elif expected < -1e-9:
            assert d <= 0.0 and world.in_collision(R, c)
    assert checked > 100


@pytest.mark.parametrize("closed_form", [True, False], ids=["ball's closed form", "FCL"])
def test_sphere_cylinder_distance_closed_form(sphere, closed_form):
    cyls = [Cylinder((0.4, 0.0, 0.15), 0.05, 0.3), Cylinder((0.0, 0.4, 0.2), 0.04, 0.25, axis=(1, 1, 0.5)),
            Cylinder((-0.3, 0.0, 0.2), 0.06, 0.2, tilt=0.7, yaw=-1.2)]
    rng = np.random.default_rng(5)
    for cyl in cyls:
        world = World(sphere, [cyl])
        world._ball = closed_form
        for c in rng.uniform([-0.6, -0.3, 0.0], [0.6, 0.7, 0.4], (100, 3)):
            expected = cylinder_distance(c, cyl) - 0.1
            d = world.distance(I3, c)
            if expected > 1e-9:
                assert d == pytest.approx(expected, abs=1e-12)
            elif expected < -1e-9:
                assert d <= 0.0 and world.in_collision(I3, c)


def test_cylinder_tilt_and_axis_agree():
    a = Cylinder((0, 0, 0), 0.1, 0.5, tilt=0.3, yaw=1.1)
    b = Cylinder((0, 0, 0), 0.1, 0.5, axis=tuple(a.axis_vector))
    np.testing.assert_allclose(a.axis_vector, b.axis_vector, atol=1e-15)
    np.testing.assert_allclose(a.rotation[:, 2], a.axis_vector, atol=1e-15)
    np.testing.assert_allclose(a.rotation.T @ a.rotation, np.eye(3), atol=1e-15)


@pytest.mark.parametrize("kind", ["box", "cylinder"])
def test_ellipsoid_distance_is_a_tight_lower_bound(kind):
    """FCL's GJK over-estimates ellipsoid distances (by up to ~1e-4 m); the world's value
    never exceeds the independently computed distance and is within 2e-6 m of it."""
    axes = (0.15, 0.12, 0.08)
    body = Ellipsoid(axes)
    rng = np.random.default_rng(6 if kind == "box" else 7)
    done = 0
    while done < 12:
        R, t = random_rotations(1, int(rng.integers(1e6)))[0], np.array([0.0, 0.0, 0.12])
        if kind == "box":
            spec = Box(tuple(rng.uniform(-0.35, 0.35, 3)), tuple(rng.uniform(0.02, 0.2, 3)), rng.uniform(-3, 3))
            point_distance = lambda p, s=spec: box_distance(p, s)  # noqa: E731
        else:
            spec = Cylinder(tuple(rng.uniform(-0.35, 0.35, 3)), rng.uniform(0.01, 0.1), rng.uniform(0.02, 0.3),
                            axis=tuple(rng.normal(size=3)))
            point_distance = lambda p, s=spec: cylinder_distance(p, s)  # noqa: E731
        world = World(body, [spec])
        d = world.distance(R, t)
        if d < 1e-3:
            continue
        exact = ellipsoid_distance(axes, R, t, point_distance)
        assert d <= exact + 1e-12
        assert d >= exact - 2e-6
        fcl_d = fcl.distance(fcl.CollisionObject(fcl.Ellipsoid(*axes), fcl.Transform(R, t)),
                             world._entries[0].fcl_object)
        assert d <= fcl_d + 1e-12
        done += 1


def test_penetration_is_negative_and_named(spheroid):
    world = World(spheroid, [Box((0.5, 0.0, 0.1), (0.2, 0.2, 0.2), name="crate"), Cylinder((0, 0.5, 0.15), 0.05, 0.3)])
    assert world.names == ("crate", "obstacles[1] (cylinder)")
    t = np.array([0.27, 0.0, 0.1])  # 2 cm into the crate
    assert world.distance(I3, t) == pytest.approx(-0.02, abs=1e-4)
    assert world.in_collision(I3, t)
    assert world.colliding_obstacles(I3, t) == ["crate"]
    np.testing.assert_allclose(world.obstacle_distances(I3, [0.0, 0.0, 0.1]), [0.25, 0.30], atol=2e-6)


# --------------------------------------------------------------------------- meshes

@pytest.fixture(scope="module")
def stl_files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("meshes")
    trimesh.creation.box((0.2, 0.3, 0.1)).export(folder / "box.stl")
    trimesh.creation.icosphere(3, 0.5).export(folder / "ball.stl")
    open_box = trimesh.creation.box((0.2, 0.2, 0.2))
    open_box.update_faces(np.arange(len(open_box.faces)) >= 2)  # drop one side: not watertight
    open_box.export(folder / "open.stl")
    return folder


def test_mesh_box_matches_box(stl_files, sphere, spheroid):
    """A box read from an STL gives the box's distances (to the STL's float32 rounding)."""
    for body, tol in ((sphere, 1e-7), (spheroid, 3e-6)):
        as_box = World(body, [Box((0.5, 0.1, 0.1), (0.2, 0.3, 0.1), 0.4)])
        as_mesh = World(body, [Mesh(str(stl_files / "box.stl"), (0.5, 0.1, 0.1), 0.4)])
        rng = np.random.default_rng(8)
        for R, t in zip(random_rotations(150, 8), rng.uniform([0.1, -0.2, 0.1], [0.4, 0.3, 0.15], (150, 3))):
            a, b = as_box.distance(R, t), as_mesh.distance(R, t)
            if a > tol:
                assert b == pytest.approx(a, abs=tol)
            elif a < -tol:
                assert b <= 0.0 and as_mesh.in_collision(R, t)


def test_ellipsoid_distance_to_a_non_convex_mesh(tmp_path, spheroid):
    """Against a torus (concave), independently: trimesh's point–triangle distances over
    the ellipsoid's surface, minimised. The world's value is a lower bound, within 1e-6 m."""
    torus = trimesh.creation.torus(0.2, 0.05, major_sections=24, minor_sections=12)
    torus.export(tmp_path / "torus.stl")
    world = World(spheroid, [Mesh(str(tmp_path / "torus.stl"), (0.0, 0.0, 0.05))])
    triangles = world.obstacles[0].vertices[world.obstacles[0].faces]

    def mesh_distance(p):
        points = np.broadcast_to(p, (len(triangles), 3))
        return float(np.min(np.linalg.norm(trimesh.triangles.closest_point(triangles, points) - points, axis=1)))

    def mesh_distances(points):  # every point against every triangle
        tri = np.repeat(triangles[None], len(points), axis=0).reshape(-1, 3, 3)
        pts = np.repeat(points, len(triangles), axis=0)
        return np.linalg.norm(trimesh.triangles.closest_point(tri, pts) - pts, axis=1).reshape(len(points), -1).min(1)

    rng = np.random.default_rng(13)
    done = 0
    while done < 4:
        R = random_rotations(1, int(rng.integers(1e6)))[0]
        t = np.array([*rng.uniform(-0.45, 0.45, 2), 0.12])
        d = world.distance(R, t)
        if not 1e-3 < d < 0.1:
            continue
        exact = ellipsoid_distance(PAPER_SPHEROID, R, t, mesh_distance, mesh_distances, n=16)
        assert exact - 1e-6 <= d <= exact + 1e-12
        done += 1
    # In the hole at the tube's height: the equator (0.15 m) reaches the inner rim (0.15 m).
    assert world.distance(np.eye(3), [0.0, 0.0, 0.05]) <= 0 and world.in_collision(np.eye(3), [0.0, 0.0, 0.05])
    assert world.distance(np.eye(3), [0.0, 0.0, 0.10]) > 0  # above the tube's top (0.10 m)


def test_mesh_scale_and_solid_inside(stl_files, sphere):
    ball = Mesh(str(stl_files / "ball.stl"), position=(3.0, 0.0, 0.0), scale=2.0)  # radius 1 m
    assert ball.watertight
    assert np.max(np.linalg.norm(ball.vertices - [3.0, 0.0, 0.0], axis=1)) == pytest.approx(1.0)
    world = World(sphere, [ball])
    inside = [3.0, 0.0, 0.1]  # wholly inside the ball: touches no triangle, still a collision
    assert world.distance(I3, inside) < 0 and world.in_collision(I3, inside)
    assert world.colliding_obstacles(I3, inside) == ["obstacles[0] (mesh)"]
    d = world.distance(I3, [1.5, 0.0, 0.1])  # the icosphere's facets lie inside the unit sphere
    assert 0.4 - 1e-12 <= d <= 0.4 + 0.01
    open_box = Mesh(str(stl_files / "open.stl"), position=(0.0, 0.0, 5.0))
    assert not open_box.watertight
    assert World(sphere, [open_box]).distance(I3, [0.0, 0.0, 5.0]) > 0  # a surface, not a solid


def test_mesh_errors(tmp_path):
    with pytest.raises(InvalidInputError, match="file: no such file"):
        Mesh(str(tmp_path / "missing.stl"))
    (tmp_path / "junk.stl").write_text("solid nothing\nendsolid nothing\n")
    with pytest.raises(InvalidInputError, match="file"):
        Mesh(str(tmp_path / "junk.stl"))


# --------------------------------------------------------------------------- world API

def test_batched_distances_equal_the_loop(spheroid):
    world = World(spheroid, [HalfSpace((0, 0, 1), 0.25), Box((0.4, 0.0, 0.1), (0.1, 0.1, 0.2))])
    R = random_rotations(40, 9)
    t = np.random.default_rng(9).uniform([0.0, -0.2, 0.1], [0.3, 0.2, 0.15], (40, 3))
    np.testing.assert_array_equal(world.distances(R, t), [world.distance(Ri, ti) for Ri, ti in zip(R, t)])


def test_a_balls_distances_in_closed_form_agree_with_fcls(sphere):
    """A ball's distances are closed forms of its centre (all poses at once); the general
    path (FCL's signed distances, refined by the support-function bound) agrees."""
    obstacles = [HalfSpace((0, 0.3, 1), 0.45), Box((0.4, 0.0, 0.1), (0.1, 0.3, 0.2), yaw=0.5),
                 Cylinder((-0.3, 0.1, 0.2), 0.06, 0.2, tilt=0.7, yaw=-1.2)]
    world = World(sphere, obstacles)
    general = World(sphere, obstacles)
    general._ball = False
    R = random_rotations(300, 11)
    t = np.random.default_rng(11).uniform([-0.6, -0.4, 0.1], [0.7, 0.5, 0.3], (300, 3))
    fast = world.distances(R, t)
    np.testing.assert_array_equal(fast, [world.distance(Ri, ti) for Ri, ti in zip(R, t)])
    reference = general.distances(R, t)
    free = reference > 1e-9
    assert 100 < free.sum() < 300
    np.testing.assert_allclose(fast[free], reference[free], rtol=0, atol=1e-9)
    assert np.all(fast[~free] <= 1e-9)
    # Each obstacle's distance, as the general path gives it (FCL's depths inside are estimates).
    for Ri, ti in zip(R[:60], t[:60]):
        each, each_reference = world.obstacle_distances(Ri, ti), general.obstacle_distances(Ri, ti)
        apart = each_reference > 1e-9
        np.testing.assert_allclose(each[apart], each_reference[apart], rtol=0, atol=1e-9)
        assert np.all(each[~apart] <= 1e-9)
    # Penetration depths: the centre's depth below the nearest face, plus the radius.
    box, cylinder = obstacles[1], obstacles[2]
    inside = np.array([box.center, cylinder.center, box.center + box.rotation @ [0.0, 0.12, 0.0]])
    np.testing.assert_allclose(world.obstacle_distances(I3, inside[0])[1], -0.05 - 0.1, atol=1e-12)
    np.testing.assert_allclose(world.obstacle_distances(I3, inside[1])[2], -0.06 - 0.1, atol=1e-12)
    np.testing.assert_allclose(world.obstacle_distances(I3, inside[2])[1], -0.03 - 0.1, atol=1e-12)


def test_no_obstacles(sphere):
    world = World(sphere)
    assert world.distance(I3, [0, 0, 0.1]) == math.inf
    assert not world.in_collision(I3, [0, 0, 0.1])
    assert world.certify(np.stack([I3, I3]), np.array([[0, 0, 0.1], [5, 0, 0.1]])).ok


def test_counter(sphere):
    world = World(sphere, [Box((1, 0, 0), (0.1, 0.1, 0.1))])
    world.distance(I3, [0, 0, 0.1])
    world.in_collision(I3, [0, 0, 0.1])
    world.distances(np.stack([I3] * 3), np.zeros((3, 3)) + [0, 0, 0.1])
    assert world.checks == 5
    world.reset_counter()
    assert world.checks == 0


def test_broadphase_never_stale(spheroid):
    """Only the body moves; every answer equals a fresh world's, whatever the query order."""
    specs = [Box((x, y, 0.1), (0.1, 0.1, 0.2)) for x in (0.3, 0.6, 0.9) for y in (-0.3, 0.3)]
    world = World(spheroid, specs)
    hit, free = np.array([0.3, -0.22, 0.1]), np.array([0.6, 0.0, 0.1])
    answers = [world.in_collision(I3, p) for p in (hit, free, hit, free)]
    assert answers == [True, False, True, False]
    rng = np.random.default_rng(10)
    R = random_rotations(30, 10)
    t = rng.uniform([0.0, -0.4, 0.1], [1.2, 0.4, 0.15], (30, 3))
    first = world.distances(R, t)
    for i in rng.permutation(30):
        assert world.distance(R[i], t[i]) == first[i] == World(spheroid, specs).distance(R[i], t[i])


def test_callback_errors_are_raised(spheroid, monkeypatch):
    """python-fcl swallows exceptions raised in broadphase callbacks: the world re-raises them.
    (An ellipsoid's distances come from the kernel; FCL's broadphase is asked where the body
    touches a box or a cylinder, for the penetration depth: here 5 cm into the box.)"""
    world = World(spheroid, [Box((0.3, 0, 0.1), (0.1, 0.1, 0.1))])

    def broken(*args, **kwargs):
        raise RuntimeError("boom")

    monkeypatch.setattr(world, "_pair_value", broken)
    with pytest.raises(RuntimeError, match="boom"):
        world.distance(I3, [0.15, 0, 0.1])


def test_bounds_and_validation(sphere):
    bounds = PlaneBounds((-0.3, 1.5), (-0.275, 0.275))
    world = World(sphere, [], bounds)
    assert world.contains_contact([1.5, 0.275]) and world.contains_contact([0, 0])
    assert not world.contains_contact([1.6, 0]) and not world.contains_contact([0, -0.3])
    assert World(sphere).contains_contact([1e5, 1e5])
    for x in [(1.0, 1.0), (2.0, 1.0), (0.0, math.nan), (0.0,), "ab"]:
        with pytest.raises(InvalidInputError, match="^x: "):
            PlaneBounds(x, (0, 1))
    bad = [(lambda: Box((0, 0, 0), (0.1, -0.1, 0.1)), "size"), (lambda: Box((0, 0, math.inf), (1, 1, 1)), "center"),
           (lambda: Box((0, 0, 0), (1, 1, 1), yaw=True), "yaw"), (lambda: HalfSpace((0, 0, 0), 1.0), "normal"),
           (lambda: Cylinder((0, 0, 0), 0.0, 1.0), "radius"),
           (lambda: Cylinder((0, 0, 0), 1.0, 1.0, (0, 0, 1), 0.2), "axis"),
           (lambda: Box((0, 0, 0), (1, 1, 1), name=""), "name")]
    for make, field in bad:
        with pytest.raises(InvalidInputError) as err:
            make()
        assert err.value.field == field
    with pytest.raises(InvalidInputError, match="obstacles\\[0\\]"):
        World(sphere, ["box"])
    with pytest.raises(InvalidInputError, match="pose"):
        World(sphere).distance(I3, [0, 0, math.nan])


# --------------------------------------------------------------------------- certification

def test_thin_wall_between_free_samples_is_not_certified(sphere):
    world = World(sphere, [Box((0.5, 0.0, 0.1), (0.01, 1.0, 1.0))])
    R = np.stack([I3, I3])
    t = np.array([[0.3, 0.0, 0.1], [0.7, 0.0, 0.1]])  # both 0.095 m clear, the wall in between
    assert np.all(world.distances(R, t) > 0.09)
    for adaptive in (True, False):
        cert = world.certify(R, t, adaptive=adaptive)
        assert not cert.ok and cert.first_bad == 0 and "step 0→1 not certified" in cert.reason


def _tumbling_line(surface, length, step=1e-3):
    """Resting poses tumbling about y while the contact advances along x, ~1 mm apart
    (near rolling), with the lowest point ``D n / sqrt(nᵀ D n)`` (n = Rᵀ(−e3)) on z = 0."""
    s = np.linspace(0.0, length, int(round(length / step)) + 1)
    R = Rotation.from_rotvec(np.outer(s / 0.12, [0.0, 1.0, 0.0])).as_matrix() @ Rotation.from_rotvec(
        [0.0, 0.0, math.pi / 2]).as_matrix()
    D = np.square(surface.semi_axes)
    n = -R[:, 2, :]
    lowest = np.einsum("nij,nj->ni", R, D * n / np.sqrt(np.sum(D * n * n, axis=1, keepdims=True)))
    t = np.stack([s, np.zeros_like(s), np.zeros_like(s)], axis=-1) - lowest
    return R, t


def test_dense_free_motion_is_certified_with_few_queries(spheroid):
    R, t = _tumbling_line(spheroid, 1.0)
    world = World(spheroid, [HalfSpace((0, 1, 0), 0.275), HalfSpace((0, -1, 0), 0.275),
                             Box((0.3, 0.22, 0.05), (0.1, 0.1, 0.1)), Box((0.7, -0.22, 0.05), (0.1, 0.1, 0.1))])
    cert = world.certify(R, t)
    assert cert.ok and cert.first_bad is None and 0 < cert.clearance <= cert.min_distance
    assert cert.queries < len(R) / 10
    plain = world.certify(R, t, adaptive=False)
    assert plain.ok and plain.queries == len(R)
    assert plain.min_distance == pytest.approx(0.02, abs=1e-3)
    # The true clearance is 2 cm: 1.5 cm is proven (with more queries), 2.5 cm refused.
    kept = world.certify(R, t, clearance=0.015)
    assert kept.ok and kept.clearance > 0.015 and cert.queries < kept.queries < len(R) / 2
    refused = world.certify(R, t, clearance=0.025)
    assert not refused.ok and "0.025 m" in refused.reason
    assert refused.first_bad == world.certify(R, t, clearance=0.025, adaptive=False).first_bad
    close = world.certify(R[300:301], t[300:301], clearance=0.025)  # the sample beside the first box
    assert not close.ok and close.reason.startswith("sample 0 within 0.02")
    assert "m of obstacles[2] (box), closer than the clearance 0.025 m to keep" in close.reason


def test_collision_in_the_middle_is_found_first(sphere):
    R, t = _tumbling_line(sphere, 1.0)
    world = World(sphere, [Box((0.6, 0.0, 0.1), (0.05, 0.05, 0.05)), Box((0.8, 0.0, 0.1), (0.05, 0.05, 0.05))])
    first = int(np.flatnonzero(world.distances(R, t) <= 0)[0])
    for adaptive in (True, False):
        cert = world.certify(R, t, adaptive=adaptive)
        assert not cert.ok and cert.first_bad == first
        assert f"sample {first} in collision with obstacles[0] (box)" in cert.reason


def test_adaptive_agrees_with_the_per_step_rule(sphere, spheroid):
    """With exact distances (a sphere among boxes and half-spaces) both give the same verdict
    and first failure; for the ellipsoid, every motion the per-step rule certifies is certified."""
    rng = np.random.default_rng(11)
    specs = [HalfSpace((0, 0, 1), 0.32), HalfSpace((0, 1, 0), 0.5), Box((0.5, 0.2, 0.1), (0.1, 0.1, 0.2), 0.3),
             Box((0.2, -0.25, 0.1), (0.15, 0.05, 0.3))]
    kinds = set()
    for body in (sphere, spheroid):
        world = World(body, specs)
        for trial in range(40):
            n = int(rng.integers(2, 300))
            steps = rng.normal(size=(n, 3)) * rng.choice([0.002, 0.01, 0.03]) * [1, 1, 0]
            t = np.array([0.0, 0.0, 0.12]) + np.cumsum(steps, axis=0)
            rotvecs = np.cumsum(rng.normal(size=(n, 3)) * rng.choice([0.01, 0.05]), axis=0)
            R = Rotation.from_rotvec(rotvecs).as_matrix()
            keep = float(rng.choice([0.0, 0.0, 0.01]))
            a, b = world.certify(R, t, clearance=keep), world.certify(R, t, adaptive=False, clearance=keep)
            if body is sphere:
                assert (a.ok, a.first_bad, a.reason.split(" ")[0]) == (b.ok, b.first_bad, b.reason.split(" ")[0])
            else:
                assert a.ok or not b.ok
            kinds.add("ok" if a.ok else a.reason.split(" ")[0])
    assert kinds == {"ok", "sample", "step"}  # certified motions and both kinds of failure were exercised
    with pytest.raises(InvalidInputError, match="clearance"):
        world.certify(R, t, clearance=-1.0)


def test_motion_bound_covers_rotation_and_translation(spheroid):
    world = World(spheroid)
    R = Rotation.from_rotvec([[0, 0, 0], [0, 0.3, 0], [0, 0.3, 0.0]]).as_matrix()
    t = np.array([[0, 0, 0.1], [0, 0, 0.1], [0.2, 0, 0.1]])
    np.testing.assert_allclose(world.motion_bounds(R, t), [0.3 * 0.15, 0.2], rtol=1e-11)
    assert world.bounding_radius == max(PAPER_SPHEROID)


class ChartOnlySpheroid(Surface):
    """The paper's spheroid seen only through its chart points: what the hull body uses
    (a ParametricSurface would do the same, after seconds of compilation)."""

    def __init__(self, spheroid):
        self.domain, self.size = spheroid.domain, spheroid.size

    def point(self, u):
        u = np.asarray(u, dtype=float)
        s1 = np.sin(u[..., 0])
        return np.stack([0.15 * np.cos(u[..., 0]), 0.15 * s1 * np.cos(u[..., 1]), 0.10 * s1 * np.sin(u[..., 1])], -1)


def test_hull_body_of_another_surface_is_conservative(spheroid):
    """Another surface is the hull of chart samples, enlarged by the sampling gap: its
    distances never exceed the exact ones, and are off by at most a few times that gap."""
    custom = ChartOnlySpheroid(spheroid)
    specs = [HalfSpace((0, 0, 1), 0.25), Box((0.5, 0.0, 0.1), (0.2, 0.2, 0.2), 0.3), Cylinder((0, 0.5, 0.1), 0.05, 0.3)]
    hull, exact = World(custom, specs), World(spheroid, specs)
    margin = hull._body.hull_margin
    assert 0 < margin < 2e-3
    assert hull.bounding_radius >= 0.15 and hull.min_body_height == pytest.approx(0.2, abs=1e-3)
    rng = np.random.default_rng(12)
    for R, t in zip(random_rotations(60, 12), rng.uniform([0.0, -0.1, 0.1], [0.3, 0.3, 0.15], (60, 3))):
        a, b = hull.distance(R, t), exact.distance(R, t)
        if b > 0:
            assert b - 2 * margin - 1e-4 <= a <= b + 1e-12
        else:
            assert a <= 0 and hull.in_collision(R, t)


def test_room_leaves_out_what_no_horizontal_move_comes_nearer_to():
    ball = Sphere(0.1)
    ceiling = HalfSpace(normal=(0, 0, 1), offset=0.25)
    wall = HalfSpace(normal=(1, 0, 0), offset=0.5)
    box = Box(center=(0.0, 0.4, 0.1), size=(0.2, 0.2, 0.2))
    pose = (np.eye(3), np.array([0.0, 0.0, 0.1]))
    clearance, room = World(ball, [ceiling, box, wall]).clearance_and_room(*pose)
    assert clearance == pytest.approx(0.05, abs=1e-9)  # the ceiling, 5 cm above the ball
    assert room == pytest.approx(0.2, abs=1e-6)  # the box's near face at y = 0.3
    assert World(ball, [ceiling, wall]).clearance_and_room(*pose) == pytest.approx((0.05, 0.4), abs=1e-9)
    assert World(ball, [ceiling]).clearance_and_room(*pose)[1] == math.inf
    assert World(ball, []).clearance_and_room(*pose) == (math.inf, math.inf)


def test_the_distance_kernel_agrees_with_fcls_broadphase(spheroid):
    """An ellipsoid's distances to boxes and cylinders come from the kernel, which starts from
    the body centre's direction alone; FCL's broadphase refines its nearest points. Both are
    lower bounds of one distance: within 2e-6 m of each other where free, the same where the
    body penetrates (FCL's signed distance, asked for those poses)."""
    rng = np.random.default_rng(11)
    specs = [Box((0.4, 0.1, 0.1), (0.1, 0.2, 0.15), 0.4), Cylinder((-0.3, -0.2, 0.2), 0.06, 0.4, axis=(0.2, 1, 0.3)),
             HalfSpace((0, 0, 1), 0.35)]
    world = World(spheroid, specs)
    R = random_rotations(200, 12)
    t = rng.uniform([-0.5, -0.5, 0.1], [0.6, 0.5, 0.15], (200, 3))
    kernel = world.distances(R, t)
    broadphase = np.array([world._fcl_distance(R[i], t[i]) for i in range(200)])
    free = broadphase > 0.0
    assert 40 < free.sum() < 190  # both cases occur
    np.testing.assert_allclose(kernel[free], broadphase[free], atol=2e-6, rtol=0)
    np.testing.assert_array_equal(kernel[~free], broadphase[~free])
