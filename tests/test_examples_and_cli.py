"""The demo example, the geometry benchmark script and the CLI run end to end."""

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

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
