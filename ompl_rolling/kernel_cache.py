"""The disk cache of the compiled (numba) kernels: where it is, whether it is warm, warming it.

Every kernel is compiled once per machine by the first process that needs it and loaded
from disk by every later one (numba's ``cache=True``). The kernels take the surface as
data (:mod:`ompl_rolling.geometry._kernels`), so one compilation serves the sphere, every
ellipsoid and every user chart; a user's chart itself is a small function compiled in the
process that makes the :class:`~ompl_rolling.geometry.surface.ParametricSurface` (a
fraction of a second), so an edited chart is always the one used.

numba keeps the cache next to the package's source when that folder is writable, else in
the user's cache folder (``~/.cache/numba`` on Linux); the environment variable
``NUMBA_CACHE_DIR`` chooses another. A cached kernel is recompiled when its source file
changes, and by another numba version or CPU.

:func:`warm` compiles, in one go, everything a plan of a built-in object needs, and leaves
a stamp; :func:`ensure_warm` (called by the command line) says once that it is compiling
and how long that took.
"""

from __future__ import annotations

import hashlib
import inspect
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def kernel_modules() -> list:
    """The modules whose numba kernels are cached."""
    from .geometry import _kernels
    from .kinematics import _speed_profile
    from .world import distance_bounds
    return [_kernels, _speed_profile, distance_bounds]


def dispatchers() -> list:
    """Every compiled kernel of the package (numba dispatchers)."""
    from numba.core.registry import CPUDispatcher
    return [obj for module in kernel_modules() for obj in vars(module).values() if isinstance(obj, CPUDispatcher)]


def cache_folders() -> list[Path]:
    """Where numba keeps the kernels' cache, one folder per kernel module."""
    return sorted({Path(d._cache._cache_path) for d in dispatchers()})


def compiled_signatures() -> int:
    """Signatures of the package's kernels that this process compiled (not loaded from disk)."""
    return sum(sum(d.stats.cache_misses.values()) for d in dispatchers())


def _fingerprint() -> str:
    import llvmlite.binding as llvm
    import numba
    h = hashlib.sha256(f"{numba.__version__} {sys.version} {llvm.get_host_cpu_name()}".encode())
    for module in kernel_modules():
        h.update(inspect.getsource(module).encode())
    return h.hexdigest()[:16]


def _stamp() -> Path:
    return cache_folders()[0] / f"ompl_rolling-warm-{_fingerprint()}.json"


def is_warm() -> bool:
    """Whether :func:`warm` has run with these kernels, this numba and this CPU."""
    return _stamp().is_file()


def _rock(folder) -> Path:
    """A mesh obstacle's file (an icosphere) in ``folder``."""
    import trimesh
    path = Path(folder) / "rock.stl"
    trimesh.creation.icosphere(subdivisions=1, radius=0.1).export(path)
    return path


def _compile_geometry_kernels() -> None:
    """Compile the surface kernels (development, geodesics, forms) for a ball and an ellipsoid."""
    from .geometry.development import develop, develop_ends
    from .geometry.geodesics import exp_map, log_map
    from .geometry.surface import Ellipsoid, Sphere
    for surface in (Sphere(0.1), Ellipsoid((0.15, 0.12, 0.1))):
        u = surface.support_chart([0.0, 0.0, -1.0])
        surface.forms(u)
        surface.derivatives(u)
        for max_step in (None, 0.005):
            develop(surface, u, 0.0, [0.0, 0.0], [0.0, 1.0], [0.01, 0.01], [0.0, 2.0], max_step=max_step)
        develop_ends(surface, u, 0.0, [0.0, 0.0], np.zeros((2, 2)), np.full((2, 2), 0.01), np.zeros((2, 2)))
        log_map(surface, u, exp_map(surface, u, 0.3, 0.01).end)


def _compile_world_kernels() -> None:
    """Compile the obstacle-distance and timing kernels, from poses alone (no surface kernel:
    this runs beside :func:`_compile_geometry_kernels`, in another process)."""
    from .geometry.surface import Ellipsoid, Sphere
    from .kinematics.timing import DEFAULT_EXECUTION_LIMITS, time_samples
    from .rotations import rotation_exp
    from .world import Box, Cylinder, HalfSpace, Mesh, World

    with tempfile.TemporaryDirectory() as folder:
        obstacles = [HalfSpace((0, 0, 1), 0.6), Box((0.0, 0.8, 0.1), (0.3, 0.2, 0.2)),
                     Cylinder((0.0, -0.8, 0.1), 0.1, 0.2), Mesh(_rock(folder), position=(0.8, 0.8, 0.1))]
        R = rotation_exp(np.outer(np.linspace(0.0, 1.0, 8), [0.0, 1.0, 0.0]))
        t = np.column_stack([np.linspace(0.0, 0.1, 8), np.zeros(8), np.full(8, 0.1)])
        # (A ball among meshes takes the general path; without them, its closed forms.)
        for surface, among in ((Sphere(0.1), obstacles), (Sphere(0.1), obstacles[:3]),
                               (Ellipsoid((0.15, 0.12, 0.1)), obstacles)):
            world = World(surface, among)
            world.certify(R, t, clearance=0.01)
            world.distances(R, t)
            world.in_collision(R[0], t[0])
            world.clearance_and_room(R[0], t[0])
    s = np.linspace(0.0, 0.1, 8)
    time_samples(s, rotation_exp(np.outer(s / 0.1, [0.0, 1.0, 0.0])), [[0.0, 0.1, 0.0]], DEFAULT_EXECUTION_LIMITS)


def warm() -> float:
    """Compile (or load) every kernel a plan of a built-in object needs; returns the seconds
    it took. The surface kernels are compiled here while another process compiles the
    obstacle and timing kernels (on two cores, about a quarter less time); then a short
    motion of a ball and of a triaxial ellipsoid among one obstacle of each kind is planned,
    timed and verified, which loads them all (and compiles anything they missed)."""
    import subprocess

    from .planning import RollingSetup
    from .task import parse_task

    began = time.perf_counter()
    beside = subprocess.Popen([sys.executable, "-c", "from ompl_rolling.kernel_cache import _compile_world_kernels; "
                               "_compile_world_kernels()"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        _compile_geometry_kernels()
    finally:
        beside.wait()  # whatever it did not compile, the plans below do
    with tempfile.TemporaryDirectory() as folder:
        _rock(folder)
        for shape in ({"shape": "sphere", "radius": 0.1}, {"shape": "ellipsoid", "semi_axes": [0.15, 0.12, 0.1]}):
            task = parse_task({
                "object": shape,
                "workspace": {"bounds": {"x": [-1.0, 1.0], "y": [-1.0, 1.0]}, "obstacles": [
                    {"type": "halfspace", "normal": [0, 0, 1], "offset": 0.6},
                    {"type": "box", "center": [0.0, 0.8, 0.1], "size": [0.3, 0.2, 0.2]},
                    {"type": "cylinder", "center": [0.0, -0.8, 0.1], "radius": 0.1, "height": 0.2},
                    {"type": "mesh", "file": "rock.stl", "position": [0.8, 0.8, 0.1]}]},
                "start": {"orientation": [0, 0, 0, 1], "contact": [-0.2, 0.0]},
                "goal": {"orientation": [0, 0, 0.38268343, 0.92387953], "contact": [0.1, 0.1]},
                "planner": {"global": "RRTConnect", "time": 30.0, "seed": 0}}, base_dir=folder)
            setup = RollingSetup.from_task(task)
            setup.verify(setup.solve(time=30.0, seed=0).timed())
    _stamp().write_text(json.dumps({"seconds": round(time.perf_counter() - began, 1)}))
    return time.perf_counter() - began


def ensure_warm(quiet: bool = False) -> None:
    """:func:`warm` unless the cache is warm, saying so on stderr unless ``quiet``."""
    if is_warm():
        return
    if not quiet:
        print(f"compiling the numba kernels, once for this machine (cache: {cache_folders()[0]}) ...",
              file=sys.stderr, flush=True)
    seconds = warm()
    if not quiet:
        print(f"compiled in {seconds:.0f} s", file=sys.stderr, flush=True)
