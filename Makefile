# make evolve: install what is missing, then evolve an FSA for the default task.
# make test:   install what is missing, then run every test.
SHELL := /bin/bash
ROOT := $(CURDIR)
VENV := $(ROOT)/.venv
PY := $(VENV)/bin/python
VENV_STAMP := $(VENV)/.fsa_evolve-installed
BUILD_STAMP := $(ROOT)/build/.fsa_evolve-built
RUN := source $(ROOT)/env.sh &&
TASK ?= reach
# Seed 1 with the task defaults is the run whose FSA ships as config/fsa/reach.yaml (the only
# run, not chosen among several): make evolve repeats it exactly.
SEED ?= 1
EVOLVE_ARGS ?=
PYTEST_ARGS ?=
# Test files are shared out whole to this many pytest-xdist workers (0: all in one process).
TEST_WORKERS ?= 2

.PHONY: help deps apt evolve test bench clean

help:
	@echo "make evolve   install what is missing, then evolve an FSA for task '$(TASK)'"
	@echo "make test     install what is missing, then run every test"
	@echo "make bench    run the benchmarks in bench/"
	@echo "make deps     only install (Debian packages, the venv, the catkin build)"

deps: apt $(VENV_STAMP) $(BUILD_STAMP)

apt:
	@tools/ensure-apt.sh

$(VENV_STAMP): requirements.txt setup.py package.xml | apt
	@test -x $(PY) || /usr/bin/python3 -m venv --system-site-packages $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements.txt
	$(PY) -m pip install --quiet --disable-pip-version-check --no-build-isolation --no-deps -e .
	@touch $@

$(BUILD_STAMP): CMakeLists.txt package.xml setup.py $(wildcard msg/*.msg) $(wildcard srv/*.srv) $(wildcard action/*.action) $(wildcard scripts/*.py) $(VENV_STAMP)
	cmake -S $(ROOT) -B $(ROOT)/build -DCATKIN_DEVEL_PREFIX=$(ROOT)/build/devel \
	  -DPYTHON_EXECUTABLE=$(PY) -DCATKIN_ENABLE_TESTING=ON > $(ROOT)/build.log 2>&1 \
	  || { tail -n 30 $(ROOT)/build.log; exit 1; }
	cmake --build $(ROOT)/build -- -j2 >> $(ROOT)/build.log 2>&1 || { tail -n 30 $(ROOT)/build.log; exit 1; }
	@echo "compiling the swarm arena's and the recurrent net's kernels (numba) ..."
	@$(RUN) python -c "from fsa_evolve.swarm.arena import warm_kernels; warm_kernels(); \
	  from fsa_evolve.tasks.manipulation import nn_step; nn_step((0.0,) * 40, 0.0, 0.0)"
	@touch $@

evolve: deps
	@$(RUN) fsa-evolve evolve --task $(TASK) --seed $(SEED) $(EVOLVE_ARGS)

test: deps
	@$(RUN) python -m pytest -n $(TEST_WORKERS) --dist loadfile $(PYTEST_ARGS)

bench: deps
	@$(RUN) python bench/bench_engine.py
	@$(RUN) python bench/bench_drake.py
	@$(RUN) python bench/bench_validate.py
	@$(RUN) python bench/bench_swarm.py
	@$(RUN) python bench/bench_dask.py
	@$(RUN) python bench/bench_upload.py
	@$(RUN) python bench/bench_watch.py
	@$(RUN) python bench/make_results.py

clean:
	rm -rf build build.log
