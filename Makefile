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

# Most tests run on one core: TEST_JOBS pytest-xdist workers share the files out, each file's tests
# on one worker (they share its fixtures; the Ray tests, all in one file, never start two clusters).
TEST_JOBS ?= 2
test: setup lint
	$(PY) -m pytest -q -n $(TEST_JOBS) --dist loadfile

# The whole pipeline on 1000 doors at 10 % labeled, every model at its fixed default epochs:
# about 3 minutes on a 2-core CPU once .venv is built (docs/benchmarks.md).
demo: setup
	$(PY) -m doors.generate --n 1000 --n-test 50 --resolution 32 --out data/demo --resume
	$(PY) -m learning.experiments --demo --jobs $(JOBS)

# Every published set from a fresh checkout (docs/results/README.md lists them): the paper's grid,
# then the perception set, the mechanism set and the engines' deployments, each a target below
# that `make reproduce` calls in turn (each resumes where a killed one stopped). Each step's
# start, end, seconds and exit status are appended to REPRODUCE_LOG, the record's timing log;
# its first line names the CPU. The paper's grid took 65 min on the 2-core CPU on 2026-12-24
# (docs/results/README.md); `make reproduce` whole has not been timed yet.
# N, N_TEST, N_MIXED_TEST, DATA and OUT size and place it (a smoke run: N=40 N_TEST=6).
N ?= 8000
N_TEST ?= 200
N_MIXED_TEST ?= 400
DATA ?= data
OUT ?= reports
REPRODUCE_LOG ?= $(OUT)/paper/reproduce_times.log
timed = start=$$(date -u +%FT%TZ); t0=$$(date +%s); $(1); \
	status=$$?; echo "$$start $$(date -u +%FT%TZ) $$(( $$(date +%s) - t0 )) s status $$status: $(1)" \
	>> $(REPRODUCE_LOG); exit $$status
GEO_RUN = $(OUT)/perception/runs/ssnp-geo_k0.1_s0_m10
MIXED_GEO_RUN = $(OUT)/mechanisms/runs/ssnp-geo_k0.1_s0_m10
# the line that starts each set's part of the log: the target, the CPU and the commit
log_header = @mkdir -p $(dir $(REPRODUCE_LOG)); echo "$$(date -u +%FT%TZ) make $(1) on $$(nproc) CPUs ($$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); $$(grep -o -m1 avx512f /proc/cpuinfo || echo no avx512f)), JOBS=$(JOBS), commit $$(git rev-parse --short HEAD 2>/dev/null)" >> $(REPRODUCE_LOG)
# an adaptive deployment into $(2) unless it is complete there: $(call deploy,RUN,DIR,FLAGS)
deploy = test -f $(2)/adapt.json || $(PY) -m learning.adapt --run $(1) --out $(2) $(3)

.PHONY: reproduce-paper reproduce-perception reproduce-mechanisms reproduce-engines

reproduce: reproduce-paper reproduce-perception reproduce-mechanisms reproduce-engines

reproduce-paper:
	$(call log_header,reproduce-paper)
	$(call timed,$(MAKE) --no-print-directory setup)
	$(call timed,$(PY) -m doors.generate --n $(N) --n-test $(N_TEST) --out $(DATA)/doors --resume)
	$(call timed,$(PY) -m learning.experiments --data $(DATA)/doors --out $(OUT)/paper --jobs $(JOBS))

# The front-end of each seed and the models built on it, at every fraction (docs/results/geo/).
reproduce-perception: setup
	$(call log_header,reproduce-perception)
	$(call timed,$(PY) -m doors.generate --n $(N) --n-test $(N_TEST) --out $(DATA)/doors --resume)
	$(call timed,$(PY) -m learning.experiments --data $(DATA)/doors --out $(OUT)/perception --models ssnp-geo ns-geo probe-geo --images-per-door 10 --adapt-models ssnp-geo --jobs $(JOBS))

# Doors and sliders in one store, half each (docs/results/mechanisms/), beside the doors-only sets.
reproduce-mechanisms: setup
	$(call log_header,reproduce-mechanisms)
	$(call timed,$(PY) -m doors.generate --n $(N) --n-test $(N_MIXED_TEST) --mechanisms door slider --out $(DATA)/mixed --resume)
	$(call timed,$(PY) -m learning.experiments --data $(DATA)/mixed --out $(OUT)/mechanisms --models ssnp np ns oracle probe ssnp-geo --fractions 0.1 --images-per-door 10 --adapt-models ssnp np ssnp-geo --jobs $(JOBS))
	$(call timed,$(call deploy,$(MIXED_GEO_RUN),$(OUT)/mechanisms/adapt_pybullet/ssnp-geo_k0.1_s0_m10,--data $(DATA)/mixed --executor pybullet --strategy ucb))
	$(call timed,$(PY) -m bench.mechanisms --runs $(OUT)/mechanisms/runs --record $(OUT)/paper/runs $(OUT)/perception/runs --adapt $(foreach m,ssnp np ssnp-geo,$(OUT)/mechanisms/adapt/$(m)_k0.1_s0_m10/adapt.json) $(OUT)/mechanisms/adapt_pybullet/ssnp-geo_k0.1_s0_m10/adapt.json --out $(OUT)/mechanisms)

# The deployments with a physics engine executing the tries, or shown MuJoCo's renders
# (docs/results/engines/), on the runs of the paper's grid and of the perception set.
reproduce-engines: setup
	$(call log_header,reproduce-engines)
	$(call timed,$(call deploy,$(GEO_RUN),$(OUT)/engines/ssnp-geo_k0.1_s0_m10/pybullet,--data $(DATA)/doors --executor pybullet --strategy ucb random))
	$(call timed,$(call deploy,$(GEO_RUN),$(OUT)/engines/ssnp-geo_k0.1_s0_m10/mujoco_50,--data $(DATA)/doors --executor mujoco --strategy ucb --max-doors 50))
	$(call timed,$(call deploy,$(GEO_RUN),$(OUT)/engines/ssnp-geo_k0.1_s0_m10/pybullet_mujoco_renders,--data $(DATA)/doors --executor pybullet --renderer mujoco --strategy ucb))
	$(call timed,$(call deploy,$(OUT)/paper/runs/ssnp_k0.1_s0_m10,$(OUT)/engines/ssnp_k0.1_s0_m10/pybullet,--data $(DATA)/doors --executor pybullet --strategy ucb))
	$(call timed,$(call deploy,$(OUT)/paper/runs/ssnp_k0.1_s0_m10,$(OUT)/engines/ssnp_k0.1_s0_m10/mujoco_50,--data $(DATA)/doors --executor mujoco --strategy ucb --max-doors 50))
	$(call timed,$(call deploy,$(OUT)/paper/runs/np_k0.1_s0_m10,$(OUT)/engines/np_k0.1_s0_m10/pybullet,--data $(DATA)/doors --executor pybullet --strategy ucb))
	$(call timed,$(call deploy,$(OUT)/paper/runs/np_k0.1_s0_m10,$(OUT)/engines/np_k0.1_s0_m10/mujoco_50,--data $(DATA)/doors --executor mujoco --strategy ucb --max-doors 50))

bench: setup
	$(PY) -m bench

clean:
	rm -rf $(VENV) build dist *.egg-info .pytest_cache .ruff_cache
