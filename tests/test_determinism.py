"""Cross-process determinism of ``ompl-rolling plan``: the same task and seed in two fresh
processes give the same trajectory file, byte for byte but for the timing fields.

(tests/test_examples_and_cli.py runs the CLI in-process only, once per task: nothing there
compares runs.) Two processes start together (each spends ~12 s compiling the kernels): one
plans with the task's own seed, the other with the same seed given by ``--seed``, then with
another seed.
"""

from __future__ import annotations

import json
import re
import sys

import pytest

from conftest import free_ball_task, run_concurrently


#: A ball in free space; the goal 0.3 m away and turned by 1 rad about the vertical.
TASK = free_ball_task([0.3, 0.0], (0, 0, 0.4794255, 0.8775826), seed=5)

#: Wall-clock measurements: the only fields allowed to differ between runs (at any depth of
#: the statistics: the direct search's, the optimization's, the cost history's "time").
TIMING_FIELDS = ("planning_time", "global_time", "time")


def without_timing(value):
    """``value`` with every timing field removed, at any depth."""
    if isinstance(value, dict):
        return {k: without_timing(v) for k, v in value.items() if k not in TIMING_FIELDS}
    if isinstance(value, list):
        return [without_timing(v) for v in value]
    return value


def without_timing_bytes(raw: bytes) -> tuple[bytes, int]:
    """The file's bytes with the values of the timing fields blanked, and how many were."""
    pattern = rb'"(' + b"|".join(k.encode() for k in TIMING_FIELDS) + rb')":[-+0-9.eE]+'
    return re.subn(pattern, rb'"\1":0', raw)


#: The second process plans twice, seed 5 then seed 6: one compilation for two plans, and the
#: second plan shows that re-seeding in a process that has planned before works.
TWICE = """
import sys
from ompl_rolling.cli import main
task, first, second = sys.argv[1:]
sys.exit(main(["plan", task, "--out", first, "--seed", "5", "--json"])
         or main(["plan", task, "--out", second, "--seed", "6", "--json"]))
"""


def test_same_seed_same_trajectory_in_separate_processes(tmp_path):
    task = tmp_path / "task.yaml"
    task.write_text(TASK)
    runs = ["task seed", "--seed 5", "--seed 6"]
    out = {name: tmp_path / f"{i}.json" for i, name in enumerate(runs)}
    commands = {"A": [sys.executable, "-m", "ompl_rolling.cli", "plan", str(task), "--out", str(out["task seed"]),
                      "--json"],
                "B": [sys.executable, "-c", TWICE, str(task), str(out["--seed 5"]), str(out["--seed 6"])]}
    results = dict(zip(commands, run_concurrently(commands.values(), tmp_path, 300)))
    for name, (code, stdout, stderr) in results.items():
        assert code == 0, (name, stderr[-3000:])
        assert "Traceback" not in stderr, (name, stderr[-3000:])
    lines = results["A"][1].strip().splitlines()[-1:] + results["B"][1].strip().splitlines()[-2:]
    summaries = {name: json.loads(line) for name, line in zip(runs, lines)}
    raw = {name: (tmp_path / f"{i}.json").read_bytes() for i, name in enumerate(runs)}
    docs = {name: json.loads(data) for name, data in raw.items()}

    a, b = docs["task seed"], docs["--seed 5"]
    assert a["status"] == "exact" and a["final_error"]["position"] <= 1e-3
    assert len(a["samples"]) > 100 and len(a["segments"]) > 0
    # The same seed (from the task, or from --seed): identical but for the timing fields...
    assert a["samples"] == b["samples"]
    assert a["segments"] == b["segments"]
    assert without_timing(a) == without_timing(b)
    for key in ("maneuvers", "predicted_maneuvers", "local_plans", "collision_checks", "replans", "rolled_length"):
        assert a["stats"][key] == b["stats"][key], key
    # ... byte for byte.
    (a_bytes, a_count), (b_bytes, b_count) = without_timing_bytes(raw["task seed"]), without_timing_bytes(raw["--seed 5"])
    assert a_bytes == b_bytes and a_count == b_count >= 2
    for summary in (summaries["task seed"], summaries["--seed 5"]):
        summary.pop("planning_time")
        summary.pop("out"), summary.pop("figure")
    assert summaries["task seed"] == summaries["--seed 5"]

    # Another seed plans too. In free space RRTConnect joins start and goal directly, so the
    # holonomic path γ, and with it the trajectory, may well be the same for every seed: not
    # asserted either way; what matters is that it is a valid exact plan to the same goal.
    c = docs["--seed 6"]
    assert c["status"] == "exact" and c["final_error"]["position"] <= 1e-3
    assert c["samples"][0] == a["samples"][0]
    assert c["samples"][-1]["contact"] == a["samples"][-1]["contact"] or \
        max(abs(p - q) for p, q in zip(c["samples"][-1]["contact"], [0.3, 0.0])) <= 1e-3


def test_seed_0_plans_as_seed_1_every_time(tmp_path):
    """OMPL takes no seed 0 (it turns the first into 1 and ignores later ones, so that the
    random stream would go on unseeded): every solve with seed 0 is the solve with seed 1."""
    import numpy as np

    from ompl_rolling.planning import RollingSetup
    from ompl_rolling.task import load_task

    path = tmp_path / "task.yaml"
    # A box across the straight way: the global planner samples (the direct connection and
    # the straight segment in M use no random numbers).
    path.write_text(free_ball_task([0.6, 0.0], seed=5, obstacles="{type: box, center: [0.3, 0.0, 0.25], "
                                                                  "size: [0.1, 0.3, 0.5]}"))
    setup = RollingSetup.from_task(load_task(path))
    setup.set_planner("RRTConnect", direct=False)
    zero, other, zero_again, one = (setup.solve(time=20.0, seed=seed) for seed in (0, 7, 0, 1))
    assert zero.status == "exact"
    # The global planner's work tells the random streams apart.
    assert other.stats["collision_checks"] != zero.stats["collision_checks"]
    for plan in (zero_again, one):
        assert plan.stats["collision_checks"] == zero.stats["collision_checks"]
        np.testing.assert_array_equal(plan.x, zero.x)
        np.testing.assert_array_equal(plan.psi, zero.psi)


#: Keeps a core busy until killed: planning beside it runs at about half its speed.
BUSY = "while True:\n    pass\n"

#: A ball that must go round a wall (no direct connection asked for): the default global
#: planner, RRT*, samples, and stops at its first exact γ within its work budget.
AROUND_A_WALL = free_ball_task([0.6, 0.0], (0, 0, 0.4794255, 0.8775826), seed=3, obstacles=(
    "{type: box, center: [0.3, 0.0, 0.25], size: [0.1, 0.6, 0.5]}")).replace(
    "planner: {global: RRTConnect, time: 20.0, seed: 3}", "planner: {time: 60.0, seed: 3, direct: false}")


@pytest.mark.parametrize("planner", ["RRTstar", "PRMstar"])
def test_the_same_plan_under_load(tmp_path, planner):
    """The default planner (RRT*), and a roadmap one (whose own solve is paced by the clock),
    around a wall: the same plan idle and beside two busy processes (half the CPU)."""
    task = tmp_path / "task.yaml"
    task.write_text(AROUND_A_WALL if planner == "RRTstar" else
                    AROUND_A_WALL.replace("planner: {", f"planner: {{global: {planner}, "))
    plan = [sys.executable, "-m", "ompl_rolling.cli", "plan", str(task), "--no-figure", "--json", "--out"]
    [(code, stdout, stderr)] = run_concurrently([plan + [str(tmp_path / "idle.json")]], tmp_path, 300)
    assert code == 0, stderr[-3000:]
    results = run_concurrently([plan + [str(tmp_path / "loaded.json")]] + [[sys.executable, "-c", BUSY]] * 2,
                               tmp_path, 300, wait_for=1)
    code, stdout, stderr = results[0]
    assert code == 0, stderr[-3000:]
    idle, loaded = (json.loads((tmp_path / name).read_bytes()) for name in ("idle.json", "loaded.json"))
    assert idle["status"] == "exact" and idle["stats"]["global_planner_used"] == planner
    [planning] = idle["stats"]["global_planning"]
    assert planning["stopped_by"] == "first exact path" and planning["iterations"] > 10
    assert without_timing_bytes((tmp_path / "idle.json").read_bytes())[0] == \
        without_timing_bytes((tmp_path / "loaded.json").read_bytes())[0]
    assert loaded["stats"]["planning_time"] > 0


#: A ball through a gap that γ's full clearance margin closes: the first global planning
#: spends its whole budget and finds nothing; the second, with a quarter of the margin, passes.
THROUGH_A_GAP = free_ball_task([0.6, 0.0], (0, 0, 0.4794255, 0.8775826), seed=4, obstacles=(
    "{type: box, center: [0.3, 0.56, 0.25], size: [0.1, 0.88, 0.5]}, "
    "{type: box, center: [0.3, -0.56, 0.25], size: [0.1, 0.88, 0.5]}")).replace(
    "planner: {global: RRTConnect, time: 20.0, seed: 4}", "planner: {global: RRTConnect, time: 60.0, seed: 4, direct: false}")

#: The command line, in a process that drew OMPL random numbers before (OMPL's first seed in
#: the process is then its own, from the clock).
CLI_AFTER_OMPL_RANDOMNESS = ("import runpy, sys\nfrom ompl import util as ou\nou.RNG().uniform01()\n"
                             "sys.argv = ['ompl-rolling'] + sys.argv[1:]\n"
                             "runpy.run_module('ompl_rolling.cli', run_name='__main__')\n")


def test_each_global_planning_has_a_stream_of_its_own(tmp_path):
    """A planning that ends by its budget, then another: the second's random stream depends
    on the seed and on its place in the solve alone, not on what OMPL drew before."""
    task = tmp_path / "task.yaml"
    task.write_text(THROUGH_A_GAP)
    args = ["plan", str(task), "--no-figure", "--json", "--out"]
    results = run_concurrently([[sys.executable, "-m", "ompl_rolling.cli"] + args + [str(tmp_path / "a.json")],
                                [sys.executable, "-c", CLI_AFTER_OMPL_RANDOMNESS] + args + [str(tmp_path / "b.json")]],
                               tmp_path, 300)
    for code, _stdout, stderr in results:
        assert code == 0, stderr[-3000:]
    a = json.loads((tmp_path / "a.json").read_bytes())
    assert a["status"] == "exact"
    first, second = a["stats"]["global_planning"][:2]
    assert first["stopped_by"] == "iterations" and not first["exact"]
    assert second["exact"] and second["stopped_by"] == "first exact path"
    assert without_timing_bytes((tmp_path / "a.json").read_bytes())[0] == \
        without_timing_bytes((tmp_path / "b.json").read_bytes())[0]
