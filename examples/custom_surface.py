"""Plan the rolling of a user-defined object: an egg given by a chart, past two boxes.

The egg is a surface of revolution about its body z axis, written as a plain function of the
chart coordinates (u1 from the top pole to the bottom one, u2 round the axis), with its
chart domain: the two poles, where the chart is singular, are left out. The package
differentiates the chart numerically; the planner rolls the egg from lying on one side to
lying on the other, turned by 90° and moved 0.5 m, between two boxes. The motion is then
checked from first principles with a verifier body built from the chart's points alone
(``body_of(surface)``, a :class:`~ompl_rolling.verification.bodies.ChartBody`): resting, no
slip, no spin, sampling, obstacles, start and goal.

Run: ``python examples/custom_surface.py [--out out/custom_surface] [--time 30]``.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from ompl_rolling.geometry.surface import ChartDomain, ParametricSurface
from ompl_rolling.kinematics.pose import contact_state
from ompl_rolling.kinematics.rolling import RollingState
from ompl_rolling.planning import RollingSetup
from ompl_rolling.trajectory import trajectory_document, write_json_atomic
from ompl_rolling.verification import body_of, verify_trajectory
from ompl_rolling.world import Box, PlaneBounds, World

RADIUS = 0.09  # m, radius of the widest circle (before the asymmetry)
HALF_LENGTH = 0.12  # m, from the centre to either pole
ASYMMETRY = 0.2  # fattens the top half and thins the bottom one; small enough to stay convex


def egg(u1, u2):
    """Body point of chart coordinates (u1, u2): u1 ∈ (0, π) from the top pole, u2 round the axis.

    Oriented so that the derivative in u1 crossed with the derivative in u2 points outwards.
    """
    r = RADIUS * math.sin(u1) * (1.0 + ASYMMETRY * math.cos(u1))
    return (r * math.cos(u2), r * math.sin(u2), HALF_LENGTH * math.cos(u1))


#: Poles excluded (0.02 rad around each); u2 is an angle.
EGG_DOMAIN = ChartDomain((0.02, -math.pi), (math.pi - 0.02, math.pi), (False, True))


def lying_on_side(side: float, yaw: float) -> np.ndarray:
    """Orientation (body to world) of the egg lying with body +x (side = +1) or −x (side = −1)
    down, then turned by ``yaw`` about the vertical."""
    c, s = math.cos(yaw), math.sin(yaw)
    yaw_matrix = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    # Rotation about world y by side · 90°: body x goes to world −z for side = +1.
    tilt = np.array([[0.0, 0.0, side], [0.0, 1.0, 0.0], [-side, 0.0, 0.0]])
    return yaw_matrix @ tilt


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/custom_surface"), help="output folder")
    parser.add_argument("--time", type=float, default=30.0, help="planning time limit (s)")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args(argv)

    began = time.perf_counter()
    surface = ParametricSurface(egg, EGG_DOMAIN, name="egg")
    boxes = [Box((0.25, 0.26, 0.1), (0.12, 0.12, 0.2), 0.0, name="left box"),
             Box((0.3, -0.27, 0.15), (0.14, 0.12, 0.3), 0.4, name="right box")]
    world = World(surface, boxes, PlaneBounds((-0.2, 0.7), (-0.4, 0.4)))
    R_start, R_goal = lying_on_side(+1.0, 0.0), lying_on_side(-1.0, math.pi / 2)
    start_xy, goal_xy = np.array([0.0, 0.0]), np.array([0.5, 0.0])
    start = RollingState.of(*contact_state(surface, R_start, start_xy))
    goal = RollingState.of(*contact_state(surface, R_goal, goal_xy))

    setup = RollingSetup(surface, world)
    setup.set_start_and_goal(start, goal)
    setup.set_planner("RRTConnect")
    ready = time.perf_counter()
    plan = setup.solve(time=args.time, seed=args.seed)

    R, t = plan.poses()
    body = body_of(surface)
    report = verify_trajectory(body, R, t, plan.x, obstacles=world, start=(R_start, start_xy),
                               goal=(R_goal, goal_xy))
    json_path = write_json_atomic(trajectory_document(plan, plan.segments, status=plan.status,
                                                      final_error=plan.final_error),
                                  args.out / "trajectory.json")
    done = time.perf_counter()

    print(f"egg {2 * HALF_LENGTH * 100:.0f} cm long (size {surface.size:.4f} m), verifier body {body!r}")
    print(f"{plan.status}: position error {plan.final_error['position']:.2e} m, orientation error "
          f"{plan.final_error['orientation']:.2e} rad; rolled {plan.stats['rolled_length']:.2f} m in "
          f"{plan.stats['maneuvers']} maneuvers, {len(plan.s)} samples; {plan.reason}".rstrip("; "))
    print(f"compile and set-up {ready - began:.1f} s, planning {plan.stats['planning_time']:.1f} s, "
          f"verification and output {done - ready - plan.stats['planning_time']:.1f} s")
    print(report.summary())
    print(f"wrote {json_path}")
    return 0 if (report.ok and plan.status == "exact") else 1


if __name__ == "__main__":
    raise SystemExit(main())
