"""Runs of the planner comparison: one run = one task, one planner, one seed.

Each run is an ``ompl.tools.Benchmark`` experiment of one run, so that its log is
OMPL's own; the runs are spread over worker processes (``backend="process"``) or a
Dask cluster (``backend="dask"``), and every run's result is checked by the
independent verifier before it is counted. :mod:`.database` gathers the logs into
the Planner Arena database.
"""

from __future__ import annotations

import contextlib
import logging
import math
import re
import tempfile
import time
import traceback
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ChartDomainError, InputWarning, InvalidInputError, NumericalFailure
from ..kinematics.timing import DEFAULT_EXECUTION_LIMITS

#: A task set: files ``NAME_00.yaml``, ``NAME_01.yaml``, ... are samples of one kind of task.
_SET_MEMBER = re.compile(r"^(?P<group>.+)_(?P<index>\d+)$")
#: Memory limit handed to OMPL's Benchmark (MB); it records, it does not enforce.
_MEMORY_LIMIT_MB = 8192.0


@dataclass(frozen=True)
class RunSpec:
    """One run to do: ``task`` (path to the task file) with ``planner`` for ``time`` seconds,
    OMPL seeded with ``seed``. ``name`` is the task's name in the results."""

    task: str
    name: str
    group: str
    planner: str
    run: int
    seed: int
    time: float

    @property
    def experiment(self) -> str:
        """The run's unique experiment name in its OMPL log (merged per task later)."""
        return f"{self.name}::{self.planner}::{self.run}"


@dataclass
class RunRecord:
    """What one run gave.

    ``status``: ``exact`` (final errors within the tolerance), ``approximate``, ``none``
    (no motion at all) or ``error`` (the run raised; ``reason`` says what).
    ``verified``: the motion passed every check of the independent verifier except
    reaching the goal (rolling without slip or spin, dense sampling, no collision, the
    start). ``exact_verified``: status exact and every check passed, goal included.
    """

    task: str
    group: str
    planner: str
    run: int
    seed: int
    time_limit: float
    status: str
    verified: bool
    exact_verified: bool
    position_error: float
    orientation_error: float
    planning_time: float
    rolled_length: float
    maneuvers: int
    collision_checks: int
    reason: str
    failures: list
    log: str  # the OMPL Benchmark log's text
    corners: int = 0  # heading jumps of the plane path: where a robot must stop
    reference_length: float = math.nan  # d + r θ (m), the efficiency's scale (see reference_lengths)
    lower_bound: float = math.nan  # max(d, r_c θ) (m): no plan of the task rolls less
    cost_history: list = field(default_factory=list)  # [(planning time s, rolled length m)], as it improved
    # Wall-clock time of the whole run (s), and of the parts that are not planning: loading the
    # task and building its setup (the first run of a task in a worker) and the verification.
    wall_time: float = math.nan
    setup_time: float = 0.0
    verify_time: float = 0.0
    # The fastest execution of the motion within the task's execution limits (s), and the
    # seconds spent computing it.
    execution_time: float = math.nan
    timing_time: float = 0.0


def task_specs(paths, planners, *, runs: int, set_runs: int, time_limit: float | None) -> list[RunSpec]:
    """The runs of a benchmark: every task file under ``paths`` × every planner × its runs.

    A task that is one of a set (``NAME_00.yaml``, ``NAME_01.yaml``, ...) is one sample of
    start and goal among many: it is run ``set_runs`` times, a single task ``runs`` times.
    Run k of a task is seeded with the task's seed + k, whatever the planner (the same
    seeds for all). The time limit is the task's ``planner.time`` unless ``time_limit``.
    Every task is loaded first, so that a bad file is reported before anything runs.
    """
    from ..task import MAX_SEED, load_task

    for name, value in (("--runs", runs), ("--set-runs", set_runs)):
        if not (isinstance(value, int) and value >= 1):
            raise InvalidInputError(name, value, "expected an integer ≥ 1")
    if time_limit is not None and not (math.isfinite(time_limit) and time_limit > 0):
        raise InvalidInputError("--time", time_limit, "expected a positive number of seconds")
    files = discover_tasks(paths)
    names = [f.stem for f in files]
    if len(set(names)) != len(names):
        twice = sorted({n for n in names if names.count(n) > 1})
        raise InvalidInputError("tasks", twice, "two task files have the same name")
    groups = {}
    for name in names:
        match = _SET_MEMBER.match(name)
        groups[name] = match["group"] if match else name
    set_sizes = {g: list(groups.values()).count(g) for g in groups.values()}
    specs = []
    for path, name in zip(files, names):
        task = load_task(path)
        group = groups[name]
        count = set_runs if set_sizes[group] > 1 else runs
        limit = time_limit if time_limit is not None else task.planner.time
        if task.planner.seed + count - 1 > MAX_SEED:
            raise InvalidInputError("planner.seed", task.planner.seed, f"{path}: the seeds of its runs pass 2**64 - 1")
        for planner in planners:
            for k in range(count):
                specs.append(RunSpec(str(path.resolve()), name, group, planner, k, task.planner.seed + k, limit))
    return specs


def discover_tasks(paths) -> list[Path]:
    """The task files named by ``paths`` (files, or folders searched recursively), sorted."""
    files = []
    for p in map(Path, paths):
        if p.is_dir():
            files.extend(sorted(p.rglob("*.yaml")))
        elif p.is_file():
            files.append(p)
        else:
            raise InvalidInputError("tasks", str(p), "no such file or folder")
    if not files:
        raise InvalidInputError("tasks", [str(p) for p in paths], "no task files (*.yaml) found")
    return files


_SETUPS: dict = {}  # per worker process: task path → (task, RollingSetup), built once


def _sample_directions(count: int = 400) -> np.ndarray:
    """The coordinate axes and a Fibonacci sphere of ``count`` unit vectors."""
    k = np.arange(count) + 0.5
    z = 1.0 - 2.0 * k / count
    phi = math.pi * (1.0 + math.sqrt(5.0)) * k
    rho = np.sqrt(1.0 - z * z)
    return np.vstack([np.eye(3), np.column_stack([rho * np.cos(phi), rho * np.sin(phi), z])])


def body_scales(surface) -> tuple[float, float]:
    """(half the smallest width, the smallest radius of curvature) of the body (m), from its
    support function h: min over n of (h(n) + h(−n)) / 2, and of the smaller tangential
    eigenvalue of h's Hessian. For an ellipsoid a ≥ b ≥ c: c and c² / a; for a ball r and r.
    Sampled on the coordinate axes and a Fibonacci sphere (less the directions whose support
    point a user's chart leaves out), so for other bodies each may exceed its true minimum by
    a little."""
    from ..verification import body_of

    body = body_of(surface)  # a built-in body's support map has no chart, hence no poles
    normals = _sample_directions()
    try:
        body.support(np.concatenate([normals, -normals]))
    except ChartDomainError:  # a user's chart leaves its poles out: drop the directions they answer
        def answered(n):
            try:
                body.support(np.array([n, -n]))
                return True
            except ChartDomainError:
                return False
        normals = normals[[answered(n) for n in normals]]

    def support(n):
        points, _ = body.support(n)
        return np.einsum("ij,ij->i", points, n)
    half_width = float(np.min(0.5 * (support(normals) + support(-normals))))
    # The Hessian of a 1-homogeneous function annihilates n: its eigenvalues are 0 and the
    # two principal radii of curvature at the support point.
    radii = np.linalg.eigvalsh(body.support_hessian(normals))[:, 1]
    return half_width, float(np.min(radii))


def reference_lengths(task) -> tuple[float, float]:
    """(``d + r θ``, ``max(d, r_c θ)``) in metres, for the report's efficiency and bound.

    d: the plane distance from start to goal contact; θ: the rotation angle between start
    and goal orientation; r: half the body's smallest width; r_c: its smallest radius of
    curvature. ``d + r θ`` is what a ball needs to translate and to turn one after the
    other: the efficiency is rolled length / it, a scale, not a bound (a plan that turns
    while it travels can score below 1). ``max(d, r_c θ)`` is a true lower bound: the body
    turns at most 1 / r_c radians per metre rolled, and the contact moves as far as it rolls.
    """
    from ..kinematics.pose import rotation_angle

    (R_start, contact_start), (R_goal, contact_goal) = task.start_pose, task.goal_pose
    distance = float(np.linalg.norm(np.asarray(contact_goal) - np.asarray(contact_start)))
    angle = float(rotation_angle(R_start, R_goal))
    half_width, radius = body_scales(task.surface)
    return distance + half_width * angle, max(distance, radius * angle)


def _setup_for(path: str):
    from ..planning import RollingSetup
    from ..task import load_task

    if path not in _SETUPS:
        with warnings.catch_warnings():  # the sweep's process said it when it loaded the tasks first
            warnings.simplefilter("ignore", InputWarning)
            task = load_task(path)
        _SETUPS[path] = (task, RollingSetup.from_task(task, log_level="LOG_NONE"), reference_lengths(task))
    return _SETUPS[path]


def run_one(spec: RunSpec) -> RunRecord:
    """Do one run in this process (the worker function of every backend)."""
    started = time.perf_counter()
    try:
        record = _run(spec)
    except Exception as exc:  # one broken run must not end the benchmark: it is recorded
        record = _error_record(spec, traceback.format_exception_only(type(exc), exc)[-1].strip())
    record.wall_time = time.perf_counter() - started
    return record


def _error_record(spec: RunSpec, reason: str) -> RunRecord:
    return RunRecord(spec.name, spec.group, spec.planner, spec.run, spec.seed, spec.time, "error", False, False,
                     math.inf, math.inf, 0.0, 0.0, 0, 0, reason, [], "")


def _run(spec: RunSpec) -> RunRecord:
    from ompl import tools as ot

    from ..planning.space import seed_ompl
    from .planners import compared_planners

    started = time.perf_counter()
    task, setup, (reference, lower_bound) = _setup_for(spec.task)
    setup_time = time.perf_counter() - started
    planner = compared_planners()[spec.planner](setup, spec.time)
    benchmark = ot.Benchmark(setup.simple_setup, spec.experiment)
    benchmark.addPlanner(planner)
    results = []
    # The run's properties are copied before this is called: the metrics are kept aside.
    benchmark.setPostRunEvent(lambda _planner, _run: results.append(planner.result))
    request = ot.Request(spec.time, _MEMORY_LIMIT_MB, 1)
    request.displayProgress = False
    request.saveConsoleOutput = False
    # OMPL would shortcut the dense rolled path as if it were a holonomic one: meaningless here
    # (and it would take minutes on 10⁵ states).
    request.simplify = False
    seed_ompl(spec.seed)
    with tempfile.TemporaryDirectory(prefix="ompl-rolling-bench-") as scratch:
        benchmark.benchmark(request)
        log = Path(scratch, "run.log")
        benchmark.saveResultsToFile(str(log))
        log_text = log.read_text()
    plan = results[0] if results else None
    if plan is None or len(plan.s) < 2:
        errors = plan.final_error if plan is not None else {"position": math.inf, "orientation": math.inf}
        return RunRecord(spec.name, spec.group, spec.planner, spec.run, spec.seed, spec.time, "none", False, False,
                         errors["position"], errors["orientation"],
                         plan.stats["planning_time"] if plan else spec.time, 0.0, 0, 0,
                         plan.reason if plan else "no result", [], log_text, reference_length=reference,
                         lower_bound=lower_bound, setup_time=setup_time)
    started = time.perf_counter()
    R, t = plan.poses()
    history = [(float(h["time"]), float(h["rolled_length"])) for h in plan.stats.get("cost_history", [])]
    report = task.verify(R, t, plan.x)
    verify_time = time.perf_counter() - started
    failures = [c.line() for c in report.checks if not c.passed and not c.name.startswith("goal_")]
    started = time.perf_counter()
    try:
        execution_time = plan.timed(task.execution or DEFAULT_EXECUTION_LIMITS).stats["execution_time"]
    except NumericalFailure:
        execution_time = math.nan
    timing_time = time.perf_counter() - started
    return RunRecord(spec.name, spec.group, spec.planner, spec.run, spec.seed, spec.time, plan.status,
                     not failures, plan.status == "exact" and report.ok,
                     plan.final_error["position"], plan.final_error["orientation"],
                     float(plan.stats["planning_time"]), float(plan.stats["rolled_length"]),
                     int(plan.stats["maneuvers"]), int(plan.stats.get("collision_checks", 0)), plan.reason,
                     failures, with_cost_progress(log_text, history), corners=int(plan.stats.get("corners", 0)),
                     reference_length=reference, lower_bound=lower_bound, cost_history=history,
                     setup_time=setup_time, verify_time=verify_time, execution_time=execution_time,
                     timing_time=timing_time)


def with_cost_progress(log_text: str, history) -> str:
    """The run's OMPL log with its cost as OMPL's optimizing planners report it: a run
    property ``best cost`` (the final rolled length, m) and the progress properties
    ``best cost`` and ``time`` at each improvement, as Planner Arena plots them.

    OMPL's Python planners cannot register progress properties, and its post-run callback
    sees a copy of the run's properties, so the log written for this one-run experiment is
    completed here, in OMPL's format (header counts, ``v; `` run values, ``v,t,;`` samples).
    """
    if not history or not log_text.rstrip().endswith("\n."):
        return log_text
    lines = log_text.rstrip().split("\n")[:-1]  # without the planner's closing "."
    count_at = next(i for i in range(len(lines) - 1, -1, -1) if lines[i].endswith("properties for each run"))
    count = int(lines[count_at].split()[0])
    runs_at = count_at + count + 1
    if lines[runs_at] != "1 runs":
        return log_text
    lines[count_at] = f"{count + 1} properties for each run"
    lines.insert(count_at + 1 + count, "best cost REAL")
    lines[runs_at + 2] += f"{history[-1][1]!r}; "
    samples = "".join(f"{cost!r},{t!r},;" for t, cost in history)
    lines += ["2 progress properties for each run", "best cost REAL", "time REAL", "1 runs", samples, "."]
    return "\n".join(lines) + "\n"


def check_run_options(jobs, backend) -> None:
    if not (isinstance(jobs, int) and jobs >= 1):
        raise InvalidInputError("--jobs", jobs, "expected an integer ≥ 1")
    if backend not in ("process", "dask"):
        raise InvalidInputError("--backend", backend, "expected process or dask")


def run_all(specs, *, jobs: int = 1, backend: str = "process", scheduler: str | None = None,
            progress=None):
    """Do every run; yield the records as they finish.

    ``backend``: ``"process"`` (``jobs`` worker processes; 1: in this process) or
    ``"dask"`` (a Dask cluster at ``scheduler``, or a local one of ``jobs`` workers).
    ``progress``: called with each record as it arrives.
    """
    check_run_options(jobs, backend)
    # Longest first, so that the workers finish together.
    order = sorted(specs, key=lambda s: -s.time)
    records = _run_processes(order, jobs) if backend == "process" else _run_dask(order, jobs, scheduler)
    for record in records:
        if progress is not None:
            progress(record)
        yield record


#: How often the worker processes may die (killed, or a crash in native code) before the runs
#: still to do are recorded as errors instead of being tried again in new workers.
_WORKER_DEATHS = 3


def _run_processes(specs, jobs):
    if jobs == 1:
        for spec in specs:
            yield run_one(spec)
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    todo = list(specs)
    for death in range(_WORKER_DEATHS + 1):
        # spawn: OMPL and numba hold threads and locks that a fork would copy half-way.
        with ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
            futures = {pool.submit(run_one, spec): spec for spec in todo}
            try:
                for future in as_completed(futures):
                    record = future.result()
                    todo.remove(futures[future])
                    yield record
                return
            except BrokenProcessPool:  # a worker died: the runs not finished go to new workers
                for future, spec in futures.items():
                    if spec in todo and future.done() and not future.cancelled() and future.exception() is None:
                        todo.remove(spec)
                        yield future.result()
            finally:
                for future in futures:
                    future.cancel()
    for spec in todo:
        yield _error_record(spec, f"the worker process died {_WORKER_DEATHS + 1} times (killed, or a crash)")


def _run_dask(specs, jobs, scheduler):
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise InvalidInputError("--backend", "dask", "needs the dask extra: pip install 'ompl_rolling[dask]'") from None
    with contextlib.ExitStack() as stack:
        if scheduler is None:
            cluster = stack.enter_context(LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                                                       dashboard_address=None, silence_logs=logging.ERROR))
            client = stack.enter_context(Client(cluster))
        else:
            client = stack.enter_context(Client(scheduler))
        client.register_plugin(_paused_profiler(), name=_PAUSED_PROFILER)
        stack.callback(_resume_profiler, client)
        futures = client.map(run_one, specs, pure=False)
        try:
            for future in as_completed(futures):
                yield future.result()
        finally:
            client.cancel(futures)


_PAUSED_PROFILER = "ompl-rolling-paused-profiler"


def _paused_profiler():
    """A worker plugin that takes the worker's statistical profiler out of its periodic
    callbacks while it is registered (also on workers that join or restart meanwhile).

    The profiler keeps the frames it samples, so the Python objects of OMPL states handed to
    a callback live on after OMPL frees them, and nanobind hands such a stale object out for
    the next C++ object at its address. States are read by value index
    (:class:`~ompl_rolling.planning.space.RollingSpace`), which no stale object can
    mislead, but a new state handed out as a stale object is not owned by it: in an
    experiment, writing to one crashed the process.
    """
    from distributed import WorkerPlugin

    class PausedProfiler(WorkerPlugin):
        profile = None

        def setup(self, worker):
            self.profile = worker.periodic_callbacks.pop("profile", None)
            if self.profile is not None:
                self.profile.stop()

        def teardown(self, worker):
            if self.profile is not None:
                worker.periodic_callbacks["profile"] = self.profile
                self.profile.start()

    return PausedProfiler()


def _resume_profiler(client) -> None:
    """Unregister the plugin: the workers' profilers run again. A failure here (the
    cluster is gone) must not hide why the runs ended."""
    try:
        client.unregister_worker_plugin(_PAUSED_PROFILER)
    except Exception as exc:  # noqa: BLE001 (any failure of a cluster that is going away)
        logging.getLogger(__name__).warning("could not restart the Dask workers' profiler: %s", exc)


def record_dict(record: RunRecord) -> dict:
    """A record as plain JSON types, without its log."""
    d = asdict(record)
    d.pop("log")
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in d.items()}
