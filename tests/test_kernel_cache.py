"""The compiled kernels are cached on disk: a process after the first compiles none of them,
for built-in objects and for a user's chart (whose own small function is all it compiles)."""

import json
import subprocess
import sys

from conftest import ROOT, free_ball_task, run_concurrently

from ompl_rolling import kernel_cache
from ompl_rolling.cli import main

# Plans a ball among obstacles and a triaxial ellipsoid in free space, verifies them, rolls a
# user's chart along a geodesic, and prints how many kernel signatures it compiled.
_LATER_PROCESS = r"""
import json, math, sys
from ompl_rolling import kernel_cache
from ompl_rolling.geometry.geodesics import exp_map
from ompl_rolling.geometry.surface import ChartDomain, ParametricSurface
from ompl_rolling.planning import RollingSetup
from ompl_rolling.task import load_task

counts = {}
for name in sys.argv[1:]:
    setup = RollingSetup.from_task(load_task(name))
    plan = setup.solve(time=30.0, seed=0)
    assert plan.status == "exact" and setup.verify(plan).ok, name
    counts[name] = kernel_cache.compiled_signatures()

def egg(u1, u2):
    r = 0.09 * math.sin(u1) * (1.0 + 0.2 * math.cos(u1))
    return (r * math.cos(u2), r * math.sin(u2), 0.12 * math.cos(u1))

surface = ParametricSurface(egg, ChartDomain((0.05, -math.pi), (math.pi - 0.05, math.pi), (False, True)))
exp_map(surface, [1.5, 0.3], 0.4, 0.05)
counts["user chart"] = kernel_cache.compiled_signatures()
print(json.dumps(counts))
"""


def test_a_later_process_compiles_no_kernel(tmp_path):
    kernel_cache.ensure_warm()
    assert kernel_cache.is_warm()
    (tmp_path / "ball.yaml").write_text(free_ball_task([0.5, 0.2], time=30.0))
    (tmp_path / "boxes.yaml").write_text(free_ball_task([0.6, 0.0], time=30.0, obstacles=(
        "{type: box, center: [0.3, 0.3, 0.1], size: [0.2, 0.2, 0.2]}, "
        "{type: cylinder, center: [0.3, -0.3, 0.1], radius: 0.1, height: 0.2}")))
    (tmp_path / "ellipsoid.yaml").write_text(free_ball_task([0.4, -0.1], time=30.0).replace(
        "{shape: sphere, radius: 0.1}", "{shape: ellipsoid, semi_axes: [0.12, 0.09, 0.06]}"))
    [(code, out, err)] = run_concurrently(
        [[sys.executable, "-c", _LATER_PROCESS, "ball.yaml", "ellipsoid.yaml", "boxes.yaml"]], tmp_path, timeout=600)
    assert code == 0, err
    assert json.loads(out) == {"ball.yaml": 0, "ellipsoid.yaml": 0, "boxes.yaml": 0, "user chart": 0}


def test_info_shows_the_cache(capsys):
    assert main(["info"]) == 0
    out = capsys.readouterr().out
    folder = str(kernel_cache.cache_folders()[0])
    assert f"kernel cache: {folder}" in out and out.rstrip().endswith(": warm")


def test_version():
    out = subprocess.run([sys.executable, "-m", "ompl_rolling.cli", "--version"], capture_output=True, text=True,
                         cwd=ROOT)
    assert out.returncode == 0 and out.stdout.startswith("ompl-rolling 0.")
