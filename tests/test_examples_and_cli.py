"""The demo example, the geometry benchmark script and the CLI run end to end."""

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import free_ball_task
from ompl_rolling.cli import main as cli_main

ROOT = Path(__file__).resolve().parents[1]


def load_script(relative):
    spec = importlib.util.spec_from_file_location(Path(relative).stem, ROOT / relative)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_demo_example_writes_a_verified_trajectory(tmp_path):
    assert load_script("examples/roll_polyline.py").main(["--out", str(tmp_path), "--loops", "2"]) == 0
    doc = json.loads((tmp_path / "trajectory.json").read_text())
    assert doc["format"] == "ompl_rolling/trajectory-1" and doc["status"] == "exact"
    assert doc["object"] == {"shape": "ellipsoid", "semi_axes": [0.15, 0.15, 0.1]}
    contacts = np.array([s["contact"] for s in doc["samples"]])
    assert np.max(np.linalg.norm(np.diff(contacts, axis=0), axis=1)) <= 1e-3
    assert len(doc["segments"]) == 6
    png = (tmp_path / "roll.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    assert not list(tmp_path.glob("*.tmp*")), "temporary files left behind"


def test_benchmark_script_writes_its_results(tmp_path):
    out = tmp_path / "geometry.json"
    assert load_script("benchmarks/bench_geometry.py").main(["--out", str(out), "--runs", "5"]) == 0
    report = json.loads(out.read_text())
    assert set(report["median_ms"]) >= {"exp_map", "log_map", "polyline_roll"}
    assert all(v > 0 for v in report["median_ms"].values())
    assert out.with_suffix(".md").read_text().startswith("| operation |")


def test_cli_info_and_usage_errors(capsys):
    assert cli_main(["info"]) == 0
    assert "ompl_rolling" in capsys.readouterr().out
    result = subprocess.run([sys.executable, "-m", "ompl_rolling.cli", "no-such-command"],
                            capture_output=True, text=True, cwd=ROOT)
    assert result.returncode == 2 and "invalid choice" in result.stderr and "Traceback" not in result.stderr


def test_trajectory_document_keeps_arc_curvatures(triaxial):
    from ompl_rolling.kinematics.rolling import RollingState, roll_path
    from ompl_rolling.trajectory import trajectory_document

    segments = [[0.3, 0.02, 12.0], [1.0, 0.01, 0.0]]
    state = RollingState.of(triaxial.support_chart([0, 0, -1.0]), [0.0, 0.0], 0.0)
    doc = trajectory_document(roll_path(triaxial, state, segments), segments)
    assert doc["segments"] == [{"heading": 0.3, "length": 0.02, "curvature": 12.0}, {"heading": 1.0, "length": 0.01}]


SHORT_CORRIDOR = """
object: {shape: ellipsoid, semi_axes: [0.15, 0.15, 0.10]}
workspace:
  bounds: {x: [-0.3, 1.5], y: [-0.275, 0.275]}
  obstacles:
    - {type: halfspace, normal: [0, 0, 1], offset: 0.25}
    - {type: halfspace, normal: [0, 1, 0], offset: 0.275}
    - {type: halfspace, normal: [0, -1, 0], offset: 0.275}
start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}
goal: {orientation: [0, 0, 0.7071068, 0.7071068], contact: [0.15, 0.0]}
planner: {global: RRTConnect, time: 60.0, seed: 3, local: {neighbourhood: 0.16}}
"""


def test_cli_plans_writes_and_verifies_a_trajectory(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    task = tmp_path / "short.yaml"
    task.write_text(SHORT_CORRIDOR)
    out = tmp_path / "traj.json"
    assert cli_main(["plan", str(task), "--out", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["status"] == "exact" and summary["final_error"]["position"] < 1e-3
    doc = json.loads(out.read_text())
    assert doc["format"] == "ompl_rolling/trajectory-1" and doc["status"] == "exact"
    assert set(doc["stats"]) >= {"planning_time", "rolled_length", "maneuvers", "predicted_maneuvers"}
    samples = doc["samples"]
    contacts = np.array([s["contact"] for s in samples])
    assert np.max(np.linalg.norm(np.diff(contacts, axis=0), axis=1)) <= 1e-3
    # Every segment end is a sample.
    ends = np.cumsum([seg["length"] for seg in doc["segments"]])
    s = np.array([sample["s"] for sample in samples])
    assert np.all(np.min(np.abs(s[None, :] - ends[:, None]), axis=1) < 1e-9)
    assert cli_main(["verify", str(out), "--task", str(task), "--quiet"]) == 0
    # A tampered trajectory (the body lifted off the plane) fails verification: exit 1.
    samples[len(samples) // 2]["position"][2] += 1e-4
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    assert cli_main(["verify", str(bad), "--task", str(task), "--quiet"]) == 1


def test_cli_bad_input_is_one_line_and_exit_2(tmp_path, capsys):
    task = tmp_path / "bad.yaml"
    task.write_text(SHORT_CORRIDOR.replace("semi_axes: [0.15, 0.15, 0.10]", "semi_axes: [0.15, -0.15, 0.10]"))
    assert cli_main(["plan", str(task), "--out", str(tmp_path / "t.json")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "object.semi_axes" in err and "-0.15" in err
    assert not (tmp_path / "t.json").exists()


def test_cli_out_of_time_writes_the_best_trajectory_marked_approximate(tmp_path, capsys):
    task = tmp_path / "far.yaml"
    task.write_text(SHORT_CORRIDOR.replace("contact: [0.15, 0.0]}", "contact: [1.0, 0.0]}"))
    out = tmp_path / "traj.json"
    assert cli_main(["plan", str(task), "--out", str(out), "--time", "0.05", "--quiet"]) == 3
    doc = json.loads(out.read_text())
    assert doc["status"] == "approximate" and doc["final_error"]["position"] > 1e-3
    assert len(doc["samples"]) >= 1


def test_cli_verifies_a_plan_in_free_space(tmp_path):
    task = tmp_path / "free.yaml"
    task.write_text("object: {shape: sphere, radius: 0.1}\n"
                    "workspace: {bounds: {x: [-1, 1], y: [-1, 1]}}\n"
                    "start: {orientation: [0, 0, 0, 1], contact: [0.0, 0.0]}\n"
                    "goal: {orientation: [0, 0, 0, 1], contact: [0.05, 0.02]}\n"
                    "planner: {global: RRTConnect, time: 20.0}\n")
    out = tmp_path / "traj.json"
    assert cli_main(["plan", str(task), "--out", str(out), "--quiet"]) == 0
    assert cli_main(["verify", str(out), "--task", str(task), "--quiet"]) == 0
    assert (tmp_path / "traj.summary.png").exists()


def test_trajectory_files_by_suffix_read_back_alike(tmp_path):
    """.json, .json.gz and .npz hold the same trajectory; every command reads each; --max-step
    thins the samples."""
    from ompl_rolling.trajectory import read_trajectory
    task = tmp_path / "free.yaml"
    task.write_text(free_ball_task([0.3, 0.1], seed=2))
    files = [tmp_path / name for name in ("t.json", "t.json.gz", "t.npz")]
    for out in files:
        assert cli_main(["plan", str(task), "--out", str(out), "--quiet"]) == 0
        assert cli_main(["verify", str(out), "--task", str(task), "--quiet"]) == 0
    assert (tmp_path / "t.summary.png").exists() and not (tmp_path / "t.json.summary.png").exists()
    plain, packed, arrays = (read_trajectory(f) for f in files)
    for other in (packed, arrays):
        for key in ("s", "R", "t", "contact", "u", "psi"):
            np.testing.assert_array_equal(getattr(other, key), getattr(plain, key))
        assert other.stats.keys() == plain.stats.keys() and other.status == plain.status
        assert other.object == plain.object and other.stats["rolled_length"] == plain.stats["rolled_length"]
        np.testing.assert_array_equal(other.segments, plain.segments)
    assert files[1].stat().st_size < 0.5 * files[0].stat().st_size
    assert cli_main(["animate", str(files[2]), "-o", str(tmp_path / "t.png"), "--quiet"]) == 0
    coarse = tmp_path / "coarse.json.gz"
    assert cli_main(["plan", str(task), "--out", str(coarse), "--max-step", "0.005", "--no-figure", "--quiet"]) == 0
    thinned = read_trajectory(coarse)
    assert np.max(np.diff(thinned.s)) <= 0.005 + 1e-12 and len(thinned) < 0.5 * len(plain)
    assert np.max(np.diff(plain.s)) <= 1e-3 + 1e-12  # the format's 1 mm by default


def test_plan_refuses_an_unknown_trajectory_suffix(tmp_path, capsys):
    task = tmp_path / "free.yaml"
    task.write_text(free_ball_task([0.3, 0.1], seed=2))
    assert cli_main(["plan", str(task), "--out", str(tmp_path / "t.yaml")]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and ".json, .json.gz, .npz" in err and len(err.strip().splitlines()) == 1
    assert cli_main(["plan", str(task), "--out", str(tmp_path / "t.json"), "--max-step", "0"]) == 2
    assert "--max-step" in capsys.readouterr().err


def test_simple_setup_example_plans_verifies_and_draws(tmp_path, capsys):
    assert load_script("examples/simple_setup.py").main(["--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("exact: position error") and "trajectory verification: OK" in out
    doc = json.loads((tmp_path / "trajectory.json").read_text())
    assert doc["status"] == "exact" and doc["format"] == "ompl_rolling/trajectory-1"
    assert (tmp_path / "summary.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_compare_planners_example_writes_a_report(tmp_path, capsys):
    assert load_script("examples/compare_planners.py").main(["--out", str(tmp_path), "--time", "2"]) == 0
    report = (tmp_path / "report.md").read_text()
    assert "| free_sphere | LocalLocal-pair | 2/2 |" in report and "control-RRT" in report
    assert (tmp_path / "benchmark.db").stat().st_size > 10_000


def test_cli_animates_draws_and_exports_a_trajectory(tmp_path, capsys):
    from PIL import Image

    assert load_script("examples/roll_polyline.py").main(["--out", str(tmp_path), "--loops", "1"]) == 0
    trajectory = str(tmp_path / "trajectory.json")
    assert cli_main(["animate", trajectory, "-o", str(tmp_path / "roll.gif"), "--frames", "6", "--quiet"]) == 0
    with Image.open(tmp_path / "roll.gif") as gif:
        assert gif.n_frames == 6 and min(gif.size) > 200
    capsys.readouterr()
    assert cli_main(["animate", trajectory, "-o", str(tmp_path / "scene.glb"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["bytes"] > 10_000
    assert cli_main(["animate", trajectory, "-o", str(tmp_path / "roll.png"), "--fps", "5"]) == 2
    assert "--fps: only for animations" in capsys.readouterr().err


def test_corridor_example_plans_verifies_and_draws(tmp_path, capsys):
    """What `make demo` runs: the paper's corridor, planned, verified, drawn and animated."""
    from PIL import Image

    assert load_script("examples/corridor.py").main(["--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("exact: position error") and "trajectory verification: OK" in out
    assert json.loads((tmp_path / "trajectory.json").read_text())["status"] == "exact"
    with Image.open(tmp_path / "corridor.png") as png:
        assert png.size[0] > 1000 and len(png.getcolors(1 << 20) or []) > 50  # a picture, not a blank
    with Image.open(tmp_path / "corridor.gif") as gif:
        assert gif.n_frames > 50


def test_custom_surface_example_plans_exactly_and_verifies(tmp_path, capsys):
    """A user-defined egg planned past two boxes and verified with a ChartBody."""
    assert load_script("examples/custom_surface.py").main(["--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("egg ") and "exact:" in out and "trajectory verification: OK (10 checks)" in out
    doc = json.loads((tmp_path / "trajectory.json").read_text())
    assert doc["status"] == "exact"
    assert doc["final_error"]["position"] <= 1e-3 and doc["final_error"]["orientation"] <= 1e-3
    assert len(doc["samples"]) > 1000


@pytest.mark.parametrize("argv, message", [
    (["--figure", "x.gif"], "--figure: expected .png, .svg, .pdf (animations: ompl-rolling animate)"),
    (["--figure", "{out}"], "--figure: expected .png, .svg, .pdf"),  # the trajectory file is no picture
])
def test_cli_plan_refuses_a_bad_figure_before_planning(argv, message, tmp_path, capsys):
    out = tmp_path / "t.json"
    argv = [a.replace("{out}", str(out)) for a in argv]
    assert cli_main(["plan", str(ROOT / "configs" / "corridor.yaml"), "--out", str(out), *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1, err
    assert not out.exists()
