# ridelab: one-command set-up, demo, tests, benchmarks and lint.
# `make demo` and `make test` are all a fresh machine needs (Python 3.11, git, apt).

PYTHON      ?= python3.11
VENV        := .venv
VPY         := $(VENV)/bin/python
STAMP       := $(VENV)/.ridelab-deps
WS          := ros2_ws
RUN         := tools/run
PYTEST_ARGS ?=

.PHONY: setup venv build demo test bench lint freeze clean

setup: build

# The venv and its pinned dependencies; redone only when requirements.txt changes.
$(STAMP): requirements.txt tools/fix_ros_wheels.py
	@command -v $(PYTHON) >/dev/null 2>&1 || { echo "make: $(PYTHON) not found; install Python 3.11 or run 'make PYTHON=python3 ...'"; exit 1; }
	test -x $(VPY) || $(PYTHON) -m venv $(VENV)
	$(VPY) -m pip install --quiet --upgrade pip
	$(VPY) -m pip install --quiet -r requirements.txt
	$(VPY) tools/fix_ros_wheels.py
	touch $(STAMP)

venv: $(STAMP)

# colcon build of the workspace (incremental; python packages are symlink-installed).
build: $(STAMP)
	cd $(WS) && env VIRTUAL_ENV=$(CURDIR)/$(VENV) PATH=$(CURDIR)/$(VENV)/bin:$$PATH \
	  AMENT_PREFIX_PATH=$(CURDIR)/$(VENV) \
	  $(CURDIR)/$(VENV)/bin/colcon --log-level error build --base-paths src --symlink-install \
	  --event-handlers console_cohesion- summary+
	@# bytecode of our modules, which every node process would otherwise compile on import
	@# where PYTHONDONTWRITEBYTECODE is set (docs/startup.md)
	$(VPY) -m compileall -q -j 0 src >/dev/null

demo: setup
	$(RUN) bash tools/demo.sh

test: setup
	$(RUN) python -m pytest tests --durations=15 $(PYTEST_ARGS)

bench: setup
	@for b in benchmarks/bench_*.py; do echo "== $$b"; $(RUN) python $$b || exit 1; done

lint: $(STAMP)
	$(VENV)/bin/ruff check src tests benchmarks tools
	$(VENV)/bin/ruff format --check src tests benchmarks tools

freeze: $(STAMP)
	$(VPY) tools/freeze.py

clean:
	rm -rf $(WS)/build $(WS)/install $(WS)/log
