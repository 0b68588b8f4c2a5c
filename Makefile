# The two commands of the README: `make reproduce` and `make test`.
# Each creates the virtual environment on a fresh machine if it is missing.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: test test-slow tiers test-min reproduce lint benchmark robot-example clean

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e ".[dev]"
	touch $(STAMP)

# The suite in parallel (one process per core, a test file per process), in two
# tiers: `make test` leaves out the tests marked slow (the end-to-end ones, and
# those measured at 2 s or more, listed in tests/slow_tests.txt), `make test-slow`
# runs them; CI runs both. `make tiers` measures the list again (tests/tiers.py).
# Files go to the workers in collection order, the largest first (tests/conftest.py).
# Each run ends with its 15 slowest test steps (pytest --durations).
JOBS ?= auto
PYTEST := $(PY) -m pytest -q -n $(JOBS) --dist loadfile --no-loadscope-reorder --durations=15

test: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(PYTEST) -m "not slow"

test-slow: $(STAMP)
	$(PYTEST) -m slow

# The whole suite with the list off, then the quick tier: the list from both reports.
tiers: $(STAMP)
	FUZZYJAX_SLOW_LIST=off $(PYTEST) -m "not slow" --junitxml=.tiers-all.xml
	$(PY) tests/tiers.py .tiers-all.xml
	$(PYTEST) -m "not slow" --junitxml=.tiers-quick.xml
	$(PY) tests/tiers.py .tiers-all.xml .tiers-quick.xml
	rm -f .tiers-all.xml .tiers-quick.xml

# The suite on the oldest versions pyproject.toml allows (its ">=" floors, pinned),
# in a virtual environment of its own; not part of `make test`.
VENV_MIN ?= .venv-min
FLOORS = $(shell $(PYTHON) -c "import tomllib; d = tomllib.load(open('pyproject.toml', 'rb')); print(' '.join(r.replace('>=', '==') for r in d['project']['dependencies']))")

test-min:
	test -x $(VENV_MIN)/bin/python || $(PYTHON) -m venv $(VENV_MIN)
	$(VENV_MIN)/bin/python -m pip install -q --upgrade pip
	$(VENV_MIN)/bin/python -m pip install -q -e ".[dev]" $(FLOORS)
	$(VENV_MIN)/bin/python -m pip list 2>/dev/null | grep -iE "^(jax|jaxlib|numpy|optax|matplotlib|tqdm) "
	$(VENV_MIN)/bin/python -m pytest -q -n $(JOBS) --dist loadfile --no-loadscope-reorder

reproduce: $(STAMP)
	$(PY) -m tuning.reproduce --out results

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

benchmark: $(STAMP)
	$(PY) benchmarks/fis.py
	$(PY) benchmarks/rollout.py

# The exported paper controller in closed loop with the robot, in C (prints the RMS).
robot-example: $(STAMP)
	$(MAKE) -C examples/robot_controller run PYTHON=$(abspath $(PY))

clean:
	rm -rf $(VENV) $(VENV_MIN) .pytest_cache .hypothesis .ruff_cache *.egg-info
