"""Write the benchmark's free-space task set: 20 random start/goal pairs per object.

    python benchmarks/make_free_space_tasks.py [--out configs/bench/free_space] [--pairs 20] [--seed 2026]

Each task: the object resting in a uniformly random orientation at a random contact
in the middle of a 2 × 2 m plane, the goal 0.2–0.6 m away in another random orientation.
The files are committed; this script documents (and reproduces) how they were drawn.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
OBJECTS = {
    "sphere": "{shape: sphere, radius: 0.1}",
    "spheroid": "{shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}",  # the paper's object
}


def random_quaternion(rng) -> list[float]:
    """Uniform on SO(3) (x, y, z, w)."""
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    return [round(float(v), 7) for v in (q if q[3] >= 0 else -q)]


def task_text(obj: str, rng, index: int) -> str:
    start = rng.uniform(-0.4, 0.4, 2)
    heading, distance = rng.uniform(-np.pi, np.pi), rng.uniform(0.2, 0.6)
    goal = start + distance * np.array([np.cos(heading), np.sin(heading)])
    fmt = lambda v: "[" + ", ".join(f"{x:.4f}" for x in v) + "]"  # noqa: E731
    return (f"# Free-space pair {index} (benchmarks/make_free_space_tasks.py): {distance:.2f} m apart.\n"
            f"object: {obj}\n"
            "workspace: {bounds: {x: [-1.0, 1.0], y: [-1.0, 1.0]}}\n"
            f"start: {{orientation: {random_quaternion(rng)}, contact: {fmt(start)}}}\n"
            f"goal: {{orientation: {random_quaternion(rng)}, contact: {fmt(goal)}}}\n"
            "tolerance: {position: 1.0e-3, orientation: 1.0e-3}\n"
            f"planner: {{global: RRTConnect, time: 4.0, seed: {index + 1}}}\n")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "configs" / "bench" / "free_space")
    parser.add_argument("--pairs", type=int, default=20)
    parser.add_argument("--seed", type=int, default=2026)
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    for k, (name, obj) in enumerate(OBJECTS.items()):
        rng = np.random.default_rng([args.seed, k])
        for i in range(args.pairs):
            (args.out / f"free_{name}_{i:02d}.yaml").write_text(task_text(obj, rng, i))
    print(f"wrote {len(OBJECTS) * args.pairs} tasks to {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
