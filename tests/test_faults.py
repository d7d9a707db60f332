"""Faults during planning (issue #7): the time limit, Ctrl-C, bad command-line values and
numerical failures of local plans."""

import json
import math
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from conftest import free_ball_task
from ompl_rolling.cli import main as cli_main
from ompl_rolling.errors import GeodesicNotFound, InvalidInputError
from ompl_rolling.planning import RollingSetup
from ompl_rolling.planning.planner import _Interrupts
from ompl_rolling.task import load_task

ROOT = Path(__file__).resolve().parents[1]
CORRIDOR = ROOT / "configs" / "corridor.yaml"
TIME_LIMIT = 3.0
# What planning may take after its time limit: measured 0.1–0.4 s on a loaded 2-core machine;
# the bound is generous so that a busy CI machine does not fail it.
MARGIN = max(1.0, 0.1 * TIME_LIMIT)
GOAL_CHECKS = {"goal_position", "goal_orientation"}
SMALL_LOOPS = 0.03  # m, the neighbourhood of the local plans
#: The first release's steering with small loops: quadrilaterals in a neighbourhood of 3 cm, no
#: direct connection, no route, no roomy γ, no shortening: slow enough for the time limits here,
#: with its first local plans at once.
SLOW = {"neighbourhood": SMALL_LOOPS, "loops": "quadrilateral", "size_loops": False, "direct": False,
        "route": False, "roomy_gamma": False, "optimize": False}


@pytest.fixture(scope="module")
def corridor():
    """The paper's corridor with small loops (a neighbourhood of 3 cm): the first local plans
    come at once (about 0.1 s each), the goal takes about 7 s (idle machine): more than the limits here."""
    task = load_task(CORRIDOR)
    setup = RollingSetup.from_task(task)  # compiles the kernels: not charged to any time limit
    setup.set_planner("RRTConnect", **SLOW)
    return task, setup


@pytest.fixture(scope="module")
def pillars():
    """A corridor whose straight segment in M is blocked by pillars: the global planner runs."""
    task = load_task(ROOT / "configs" / "corridor_pillars.yaml")
    setup = RollingSetup.from_task(task)
    setup.set_planner("RRTConnect", **SLOW)
    return task, setup


def failed_checks(task, plan) -> set:
    R, t = plan.poses()
    return {c.name for c in task.verify(R, t, plan.x).checks if not c.passed}


def check_partial(task, plan):
    """A partial plan: whole local plans, verified from first principles but for the goal."""
    assert plan.status == "approximate"
    assert plan.stats["local_plans"] >= 1 and len(plan.s) > 1
    assert plan.final_error["position"] > task.tolerance.position
    failed = failed_checks(task, plan)
    assert failed and failed <= GOAL_CHECKS, failed


def test_the_time_limit_stops_planning_within_its_margin(corridor):
    task, setup = corridor
    started = time.perf_counter()
    plan = setup.solve(time=TIME_LIMIT, seed=1)
    wall = time.perf_counter() - started
    assert TIME_LIMIT - 0.05 <= plan.stats["planning_time"] <= TIME_LIMIT + MARGIN, plan.stats["planning_time"]
    assert wall <= TIME_LIMIT + MARGIN, wall
    assert "time limit" in plan.reason and not plan.stats["interrupted"]
    check_partial(task, plan)
    # The OMPL solution path, built up while planning, holds every sample.
    ss = setup.simple_setup
    assert ss.haveSolutionPath() and not ss.haveExactSolutionPath()
    path = ss.getSolutionPath()
    assert path.getStateCount() == len(plan.s)
    for i in (0, len(plan.s) // 2, len(plan.s) - 1):
        state = setup.rolling_space.read(path.getState(i))
        assert state.x.tolist() == pytest.approx(plan.x[i].tolist(), abs=1e-12)
        assert math.remainder(state.psi - plan.psi[i], 2 * math.pi) == pytest.approx(0.0, abs=1e-12)
    # An unset global planning time is a fifth of each solve's own limit, not of the first one's.
    assert setup.options.global_time is None


def test_the_global_planner_gets_no_more_than_the_remaining_time(pillars):
    task, setup = pillars
    setup.set_planner("RRTstar", **SLOW, global_optimize=True, global_iterations=10**9,
                      global_time=30.0)  # anytime: it would use all 30 s
    try:
        started = time.perf_counter()
        plan = setup.solve(time=1.0, seed=1)
        wall = time.perf_counter() - started
    finally:
        setup.set_planner("RRTConnect", **SLOW)
    assert wall <= 1.0 + MARGIN, wall
    assert plan.reason == "time limit" and plan.stats["local_plans"] == 0


def test_bad_solve_arguments_are_named(corridor):
    _, setup = corridor
    for kwargs, field in (({"time": math.nan}, "planner.time"), ({"time": 1.0, "seed": -1}, "planner.seed"),
                          ({"time": 1.0, "seed": 1.5}, "planner.seed")):
        with pytest.raises(InvalidInputError, match=field):
            setup.solve(**kwargs)


def sigint_after(delay: float, count: int = 1) -> threading.Timer:
    def send():
        for _ in range(count):
            os.kill(os.getpid(), signal.SIGINT)
    timer = threading.Timer(delay, send)
    timer.start()
    return timer


def solve_interrupted(setup, seconds: float = 1.0):
    """(plan, wall time) of a 60 s solve that gets a SIGINT after ``seconds``."""
    timer = sigint_after(seconds)
    started = time.perf_counter()
    try:
        plan = setup.solve(time=60.0, seed=1)
    finally:
        timer.cancel()
    return plan, time.perf_counter() - started


def test_ctrl_c_stops_planning_and_returns_the_plan_so_far(corridor):
    task, setup = corridor
    previous = signal.getsignal(signal.SIGINT)
    plan, wall = solve_interrupted(setup)
    assert wall < 1.0 + MARGIN, wall
    assert plan.stats["interrupted"] and plan.reason.endswith("interrupted") and "time limit" not in plan.reason
    check_partial(task, plan)
    assert signal.getsignal(signal.SIGINT) is previous  # the handler is only installed while solving


def test_ctrl_c_inside_a_threaded_global_planner(pillars):
    """PRM* solves in two threads: a KeyboardInterrupt raised in its validity checks would end
    in std::terminate (the process aborts); the first Ctrl-C must stop it cleanly."""
    task, setup = pillars
    setup.set_planner("PRMstar", **SLOW, global_optimize=True, global_iterations=10**9, global_time=20.0)
    try:
        plan, wall = solve_interrupted(setup)
    finally:
        setup.set_planner("RRTConnect", **SLOW)
    assert wall < 1.0 + MARGIN, wall
    assert plan.status == "approximate" and plan.reason == "interrupted"
    assert plan.stats["local_plans"] == 0 and len(plan.s) == 1  # stopped in the global planning


def test_a_second_ctrl_c_aborts_hard_but_never_inside_ompl():
    """The second SIGINT raises KeyboardInterrupt, but only where the planner polls: never in
    the signal handler (which may run inside a validity check called by OMPL, or inside a
    numba dispatch, where a KeyboardInterrupt turns into a SystemError)."""
    previous = signal.getsignal(signal.SIGINT)
    with _Interrupts() as interrupts:
        signal.raise_signal(signal.SIGINT)  # the first: a request, nothing raised
        assert interrupts.requested and interrupts.stop() and interrupts.poll()
        with pytest.raises(KeyboardInterrupt):
            with interrupts.inside_ompl():
                signal.raise_signal(signal.SIGINT)  # the second, "inside OMPL": deferred ...
                assert interrupts.poll()  # ... even past a poll ...
                reached = True
        assert reached  # ... to the end of the OMPL call
        signal.raise_signal(signal.SIGINT)  # a third, in Python code: at the next poll
        with pytest.raises(KeyboardInterrupt):
            interrupts.poll()
    assert signal.getsignal(signal.SIGINT) is previous
    with pytest.raises(KeyboardInterrupt):  # one after the last poll is not lost either
        with _Interrupts():
            signal.raise_signal(signal.SIGINT)
            signal.raise_signal(signal.SIGINT)
    assert signal.getsignal(signal.SIGINT) is previous


#: 15 cm down the corridor, ending tilted by 0.3 rad about y (so the contact moves on the body).
SHORT_CORRIDOR = CORRIDOR.read_text().replace(
    "goal: {orientation: [0, 0, 0.7071068, 0.7071068], contact: [1.0, 0.0]}",
    "goal: {orientation: [0, 0.1494381, 0, 0.9887711], contact: [0.15, 0.0]}").replace(
    "global: RRTstar, time: 120.0", "global: RRTConnect, time: 60.0, direct: false, route: false, optimize: false")


class FrameSampler(threading.Thread):
    """Samples another thread's Python stack and keeps the frames a while, releasing the GIL
    meanwhile, as Dask's worker profiler does: the locals of those frames (the OMPL states
    handed to callbacks) outlive their calls, and nanobind hands such a stale Python object
    out again for whatever C++ object is allocated at its address next."""

    def __init__(self, target: int, hold: float = 0.002, pause: float = 0.0005):
        super().__init__(daemon=True)
        self.target, self.hold, self.pause = target, hold, pause
        self.done = threading.Event()
        self.samples = 0

    def run(self):
        while not self.done.is_set():
            frame, held = sys._current_frames().get(self.target), []
            while frame is not None:
                held.append(frame)
                frame = frame.f_back
            self.samples += bool(held)
            time.sleep(self.hold)
            del held
            time.sleep(self.pause)


@pytest.mark.parametrize("planner", ["local-local", "control-RRT"])
def test_planning_holds_while_another_thread_keeps_its_frames(tmp_path, planner):
    """Before states were read by value index, each of 3 runs of this test failed (``state[2]``
    a CompoundState, as in 2 of 4 first runs on a fresh Dask worker) or crashed the process."""
    from ompl_rolling.baselines.control import ControlPlannerOptions, solve_with_control_planner

    path = tmp_path / "ball.yaml"
    path.write_text(free_ball_task([0.3, 0.1], seed=3))
    task = load_task(path)
    setup = RollingSetup.from_task(task)
    sampler = FrameSampler(threading.get_ident())
    sampler.start()
    try:
        if planner == "local-local":
            plan = setup.solve(time=task.planner.time, seed=task.planner.seed)
            assert plan.status == "exact", plan.reason
        else:
            plan = solve_with_control_planner(setup, ControlPlannerOptions(max_propagations=20_000),
                                              task.planner.time, task.planner.seed)
            assert len(plan.s) > 1, plan.reason
    finally:
        sampler.done.set()
        sampler.join()
    assert sampler.samples > 5  # it sampled while planning
    assert failed_checks(task, plan) <= (GOAL_CHECKS if plan.status != "exact" else set())


def test_numerical_failures_shrink_the_step_and_are_counted(tmp_path, capsys, monkeypatch, corridor):
    """A geodesic that does not converge (Step 1) and a loop past its range (Steps 2, 3), once
    each: both local plans are rejected, counted, and replaced by verified ones."""
    import ompl_rolling.local.families as families
    import ompl_rolling.local.planner as local

    task_file = tmp_path / "short.yaml"
    task_file.write_text(SHORT_CORRIDOR)
    injected = []

    def steering() -> bool:  # inside a local plan of the steering, not the setup's warm-up
        return local._SHOULD_STOP.get() is not None

    def failing(owner, name, error):
        original = getattr(owner, name)

        def wrapper(*args, **kwargs):
            if steering() and name not in injected:
                injected.append(name)
                raise error()
            return original(*args, **kwargs)
        monkeypatch.setattr(owner, name, wrapper)

    failing(local, "log_map", lambda: GeodesicNotFound("the shooting did not converge (injected)"))
    failing(families.LobeLoops, "loop", lambda: families.LoopConstructionError("past its range (injected)"))
    out = tmp_path / "traj.json"
    assert cli_main(["plan", str(task_file), "--out", str(out), "--json"]) == 0
    assert sorted(injected) == ["log_map", "loop"]
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["status"] == "exact" and summary["rejected_local_plans"]["numerical"] == 2, summary
    doc = json.loads(out.read_text())
    assert doc["stats"]["rejected_local_plans"]["numerical"] == 2 and doc["reason"] == ""
    assert cli_main(["verify", str(out), "--task", str(task_file), "--quiet"]) == 0


def test_ctrl_c_on_the_command_line_writes_the_best_trajectory(tmp_path):
    out = tmp_path / "traj.json"
    process = subprocess.Popen([sys.executable, "-m", "ompl_rolling.cli", "plan", str(CORRIDOR), "--out", str(out),
                                "--time", "120"], cwd=ROOT, stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                               env={**os.environ, "PYTHONPATH": str(ROOT)})
    lines, planning = [], threading.Event()

    def read_stderr():
        for line in process.stderr:
            lines.append(line)
            if line.startswith("planning "):
                planning.set()
    reader = threading.Thread(target=read_stderr, daemon=True)
    reader.start()
    try:
        assert planning.wait(timeout=240), "".join(lines)  # after the setup (its compilation) is done
        time.sleep(1.0)  # the corridor takes a few seconds
        process.send_signal(signal.SIGINT)
        sent = time.perf_counter()
        process.wait(timeout=60)
        took = time.perf_counter() - sent
        reader.join(timeout=10)
        stdout, stderr = process.stdout.read(), "".join(lines)
    finally:
        process.kill()
    assert process.returncode == 3, stderr
    assert took < 5.0, took
    assert "Traceback" not in stderr, stderr
    assert "(interrupted)" in stdout, stdout
    doc = json.loads(out.read_text())
    assert doc["format"] == "ompl_rolling/trajectory-1" and doc["status"] == "approximate"
    assert doc["reason"] == "interrupted" and doc["stats"]["interrupted"] is True
    assert len(doc["samples"]) >= 1 and doc["samples"][0]["contact"] == pytest.approx([0.0, 0.0], abs=1e-9)
    assert not list(tmp_path.glob("*.tmp*")), "temporary files left behind"


# A subprocess that runs the CLI, then reports how many numba kernels got compiled.
CLI_AND_COMPILED = """
import gc, sys
from ompl_rolling.cli import main
code = main(sys.argv[1:])
from numba.core.registry import CPUDispatcher
print("compiled", sum(1 for d in gc.get_objects() if isinstance(d, CPUDispatcher) and d.signatures))
sys.exit(code)
"""


@pytest.mark.parametrize("extra, field", [(["--time", "nan"], "--time"), (["--time", "-1"], "--time"),
                                          (["--time", "inf"], "--time"), (["--seed", "-1"], "--seed"),
                                          ([], "planner.global")])
def test_bad_command_line_values_fail_before_any_compilation(tmp_path, extra, field):
    task_file = CORRIDOR
    if field == "planner.global":
        task_file = tmp_path / "bad_planner.yaml"
        task_file.write_text(CORRIDOR.read_text().replace("global: RRTstar", "global: RRTstarr"))
    out = tmp_path / "traj.json"
    result = subprocess.run([sys.executable, "-c", CLI_AND_COMPILED, "plan", str(task_file), "--out", str(out), *extra],
                            cwd=ROOT, capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert result.returncode == 2, result.stderr
    lines = [line for line in result.stderr.splitlines() if "leaked" not in line and "nanobind" not in line]
    assert len(lines) == 1 and field in lines[0] and "Traceback" not in result.stderr, result.stderr
    assert (extra[1] if extra else "RRTstarr") in lines[0]
    assert result.stdout.strip() == "compiled 0"  # failed before numba compiled anything
    assert not out.exists()
