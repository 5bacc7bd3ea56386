# Every user-facing target sets up .venv, installs the project and builds the
# FMUs first, so each works on a fresh clone with only the system Python.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
FMUS   := build/fmus/HydraulicServoAxis.fmu build/fmus/PositionController.fmu build/fmus/FaultManager.fmu
FMU_SOURCES := $(shell find fmus src/faultmanager src/servoaxis/fmubuild -type f -not -name "*.pyc" 2>/dev/null) build_fmu.py
# fmusim, the Reference FMUs' C importer (tests/test_fmu_importers.py), from the shared folder
# beside the checkout; built once into build/tools (its script installs its Debian build deps)
FMUSIM_SH := $(wildcard ../shared/tools/fmusim/build.sh)
TOOLS := $(if $(FMUSIM_SH),build/tools/fmusim)

.PHONY: all venv bytecode fmus tools demo test test-fast lint bench clean

all: fmus

# the exact versions of requirements.lock, then the project itself (editable, no dependencies of its own)
$(STAMP): pyproject.toml requirements.lock
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.lock
	$(PY) -m pip install --quiet --no-deps -e .
	touch $(STAMP)

venv: $(STAMP)

# the project's bytecode, written once: an editable install compiles nothing, and where
# PYTHONDONTWRITEBYTECODE is set (this CI machine) every process - each campaign worker among
# them - compiled the sources again (~0.1 s of a worker's start); up-to-date files are skipped
bytecode: $(STAMP)
	$(PY) -m compileall -q src

build/fmus/.stamp: $(STAMP) $(FMU_SOURCES)
	$(PY) build_fmu.py --out build/fmus
	touch $@

fmus: build/fmus/.stamp

build/tools/fmusim: $(FMUSIM_SH)
	bash $(FMUSIM_SH) build/tools

tools: $(TOOLS)

demo: fmus
	$(VENV)/bin/servoaxis demo --out out/demo

test: fmus tools bytecode
	$(PY) -m pytest -q

# the quick tests only (under a minute): no campaigns, long closed loops, builds or installs
test-fast: fmus bytecode
	$(PY) -m pytest -q -m "not slow"

# the guardrails, first in CI: lint and format (ruff, with a complexity cap), types (mypy, strict on
# the core); the C compiles with -Wall -Wextra -Werror in every build
lint: venv
	$(VENV)/bin/ruff check src tests fmus campaigns build_fmu.py
	$(VENV)/bin/ruff format --check src tests fmus campaigns build_fmu.py
	$(VENV)/bin/mypy

bench: fmus bytecode
	$(VENV)/bin/servoaxis bench --out out/bench

clean:
	rm -rf build out
