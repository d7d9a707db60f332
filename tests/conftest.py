import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from hypothesis import settings

from ompl_rolling.geometry.surface import Ellipsoid, Sphere

def pytest_configure(config):
    """Compile the numba kernels once, before pytest-xdist starts its workers: every test
    process (and every command-line child) then loads them from the disk cache."""
    if not hasattr(config, "workerinput"):
        from ompl_rolling.kernel_cache import ensure_warm
        ensure_warm()


# Property-based tests draw the same examples on every run: a failure reproduces, CI is stable.
settings.register_profile("reproducible", derandomize=True)
settings.load_profile("reproducible")

#: The paper's oblate spheroid (principal axes 30, 30, 20 cm) and a triaxial ellipsoid.
PAPER_SPHEROID = (0.15, 0.15, 0.10)
TRIAXIAL = (0.12, 0.09, 0.06)


@pytest.fixture(scope="session")
def sphere():
    return Sphere(0.1)


@pytest.fixture(scope="session")
def spheroid():
    return Ellipsoid(PAPER_SPHEROID)


@pytest.fixture(scope="session")
def triaxial():
    return Ellipsoid(TRIAXIAL)


@pytest.fixture(scope="session", params=["sphere", "spheroid", "triaxial"])
def surface(request):
    return request.getfixturevalue(request.param)


ROOT = Path(__file__).resolve().parents[1]


def run_concurrently(commands, cwd, timeout: float, wait_for: int | None = None) -> list[tuple[int, str, str]]:
    """Run ``commands`` (argument lists) at once, with this checkout's package importable:
    (exit code, stdout, stderr) of each, in order. A child still running after ``timeout``
    seconds is killed (and ``subprocess.TimeoutExpired`` raised). With ``wait_for``, only the
    first ``wait_for`` commands are waited for; the others (load beside them) are then killed."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    children = [subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=cwd,
                                 env=env) for command in commands]
    results = []
    try:
        for child in children[:wait_for]:
            stdout, stderr = child.communicate(timeout=timeout)
            results.append((child.returncode, stdout, stderr))
    finally:
        for child in children:
            if child.poll() is None:
                child.kill()
                child.communicate()
    return results


#: A quarter turn about the vertical (x, y, z, w).
QUARTER_TURN = (0, 0, 0.7071068, 0.7071068)


def free_ball_task(goal_contact, goal_orientation=QUARTER_TURN, *, time: float = 20.0, seed: int | None = None,
                   obstacles: str = "") -> str:
    """A task file's text: a ball of radius 10 cm in free space (bounds ±1 m), from resting
    unturned at the origin to ``goal_contact`` turned by ``goal_orientation``, RRTConnect for
    ``time`` seconds (with ``seed`` unless None: the task's default); ``obstacles``: the
    workspace's obstacles as a YAML flow list's items (none by default)."""
    def flow(values):
        return "[" + ", ".join(str(v) for v in values) + "]"
    return (f"object: {{shape: sphere, radius: 0.1}}\n"
            f"workspace: {{bounds: {{x: [-1, 1], y: [-1, 1]}}, obstacles: [{obstacles}]}}\n"
            f"start: {{orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}}\n"
            f"goal: {{orientation: {flow(goal_orientation)}, contact: {flow(goal_contact)}}}\n"
            f"planner: {{global: RRTConnect, time: {time}" + ("" if seed is None else f", seed: {seed}") + "}\n")


def bottom_of(surface) -> np.ndarray:
    """Chart point of the lowest point when resting on the -z end of the body z axis."""
    return surface.support_chart(np.array([0.0, 0.0, -1.0]))


def random_interior_points(surface, n, rng, margin=0.3):
    """Chart points well inside the domain (at least ``margin`` rad from the poles)."""
    lo, hi = surface.domain.lower, surface.domain.upper
    u1 = rng.uniform(lo[0] + margin, hi[0] - margin, n)
    u2 = rng.uniform(-math.pi, math.pi, n)
    return np.stack([u1, u2], axis=-1)


def gauss_image_solid_angle(normals) -> float:
    """Signed solid angle enclosed by a closed curve of unit normals (m, 3): a fan of spherical
    triangles from their mean, by Van Oosterom–Strackee, tan(Ω/2) = c·(a×b) / (1 + c·a + c·b + a·b);
    positive for a curve running counter-clockwise seen from outside."""
    c = normals.mean(axis=0)
    c /= np.linalg.norm(c)
    a, b = normals, np.roll(normals, -1, axis=0)
    num = np.einsum("j,nj->n", c, np.cross(a, b))
    den = 1 + a @ c + b @ c + np.sum(a * b, axis=1)
    return float(np.sum(2 * np.arctan2(num, den)))
