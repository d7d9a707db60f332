"""Benchmark of the local-local planner on the paper's spheroid.

Random local problems from tilted resting starts (contact moved ≤ 2 cm on the body,
≤ 1 cm on the plane, ψ by ≤ 0.1 rad), neighbourhood 0.1 m. For ε = 1e-2 … 1e-6
(the same ε for u, x and ψ), each mode ("tuned", "paper") and each kind of quanta
("pair", "commutator"): median planning time (including rolling the dense
trajectory), rolled length, maneuvers, worst final errors, and failures. The paper's
mode is skipped where its predicted count exceeds the planner's bound (it says so).

Run: ``make bench`` (writes benchmarks/results/local.json and .md).
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

import ompl_rolling as orl
from ompl_rolling.local.planner import LocalLocalPlanner, LocalPlanningFailed, LocalTolerance
from ompl_rolling.trajectory import write_json_atomic

EPSILONS = (1e-2, 1e-3, 1e-4, 1e-5, 1e-6)


def problems(surface, n, seed):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        tilt = Rotation.from_rotvec(rng.normal(size=3) * 0.3).as_matrix()
        u0, x0, psi0 = orl.contact_state(surface, tilt, [0.0, 0.0])
        ug = orl.exp_map(surface, u0, rng.uniform(-math.pi, math.pi), rng.uniform(0.002, 0.02)).end
        out.append((orl.RollingState.of(u0, x0, psi0),
                    orl.RollingState.of(ug, x0 + rng.uniform(-0.01, 0.01, 2), psi0 + rng.uniform(-0.1, 0.1))))
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results/local.json"))
    parser.add_argument("--problems", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    surface = orl.Ellipsoid((0.15, 0.15, 0.10))
    cases = problems(surface, args.problems, args.seed)
    LocalLocalPlanner(surface).plan(*cases[0])  # compile the kernels outside the timings

    rows = []
    for mode in ("tuned", "paper"):
        for quanta in ("pair", "commutator"):
            planner = LocalLocalPlanner(surface, neighbourhood=0.1, mode=mode, quanta=quanta)
            for eps in EPSILONS:
                times, lengths, counts, errors, failures, reasons = [], [], [], [], 0, set()
                for start, goal in cases:
                    t0 = time.perf_counter()
                    try:
                        plan = planner.plan(start, goal, LocalTolerance(eps, eps, eps))
                    except LocalPlanningFailed as exc:
                        failures += 1
                        reasons.add("over the maneuver bound" if "max_maneuvers" in str(exc) else str(exc)[:60])
                        continue
                    times.append(time.perf_counter() - t0)
                    lengths.append(plan.rolled_length)
                    counts.append(plan.maneuvers)
                    errors.append(max(plan.errors["x"], plan.errors["psi"]))
                    if not plan.within_tolerance:
                        failures += 1
                        reasons.add("outside tolerance")
                rows.append({"mode": mode, "quanta": quanta, "epsilon": eps, "problems": len(cases),
                             "failures": failures, "failure_reasons": sorted(reasons),
                             "median_ms": 1e3 * statistics.median(times) if times else None,
                             "median_rolled_length_m": statistics.median(lengths) if lengths else None,
                             "median_maneuvers": statistics.median(counts) if counts else None,
                             "worst_error": max(errors) if errors else None})
                print(_row_text(rows[-1]), flush=True)

    write_json_atomic({"benchmark": "local-local planner, paper's spheroid", "rows": rows}, args.out)
    header = ["| mode | quanta | ε | median time (ms) | rolled length (m) | maneuvers | worst error | failed |",
              "|---|---|---|---|---|---|---|---|"]
    args.out.with_suffix(".md").write_text("\n".join(header + [_row_text(r) for r in rows]) + "\n")
    print(f"wrote {args.out} and {args.out.with_suffix('.md')}")
    return 0


def _row_text(r) -> str:
    def f(x, spec):
        return "—" if x is None else format(x, spec)
    failed = f"{r['failures']}/{r['problems']}" + (f" ({'; '.join(r['failure_reasons'])})" if r["failures"] else "")
    return (f"| {r['mode']} | {r['quanta']} | {r['epsilon']:.0e} | {f(r['median_ms'], '.1f')} | "
            f"{f(r['median_rolled_length_m'], '.3f')} | {f(r['median_maneuvers'], '.0f')} | "
            f"{f(r['worst_error'], '.1e')} | {failed} |")


if __name__ == "__main__":
    raise SystemExit(main())
