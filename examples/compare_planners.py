"""A small planner comparison through the Python API: two free-space tasks of the benchmark
suite, this package's planner with either kind of translation quanta, and OMPL's control RRT.
Writes the Planner Arena database, the runs and a Markdown report with plots.

Run: ``python examples/compare_planners.py [--out out/compare_planners]`` (under a minute).
The full comparison is ``make bench`` (``ompl-rolling bench configs/bench``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ompl_rolling.benchmark import run_benchmark, task_specs
from ompl_rolling.benchmark.report import markdown_table

ROOT = Path(__file__).resolve().parents[1]
TASKS = [ROOT / "configs" / "bench" / "free_space" / name for name in ("free_sphere_00.yaml", "free_sphere_01.yaml")]
PLANNERS = ["LocalLocal-pair", "LocalLocal-commutator", "control-RRT"]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/compare_planners"))
    parser.add_argument("--time", type=float, default=4.0, help="time limit per run (s)")
    args = parser.parse_args(argv)

    specs = task_specs(TASKS, PLANNERS, runs=1, set_runs=1, time_limit=args.time)
    outcome = run_benchmark(specs, args.out, progress=lambda r: print(f"  {r.task} / {r.planner}: {r.status}"))
    print(markdown_table(outcome.rows))
    print(f"wrote {outcome.report} and {outcome.database}")
    # Every motion any planner returned passed the independent verifier (real rolling, no collision).
    return 0 if all(r.verified or r.status == "none" for r in outcome.records) else 1


if __name__ == "__main__":
    raise SystemExit(main())
