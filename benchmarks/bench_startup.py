"""Benchmark of a command's whole wall time, as a user meets it (issue figures).

``ompl-rolling plan`` of a ball in free space (radius 0.1 m, 0.8 m away, turned 2.5 rad about a
tilted axis), with the default planner and with RRTConnect: the wall time of the process, start
to exit (imports, loading the compiled kernels from their disk cache, planning, timing, writing
the file), and the planning time it reports. Each is run once to warm the cache, then ``--runs``
times; the median and the slowest are reported.

Run: ``make bench`` (writes benchmarks/results/startup.json and .md).
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from ompl_rolling.trajectory import write_json_atomic

BALL = """object: {shape: sphere, radius: 0.1}
workspace: {bounds: {x: [-1.5, 1.5], y: [-1.5, 1.5]}}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: {axis: [0.3, 0.5, 0.81], angle: 2.5}, contact: [0.8, 0.0]}
"""


def command() -> list[str]:
    """The installed command line, next to this Python (the virtual environment's)."""
    found = shutil.which("ompl-rolling", path=str(Path(sys.executable).parent))
    return [found] if found else [sys.executable, "-c", "from ompl_rolling.cli import main; main()"]


def wall_runs(task: Path, runs: int, planner: str | None) -> list[dict]:
    args = command() + ["plan", str(task), "--out", str(task.with_suffix(".json")), "--no-figure", "--json"]
    if planner:
        args += ["--planner", planner]
    rows = []
    for run in range(runs + 1):  # the first warms the cache, and is not counted
        began = time.perf_counter()
        done = subprocess.run(args, capture_output=True, text=True, check=True)
        wall = time.perf_counter() - began
        summary = json.loads(done.stdout)
        if run:
            rows.append({"wall_s": wall, "planning_time_s": summary["planning_time"], "status": summary["status"],
                         "rolled_length_m": summary["rolled_length"]})
            print(planner or "default", rows[-1], flush=True)
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results/startup.json"))
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args(argv)
    results = {}
    with tempfile.TemporaryDirectory() as folder:
        task = Path(folder) / "ball.yaml"
        task.write_text(BALL)
        for planner in (None, "RRTConnect"):
            rows = wall_runs(task, args.runs, planner)
            results[planner or "default"] = {
                "runs": rows,
                "median_wall_s": statistics.median(r["wall_s"] for r in rows),
                "max_wall_s": max(r["wall_s"] for r in rows),
                "median_planning_time_s": statistics.median(r["planning_time_s"] for r in rows),
                "all_exact": all(r["status"] == "exact" for r in rows)}
    write_json_atomic({"benchmark": "ompl-rolling plan, wall time of the process", "task": BALL,
                       "results": results}, args.out)
    lines = ["| planner | median wall (s) | slowest wall (s) | median planning (s) | all exact |", "|---|---|---|---|---|"]
    lines += [f"| {name} | {r['median_wall_s']:.2f} | {r['max_wall_s']:.2f} | {r['median_planning_time_s']:.2f} | "
              f"{r['all_exact']} |" for name, r in results.items()]
    args.out.with_suffix(".md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
