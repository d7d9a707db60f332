"""The Planner Arena database of a benchmark, from OMPL's own logs.

Each run's ``ompl.tools.Benchmark`` log is read by OMPL's ``readBenchmarkLog`` (what
``ompl_benchmark_statistics`` does) into SQLite. The runs of one task, logged as
separate experiments, are then merged into one experiment named after the task, and
the rolling metrics OMPL does not know are added as columns of ``runs``
(OMPL's post-run callback gets a copy of the run's properties, so they cannot be
logged by OMPL itself).
"""

from __future__ import annotations

import contextlib
import io
import math
import os
import sqlite3
from pathlib import Path

#: Columns added to OMPL's ``runs`` table: name → (SQL type, RunRecord attribute).
EXTRA_COLUMNS = {
    "rolling_task_group": "VARCHAR(512)",
    "rolling_status": "VARCHAR(16)",
    "rolling_verified": "BOOLEAN",
    "rolling_exact_verified": "BOOLEAN",
    "rolling_position_error": "REAL",
    "rolling_orientation_error": "REAL",
    "rolling_planning_time": "REAL",
    "rolling_length": "REAL",
    "rolling_maneuvers": "INTEGER",
    "rolling_collision_checks": "INTEGER",
    "rolling_seed": "INTEGER",
    "rolling_reason": "TEXT",
    "rolling_corners": "INTEGER",
    "rolling_reference_length": "REAL",
    "rolling_lower_bound": "REAL",
    "rolling_wall_time": "REAL",
    "rolling_setup_time": "REAL",
    "rolling_verify_time": "REAL",
    "rolling_execution_time": "REAL",
}


def _values(record) -> list:
    def finite(x):
        return float(x) if math.isfinite(x) else None
    return [record.group, record.status, int(record.verified), int(record.exact_verified),
            finite(record.position_error), finite(record.orientation_error), record.planning_time,
            record.rolled_length, record.maneuvers, record.collision_checks, record.seed, record.reason,
            record.corners, finite(record.reference_length), finite(record.lower_bound), finite(record.wall_time),
            record.setup_time, record.verify_time, finite(record.execution_time)]


def write_database(records, destination: Path, log_folder: Path) -> Path:
    """Write each record's OMPL log into ``log_folder`` and build the SQLite database
    ``destination`` from them (replaced atomically)."""
    from ompl.tools import computeViews, readBenchmarkLog

    log_folder.mkdir(parents=True, exist_ok=True)
    for old in log_folder.glob("*.log"):
        old.unlink()
    logged, logs = [], []
    for k, record in enumerate(records):
        if record.log:  # a run that raised has no log; it stays in the report
            path = log_folder / f"{k:05d}.log"
            path.write_text(record.log)
            logs.append(str(path))
            logged.append(record)
    destination.parent.mkdir(parents=True, exist_ok=True)
    tmp = destination.with_name(destination.name + ".tmp")
    tmp.unlink(missing_ok=True)
    try:
        with contextlib.redirect_stdout(io.StringIO()):  # it prints a line per log
            readBenchmarkLog(str(tmp), logs, False)
        with contextlib.closing(sqlite3.connect(tmp)) as db, db:
            _add_metrics(db, logged)
            _merge_experiments(db)
        with contextlib.redirect_stdout(io.StringIO()):
            computeViews(str(tmp), False)
        os.replace(tmp, destination)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return destination


def _add_metrics(db, records) -> None:
    for column, sql_type in EXTRA_COLUMNS.items():
        db.execute(f"ALTER TABLE runs ADD {column} {sql_type}")
    assignments = ", ".join(f"{c} = ?" for c in EXTRA_COLUMNS)
    for record in records:
        experiment = f"{record.task}::{record.planner}::{record.run}"
        cursor = db.execute(f"UPDATE runs SET {assignments} WHERE experimentid = "
                            "(SELECT id FROM experiments WHERE name = ?)", [*_values(record), experiment])
        if cursor.rowcount != 1:
            raise RuntimeError(f"benchmark database: expected one run of {experiment}, found {cursor.rowcount}")


def _merge_experiments(db) -> None:
    """One experiment per task: the runs of ``task::planner::k`` move to experiment ``task``."""
    rows = db.execute("SELECT id, name, totaltime FROM experiments ORDER BY id").fetchall()
    by_task: dict[str, list] = {}
    for id_, name, total in rows:
        by_task.setdefault(name.split("::")[0], []).append((id_, total))
    for task, members in by_task.items():
        keep = members[0][0]
        ids = [m[0] for m in members]
        marks = ",".join("?" * len(ids))
        db.execute(f"UPDATE runs SET experimentid = ? WHERE experimentid IN ({marks})", [keep, *ids])
        runs_per_planner = db.execute("SELECT MAX(n) FROM (SELECT COUNT(*) AS n FROM runs WHERE experimentid = ? "
                                      "GROUP BY plannerid)", [keep]).fetchone()[0]
        db.execute("UPDATE experiments SET name = ?, totaltime = ?, runcount = ? WHERE id = ?",
                   [task, sum(m[1] for m in members), runs_per_planner, keep])
        db.execute(f"DELETE FROM experiments WHERE id IN ({marks}) AND id != ?", [*ids, keep])


def read_runs(database: Path) -> list[dict]:
    """Every run of the database with its task, planner and rolling metrics."""
    columns = ", ".join(f"r.{c}" for c in EXTRA_COLUMNS)
    with contextlib.closing(sqlite3.connect(database)) as db:
        db.row_factory = sqlite3.Row
        rows = db.execute(f"SELECT e.name AS task, p.name AS planner, r.time AS ompl_time, {columns} "
                          "FROM runs r JOIN experiments e ON r.experimentid = e.id "
                          "JOIN plannerConfigs p ON r.plannerid = p.id ORDER BY r.id").fetchall()
    # OMPL's Benchmark names the planners of a geometric setup "geometric_<name>".
    return [{**dict(row), "planner": row["planner"].removeprefix("geometric_")} for row in rows]
