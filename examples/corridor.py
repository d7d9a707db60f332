"""The paper's example: the 30 × 30 × 20 cm ellipsoid rolled 1 m down a corridor 55 cm wide and
25 cm high, turning by 90°. Plans it, verifies it from first principles, and writes the
trajectory (JSON), a summary picture (PNG) and an animation (GIF).

Run: ``python examples/corridor.py [--task configs/corridor.yaml] [--out out/corridor]``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ompl_rolling.planning import RollingSetup
from ompl_rolling.task import load_task
from ompl_rolling.visualize import animate, save_summary

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", type=Path, default=ROOT / "configs" / "corridor.yaml")
    parser.add_argument("--out", type=Path, default=Path("out/corridor"))
    parser.add_argument("--time", type=float, help="time limit (s), default: the task's")
    parser.add_argument("--no-animation", action="store_true", help="skip the GIF (about 10 s)")
    args = parser.parse_args(argv)

    task = load_task(args.task)
    plan = RollingSetup.from_task(task).solve(time=args.time or task.planner.time, seed=task.planner.seed)

    R, t = plan.poses()
    report = task.verify(R, t, plan.x)
    json_path = plan.save(args.out / "trajectory.json")
    png_path = save_summary(task, plan, args.out / "corridor.png")
    gif_path = animate(task, plan, args.out / "corridor.gif") if not args.no_animation else None
    print(plan.summary())
    print(report.summary())
    print(f"wrote {json_path}, {png_path}" + (f" and {gif_path}" if gif_path else ""))
    return 0 if (report.ok and plan.status == "exact") else 1


if __name__ == "__main__":
    raise SystemExit(main())
