# Quick start: `make demo` and `make test`. Both create .venv when it is missing.
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp

.PHONY: test demo bench clean

$(STAMP): pyproject.toml
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -e '.[test]'
	$(VENV)/bin/ompl-rolling info --warm  # compiles the numba kernels once (cached on disk)
	touch $(STAMP)

# Two workers; an idle one takes tests queued for the other (worksteal): the slowest tests no
# longer end the run on one core (when chosen: 4 min 04 s instead of 4 min 44 s here).
test: $(STAMP)
	$(PY) -m pytest -q -m "not slow" -n 2 --dist worksteal

# The paper's corridor: plan, verify, write out/corridor/trajectory.json, corridor.png and corridor.gif.
demo: $(STAMP)
	$(PY) examples/corridor.py --out out/corridor
	$(VENV)/bin/ompl-rolling verify out/corridor/trajectory.json --task configs/corridor.yaml

# Speed and accuracy of the geometry, the local planner and planning, a command's wall time; the plans' targets
# (this package's planner, 10 seeds of the corridor and the clutter tasks; 20 pairs of each
# free-space set against the continuation baseline); then the planner comparison on
# configs/bench (reports: benchmarks/results/*/report.md; about 1 h 30 on 2 cores).
bench: $(STAMP)
	$(PY) benchmarks/bench_geometry.py --out benchmarks/results/geometry.json
	$(PY) benchmarks/bench_local.py --out benchmarks/results/local.json
	$(PY) benchmarks/bench_planning.py --out benchmarks/results/planning.json
	$(PY) benchmarks/bench_startup.py --out benchmarks/results/startup.json
	$(PY) benchmarks/bench_atlas.py --out benchmarks/results/atlas.json
	$(VENV)/bin/ompl-rolling bench configs/corridor.yaml configs/bench/clutter --planners LocalLocal-pair \
	    --runs 10 --jobs 2 --out benchmarks/results/targets
	$(VENV)/bin/ompl-rolling bench configs/bench/free_space --planners LocalLocal-pair,Continuation \
	    --jobs 2 --out benchmarks/results/free_space
	$(VENV)/bin/ompl-rolling bench configs/bench --runs 2 --jobs 2 --out benchmarks/results/comparison

clean:
	rm -rf $(VENV) out build *.egg-info
