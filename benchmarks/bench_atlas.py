"""Benchmark of chart switches: what a development pays for going over to other charts.

One physical motion rolled twice: a straight roll once round the body's z = 0 section (a closed
geodesic of an ellipsoid), started in the first chart of the atlas (poles on the ends of body x),
whose poles it crosses, so that it goes over to other charts and back, and started in the chart
with poles on body z, which has the whole section inside its domain and never switches. Both
end in the same state. For each (end state only, and with dense samples at the default spacing)
on a sphere (closed form), the paper's spheroid and a triaxial ellipsoid (the integrator):

- the median time of both, and the extra time of the switching one. This is more than the
  switches: near the first chart's poles, where the motion is before it switches, its chart
  coordinates change fast and the steps are shorter than on the other chart's equator;
- the switches' own cost: their number (chart changes in the dense samples) times the time of
  one (the kernel's switch and the restart of the integrator's rates, timed in a compiled loop),
  over the switching development's time. Target: at most 10 %.

Run: ``make bench`` (writes benchmarks/results/atlas.json and .md).
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from pathlib import Path

import numpy as np
from numba import njit

from ompl_rolling.geometry import _kernels
from ompl_rolling.geometry.atlas import transition
from ompl_rolling.geometry.development import develop
from ompl_rolling.geometry.surface import Ellipsoid, Sphere
from ompl_rolling.kinematics.rolling import dense_sample_spacing
from ompl_rolling.trajectory import write_json_atomic

BODIES = {"sphere": Sphere(0.1), "spheroid": Ellipsoid((0.15, 0.15, 0.10)), "triaxial": Ellipsoid((0.12, 0.09, 0.06))}
TARGET = 0.10


def section_length(a: float, b: float) -> float:
    t = np.linspace(0.0, 2 * math.pi, 200_001)
    return float(np.trapezoid(np.hypot(a * np.sin(t), b * np.cos(t)), t))


@njit
def _switches(kinds, charts, table, c, y, target, repeats):
    """``repeats`` switches of state y from chart c to chart ``target`` and the rates there."""
    D = np.empty((6, 3))
    rate = np.empty(_kernels.STATE_SIZE)
    total = 0.0
    for _ in range(repeats):
        _kernels.surface_derivs(kinds[c], charts[c], table[c, :4], y[0], y[1], D)
        _, y_new, _, _ = _kernels._rechart(kinds, charts, table, c, y, D, target, 0.0)
        _kernels._rates(kinds[target], charts[target], table[target, :4], y_new, 0.0, D, rate)
        total += y_new[0]
    return total


def switch_us(surface, repeats: int = 20_000) -> float:
    """Time (µs) of one switch: from the first chart, 0.05 rad from its pole, to the one with poles on z."""
    first = surface.atlas[0]
    y = np.array([0.05, 0.3, 0.2, 0.0, 0.0])
    args = (*first._atlas_args, 0, y, surface.with_poles_on(2).chart_index)
    _switches(*args, 10)
    t0 = time.perf_counter()
    _switches(*args, repeats)
    return 1e6 * (time.perf_counter() - t0) / repeats


def median_ms(fn, runs: int) -> float:
    fn()  # loads the kernels
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(times)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results/atlas.json"))
    parser.add_argument("--runs", type=int, default=200)
    args = parser.parse_args(argv)
    rows = []
    for name, surface in BODIES.items():
        first, equatorial = surface.atlas[0], surface.with_poles_on(2)
        u0 = np.array([1.0, 0.0])  # on the z = 0 section (u2 = 0), 1 rad from a pole of the first chart
        u1, psi1 = transition(first, equatorial, u0, 0.0)
        length = section_length(*surface.semi_axes[:2])
        for dense in (False, True):
            step = dense_sample_spacing(surface) if dense else None
            switching = develop(first, u0, 0.0, [0.0, 0.0], [0.0], [length], max_step=step)
            plain = develop(equatorial, u1, float(psi1), [0.0, 0.0], [0.0], [length], max_step=step)
            if dense:  # (its samples at the first chart's poles are of the others)
                assert len(set(plain.chart.tolist())) == 1 and len(set(switching.chart.tolist())) > 1
            end_a = first.point(switching.final_u)
            end_b = equatorial.point(plain.final_u)
            ms_switching = median_ms(lambda: develop(first, u0, 0.0, [0.0, 0.0], [0.0], [length], max_step=step),
                                     args.runs)
            ms_plain = median_ms(lambda: develop(equatorial, u1, float(psi1), [0.0, 0.0], [0.0], [length],
                                                 max_step=step), args.runs)
            switches = int(np.count_nonzero(np.diff(
                develop(first, u0, 0.0, [0.0, 0.0], [0.0], [length], max_step=dense_sample_spacing(surface)).chart)))
            one = switch_us(surface)
            rows.append({"body": name, "samples": "dense" if dense else "ends", "length_m": length,
                         "switching_ms": ms_switching, "no_switch_ms": ms_plain,
                         "extra": ms_switching / ms_plain - 1.0, "switches": switches, "switch_us": one,
                         "switch_share": switches * one * 1e-3 / ms_switching,
                         "end_point_difference_m": float(np.linalg.norm(end_a - end_b))})
    result = {"target_switch_share": TARGET, "runs": args.runs, "cases": rows,
              "met": all(r["switch_share"] <= TARGET for r in rows)}
    write_json_atomic(result, args.out)
    lines = ["| body | samples | length (m) | switching (ms) | no switch (ms) | extra | switches | one switch (µs) "
             "| switches' share | ends apart (m) |", "|---|---|---|---|---|---|---|---|---|---|"]
    lines += [f"| {r['body']} | {r['samples']} | {r['length_m']:.4f} | {r['switching_ms']:.3f} | "
              f"{r['no_switch_ms']:.3f} | {100 * r['extra']:+.1f} % | {r['switches']} | {r['switch_us']:.2f} | "
              f"{100 * r['switch_share']:.1f} % | {r['end_point_difference_m']:.1e} |" for r in rows]
    lines.append(f"\ntarget: switches cost at most {100 * TARGET:.0f} % of a development: "
                 f"{'met' if result['met'] else 'NOT met'}")
    args.out.with_suffix(".md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0 if result["met"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
