"""The OMPL-style script: build the object and the world, set start and goal, choose the global
planner by name, solve, then check, export and plot the plan.

Run: ``python examples/simple_setup.py [--out out/simple_setup]`` (about 20 s, most of it compiling).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from ompl_rolling import Ellipsoid
from ompl_rolling.planning import RollingSetup
from ompl_rolling.world import Box, PlaneBounds, World


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/simple_setup"))
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args(argv)

    # The object (semi-axes along body x, y, z, metres) and the world it rolls in.
    body = Ellipsoid((0.12, 0.10, 0.07))
    world = World(body, [Box(center=(0.35, 0.2, 0.15), size=(0.15, 0.15, 0.3), name="box")],
                  PlaneBounds(x=(-0.4, 1.0), y=(-0.5, 0.6)))

    setup = RollingSetup(body, world)
    # Start resting flat at the origin; goal 0.6 m away, turned by 90° about the vertical.
    # Orientations are quaternions (x, y, z, w), body to world; contacts are points on the plane.
    quarter_turn = [0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4)]
    setup.set_start_and_goal(setup.resting([0, 0, 0, 1], [0.0, 0.0]), setup.resting(quarter_turn, [0.6, 0.1]),
                             position_tolerance=1e-3, orientation_tolerance=1e-3)
    setup.set_planner("RRTConnect")  # any of ompl_rolling.planning.available_global_planners()
    plan = setup.solve(time=30.0, seed=args.seed)

    print(plan.summary())                      # status, errors, rolled length, maneuvers, time
    report = setup.verify(plan)                # first principles: rolling, no slip or spin, obstacles, goal
    print(report.summary().splitlines()[0])
    plan.save(args.out / "trajectory.json")    # the trajectory format: segments and dense poses
    setup.render(plan, args.out / "summary.png")    # or .gif, .mp4 (animations), .glb (3-D scene)
    print(f"wrote {args.out / 'trajectory.json'} and {args.out / 'summary.png'}")
    return 0 if plan.status == "exact" and report.ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
