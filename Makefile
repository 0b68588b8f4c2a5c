# The two commands of the README: `make reproduce` and `make test`.
# Each creates the virtual environment on a fresh machine if it is missing.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: test reproduce lint benchmark robot-example clean

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e ".[dev]"
	touch $(STAMP)

test: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(PY) -m pytest -q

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
	rm -rf $(VENV) .pytest_cache .hypothesis .ruff_cache *.egg-info
