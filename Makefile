# quadtune: two commands do all the set-up on a fresh machine.
#   make run   — the service on 127.0.0.1:8000 (dashboard at /, viser 3-D viewer beside it)
#   make test  — the whole test suite (installs Debian's chromium for the browser tests)

PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
# pytest-xdist worker processes for `make test` (0: one process): many tests wait (servers,
# Chromium, Dask), so they overlap well even on 2 cores. --dist loadgroup with the groups of
# tests/conftest.py: a test file stays whole on one worker, and the Chromium tests run one at a time
TEST_WORKERS ?= 2
STAMP  := $(VENV)/.installed-$(shell cat pyproject.toml | sha1sum | cut -c1-12)

.PHONY: run test lint typecheck bench bench-load paper paper-quick chromium postgresql clean

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test,rotorpy,postgres]'
	rm -f $(VENV)/.installed-*
	touch $(STAMP)

run: $(STAMP)
	$(VENV)/bin/quadtune serve

# Debian's chromium for the Playwright tests (never `playwright install`: it downloads a browser).
chromium:
	@test -x /usr/lib/chromium/chromium || { \
	  if [ "$$(id -u)" = 0 ]; then apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; \
	  else sudo apt-get update -qq && sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; fi; }

# Debian's PostgreSQL for tests/test_postgres.py (the tests start their own server as the postgres user).
postgresql:
	@command -v initdb >/dev/null || ls /usr/lib/postgresql/*/bin/initdb >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ]; then apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq postgresql >/dev/null; \
	  else sudo apt-get update -qq && sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq postgresql >/dev/null; fi; }

test: $(STAMP) chromium postgresql typecheck
	$(VENV)/bin/ruff check backend tests experiments
	$(PY) -m pytest -q --durations=25 -n $(TEST_WORKERS) --dist loadgroup

# mypy over backend/quadtune (settings in pyproject.toml [tool.mypy]; numba's kernels are skipped)
typecheck: $(STAMP)
	$(VENV)/bin/mypy

lint: $(STAMP)
	$(VENV)/bin/ruff check backend tests experiments

bench: $(STAMP)
	$(PY) experiments/bench.py

# the service under a crowd of readers (experiments/README.md, "load_bench.py")
bench-load: $(STAMP)
	$(PY) experiments/load_bench.py

paper-quick: $(STAMP)
	$(VENV)/bin/quadtune paper --quick

paper: $(STAMP)
	$(VENV)/bin/quadtune paper

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache test-artifacts
