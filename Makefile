# One command sets a fresh machine up and runs the main job (`make demo`), one the tests
# (`make test`). Everything goes into .venv; nothing relies on packages installed by hand.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
# Grid runs trained at once (learning.experiments --jobs), one torch thread each on 2 cores.
JOBS ?= 2
export PYOPENGL_PLATFORM ?= egl

.PHONY: setup test lint demo reproduce bench clean

# torch first, so that the `torch>=2.3` range of the `learning` extra (in `all`) is already
# satisfied and pip pulls no other build. On this project's machines the configured index serves
# torch 2.13.0 as a CPU build; elsewhere PyPI's Linux torch is the multi-GB CUDA build: set
# TORCH_INDEX=https://download.pytorch.org/whl/cpu (and TORCH_VERSION to one it serves).
TORCH_VERSION ?= 2.13.0
TORCH_INDEX ?=
$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet torch==$(TORCH_VERSION) $(if $(TORCH_INDEX),--index-url $(TORCH_INDEX))
	$(PY) -m pip install --quiet -e '.[all,dev]'
	touch $(STAMP)

setup: $(STAMP)

lint: setup
	$(PY) -m ruff check .
	$(PY) -m mypy  # the packages and settings: pyproject.toml's [tool.mypy]

test: setup lint
	$(PY) -m pytest -q

# The whole pipeline on 1000 doors, every model at its fixed default epochs: about 3.5 minutes
# on a 2-core CPU once .venv is built (docs/benchmarks.md).
demo: setup
	$(PY) -m doors.generate --n 1000 --n-test 50 --resolution 32 --out data/demo --resume
	$(PY) -m learning.experiments --demo --jobs $(JOBS)

# The paper's grid, the deployment and the report into reports/paper: 65 min on the 2-core
# CPU on 2026-12-24, the store generated from nothing (docs/results/README.md). Each step's
# start, end, seconds and exit status are appended to REPRODUCE_LOG, the record's timing log.
REPRODUCE_LOG ?= reports/paper/reproduce_times.log
timed = start=$$(date -u +%FT%TZ); t0=$$(date +%s); $(1); \
	status=$$?; echo "$$start $$(date -u +%FT%TZ) $$(( $$(date +%s) - t0 )) s status $$status: $(1)" \
	>> $(REPRODUCE_LOG); exit $$status

reproduce:
	@mkdir -p $(dir $(REPRODUCE_LOG))
	@echo "$$(date -u +%FT%TZ) make reproduce on $$(nproc) CPUs, JOBS=$(JOBS), commit $$(git rev-parse --short HEAD 2>/dev/null)" >> $(REPRODUCE_LOG)
	$(call timed,$(MAKE) --no-print-directory setup)
	$(call timed,$(PY) -m doors.generate --n 8000 --n-test 200 --out data/doors --resume)
	$(call timed,$(PY) -m learning.experiments --data data/doors --out reports/paper --jobs $(JOBS))

bench: setup
	$(PY) -m bench

clean:
	rm -rf $(VENV) build dist *.egg-info .pytest_cache .ruff_cache
