# granwave: set-up, demo and tests, each in its own virtual environment (.venv)
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
SOURCES := pyproject.toml CMakeLists.txt $(wildcard cmake/*.py pair_style/* pyscripts/granwave/*.py pyscripts/granwave/*/*.py inputs/*.in)

.PHONY: demo test lint clean

$(VENV)/.installed: $(SOURCES)
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet ".[test]"
	touch $@

## demo: set up, run the elastic and elasto-plastic chain and a small hexagonal packing hit on
## one bead, and write their figures to out/demo (the packing's under out/demo/packing)
demo: $(VENV)/.installed
	$(VENV)/bin/granwave demo --out out/demo

## test: set up, check style and run the test suite
test: $(VENV)/.installed
	$(VENV)/bin/ruff check .
	$(PY) -m pytest -q

clean:
	rm -rf $(VENV) build out
