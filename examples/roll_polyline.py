"""Roll the paper's spheroid around a closed geodesic loop, verify it, save it.

The spheroid (principal axes 30, 30, 20 cm) rests on its short-axis pole. The
contact traces a geodesic triangle from the pole five times: each loop
brings the contact back to the pole, turns the body by the holonomy (the
integral of the Gaussian curvature enclosed, Gauss–Bonnet) and moves it a little.
The motion is checked from first principles (resting, no slip, no spin), and
written as a trajectory JSON and a picture.

Run: ``python examples/roll_polyline.py --out out/demo``.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

import ompl_rolling as orl
from ompl_rolling.trajectory import save_figure_atomic, trajectory_document, write_json_atomic


def loop_segments(surface, base, side: float, loops: int):
    """Plane segments whose development is a geodesic triangle at ``base`` (two sides of
    length ``side`` at a right angle, closed by a third geodesic), repeated ``loops`` times."""
    corners = [base] + [orl.exp_map(surface, base, beta, side).end for beta in (0.0, math.pi / 2)]
    segments, psi = [], 0.0
    for _ in range(loops):
        for a, b in zip(corners, corners[1:] + corners[:1]):
            g = orl.log_map(surface, a, b)
            segments.append([orl.plane_heading(g.direction, psi), g.length])
            psi += g.holonomy
    return np.array(segments)


def save_picture(path: orl.RolledPath, destination: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(10, 4.5))
    ax = fig.add_subplot(1, 2, 1)
    ax.plot(path.x[:, 0] * 100, path.x[:, 1] * 100, lw=1)
    ax.plot(*path.x[0] * 100, "go", label="start")
    ax.plot(*path.x[-1] * 100, "rs", label="end")
    ax.set(title="contact on the plane", xlabel="x (cm)", ylabel="y (cm)", aspect="equal")
    ax.legend()
    # The contact trace on the object, projected on the body x-y plane.
    ax2 = fig.add_subplot(1, 2, 2)
    p = path.contact_points() * 100  # (each sample in its chart: near a chart's pole, another one)
    outline = np.linspace(0, 2 * math.pi, 200)
    a, b = path.surface.semi_axes[0] * 100, path.surface.semi_axes[1] * 100
    ax2.plot(a * np.cos(outline), b * np.sin(outline), color="0.6", lw=1, label="outline")
    ax2.plot(p[:, 0], p[:, 1], "C1", lw=1.5, label="contact trace")
    ax2.plot(p[0, 0], p[0, 1], "go")
    ax2.set(title="contact on the object (projected on body x-y)", xlabel="body x (cm)",
            ylabel="body y (cm)", aspect="equal")
    ax2.legend(loc="upper right")
    fig.tight_layout()
    save_figure_atomic(fig, destination, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/demo"), help="output folder")
    parser.add_argument("--loops", type=int, default=5)
    args = parser.parse_args(argv)

    spheroid = orl.Ellipsoid((0.15, 0.15, 0.10))
    pole = spheroid.support_chart([0.0, 0.0, -1.0])
    start = orl.RollingState.of(pole, [0.0, 0.0], 0.0)
    segments = loop_segments(spheroid, pole, side=0.06, loops=args.loops)
    path = orl.roll_polyline(spheroid, start, segments)

    R, t = path.poses()
    report = orl.verify_trajectory(orl.body_of(spheroid), R, t, path.x)
    yaw = orl.rotation_angle(R[0], R[-1])
    document = trajectory_document(path, segments, status="exact" if report.ok else "unverified",
                                   stats={"rolled_length": float(path.s[-1]), "maneuvers": args.loops})
    json_path = write_json_atomic(document, args.out / "trajectory.json")
    png_path = args.out / "roll.png"
    save_picture(path, png_path)

    print(f"rolled {path.s[-1]:.3f} m in {len(segments)} geodesic segments ({args.loops} loops)")
    print(f"contact back at the pole to {np.linalg.norm(spheroid.point(path.u[-1]) - spheroid.point(pole)):.1e} m; "
          f"body turned by {yaw:.6f} rad, moved {np.linalg.norm(path.x[-1] - path.x[0]) * 1000:.2f} mm")
    print(report.summary())
    print(f"wrote {json_path} and {png_path}")
    return 0 if report.ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
