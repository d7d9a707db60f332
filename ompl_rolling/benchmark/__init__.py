"""Planner comparison (``ompl-rolling bench``): every compared planner on a suite of
task files, over several seeds; OMPL's Planner Arena database, a JSON file of the runs
and a Markdown report with plots.

    specs = task_specs(["configs/bench"], list(compared_planners()), runs=2, set_runs=1, time_limit=None)
    outcome = run_benchmark(specs, Path("out/bench"), jobs=2)
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path

from ..trajectory import write_text_atomic
from . import journal
from .database import read_runs, write_database
from .planners import check_planner_names, compared_planners
from .report import summarize, write_report
from .runner import RunRecord, RunSpec, record_dict, run_all, run_one, task_specs

__all__ = ["BenchmarkOutcome", "RunRecord", "RunSpec", "check_planner_names", "compared_planners", "read_runs",
           "run_benchmark", "run_one", "summarize", "task_specs"]


@dataclass(frozen=True)
class BenchmarkOutcome:
    """Where the results went, the summary rows, and whether every run was done."""

    records: list
    rows: list
    report: Path
    database: Path | None
    complete: bool


def run_benchmark(specs, out: Path, *, jobs: int = 1, backend: str = "process", scheduler: str | None = None,
                  progress=None, command: str = "", resume: bool = False) -> BenchmarkOutcome:
    """Do the runs and write ``out/runs.json``, ``out/benchmark.db`` (with ``out/logs/``)
    and ``out/report.md`` with its plots. Interrupted (Ctrl-C), it writes what was done.

    Every finished run is journaled in ``out`` as it arrives (:mod:`.journal`); with
    ``resume`` the runs journaled there by an earlier call with the same ``specs`` (see
    :func:`.journal.read_sweep`) are kept and only the others are done."""
    out = Path(out)
    started = time.perf_counter()
    if resume:
        done = journal.finished(out, specs)
    else:
        journal.start(out, specs, command)
        done = {}
    index_of = {journal.run_key(s): i for i, s in enumerate(specs)}
    records, complete = list(done.values()), True
    try:
        todo = [s for i, s in enumerate(specs) if i not in done]
        for record in run_all(todo, jobs=jobs, backend=backend, scheduler=scheduler, progress=progress):
            journal.add(out, index_of[journal.run_key(record)], record)
            records.append(record)
    except KeyboardInterrupt:
        complete = False
    elapsed = time.perf_counter() - started
    # The order the runs finished in is not reproducible; the order they were asked for is.
    planner_order = {p: i for i, p in enumerate(dict.fromkeys(s.planner for s in specs))}
    records.sort(key=lambda r: (r.task, planner_order[r.planner], r.run))
    plain = [record_dict(r) for r in records]
    write_text_atomic(json.dumps({"command": command, "complete": complete, "elapsed": elapsed, "runs": plain},
                                 indent=1), out / "runs.json")
    database = write_database(records, out / "benchmark.db", out / "logs") if any(r.log for r in records) else None
    title = "Planner comparison" + ("" if complete else f" (interrupted after {len(records)} of {len(specs)} runs)")
    report = write_report(plain, out, title=title, command=command, elapsed=elapsed, database=database) \
        if plain else None
    return BenchmarkOutcome(records, summarize(plain), report, database, complete)
