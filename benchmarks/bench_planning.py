"""Benchmark of planning among obstacles (issue figures).

1. The paper's corridor (configs/corridor.yaml) over N seeds: exact success within the task's
   tolerance (1 mm / 1 mrad), planning time, rolled length, maneuvers.
2. A ball (radius 0.1 m) in free space, 1 m away and turned 2 rad about a tilted axis.

Run: ``make bench`` (writes benchmarks/results/planning.json and .md).
"""

from __future__ import annotations

import argparse
import statistics
from pathlib import Path

import numpy as np

from ompl_rolling.geometry.surface import Sphere
from ompl_rolling.kinematics.pose import contact_state
from ompl_rolling.kinematics.rolling import RollingState
from ompl_rolling.planning import RollingSetup
from ompl_rolling.task import load_task
from ompl_rolling.trajectory import write_json_atomic
from ompl_rolling.world import PlaneBounds, World

ROOT = Path(__file__).resolve().parents[1]


def corridor_runs(seeds, time_limit, global_planner=None):
    task = load_task(ROOT / "configs" / "corridor.yaml")
    rows = []
    for seed in seeds:
        plan = RollingSetup.from_task(task, global_planner=global_planner).solve(time=time_limit, seed=seed)
        rows.append({"seed": seed, "global_planner": plan.stats["global_planner"], "status": plan.status, **plan.final_error,
                     **{k: plan.stats[k] for k in ("planning_time", "rolled_length", "maneuvers", "local_plans",
                                                   "replans", "collision_checks")}})
        print(rows[-1], flush=True)
    return rows


def ball_run(time_limit, seed=1):
    from scipy.spatial.transform import Rotation
    ball = Sphere(0.1)
    world = World(ball, [], PlaneBounds((-0.5, 1.5), (-0.6, 0.6)))
    axis = np.array([0.3, 0.5, 0.8]) / np.linalg.norm([0.3, 0.5, 0.8])
    start = RollingState.of(*contact_state(ball, np.eye(3), [0.0, 0.0]))
    goal = RollingState.of(*contact_state(ball, Rotation.from_rotvec(2.0 * axis).as_matrix(), [1.0, 0.0]))
    setup = RollingSetup(ball, world)
    setup.set_start_and_goal(start, goal)
    setup.set_planner("RRTConnect", global_time=0.2, neighbourhood=0.15)
    plan = setup.solve(time=time_limit, seed=seed)
    return {"status": plan.status, **plan.final_error,
            **{k: plan.stats[k] for k in ("planning_time", "rolled_length", "maneuvers", "local_plans")}}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results/planning.json"))
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--time", type=float, default=120.0, help="time limit per corridor run (s)")
    args = parser.parse_args(argv)
    # The task's RRT* is anytime: it uses its whole budget (a fifth of the time limit, at most
    # 10 s) before the steering starts; RRTConnect stops at its first path.
    rows = corridor_runs(range(1, args.seeds + 1), args.time)
    fast = corridor_runs(range(1, args.seeds + 1), args.time, global_planner="RRTConnect")
    ball = ball_run(30.0)
    exact = [r for r in rows if r["status"] == "exact"]
    summary = {"corridor_runs": len(rows), "corridor_exact": len(exact),
               "corridor_median_time_s": statistics.median(r["planning_time"] for r in rows),
               "corridor_median_rolled_length_m": statistics.median(r["rolled_length"] for r in rows),
               "corridor_median_maneuvers": statistics.median(r["maneuvers"] for r in rows),
               "corridor_worst_errors": {"position": max(r["position"] for r in rows),
                                         "orientation": max(r["orientation"] for r in rows)},
               "corridor_rrtconnect_exact": sum(r["status"] == "exact" for r in fast),
               "corridor_rrtconnect_median_time_s": statistics.median(r["planning_time"] for r in fast),
               "ball": ball}
    write_json_atomic({"benchmark": "planning among obstacles", "summary": summary, "corridor": rows + fast},
                      args.out)
    lines = ["| global | seed | status | time (s) | rolled (m) | maneuvers | position error (m) | orientation error (rad) |",
             "|---|---|---|---|---|---|---|---|"]
    lines += [f"| {r['global_planner']} | {r['seed']} | {r['status']} | {r['planning_time']:.2f} | {r['rolled_length']:.1f} | "
              f"{r['maneuvers']} | {r['position']:.1e} | {r['orientation']:.1e} |" for r in rows + fast]
    lines += ["", f"corridor: {len(exact)}/{len(rows)} exact, median {summary['corridor_median_time_s']:.1f} s with "
              f"RRTstar; {summary['corridor_rrtconnect_exact']}/{len(fast)} exact, median "
              f"{summary['corridor_rrtconnect_median_time_s']:.2f} s with RRTConnect; "
              f"ball in free space: {ball['status']} in {ball['planning_time']:.1f} s "
              f"(errors {ball['position']:.1e} m, {ball['orientation']:.1e} rad)"]
    args.out.with_suffix(".md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
