"""A benchmark sweep loses nothing: a sweep killed with SIGKILL resumes from its journal (no run
redone, none doubled, the database rebuilt as an uninterrupted sweep's), and a Dask worker
killed in the middle of a run has that run redone elsewhere."""

import json
import os
import signal
import subprocess
import sys
import threading
import time

import pytest

from conftest import ROOT, free_ball_task
from ompl_rolling.benchmark import read_runs, run_benchmark, task_specs
from ompl_rolling.cli import main as cli_main

#: Wall-clock columns of the database and fields of a run: all that may differ between sweeps.
TIMING = {"ompl_time", "rolling_planning_time", "rolling_wall_time", "rolling_setup_time", "rolling_verify_time",
          "planning_time", "wall_time", "setup_time", "verify_time", "timing_time", "cost_history"}


@pytest.fixture
def tasks(tmp_path):
    """Four runs of a few seconds each: three free-ball tasks, one of them run twice."""
    folder = tmp_path / "tasks"
    folder.mkdir()
    for k, goal in enumerate(([0.25, 0.1], [-0.2, 0.1], [0.3, -0.1])):
        (folder / f"ball_{k}.yaml").write_text(free_ball_task(goal, seed=k + 1))
    return folder


def without_timing(rows):
    return [{k: v for k, v in row.items() if k not in TIMING} for row in rows]


def sweep(tasks, out, *extra):
    code = cli_main(["bench", str(tasks), "--out", str(out), "--planners", "LocalLocal-pair", "--runs", "1",
                     "--quiet", *extra])
    return code, json.loads((out / "runs.json").read_text())


def test_a_sweep_killed_with_sigkill_resumes_where_it_stopped(tasks, tmp_path):
    reference = tmp_path / "uninterrupted"
    code, uninterrupted = sweep(tasks, reference)
    assert code == 0 and len(uninterrupted["runs"]) == 3

    out = tmp_path / "killed"
    child = subprocess.Popen([sys.executable, "-m", "ompl_rolling.cli", "bench", str(tasks), "--out", str(out),
                              "--planners", "LocalLocal-pair", "--runs", "1", "--quiet"], cwd=ROOT,
                             env={**os.environ, "PYTHONPATH": str(ROOT)}, stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL)
    journal = out / "journal"
    try:
        deadline = time.monotonic() + 300
        while not list(journal.glob("*.json")) and time.monotonic() < deadline and child.poll() is None:
            time.sleep(0.05)
        child.send_signal(signal.SIGKILL)  # after the first run: nothing written but the journal
        child.wait(timeout=30)
    finally:
        child.kill()
    entries = {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in journal.glob("*.json")}
    assert 1 <= len(entries) < 3, sorted(entries)
    assert not (out / "runs.json").exists() and not (out / "benchmark.db").exists()

    assert cli_main(["bench", "--resume", str(out), "--quiet"]) == 0
    resumed = json.loads((out / "runs.json").read_text())
    assert resumed["complete"] and resumed["command"].endswith("(resumed)")
    for name, (mtime, content) in entries.items():  # the journaled runs were not done again
        path = journal / name
        assert path.stat().st_mtime_ns == mtime and path.read_bytes() == content
    assert len(list(journal.glob("*.json"))) == 3
    assert without_timing(resumed["runs"]) == without_timing(uninterrupted["runs"])
    assert without_timing(read_runs(out / "benchmark.db")) == without_timing(read_runs(reference / "benchmark.db"))
    assert "| median wall (s) |" in (out / "report.md").read_text()


def test_resume_refuses_what_it_cannot_continue(tasks, tmp_path, capsys):
    assert cli_main(["bench", "--resume", str(tmp_path / "nothing")]) == 2
    assert "--resume" in capsys.readouterr().err
    out = tmp_path / "out"
    code, _ = sweep(tasks, out)
    assert code == 0
    assert cli_main(["bench", str(tasks), "--resume", str(out)]) == 2
    err = capsys.readouterr().err
    assert "tasks" in err and "not with --resume" in err, err
    (tasks / "ball_0.yaml").write_text(free_ball_task([0.2, 0.2], seed=1))
    assert cli_main(["bench", "--resume", str(out)]) == 2
    assert "changed" in capsys.readouterr().err


def test_a_dask_worker_killed_mid_run_has_its_run_redone_elsewhere(tasks, tmp_path):
    distributed = pytest.importorskip("distributed")
    specs = task_specs([tasks], ["LocalLocal-pair"], runs=1, set_runs=1, time_limit=None)
    expected = run_benchmark(specs, tmp_path / "here").records
    with (distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
          as cluster, distributed.Client(cluster) as client):
        pids = client.run(os.getpid)
        killed = []

        def kill_a_busy_worker():
            deadline = time.monotonic() + 300
            while not killed and time.monotonic() < deadline:
                busy = [address for address, keys in client.processing().items() if keys and address in pids]
                if busy:
                    time.sleep(1.0)  # well inside the run (a few seconds)
                    os.kill(pids[busy[0]], signal.SIGKILL)
                    killed.append(busy[0])
                time.sleep(0.1)

        killer = threading.Thread(target=kill_a_busy_worker, daemon=True)
        killer.start()
        outcome = run_benchmark(specs, tmp_path / "dask", backend="dask", scheduler=cluster.scheduler_address)
        killer.join(timeout=10)
    assert killed, "no worker was killed"
    assert outcome.complete and len(outcome.records) == len(specs)
    fields = ("task", "planner", "run", "seed", "status", "exact_verified", "rolled_length", "maneuvers")
    assert [[getattr(r, f) for f in fields] for r in outcome.records] == \
        [[getattr(r, f) for f in fields] for r in expected]
    assert all(r.exact_verified for r in outcome.records)
