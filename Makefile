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

# torch==2.13.0 first: on these machines it is a local CPU build; the `torch>=2.3` range of the
# `learning` extra (in `all`) is then already satisfied and pip pulls no multi-GB CUDA build.
$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet torch==2.13.0
	$(PY) -m pip install --quiet -e '.[all,dev]'
	touch $(STAMP)

setup: $(STAMP)

lint: setup
	$(PY) -m ruff check .
	$(PY) -m mypy  # the packages and settings: pyproject.toml's [tool.mypy]

test: setup lint
	$(PY) -m pytest -q

# The whole pipeline on 1000 doors, every model at its default epochs: about 4 minutes on a
# 2-core CPU once .venv is built (docs/benchmarks.md).
demo: setup
	$(PY) -m doors.generate --n 1000 --n-test 50 --resolution 32 --out data/demo --resume
	$(PY) -m learning.experiments --demo --jobs $(JOBS)

# The paper's grid, the deployment and the report into reports/paper: 2 h 29 min on the 2-core
# CPU with the store generated (docs/results/README.md).
reproduce: setup
	$(PY) -m doors.generate --n 8000 --n-test 200 --out data/doors --resume
	$(PY) -m learning.experiments --data data/doors --out reports/paper --jobs $(JOBS)

bench: setup
	$(PY) -m bench

clean:
	rm -rf $(VENV) build dist *.egg-info .pytest_cache .ruff_cache
