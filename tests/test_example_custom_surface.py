"""The custom-surface example: a user-defined egg planned past two boxes and verified with a ChartBody."""

import importlib.util
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def load_script(relative):
    spec = importlib.util.spec_from_file_location(Path(relative).stem, ROOT / relative)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_custom_surface_example_plans_exactly_and_verifies(tmp_path, capsys):
    assert load_script("examples/custom_surface.py").main(["--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("egg ") and "exact:" in out and "trajectory verification: OK (10 checks)" in out
    doc = json.loads((tmp_path / "trajectory.json").read_text())
    assert doc["status"] == "exact"
    assert doc["final_error"]["position"] <= 1e-3 and doc["final_error"]["orientation"] <= 1e-3
    assert len(doc["samples"]) > 1000
