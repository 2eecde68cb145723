# navgame: the two set-up-and-run commands of the README.
#   make paper   - create the environment, install, build the FMUs, run the article's experiment
#   make test    - create the environment, install, build the FMUs, run the whole test suite
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
NAVGAME := $(VENV)/bin/navgame
OUT ?= results

.PHONY: paper demo test fmus benchmarks clean

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $@

fmus: $(VENV)/.installed
	$(NAVGAME) build-fmus --out build/fmus

paper: fmus
	$(NAVGAME) run scenarios/demo_two_ships.toml --fmu-dir build/fmus --out $(OUT)/demo_two_ships --overwrite

demo: fmus
	$(NAVGAME) run scenarios/demo_two_ships.toml --fmu-dir build/fmus --out $(OUT)/demo_two_ships --overwrite

test: fmus
	$(PY) -m pytest

clean:
	rm -rf build $(OUT)
