"""Soak test: 200 random small tasks planned in a row in one process (``pytest -m slow``).

Free-space spheres and ellipsoids, sometimes a box beside the way, start and goal 0.2–0.4 m
apart, RRTConnect, time limits of 1–3 s, all through ``RollingSetup.from_task``. Every exact
plan must pass ``Task.verify`` (rolling, obstacles, start and goal); an approximate one must
still be a verified rolling motion from the start, collision-free. The resident memory is read
after a warm-up of 20 tasks and at the end; its growth must stay below ``RSS_GROWTH_BOUND_MB``.
The figures go to benchmarks/results/soak.json.
"""

from __future__ import annotations

import gc
import math
import os
import platform
import statistics
import time
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from ompl_rolling.task import TaskError, parse_task

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results" / "soak.json"

TASKS = 200
WARM_UP = 20
#: Measured on the 2-core development machine (shared, load average ~6–7), three runs: RSS
#: 333–341 MB after the warm-up, growth to the end +5, +24 and −0.6 MB (trend 0.018 MB/task),
#: at most 388–390 MB in between (a long trajectory's arrays). Leaking one OMPL setup or one dense
#: trajectory per task (≥ 0.5 MB each) would add ≥ 90 MB over the 180 measured tasks; 100 MB is
#: 4× the largest growth measured.
RSS_GROWTH_BOUND_MB = 100.0
#: A solve may overrun its limit by one local plan (time is checked between them, each well under
#: a second) and the assembly of the result; on a loaded machine, more.
OVERRUN_BOUND_S = 5.0


def rss_mb() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    raise RuntimeError("no VmRSS in /proc/self/status")


def quaternion(R) -> list[float]:
    return Rotation.from_matrix(R).as_quat().tolist()  # x, y, z, w


def random_task(rng: np.random.Generator):
    """A task mapping and a description of it; resampled until it loads (a resting contact at a
    chart pole, or a box touching the start or goal, is refused)."""
    while True:
        if rng.random() < 0.5:
            r = float(rng.uniform(0.05, 0.15))
            obj, axes = {"shape": "sphere", "radius": r}, (r, r, r)
        else:
            axes = tuple(float(a) for a in np.sort(rng.uniform(0.06, 0.15, 3))[::-1])
            obj = {"shape": "ellipsoid", "semi_axes": list(rng.permutation(axes).tolist())}
        R0 = Rotation.random(random_state=rng)
        # Goal: turned about the vertical and tilted a little (a new contact on the body; less for
        # ellipsoids, whose loops cost more rolling, so that most plans finish in their 1–3 s).
        turn = Rotation.from_rotvec([0.0, 0.0, float(rng.uniform(-math.pi, math.pi))])
        max_tilt = 0.4 if obj["shape"] == "sphere" else 0.2
        tilt = Rotation.from_rotvec([*rng.uniform(-max_tilt, max_tilt, 2), 0.0])
        R1 = tilt * turn * R0
        x0 = rng.uniform(-0.5, 0.5, 2)
        heading, distance = float(rng.uniform(-math.pi, math.pi)), float(rng.uniform(0.2, 0.4))
        direction = np.array([math.cos(heading), math.sin(heading)])
        x1 = x0 + distance * direction
        obstacles = []
        if rng.random() < 0.3:  # a box beside the straight way, clear of start and goal
            size = rng.uniform(0.05, 0.25, 3)
            side = float(rng.choice([-1.0, 1.0]))
            offset = 2 * max(axes) + 0.5 * math.hypot(size[0], size[1]) + float(rng.uniform(0.02, 0.2))
            centre = 0.5 * (x0 + x1) + side * offset * np.array([-direction[1], direction[0]])
            obstacles.append({"type": "box", "center": [*centre.tolist(), float(size[2] / 2)],
                              "size": size.tolist(), "yaw": float(rng.uniform(-math.pi, math.pi))})
        doc = {"object": obj,
               "workspace": {"bounds": {"x": [-1.0, 1.0], "y": [-1.0, 1.0]}, "obstacles": obstacles},
               "start": {"orientation": quaternion(R0.as_matrix()), "contact": x0.tolist()},
               "goal": {"orientation": quaternion(R1.as_matrix()), "contact": x1.tolist()},
               "planner": {"global": "RRTConnect", "time": float(rng.uniform(1.0, 3.0))}}
        try:
            return parse_task(doc, source="<soak>"), doc
        except TaskError:
            continue


def test_soak_200_random_tasks_in_one_process():
    from ompl_rolling.planning import RollingSetup
    from ompl_rolling.verification import body_of, verify_trajectory

    rng = np.random.default_rng(20240607)
    rss_samples, times, overruns = [], [], []
    counts = {"exact": 0, "approximate": 0, "with_box": 0, "ellipsoids": 0}
    rss_warm = None
    started = time.perf_counter()
    for i in range(TASKS):
        task, doc = random_task(rng)
        counts["with_box"] += bool(doc["workspace"]["obstacles"])
        counts["ellipsoids"] += doc["object"]["shape"] == "ellipsoid"
        limit = task.planner.time
        try:
            setup = RollingSetup.from_task(task)  # the first compiles the kernels: not timed
            t0 = time.perf_counter()
            plan = setup.solve(time=limit, seed=i)
            elapsed = time.perf_counter() - t0
        except Exception as exc:  # which task, to reproduce it
            raise AssertionError(f"task {i} raised {type(exc).__name__}: {exc}; task: {doc}") from exc
        times.append(elapsed)
        overruns.append(elapsed - limit)
        assert elapsed <= limit + OVERRUN_BOUND_S, (i, elapsed, limit, doc)
        counts[plan.status] += 1
        R, t = plan.poses()
        if plan.status == "exact":
            report = task.verify(R, t, plan.x)
        else:  # not at the goal, but still a verified rolling motion from the start, collision-free
            report = verify_trajectory(body_of(task.surface), R, t, plan.x, start=task.start_pose,
                                       obstacles=task.world)
        assert report.ok, (i, plan.status, plan.reason, report.summary(), doc)
        del setup, plan, R, t, report
        if i + 1 == WARM_UP:
            gc.collect()
            rss_warm = rss_mb()
        rss_samples.append(rss_mb())
    total = time.perf_counter() - started
    gc.collect()
    rss_end = rss_mb()
    growth = rss_end - rss_warm
    figures = {
        "tasks": TASKS,
        "exact": counts["exact"],
        "approximate": counts["approximate"],
        "ellipsoids": counts["ellipsoids"],
        "with_box": counts["with_box"],
        "total_time_s": round(total, 2),
        "solve_time_s": {"median": round(statistics.median(times), 3), "mean": round(statistics.fmean(times), 3),
                         "max": round(max(times), 3)},
        "max_overrun_s": round(max(overruns), 3),
        "rss_mb": {"after_warm_up": round(rss_warm, 1), "end": round(rss_end, 1),
                   "max": round(max(rss_samples), 1), "first_task": round(rss_samples[0], 1),
                   "growth_after_warm_up": round(growth, 1), "growth_bound": RSS_GROWTH_BOUND_MB,
                   # least-squares trend after the warm-up: a leak shows as a steady slope
                   "slope_per_task": round(float(np.polyfit(np.arange(TASKS - WARM_UP),
                                                            rss_samples[WARM_UP:], 1)[0]), 4)},
        "warm_up_tasks": WARM_UP,
        "machine": {"cpus": os.cpu_count(), "python": platform.python_version(),
                    "load_average_at_end": [round(v, 2) for v in os.getloadavg()]},
        "date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
    }
    from ompl_rolling.trajectory import write_json_atomic
    write_json_atomic(figures, RESULTS)
    print(figures)
    assert growth < RSS_GROWTH_BOUND_MB, figures
    # A sanity check, not a benchmark: most of these short plans finish in time (fewer on a loaded
    # machine, as the time limits are wall-clock).
    assert counts["exact"] >= 0.5 * TASKS, figures
