# navgame: the two set-up-and-run commands of the README.
#   make paper   - create the environment, install, build the FMUs, run the article's experiment
#                  (over SEEDS, default 1-5: make paper SEEDS=1-20 for a wider spread)
#   make test    - create the environment, install, build the FMUs, run the whole test suite
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
NAVGAME := $(VENV)/bin/navgame
OUT ?= results
SEEDS ?= 1-5
STAMP := $(shell date +%Y%m%d-%H%M%S)

.PHONY: paper demo test fmus benchmarks encounter-benchmark clean

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $@

fmus: $(VENV)/.installed
	$(NAVGAME) build-fmus --out build/fmus

paper: fmus
	$(NAVGAME) experiment paper --seeds $(SEEDS) --fmu-dir build/fmus --out $(OUT)/paper-$(STAMP)
	@echo "Open $(OUT)/paper-$(STAMP)/REPRODUCTION.md (claims vs measurement), results.csv and figure_set_*.png"

demo: fmus
	$(NAVGAME) run scenarios/demo_two_ships.toml --fmu-dir build/fmus --out $(OUT)/demo-$(STAMP)

test: fmus
	$(PY) -m pytest

clean:
	rm -rf build   # results are never deleted by make

benchmarks: fmus
	$(PY) tests/benchmarks/bench_cosim.py --out .

encounter-benchmark: fmus
	$(NAVGAME) benchmark --set full --out $(OUT)/benchmark-$(STAMP)
	@echo "Open $(OUT)/benchmark-$(STAMP)/BENCHMARK.md (G vs NG per target behaviour)"
