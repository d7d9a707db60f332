"""Command line: ``ompl-rolling plan | verify | animate | bench | info | schema`` (``--help`` on each).

Exit codes: 0 success; 1 a trajectory that fails verification (``bench``: a motion that
failed the verifier, or a run that raised); 2 bad input (one line naming the field and the
value); 3 planning stopped before the goal (time limit or Ctrl-C: the best trajectory is still
written, marked approximate), or a benchmark interrupted (the finished runs are written).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_APPROXIMATE = 0, 1, 2, 3


def _info(args) -> int:
    from importlib.metadata import PackageNotFoundError, version

    import numba
    import numpy

    from . import __version__, kernel_cache
    try:
        ompl_version = version("ompl")
    except PackageNotFoundError:
        ompl_version = "not installed"
    print(f"ompl_rolling {__version__}")
    print("surfaces: sphere, ellipsoid (triaxial), parametric (user chart, compiled with numba)")
    try:
        from .planning import available_global_planners
        print(f"global planners: {', '.join(available_global_planners())}")
    except ImportError as exc:
        print(f"global planners: unavailable ({exc})")
    try:
        from .benchmark import compared_planners
        print(f"compared planners (bench --planners): {', '.join(compared_planners())}")
    except ImportError as exc:
        print(f"compared planners: unavailable ({exc})")
    print(f"numpy {numpy.__version__}, numba {numba.__version__}, ompl {ompl_version}")
    if args.warm:
        kernel_cache.ensure_warm()
    state = "warm" if kernel_cache.is_warm() else "not compiled yet (the first plan compiles; or run `ompl-rolling info --warm`)"
    print(f"kernel cache: {', '.join(map(str, kernel_cache.cache_folders()))}: {state}")
    return EXIT_OK


def _schema(args) -> int:
    from .task_format import json_schema
    print(json.dumps(json_schema(), indent=2, ensure_ascii=False))
    return EXIT_OK


def _plan(args) -> int:
    import dataclasses
    import math
    import os

    from .errors import InvalidInputError
    from .task import MAX_SEED

    # Bad values fail at once, before anything is compiled (numba: seconds in load_task, more in
    # the setup). The task's planner name and seed are checked by load_task before anything else.
    if args.time is not None and not (math.isfinite(args.time) and args.time > 0):
        raise InvalidInputError("--time", args.time, "expected a finite number of seconds > 0")
    if args.seed is not None and not 0 <= args.seed <= MAX_SEED:
        raise InvalidInputError("--seed", args.seed, "expected an integer from 0 to 2**64 - 1")
    if args.max_step is not None and not (math.isfinite(args.max_step) and args.max_step > 0):
        raise InvalidInputError("--max-step", args.max_step, "expected a positive length in metres")
    from .kinematics.timing import DEFAULT_EXECUTION_LIMITS, LIMIT_FIELDS, check_limit
    limits_given = {name: getattr(args, name) for name in LIMIT_FIELDS if getattr(args, name) is not None}
    for name, value in limits_given.items():
        check_limit("--" + name.replace("_", "-"), value)
    from .trajectory import TRAJECTORY_SUFFIXES, trajectory_stem, trajectory_suffix
    from .visualize import FIGURE_SUFFIXES

    if trajectory_suffix(args.out) is None:
        raise InvalidInputError("--out", str(args.out), f"expected a trajectory file: {', '.join(TRAJECTORY_SUFFIXES)}")
    figure = None if args.no_figure else (args.figure or Path(str(trajectory_stem(args.out)) + ".summary.png"))
    if figure is not None and figure.suffix.lower() not in FIGURE_SUFFIXES:
        raise InvalidInputError("--figure", str(figure), f"expected {', '.join(FIGURE_SUFFIXES)} "
                                "(animations: ompl-rolling animate)")
    for field, out in (("--out", args.out), ("--figure", figure)):
        if out is None:
            continue
        if out.is_dir():
            raise InvalidInputError(field, str(out), "expected a file to write, not a folder")
        folder = out.parent
        while not folder.exists() and folder != folder.parent:  # the folders to create, then one that exists
            folder = folder.parent
        if not folder.is_dir() or not os.access(folder, os.W_OK | os.X_OK):
            raise InvalidInputError(field, str(out), f"cannot write there: {folder} is not a writable folder")

    from .kernel_cache import ensure_warm
    from .planning import RollingSetup
    from .planning.planner import check_global_planner
    from .task import load_task

    if args.planner is not None:
        check_global_planner(args.planner, "--planner")
    ensure_warm(quiet=args.quiet or args.json)
    task = load_task(args.task)
    limits = dataclasses.replace(task.execution or DEFAULT_EXECUTION_LIMITS, **limits_given)
    if args.max_step is not None:  # the samples' spacing: the task's, or at most the format's 1 mm
        task = dataclasses.replace(task, planner=dataclasses.replace(task.planner, max_step=args.max_step))
    time_limit = args.time if args.time is not None else task.planner.time
    seed = args.seed if args.seed is not None else task.planner.seed
    global_planner = args.planner or task.planner.global_planner
    setup = RollingSetup.from_task(task, global_planner=global_planner)
    if not args.quiet:
        print(f"planning {args.task} with {global_planner} for at most {time_limit:g} s (seed {seed})",
              file=sys.stderr, flush=True)
    # Ctrl-C while solving stops the planning like the time limit (reason "interrupted"): the
    # best trajectory is still written, and the exit code is 3.
    with _PlanProgress(disable=args.quiet or args.json) as progress:
        plan = setup.solve(time=time_limit, seed=seed, progress=progress)
    from .errors import NumericalFailure
    try:
        plan = plan.timed(limits)
    except NumericalFailure as err:  # the motion is still worth writing, untimed
        print(f"ompl-rolling: warning: the samples are not timed: {err}", file=sys.stderr)
    plan.save(args.out)
    if figure is not None:
        from .visualize import save_summary
        save_summary(task, plan, figure)
    rejected = plan.stats.get("rejected_local_plans", {})
    if args.json:
        from .trajectory import jsonable
        print(json.dumps(jsonable({
            "status": plan.status, "final_error": plan.final_error, "rolled_length": plan.stats["rolled_length"],
            "maneuvers": plan.stats["maneuvers"], "planning_time": plan.stats["planning_time"],
            "execution_time": plan.stats.get("execution_time"), "execution_limits": plan.stats.get("execution_limits"),
            "local_plans": plan.stats.get("local_plans"), "rejected_local_plans": rejected,
            "out": str(args.out), "figure": str(figure) if figure else None, "reason": plan.reason})))
    elif not args.quiet:
        print(plan.summary())
        if rejected:
            print(f"local plans: {plan.stats.get('local_plans')} accepted, {sum(rejected.values())} rejected ("
                  + ", ".join(f"{kind} {count}" for kind, count in rejected.items()) + ")")
        print(f"wrote {args.out}" + (f" and {figure}" if figure else ""))
    return EXIT_OK if plan.status == "exact" else EXIT_APPROXIMATE


class _PlanProgress:
    """A progress bar of a solve: the direct search, how far along γ the steering is (local
    plans, rolled length), then the shortening."""

    def __init__(self, disable: bool):
        self.disable = disable
        self.bar = None

    def __enter__(self):
        if not self.disable:
            from tqdm import tqdm
            self.bar = tqdm(total=1, desc="planning γ", unit="", file=sys.stderr, leave=False,
                            bar_format="{desc} {percentage:3.0f}%|{bar}| {elapsed}{postfix}")
        return self if self.bar is not None else None

    def __call__(self, event: dict) -> None:
        bar = self.bar
        if event["stage"] == "direct":
            bar.set_description("direct connection")
        elif event["stage"] == "optimizing":
            bar.set_description("shortening")
            bar.set_postfix_str(f"{event['rolled']:.2f} m rolled", refresh=False)
        elif event["stage"] == "global":
            bar.set_description("planning γ" + (f" (replan {event['replans']})" if event["replans"] else ""))
        else:
            bar.set_description("steering along γ")
            bar.total = event["of"] - 1
            bar.n = event["gamma"]
            bar.set_postfix_str(f"{event['local_plans']} local plans, {event['rolled']:.2f} m rolled", refresh=False)
        bar.refresh()

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.close()


def _verify(args) -> int:
    from .kernel_cache import ensure_warm
    from .task import load_task
    from .trajectory import check_same_object, read_trajectory

    trajectory = read_trajectory(args.trajectory)  # first: it is quick, the task's checks compile
    ensure_warm(quiet=args.quiet or args.json)
    task = load_task(args.task)
    check_same_object(trajectory, task.surface)
    trajectory = trajectory.with_contacts(task.surface)  # a trajectory made elsewhere may have poses alone
    report = task.verify(trajectory.R, trajectory.t, trajectory.contact)
    if args.json:
        print(json.dumps({"ok": report.ok, "failures": report.failures_at(trajectory.s)}))
    elif not args.quiet:
        print(report.summary(trajectory.s))
    return EXIT_OK if report.ok else EXIT_FAILED


def _animate(args) -> int:
    from tqdm import tqdm

    from .errors import InvalidInputError
    from .task import load_task
    from .trajectory import read_trajectory
    from .visualize import ANIMATION_SUFFIXES, OUTPUT_SUFFIXES, PAGE_SUFFIXES, SCENE_SUFFIXES, render

    suffix = args.output.suffix.lower()
    least_frames = 0 if suffix in SCENE_SUFFIXES + PAGE_SUFFIXES else 1  # a scene may have no snapshots
    if args.fps is not None and not args.fps > 0:
        raise InvalidInputError("--fps", args.fps, "expected a positive number")
    if args.frames is not None and not args.frames >= least_frames:
        raise InvalidInputError("--frames", args.frames, f"expected an integer ≥ {least_frames}")
    if suffix not in OUTPUT_SUFFIXES:
        raise InvalidInputError("--output", str(args.output), "expected " + ", ".join(OUTPUT_SUFFIXES))
    if args.fps is not None and suffix not in ANIMATION_SUFFIXES:
        raise InvalidInputError("--fps", args.fps, f"only for animations ({', '.join(ANIMATION_SUFFIXES)})")
    if args.frames is not None and suffix not in ANIMATION_SUFFIXES + SCENE_SUFFIXES + PAGE_SUFFIXES:
        raise InvalidInputError("--frames", args.frames, "only for animations, 3-D scenes and pages")
    if args.task is not None:
        from .kernel_cache import ensure_warm
        ensure_warm(quiet=args.quiet or args.json)
    task = load_task(args.task) if args.task is not None else None
    trajectory = read_trajectory(args.trajectory)
    options = {k: v for k, v in (("frames", args.frames), ("fps", args.fps)) if v is not None}
    bar = None
    if not (args.quiet or args.json) and suffix in ANIMATION_SUFFIXES:  # the only renderings made frame by frame
        bar = tqdm(unit="frame", desc="rendering", file=sys.stderr, leave=False)

    def progress(done, total):
        bar.total = total
        bar.update(done - bar.n)

    try:
        written = render(task, trajectory, args.output, progress=progress if bar is not None else None, **options)
    finally:
        if bar is not None:
            bar.close()
    if args.json:
        print(json.dumps({"out": str(written), "bytes": written.stat().st_size}))
    elif not args.quiet:
        print(f"wrote {written} ({written.stat().st_size / 1e6:.1f} MB)")
    return EXIT_OK


def _bench(args) -> int:
    from tqdm import tqdm

    from .benchmark import check_planner_names, compared_planners, journal, run_benchmark, task_specs
    from .benchmark.report import markdown_table
    from .benchmark.runner import check_run_options
    from .errors import InvalidInputError
    from .trajectory import jsonable

    check_run_options(args.jobs, args.backend)
    if args.scheduler is not None and args.backend != "dask":
        raise InvalidInputError("--scheduler", args.scheduler, "needs --backend dask")
    if args.resume is not None:
        given = [name for name, value in (("tasks", args.tasks), ("--out", args.out), ("--planners", args.planners),
                                          ("--runs", args.runs), ("--set-runs", args.set_runs), ("--time", args.time))
                 if value not in (None, [])]
        if given:
            raise InvalidInputError(given[0], getattr(args, given[0].lstrip("-").replace("-", "_")),
                                    "not with --resume: the sweep's own are used")
        out = args.resume
        specs, command = journal.read_sweep(out)
        command += " (resumed)"
    else:
        if not args.tasks:
            raise InvalidInputError("tasks", [], "give task files or folders (or --resume DIR)")
        planners = check_planner_names(args.planners.split(",")) if args.planners else list(compared_planners())
        out = args.out or Path("out/bench")
        specs = task_specs(args.tasks, planners, runs=2 if args.runs is None else args.runs,
                           set_runs=1 if args.set_runs is None else args.set_runs, time_limit=args.time)
        command = "ompl-rolling " + " ".join(sys.argv[1:])
    from .kernel_cache import ensure_warm
    ensure_warm(quiet=args.quiet or args.json)  # once here, not in every worker
    bar = tqdm(total=len(specs), unit="run", desc="benchmark", disable=args.quiet or args.json, file=sys.stderr)

    def progress(record):
        bar.set_postfix_str(f"{record.task} / {record.planner}: {record.status}", refresh=False)
        bar.update(1)

    with bar:
        outcome = run_benchmark(specs, out, jobs=args.jobs, backend=args.backend, scheduler=args.scheduler,
                                progress=progress, command=command, resume=args.resume is not None)
    unverified = sum(row["unverified"] for row in outcome.rows)
    if args.json:
        print(json.dumps(jsonable({"complete": outcome.complete, "runs": len(outcome.records), "of": len(specs),
                                    "unverified": unverified, "report": str(outcome.report),
                                    "database": str(outcome.database), "rows": outcome.rows})))
    elif not args.quiet:
        print(markdown_table(outcome.rows))
        print(f"{'' if outcome.complete else 'interrupted: '}{len(outcome.records)} of {len(specs)} runs; "
              f"wrote {outcome.report} and {outcome.database}")
    errors = sum(r.status == "error" for r in outcome.records)
    if unverified or errors:
        print(f"ompl-rolling: {unverified} motions failed the verifier, {errors} runs raised (see the report)",
              file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK if outcome.complete else EXIT_APPROXIMATE


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ompl-rolling", description="Plan and check rolling motions among obstacles.")
    sub = parser.add_subparsers(dest="command", required=True)
    from . import __version__
    parser.add_argument("--version", action="version", version=f"ompl-rolling {__version__}")
    info = sub.add_parser("info", help="versions, surfaces, the planners of this OMPL build and the kernel cache")
    info.add_argument("--warm", action="store_true", help="compile the numba kernels now (once per machine)")
    info.set_defaults(run=_info)
    schema = sub.add_parser("schema", help="print the JSON Schema of task files (for editors)",
                            description="Print the task format as a JSON Schema (draft 2020-12), for editors to "
                                        "complete and check task files: e.g. `ompl-rolling schema > task.schema.json`, "
                                        "then `# yaml-language-server: $schema=task.schema.json` atop a task.")
    schema.set_defaults(run=_schema)
    plan = sub.add_parser("plan", help="plan a task file and write the trajectory")
    plan.add_argument("task", type=Path, help="task file (YAML)")
    plan.add_argument("--out", type=Path, required=True,
                      help="trajectory file to write: .json, .json.gz (compressed) or .npz (numpy arrays)")
    plan.add_argument("--max-step", type=float, metavar="M",
                      help="spacing of the samples (m; default: the task's, else dense and at most 1 mm)")
    plan.add_argument("--time", type=float, help="time limit in seconds (default: the task's)")
    from .kinematics.timing import DEFAULT_EXECUTION_LIMITS
    for name, metavar, unit, what in (("max_speed", "V", "m/s", "contact speed"),
                                      ("max_accel", "A", "m/s²", "contact acceleration"),
                                      ("max_angular_speed", "W", "rad/s", "angular speed of the body"),
                                      ("max_angular_accel", "ALPHA", "rad/s²", "angular acceleration of the body")):
        plan.add_argument("--" + name.replace("_", "-"), type=float, metavar=metavar,
                          help=f"largest {what} ({unit}) of the execution the samples are timed for (default: "
                               "the task's execution section, where an angular limit left out is none; without "
                               f"that section {getattr(DEFAULT_EXECUTION_LIMITS, name):g})")
    plan.add_argument("--seed", type=int, help="random seed (default: the task's)")
    plan.add_argument("--planner", help="OMPL global planner (default: the task's; see `ompl-rolling info`)")
    plan.add_argument("--figure", type=Path, help="summary picture to write, .png/.svg/.pdf (default: TRAJ.summary.png)")
    plan.add_argument("--no-figure", action="store_true", help="write no picture")
    verify = sub.add_parser("verify", help="check a trajectory from first principles")
    verify.add_argument("trajectory", type=Path, help="trajectory file: JSON, or CSV with the columns t,x,y,z,qx,qy,qz,qw (poses alone)")
    verify.add_argument("--task", type=Path, required=True, help="the task it was planned for (YAML)")
    animate = sub.add_parser("animate", help="animate a trajectory (GIF, MP4, HTML), or draw it (PNG) or export it (GLB)",
                             description="Render a trajectory file: .gif or .mp4 (needs ffmpeg) an animation with top "
                                         "and side views and the contact traces on the plane and on the object; "
                                         ".png/.svg/.pdf a still summary; .glb a 3-D scene with a glTF animation of "
                                         "the motion, for any glTF viewer; .html one self-contained page that plays "
                                         "it in a browser (three.js embedded, works offline).")
    animate.add_argument("trajectory", type=Path, help="trajectory file: JSON, or CSV with the columns t,x,y,z,qx,qy,qz,qw (poses alone)")
    animate.add_argument("--task", type=Path, help="the task it was planned for (YAML): draws the obstacles")
    animate.add_argument("-o", "--output", type=Path, required=True, help="file to write (.gif .mp4 .png .svg .pdf .glb .html)")
    animate.add_argument("--frames", type=int, help="number of frames (animations: default ≤ 150; GLB and HTML: snapshots of the body)")
    animate.add_argument("--fps", type=float, help="frames per second of an animation (default 20)")
    animate.set_defaults(run=_animate)
    bench = sub.add_parser("bench", help="compare planners on task files; Planner Arena database and a report",
                           description="Run every planner on every task, several seeds each, verify every motion, "
                                       "and write OUT/benchmark.db (Planner Arena), OUT/runs.json and OUT/report.md.")
    bench.add_argument("tasks", type=Path, nargs="*", help="task files or folders (searched for *.yaml)")
    bench.add_argument("--out", type=Path, help="results folder (default out/bench)")
    bench.add_argument("--resume", type=Path, metavar="DIR",
                       help="continue the interrupted sweep in DIR: only its runs not yet done")
    bench.add_argument("--runs", type=int, help="runs (seeds) per task (default 2)")
    bench.add_argument("--set-runs", type=int,
                       help="runs per task of a task set NAME_00.yaml, NAME_01.yaml, ... (default 1)")
    bench.add_argument("--time", type=float, help="time limit per run (s; default: each task's)")
    bench.add_argument("--planners", help="comma-separated planners (default: all; see `ompl-rolling info`)")
    bench.add_argument("--jobs", type=int, default=1, help="runs in parallel (worker processes, default 1)")
    bench.add_argument("--backend", choices=("process", "dask"), default="process",
                       help="process: local worker processes; dask: a Dask cluster (local unless --scheduler)")
    bench.add_argument("--scheduler", help="address of a running Dask scheduler (with --backend dask)")
    bench.set_defaults(run=_bench)
    for p in (plan, verify, animate, bench):
        p.add_argument("--quiet", action="store_true", help="print nothing but errors")
        p.add_argument("--json", action="store_true", help="print a JSON summary")
    plan.set_defaults(run=_plan)
    verify.set_defaults(run=_verify)
    return parser


def main(argv=None) -> int:
    """Run the command line; the exit code (see the module docstring). A Ctrl-C that is not
    handled by the command itself (``plan`` handles the first one while solving: the best
    trajectory is written and the exit code is 3) prints one line, writes nothing more and
    exits with 130 (128 + SIGINT), without a traceback."""
    args = build_parser().parse_args(argv)
    import warnings

    from .errors import InputWarning, OmplRollingError

    def show(message, category, *rest, **kw):
        if issubclass(category, InputWarning):
            print(f"ompl-rolling: warning: {message}", file=sys.stderr)
        else:
            default_show(message, category, *rest, **kw)
    default_show = warnings.showwarning
    try:
        warnings.showwarning = show
        return args.run(args)
    except OmplRollingError as exc:  # bad input (the ValueError kinds): one line, no traceback
        if not isinstance(exc, ValueError):
            raise
        print(f"ompl-rolling: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except (KeyboardInterrupt, SystemError) as exc:
        # A KeyboardInterrupt raised while numba dispatches a compiled call surfaces as a
        # SystemError caused by it.
        cause = exc
        while cause is not None and not isinstance(cause, KeyboardInterrupt):
            cause = cause.__cause__ or cause.__context__
        if cause is None:
            raise
        print(f"ompl-rolling: interrupted ({args.command} stopped; nothing more written)", file=sys.stderr)
        return 130
    finally:
        warnings.showwarning = default_show


if __name__ == "__main__":
    sys.exit(main())
