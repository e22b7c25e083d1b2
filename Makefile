# Two entry points: `make run` (the main job) and `make test` (the suite CI runs).
# Each builds .venv from requirements.lock the first time (or when the lock changes).
PYTHON ?= python3.11
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: run test docker-test lint bench venv lock clean

$(STAMP): requirements.lock pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.lock
	$(PY) -m pip install --quiet --no-deps -e .
	touch $(STAMP)

venv: $(STAMP)

run: $(STAMP)
	$(VENV)/bin/vip-sweep run configs/main.yaml

test: $(STAMP)
	$(VENV)/bin/ruff check .
	$(PY) -m pytest -q -ra --durations=15

# The Docker deployment, for real (needs root): build the image, start dockerd, run tests/test_docker.py.
docker-test: $(STAMP)
	.ci/docker

lint: $(STAMP)
	$(VENV)/bin/ruff check . && $(VENV)/bin/ruff format --check .

bench: $(STAMP)
	$(PY) benchmarks/bench_kl_gradient.py

# Re-resolve the lock file from pyproject.toml (exact versions of everything installed).
lock:
	rm -rf /tmp/vip-lock && $(PYTHON) -m venv /tmp/vip-lock
	/tmp/vip-lock/bin/pip install --quiet --upgrade pip
	/tmp/vip-lock/bin/pip install --quiet -e '.[dev]'
	/tmp/vip-lock/bin/pip freeze --exclude-editable | grep -v '^-e ' > requirements.lock

clean:
	rm -rf $(VENV)
