"""The benchmark's Markdown report and its plots, from the run records."""

from __future__ import annotations

import itertools
import math
from collections import defaultdict
from pathlib import Path

import numpy as np

from ..trajectory import save_figure_atomic, write_text_atomic


def _median(values) -> float:
    values = [v for v in values if v is not None and math.isfinite(v)]
    return float(np.median(values)) if values else math.nan


def _finite(x) -> bool:
    return x is not None and math.isfinite(x)


def _positive(x) -> bool:
    return x is not None and math.isfinite(x) and x > 0


def _fmt(x, spec=".3g") -> str:
    return "–" if x is None or not math.isfinite(x) else format(x, spec)


def summarize(records: list[dict]) -> list[dict]:
    """One row per task (set) and planner: counts of exact / approximate / failed runs,
    median times, the approximate runs' final errors, rolled length, maneuvers, checks."""
    cells = defaultdict(list)
    for r in records:
        cells[(r["group"], r["planner"])].append(r)
    rows = []
    for (group, planner), runs in cells.items():
        exact = [r for r in runs if r["exact_verified"]]
        approximate = [r for r in runs if r["status"] == "approximate"]
        rows.append({
            "task": group, "planner": planner, "runs": len(runs), "exact": len(exact),
            "approximate": len(approximate),
            "failed": sum(r["status"] in ("none", "error") for r in runs),
            # a motion that failed the verifier's rolling or collision checks, or an exact status
            # it did not confirm: must never happen
            "unverified": sum((r["status"] in ("exact", "approximate") and not r["verified"])
                              or (r["status"] == "exact" and not r["exact_verified"]) for r in runs),
            "median_time": _median([r["planning_time"] for r in runs]),
            "median_time_exact": _median([r["planning_time"] for r in exact]),
            "median_wall_time": _median([r.get("wall_time") for r in runs]),
            "approx_position_error": _median([r["position_error"] for r in approximate]),
            "approx_orientation_error": _median([r["orientation_error"] for r in approximate]),
            "rolled_length": _median([r["rolled_length"] for r in exact]),
            # Of every exact run, or none (a sweep resumed from runs journaled before timing).
            "execution_time": _median([r.get("execution_time") for r in exact])
            if all(_finite(r.get("execution_time")) for r in exact) else math.nan,
            "efficiency": _median([r["rolled_length"] / r["reference_length"] for r in exact
                                   if _positive(r.get("reference_length"))]),
            "lower_bound": _median([r.get("lower_bound") for r in runs]),
            "maneuvers": _median([r["maneuvers"] for r in exact]),
            "corners": _median([r.get("corners") for r in exact]),
            "collision_checks": _median([r["collision_checks"] for r in runs]),
        })
    order = {p: i for i, p in enumerate(dict.fromkeys(r["planner"] for r in records))}
    return sorted(rows, key=lambda row: (row["task"], order[row["planner"]]))


def markdown_table(rows: list[dict]) -> str:
    head = ("| task | planner | exact | approx. | failed | median time (s) | median time, exact (s) | median wall (s) "
            "| approx.: median position error (m) | approx.: median orientation error (rad) "
            "| rolled length, exact (m) | execution, exact (s) | lower bound (m) | efficiency | maneuvers | corners | collision checks |")
    lines = [head, "|" + "---|" * head.count(" | ") + "---|"]
    for r in rows:
        lines.append(
            f"| {r['task']} | {r['planner']} | {r['exact']}/{r['runs']} | {r['approximate']} | {r['failed']} "
            f"| {_fmt(r['median_time'], '.2f')} | {_fmt(r['median_time_exact'], '.2f')} "
            f"| {_fmt(r['median_wall_time'], '.2f')} "
            f"| {_fmt(r['approx_position_error'])} | {_fmt(r['approx_orientation_error'])} "
            f"| {_fmt(r['rolled_length'], '.2f')} | {_fmt(r['execution_time'], '.1f')} | {_fmt(r['lower_bound'], '.2f')} | {_fmt(r['efficiency'], '.2f')} "
            f"| {_fmt(r['maneuvers'], '.0f')} "
            f"| {_fmt(r['corners'], '.0f')} | {_fmt(r['collision_checks'], '.0f')} |")
    return "\n".join(lines)


def write_report(records: list[dict], folder: Path, *, title: str, command: str, elapsed: float,
                 database: Path | None) -> Path:
    """``folder/report.md`` and its plots (``success_vs_time.png``, ``errors.png``,
    ``rolled_length.png``, ``rolled_length_vs_time.png``)."""
    rows = summarize(records)
    plots = _plots(records, folder)
    unverified = sum(r["unverified"] for r in rows)
    errors = [r for r in records if r["status"] == "error"]
    text = [f"# {title}", "",
            f"Command: `{command}`  ",
            f"{len(records)} runs in {elapsed / 60:.1f} min."
            + (f" Database (Planner Arena format): `{database.name}`." if database else ""), "",
            "A run is **exact** when its final errors are within the task's tolerance and the independent "
            "verifier (rigid-body poses: resting, no slip, no spin, dense sampling, obstacles, start and goal) "
            "accepts the whole motion. Approximate runs are counted apart, with the median of their final "
            "errors. Times are planning times; rolled length, execution time, maneuvers and corners (heading jumps of the plane "
            "path, where a robot must stop) are medians over the exact runs. **Efficiency** is rolled length / "
            "(plane distance + smallest half-width of the body × rotation angle from start to goal): 1 is the "
            "reference of translating and turning one after the other (a plan that does both at once can score "
            "below 1). The **lower bound** max(plane distance, smallest radius of curvature × rotation angle) "
            "is one no plan can beat: the body turns at most 1 / radius per metre rolled. **Execution** is the "
            "time a robot takes to roll the motion on its fastest profile within the task's execution limits "
            f"({_limits_text()} when a task gives none), stopping at every corner. **Wall** is the "
            "whole run in its worker: planning, and " + _rest_of_wall_time(records) + ".", "",
            markdown_table(rows), "",
            f"Motions that failed the verifier's rolling or collision checks: {unverified}.", ""]
    if errors:
        text += ["Runs that raised:", ""] + [f"- {r['task']} / {r['planner']} / run {r['run']}: {r['reason']}"
                                             for r in errors] + [""]
    text += [f"![{name}]({name})" for name in plots]
    return write_text_atomic("\n".join(text) + "\n", folder / "report.md")


def _rest_of_wall_time(records: list[dict]) -> str:
    """What a run's wall time holds besides planning, with the medians over the runs."""
    def total(key):
        return sum(v for r in records if _finite(v := r.get(key)))
    walls = [r for r in records if _finite(r.get("wall_time"))]
    setup, verify, timing = total("setup_time"), total("verify_time"), total("timing_time")
    rest = sum(r["wall_time"] - r["planning_time"] for r in walls) - setup - verify - timing
    return (f"over all {len(walls)} runs: {setup:.1f} s loading tasks and building their setups (the first run "
            f"of a task in each worker), {verify:.1f} s verifying the motions, {timing:.1f} s timing them, and "
            f"{max(rest, 0.0):.1f} s in OMPL's Benchmark bookkeeping and the handing over of results")


def _limits_text() -> str:
    from ..kinematics.timing import DEFAULT_EXECUTION_LIMITS as d
    return (f"{d.max_speed:g} m/s and {d.max_accel:g} m/s² for the contact, {d.max_angular_speed:g} rad/s and "
            f"{d.max_angular_accel:g} rad/s² for the body")


def _plots(records: list[dict], folder: Path) -> list[str]:
    from matplotlib.figure import Figure

    planners = list(dict.fromkeys(r["planner"] for r in records))
    groups = sorted({r["group"] for r in records})
    colors = {p: f"C{i % 10}" for i, p in enumerate(planners)}
    names = []

    # Success vs time: the fraction of runs exact within t seconds, per task.
    columns = min(3, len(groups))
    rows = math.ceil(len(groups) / columns)
    fig = Figure(figsize=(4.2 * columns, 3.2 * rows), layout="constrained")
    for k, group in enumerate(groups):
        ax = fig.add_subplot(rows, columns, k + 1)
        runs = [r for r in records if r["group"] == group]
        limit = max(r["time_limit"] for r in runs)
        for p in planners:
            mine = [r for r in runs if r["planner"] == p]
            if not mine:
                continue
            times = np.sort([r["planning_time"] for r in mine if r["exact_verified"]])
            t = np.concatenate([[0.0], times, [limit]])
            fraction = np.concatenate([[0.0], np.arange(1, len(times) + 1), [len(times)]]) / len(mine)
            ax.step(t, fraction, where="post", color=colors[p], label=p)
        ax.set(title=group, xlabel="planning time (s)", ylabel="exact runs", ylim=(-0.03, 1.03), xlim=(0, limit))
    fig.axes[0].legend(fontsize="small")
    names.append(save_figure_atomic(fig, folder / "success_vs_time.png", dpi=100).name)

    # Final errors of every run that produced a motion, per planner (log scale); a marker per task.
    fig = Figure(figsize=(11, 4), layout="constrained")
    markers = dict(zip(groups, itertools.cycle("os^vDPX*h<>p")))
    for k, (key, label) in enumerate((("position_error", "final position error (m)"),
                                      ("orientation_error", "final orientation error (rad)"))):
        ax = fig.add_subplot(1, 2, k + 1)
        for i, p in enumerate(planners):
            for j, g in enumerate(groups):
                values = [r[key] for r in records if r["planner"] == p and r["group"] == g and r[key] is not None
                          and r["status"] != "none"]
                values = np.maximum(values, 1e-12)
                jitter = np.random.default_rng(i * len(groups) + j).uniform(-0.2, 0.2, len(values))  # reproducible
                ax.scatter(i + jitter, values, s=10, color=colors[p], marker=markers[g], alpha=0.6)
        if k == 0:
            for g in groups:
                ax.scatter([], [], s=14, color="0.4", marker=markers[g], label=g)
        ax.axhline(1e-3, color="k", ls="--", lw=0.8, label="1e-3, the suite's tolerance")
        ax.set(yscale="log", ylabel=label, xticks=range(len(planners)))
        ax.set_xticklabels(planners, rotation=30, ha="right", fontsize="small")
        ax.legend(fontsize="small")
    names.append(save_figure_atomic(fig, folder / "errors.png", dpi=100).name)

    # Rolled length of the exact runs, per task and planner.
    fig = Figure(figsize=(11, 4), layout="constrained")
    ax = fig.add_subplot(1, 1, 1)
    width = 0.8 / max(1, len(planners))
    for i, p in enumerate(planners):
        data = [[r["rolled_length"] for r in records if r["group"] == g and r["planner"] == p and r["exact_verified"]]
                for g in groups]
        positions = [j + (i - (len(planners) - 1) / 2) * width for j in range(len(groups))]
        kept = [(x, d) for x, d in zip(positions, data) if d]
        if kept:
            parts = ax.boxplot([d for _, d in kept], positions=[x for x, _ in kept], widths=0.9 * width,
                               patch_artist=True, manage_ticks=False)
            for box in parts["boxes"]:
                box.set(facecolor=colors[p], alpha=0.6)
        ax.plot([], [], color=colors[p], lw=6, alpha=0.6, label=p)
    ax.set(yscale="log", ylabel="rolled length of exact runs (m)", xticks=range(len(groups)))
    ax.set_xticklabels(groups, rotation=15)
    ax.legend(fontsize="small")
    names.append(save_figure_atomic(fig, folder / "rolled_length.png", dpi=100).name)

    # The anytime optimization: rolled length of the best plan so far against planning time.
    histories = [r for r in records if r.get("cost_history") and r["exact_verified"]]
    if histories:
        fig = Figure(figsize=(4.2 * columns, 3.2 * rows), layout="constrained")
        for k, group in enumerate(groups):
            ax = fig.add_subplot(rows, columns, k + 1)
            for p in planners:
                for j, r in enumerate(r for r in histories if r["group"] == group and r["planner"] == p):
                    t, cost = np.array(r["cost_history"], dtype=float).T
                    t = np.append(t, r["planning_time"])
                    cost = np.append(cost, cost[-1])
                    ax.step(t, cost, where="post", color=colors[p], alpha=0.6, lw=1, label=p if j == 0 else None)
            ax.set(title=group, xlabel="planning time (s)", ylabel="rolled length (m)", yscale="log")
        for ax in fig.axes:
            if ax.get_legend_handles_labels()[0]:
                ax.legend(fontsize="small")
                break
        names.append(save_figure_atomic(fig, folder / "rolled_length_vs_time.png", dpi=100).name)
    return names
