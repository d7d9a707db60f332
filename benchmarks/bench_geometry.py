"""Benchmark of the geometry core on the paper's spheroid (semi-axes 0.15, 0.15, 0.10 m).

Median wall time of: the exponential map (a 0.1 m geodesic), the logarithm map
(between the resting pole and points 0.02–0.1 m away), and a 4-segment polyline
roll (4 × 0.04 m, random headings, end state only and with dense samples at the default spacing), at
the default integration tolerance. Accuracy is measured against the same
computation at tolerance 1e-14. The first calls (numba: loading the cached
kernels, or compiling them once per machine) are timed apart and excluded from the medians.

Run: ``make bench`` (writes benchmarks/results/geometry.json and .md).
"""

from __future__ import annotations

import argparse
import math
import platform
import statistics
import time
from pathlib import Path

import numpy as np

import ompl_rolling as orl
from ompl_rolling.trajectory import write_json_atomic

TARGETS_MS = {"exp_map": 0.2, "log_map": 2.0, "polyline_roll": 2.0}


def median_ms(fn, cases) -> float:
    times = []
    for case in cases:
        t0 = time.perf_counter()
        fn(*case)
        times.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(times)


def roll_end_state(surface, state, segments):
    """A polyline roll that keeps only the segment ends (what a planner's inner loop needs)."""
    return orl.develop(surface, state.u, state.psi, state.x, segments[:, 0], segments[:, 1])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results/geometry.json"))
    parser.add_argument("--runs", type=int, default=300)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(args.seed)

    t0 = time.perf_counter()
    surface = orl.Ellipsoid((0.15, 0.15, 0.10))
    pole = surface.support_chart([0.0, 0.0, -1.0])
    state = orl.RollingState.of(pole, [0.0, 0.0], 0.0)
    orl.log_map(surface, pole, orl.exp_map(surface, pole, 0.3, 0.05).end)
    orl.roll_polyline(surface, state, [[0.0, 0.1]])
    compile_s = time.perf_counter() - t0

    directions = rng.uniform(-math.pi, math.pi, args.runs)
    exp_cases = [(surface, pole, beta, 0.1) for beta in directions]
    targets = [orl.exp_map(surface, pole, beta, d).end
               for beta, d in zip(directions, rng.uniform(0.02, 0.1, args.runs))]
    log_cases = [(surface, pole, target) for target in targets]
    polylines = [np.column_stack([rng.uniform(-math.pi, math.pi, 4), np.full(4, 0.04)]) for _ in range(args.runs)]
    roll_cases = [(surface, state, segments) for segments in polylines]

    results = {
        "exp_map": median_ms(orl.exp_map, exp_cases),
        "log_map": median_ms(orl.log_map, log_cases),
        "polyline_roll": median_ms(roll_end_state, roll_cases),
        "polyline_roll_dense_samples": median_ms(orl.roll_polyline, roll_cases),
    }

    # Accuracy against a much tighter integration (metres on the surface, radians for ψ).
    exp_err = max(np.linalg.norm(surface.point(orl.exp_map(surface, pole, b, 0.1).end)
                                 - surface.point(orl.exp_map(surface, pole, b, 0.1, tolerance=1e-14).end))
                  for b in directions[:50])
    log_err = max(np.linalg.norm(surface.point(orl.log_map(surface, pole, t).end) - surface.point(t)) for t in targets[:50])
    roll_err = 0.0
    for seg in polylines[:50]:
        a = orl.develop(surface, state.u, state.psi, state.x, seg[:, 0], seg[:, 1])
        b = orl.develop(surface, state.u, state.psi, state.x, seg[:, 0], seg[:, 1], tolerance=1e-14)
        roll_err = max(roll_err, float(np.linalg.norm(surface.point(a.final_u) - surface.point(b.final_u))),
                       abs(a.final_psi - b.final_psi) * surface.size)

    report = {
        "benchmark": "geometry core, paper's spheroid (0.15, 0.15, 0.10) m",
        "machine": {"python": platform.python_version(), "processor": platform.processor() or platform.machine()},
        "runs": args.runs,
        "compile_seconds": round(compile_s, 3),
        "median_ms": {k: round(v, 4) for k, v in results.items()},
        "targets_ms": TARGETS_MS,
        "max_error_m": {"exp_map": exp_err, "log_map_miss": log_err, "polyline_roll": roll_err},
    }
    write_json_atomic(report, args.out)
    lines = ["| operation | median (ms) | target (ms) |", "|---|---|---|"]
    lines += [f"| {k} | {v:.4f} | {TARGETS_MS.get(k, '')} |" for k, v in results.items()]
    lines += ["", f"max errors vs tolerance 1e-14: exp {exp_err:.1e} m, log miss {log_err:.1e} m, "
              f"roll {roll_err:.1e} m; compile {compile_s:.1f} s"]
    table = "\n".join(lines)
    args.out.with_suffix(".md").write_text(table + "\n")
    print(table)
    print(f"wrote {args.out} and {args.out.with_suffix('.md')}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
