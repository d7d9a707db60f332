"""The paper's example: the 30 × 30 × 20 cm ellipsoid rolled 1 m down a corridor 55 cm wide and
25 cm high, turning by 90°. Plans it, verifies it from first principles, and writes the
trajectory (JSON) and a picture (PNG).

Run: ``python examples/corridor.py [--task configs/corridor.yaml] [--out out/corridor]``.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from ompl_rolling.planning import RollingSetup
from ompl_rolling.task import load_task
from ompl_rolling.trajectory import save_figure_atomic, trajectory_document, write_json_atomic

ROOT = Path(__file__).resolve().parents[1]


def save_picture(task, plan, destination: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Ellipse

    R, t = plan.poses()
    fig, (top, trace) = plt.subplots(2, 1, figsize=(11, 7), gridspec_kw={"height_ratios": [1.1, 1]})
    bounds = task.world.bounds
    top.axhspan(bounds.y[1], bounds.y[1] + 0.05, color="0.7")
    top.axhspan(bounds.y[0] - 0.05, bounds.y[0], color="0.7")
    # The body's outline seen from above at a few instants, and the contact trace.
    axes = np.array(task.surface.semi_axes)
    for k in np.linspace(0, len(R) - 1, 9).astype(int):
        heading = math.atan2(R[k][1, 0], R[k][0, 0])
        top.add_patch(Ellipse(t[k][:2], 2 * axes[0], 2 * axes[1], angle=math.degrees(heading),
                              fill=False, color="C0", alpha=0.5))
    top.plot(plan.x[:, 0], plan.x[:, 1], "C1", lw=0.3)
    top.plot(*plan.x[0], "go")
    top.plot(*plan.x[-1], "rs")
    top.set(title=f"corridor seen from above: {plan.status}, rolled {plan.stats['rolled_length']:.1f} m in "
                  f"{plan.stats['maneuvers']} maneuvers", xlabel="x (m)", ylabel="y (m)", aspect="equal",
            ylim=(bounds.y[0] - 0.06, bounds.y[1] + 0.06))
    trace.plot(plan.s, np.degrees(np.arccos(np.clip(-task.surface.forms(plan.u).frame[:, 2, 2], -1, 1))), lw=0.5)
    trace.axhline(math.degrees(math.acos(0.742)), color="r", ls="--", lw=0.8, label="ceiling limit (≈42°)")
    trace.set(xlabel="rolled length (m)", ylabel="contact normal from short axis (°)",
              title="the contact stays near the pole: the object advances by loops")
    trace.legend(loc="upper right")
    fig.tight_layout()
    save_figure_atomic(fig, destination, dpi=100)
    plt.close(fig)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", type=Path, default=ROOT / "configs" / "corridor.yaml")
    parser.add_argument("--out", type=Path, default=Path("out/corridor"))
    parser.add_argument("--time", type=float, help="time limit (s), default: the task's")
    args = parser.parse_args(argv)

    task = load_task(args.task)
    plan = RollingSetup.from_task(task).solve(time=args.time or task.planner.time, seed=task.planner.seed)

    R, t = plan.poses()
    report = task.verify(R, t, plan.x)
    json_path = write_json_atomic(trajectory_document(plan, plan.segments, status=plan.status,
                                                      final_error=plan.final_error,
                                                      stats={k: v for k, v in plan.stats.items()}),
                                  args.out / "trajectory.json")
    png_path = args.out / "corridor.png"
    save_picture(task, plan, png_path)
    print(f"{plan.status}: position error {plan.final_error['position']:.2e} m, orientation error "
          f"{plan.final_error['orientation']:.2e} rad; rolled {plan.stats['rolled_length']:.1f} m in "
          f"{plan.stats['maneuvers']} maneuvers; planning {plan.stats['planning_time']:.1f} s")
    print(report.summary())
    print(f"wrote {json_path} and {png_path}")
    return 0 if (report.ok and plan.status == "exact") else 1


if __name__ == "__main__":
    raise SystemExit(main())
