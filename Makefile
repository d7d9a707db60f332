# Quick start: `make demo` and `make test`. Both create .venv when it is missing.
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp

.PHONY: test demo bench clean

$(STAMP): pyproject.toml
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -e '.[test]'
	touch $(STAMP)

test: $(STAMP)
	$(PY) -m pytest -q -m "not slow"

demo: $(STAMP)
	$(PY) examples/roll_polyline.py --out out/demo

bench: $(STAMP)
	$(PY) benchmarks/bench_geometry.py --out benchmarks/results/geometry.json
	$(PY) benchmarks/bench_local.py --out benchmarks/results/local.json

clean:
	rm -rf $(VENV) out build *.egg-info
