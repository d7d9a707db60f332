"""The journal of a benchmark sweep, so that an interrupted or crashed sweep loses nothing.

``OUT/sweep.json`` holds what the sweep was asked to do (the runs, the command, a digest of
every task file with the files it names); ``OUT/journal/NNNNN.json`` one finished run each (its record and its OMPL
log), written atomically as the run arrives. ``bench --resume OUT`` reads both and does only
the runs that have no entry: none is redone, none counted twice, and the database and report
are rebuilt from all of them.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict
from pathlib import Path

from ..errors import InvalidInputError
from ..trajectory import write_text_atomic
from .runner import RunRecord, RunSpec

_FORMAT = "ompl_rolling/bench-sweep-1"
SWEEP_FILE = "sweep.json"
JOURNAL_FOLDER = "journal"


def run_key(run) -> tuple:
    """What identifies a run within a sweep (a RunSpec's or a RunRecord's): task, planner, k."""
    return (run.name if isinstance(run, RunSpec) else run.task, run.planner, run.run)


def _digest(path: str) -> str:
    """SHA-256 of a task file and of the files it names (a user's surface module, meshes):
    an edit to any of them makes another task."""
    task = Path(path)
    h = hashlib.sha256(task.read_bytes())
    for name in _files_named(task):
        named = task.parent / name
        h.update(b"\0" + name.encode() + b"\0" + (named.read_bytes() if named.is_file() else b"missing"))
    return h.hexdigest()


def _files_named(task: Path) -> list[str]:
    import yaml
    try:
        document = yaml.safe_load(task.read_text())
    except (OSError, ValueError, yaml.YAMLError):
        return []  # a task that cannot be read is refused when it is loaded
    if not isinstance(document, dict):
        return []
    names = []
    obj = document.get("object")
    if isinstance(obj, dict) and isinstance(obj.get("module"), str):
        names.append(obj["module"])
    workspace = document.get("workspace")
    obstacles = workspace.get("obstacles") if isinstance(workspace, dict) else None
    for obstacle in obstacles if isinstance(obstacles, list) else []:
        if isinstance(obstacle, dict) and isinstance(obstacle.get("file"), str):
            names.append(obstacle["file"])
    return names


def start(out: Path, specs: list[RunSpec], command: str) -> None:
    """Begin a sweep in ``out``: write its ``sweep.json`` and empty its journal."""
    folder = Path(out) / JOURNAL_FOLDER
    folder.mkdir(parents=True, exist_ok=True)
    for old in folder.glob("*.json"):
        old.unlink()
    write_text_atomic(json.dumps({"format": _FORMAT, "command": command, "runs": [asdict(s) for s in specs],
                                  "task_digests": {s.task: _digest(s.task) for s in specs}}, indent=1),
                      Path(out) / SWEEP_FILE)


def add(out: Path, index: int, record: RunRecord) -> None:
    """Journal one finished run (``index``: its place among the sweep's runs)."""
    write_text_atomic(json.dumps(asdict(record)), Path(out) / JOURNAL_FOLDER / f"{index:05d}.json")


def read_sweep(out: Path) -> tuple[list[RunSpec], str]:
    """The runs and the command of the sweep in ``out``; a clear error if there is none, or
    if a task file changed since it started (its runs would not be comparable)."""
    path = Path(out) / SWEEP_FILE
    try:
        document = json.loads(path.read_text())
        if document.get("format") != _FORMAT:
            raise ValueError(f"format {document.get('format')!r}")
        specs = [RunSpec(**s) for s in document["runs"]]
    except FileNotFoundError:
        raise InvalidInputError("--resume", str(out), f"no sweep to resume there (no {SWEEP_FILE})") from None
    except (ValueError, TypeError, KeyError) as exc:
        raise InvalidInputError("--resume", str(path), f"not a sweep file of this version ({exc})") from None
    for task, digest in document["task_digests"].items():
        if not Path(task).is_file() or _digest(task) != digest:
            raise InvalidInputError("--resume", str(out), f"the task file {task} (or a file it names) changed or is "
                                                          "gone since the sweep started: start a new sweep")
    return specs, document["command"]


def finished(out: Path, specs: list[RunSpec]) -> dict[int, RunRecord]:
    """The journaled runs of the sweep, by their index in ``specs``. An entry that cannot be
    read (a crash while writing leaves none: writes are atomic) or that is not the run of its
    index is ignored: that run is done again."""
    records = {}
    for path in sorted((Path(out) / JOURNAL_FOLDER).glob("*.json")):
        try:
            index = int(path.stem)
            record = RunRecord(**json.loads(path.read_text()))
        except (ValueError, TypeError):
            continue
        if 0 <= index < len(specs) and run_key(record) == run_key(specs[index]):
            records[index] = record
    return records
