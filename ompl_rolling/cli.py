"""Command line: ``ompl-rolling plan | verify | info``.

Exit codes: 0 success; 1 a trajectory that fails verification; 2 bad input (one
line naming the field and the value); 3 planning ran out of time (the best
trajectory is still written, marked approximate).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_APPROXIMATE = 0, 1, 2, 3


def _info(_args) -> int:
    from importlib.metadata import PackageNotFoundError, version

    import numba
    import numpy

    from . import __version__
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
    print(f"numpy {numpy.__version__}, numba {numba.__version__}, ompl {ompl_version}")
    return EXIT_OK


def _plan(args) -> int:
    from .planning import RollingSetup
    from .task import load_task
    from .trajectory import trajectory_document, write_json_atomic

    task = load_task(args.task)
    options = task.planner
    time_limit = args.time if args.time is not None else options.time
    seed = args.seed if args.seed is not None else options.seed
    setup = RollingSetup.from_task(task)
    if not args.quiet:
        print(f"planning {args.task} with {options.global_planner} for at most {time_limit:g} s (seed {seed})",
              file=sys.stderr)
    plan = setup.solve(time=time_limit, seed=seed)
    document = trajectory_document(plan, plan.segments, status=plan.status, final_error=plan.final_error,
                                   stats=_jsonable(plan.stats))
    write_json_atomic(document, args.out)
    summary = {"status": plan.status, "final_error": plan.final_error,
               "rolled_length": plan.stats["rolled_length"], "maneuvers": plan.stats["maneuvers"],
               "planning_time": plan.stats["planning_time"], "out": str(args.out), "reason": plan.reason}
    if args.json:
        print(json.dumps(_jsonable(summary)))
    elif not args.quiet:
        print(f"{plan.status}: position error {plan.final_error['position']:.3g} m, orientation error "
              f"{plan.final_error['orientation']:.3g} rad; rolled {plan.stats['rolled_length']:.3f} m in "
              f"{plan.stats['maneuvers']} maneuvers; {plan.stats['planning_time']:.1f} s"
              + (f" ({plan.reason})" if plan.reason else ""))
        print(f"wrote {args.out}")
    return EXIT_OK if plan.status == "exact" else EXIT_APPROXIMATE


def _verify(args) -> int:
    import numpy as np

    from .kinematics.pose import quaternion_to_matrix
    from .task import load_task
    from .errors import InvalidInputError

    task = load_task(args.task)
    try:
        document = json.loads(Path(args.trajectory).read_text())
        samples = document["samples"]
        R = quaternion_to_matrix(np.array([s["quaternion"] for s in samples], dtype=float), field="samples.quaternion")
        t = np.array([s["position"] for s in samples], dtype=float)
        contact = np.array([s["contact"] for s in samples], dtype=float)
    except (OSError, json.JSONDecodeError, KeyError, TypeError, ValueError) as exc:
        raise InvalidInputError("trajectory", str(args.trajectory), f"not a readable trajectory file ({exc})") from None
    report = task.verify(R, t, contact)
    if args.json:
        print(json.dumps({"ok": report.ok, "failures": report.failures}))
    elif not args.quiet:
        print(report.summary())
    return EXIT_OK if report.ok else EXIT_FAILED


def _jsonable(value):
    """Plain JSON types (numpy scalars and arrays converted)."""
    import numpy as np

    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ompl-rolling", description="Plan and check rolling motions among obstacles.")
    sub = parser.add_subparsers(dest="command", required=True)
    info = sub.add_parser("info", help="versions, surfaces and the planners of this OMPL build")
    info.set_defaults(run=_info)
    plan = sub.add_parser("plan", help="plan a task file and write the trajectory")
    plan.add_argument("task", type=Path, help="task file (YAML)")
    plan.add_argument("--out", type=Path, required=True, help="trajectory file to write (JSON)")
    plan.add_argument("--time", type=float, help="time limit in seconds (default: the task's)")
    plan.add_argument("--seed", type=int, help="random seed (default: the task's)")
    verify = sub.add_parser("verify", help="check a trajectory from first principles")
    verify.add_argument("trajectory", type=Path, help="trajectory file (JSON)")
    verify.add_argument("--task", type=Path, required=True, help="the task it was planned for (YAML)")
    for p in (plan, verify):
        p.add_argument("--quiet", action="store_true", help="print nothing but errors")
        p.add_argument("--json", action="store_true", help="print a JSON summary")
    plan.set_defaults(run=_plan)
    verify.set_defaults(run=_verify)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    from .errors import OmplRollingError
    try:
        return args.run(args)
    except OmplRollingError as exc:  # bad input (the ValueError kinds): one line, no traceback
        if not isinstance(exc, ValueError):
            raise
        print(f"ompl-rolling: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
