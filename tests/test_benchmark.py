"""``ompl-rolling bench``: runs in worker processes and on a Dask cluster, OMPL's Planner
Arena database with the rolling metrics, the report and its plots."""

import json
import sqlite3

import pytest

from conftest import free_ball_task
from ompl_rolling.benchmark import read_runs, task_specs
from ompl_rolling.cli import main as cli_main



@pytest.fixture
def suite(tmp_path):
    """A task set of two free-space pairs and one single task."""
    folder = tmp_path / "suite"
    (folder / "set").mkdir(parents=True)
    (folder / "set" / "free_ball_00.yaml").write_text(free_ball_task([0.25, 0.1], seed=1))
    (folder / "set" / "free_ball_01.yaml").write_text(free_ball_task([-0.2, 0.1], seed=2))
    (folder / "single_ball.yaml").write_text(free_ball_task([0.3, 0.1], seed=3))
    return folder


def test_runs_are_one_per_seed_and_set_members_count_as_samples(suite):
    specs = task_specs([suite], ["LocalLocal-pair", "Continuation"], runs=3, set_runs=1, time_limit=None)
    runs = {(s.name, s.planner): [] for s in specs}
    for s in specs:
        runs[(s.name, s.planner)].append(s.seed)
    assert runs[("single_ball", "LocalLocal-pair")] == [3, 4, 5] == runs[("single_ball", "Continuation")]
    assert runs[("free_ball_00", "LocalLocal-pair")] == [1]
    assert {s.group for s in specs} == {"free_ball", "single_ball"}
    assert all(s.time == 20.0 for s in specs)


def test_bench_writes_the_database_the_runs_and_the_report(suite, tmp_path, capsys):
    out = tmp_path / "out"
    code = cli_main(["bench", str(suite), "--out", str(out), "--runs", "2", "--jobs", "2",
                     "--planners", "LocalLocal-pair,control-RRT", "--time", "3", "--json"])
    summary = json.loads(capsys.readouterr().out)
    assert code == 0, summary
    assert summary["complete"] and summary["runs"] == summary["of"] == 2 * (2 + 2)
    assert summary["unverified"] == 0

    runs = json.loads((out / "runs.json").read_text())["runs"]
    ours = [r for r in runs if r["planner"] == "LocalLocal-pair"]
    assert all(r["status"] == "exact" and r["exact_verified"] for r in ours), ours
    control = [r for r in runs if r["planner"] == "control-RRT"]
    assert all(r["verified"] for r in control if r["status"] != "none")  # whatever they reach is real rolling

    # OMPL's database: one experiment per task, every run with the rolling metrics.
    with sqlite3.connect(out / "benchmark.db") as db:
        experiments = dict(db.execute("SELECT name, runcount FROM experiments").fetchall())
        assert experiments == {"free_ball_00": 1, "free_ball_01": 1, "single_ball": 2}
        planners = {name for (name,) in db.execute("SELECT name FROM plannerConfigs")}
        assert planners == {"geometric_LocalLocal-pair", "geometric_control-RRT"}
        assert db.execute("SELECT COUNT(*) FROM runs").fetchone()[0] == 8
        assert db.execute("SELECT COUNT(*) FROM runs WHERE time IS NOT NULL").fetchone()[0] == 8  # OMPL's own
        # The rolled length as OMPL's optimizing planners report their cost: the run's best
        # cost and its progress (best cost against time), as Planner Arena plots them.
        best = db.execute("SELECT r.best_cost, r.rolling_length FROM runs r JOIN plannerConfigs p "
                          "ON r.plannerid = p.id WHERE p.name = 'geometric_LocalLocal-pair'").fetchall()
        assert len(best) == 4 and all(cost == pytest.approx(length) for cost, length in best)
        progress = db.execute("SELECT best_cost, time FROM progress").fetchall()
        assert len(progress) >= 4 and all(cost > 0 and time > 0 for cost, time in progress)
    rows = read_runs(out / "benchmark.db")
    assert all(r["rolling_status"] in ("exact", "approximate", "none") for r in rows)
    for r in rows:
        if r["planner"] == "LocalLocal-pair":
            assert r["rolling_exact_verified"] == 1 and r["rolling_position_error"] <= 1e-3 and r["rolling_length"] > 0.2
    assert len(list((out / "logs").glob("*.log"))) == 8

    report = (out / "report.md").read_text()
    assert "| free_ball | LocalLocal-pair | 2/2 |" in report and "| single_ball | LocalLocal-pair | 2/2 |" in report
    assert "| lower bound (m) | efficiency |" in report
    for r in ours:  # a ball rolls at least max(d, r θ); d + r θ is the efficiency's scale
        assert r["reference_length"] > r["lower_bound"] >= 0.22 and r["rolled_length"] >= r["lower_bound"]
        assert r["cost_history"] and r["cost_history"][-1][1] == pytest.approx(r["rolled_length"])
    for name in ("success_vs_time.png", "errors.png", "rolled_length.png", "rolled_length_vs_time.png"):
        png = (out / name).read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5_000 and f"]({name})" in report
    assert not list(out.rglob("*.tmp*")), "temporary files left behind"


def test_a_local_dask_cluster_gives_the_runs_of_this_process(tmp_path):
    """A run is seeded by the task's seed (+ k for run k), wherever it runs: on a Dask worker
    or here, for a task where the global planner (RRT*) samples: the same run, to the bit."""
    pytest.importorskip("distributed")
    task = tmp_path / "around_a_wall.yaml"
    task.write_text(free_ball_task([0.6, 0.0], (0, 0, 0.4794255, 0.8775826), seed=3, obstacles=(
        "{type: box, center: [0.3, 0.0, 0.25], size: [0.1, 0.6, 0.5]}")).replace(
        "planner: {global: RRTConnect, time: 20.0, seed: 3}", "planner: {time: 60.0, seed: 3, direct: false}"))
    outcomes = []
    for backend in ("dask", "process"):
        out = tmp_path / backend
        assert cli_main(["bench", str(task), "--out", str(out), "--runs", "1", "--jobs", "1",
                         "--planners", "LocalLocal-pair", "--backend", backend, "--quiet"]) == 0
        runs = json.loads((out / "runs.json").read_text())["runs"]
        assert [(r["run"], r["seed"], r["exact_verified"]) for r in runs] == [(0, 3, True)]
        outcomes.append([(r["rolled_length"], r["maneuvers"], r["corners"], r["position_error"],
                          r["orientation_error"], r["collision_checks"]) for r in runs])
    assert outcomes[0] == outcomes[1]


def test_the_dask_workers_profiler_is_paused_while_the_benchmark_runs():
    """Dask's profiler keeps sampled frames, and with them OMPL states freed by OMPL (see
    ``_paused_profiler``): it is out of every worker's callbacks, also of a worker that
    joins meanwhile, until the benchmark ends."""
    distributed = pytest.importorskip("distributed")
    from ompl_rolling.benchmark.runner import _PAUSED_PROFILER, _paused_profiler, _resume_profiler

    def profiling(dask_worker):
        callback = dask_worker.periodic_callbacks.get("profile")
        return callback is not None and callback.is_running()

    with (distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                   dashboard_address=None) as cluster,
          distributed.Client(cluster) as client):
        assert list(client.run(profiling).values()) == [True]
        client.register_plugin(_paused_profiler(), name=_PAUSED_PROFILER)
        assert list(client.run(profiling).values()) == [False]
        cluster.scale(2)
        client.wait_for_workers(2)
        assert list(client.run(profiling).values()) == [False, False]
        _resume_profiler(client)
        assert list(client.run(profiling).values()) == [True, True]


@pytest.mark.parametrize("argv, message", [
    (["--runs", "0"], "--runs: expected an integer ≥ 1 (got 0)"),
    (["--jobs", "0"], "--jobs: expected an integer ≥ 1 (got 0)"),
    (["--time", "-1"], "--time: expected a positive number of seconds (got -1.0)"),
    (["--planners", "RRT"], "--planners: unknown planner; available: LocalLocal-pair"),
])
def test_bad_bench_arguments_are_one_line(argv, message, suite, tmp_path, capsys):
    assert cli_main(["bench", str(suite), "--out", str(tmp_path / "x"), *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1, err
    assert not (tmp_path / "x").exists()


def test_a_missing_task_folder_is_named(tmp_path, capsys):
    assert cli_main(["bench", str(tmp_path / "nowhere"), "--out", str(tmp_path / "x")]) == 2
    assert "tasks: no such file or folder" in capsys.readouterr().err
