# The two commands a new user types: `make run` and `make test`.
# Both create .venv/ on first use and install graspcamp into it from requirements.lock,
# the pip-compile lock of every dependency (transitive ones included).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp
LOCK := requirements.lock

.PHONY: run test lint lock bench bench-quick install browser clean

$(STAMP): pyproject.toml $(LOCK)
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade 'pip>=24'
	$(BIN)/python -m pip install --quiet -r $(LOCK)
	$(BIN)/python -m pip install --quiet --no-deps -e .
	@touch $(STAMP)

install: $(STAMP)

run: $(STAMP)
	$(BIN)/graspcamp run campaigns/quickstart.yaml

test: $(STAMP) browser
	$(BIN)/python -m pytest -q

# The web view's browser tests drive Debian's chromium through Selenium and Debian's
# chromium-driver (no browser build is downloaded). Installed when we are root and they
# are missing; otherwise the tests skip, naming this command.
browser:
	@{ command -v chromium && command -v chromedriver; } >/dev/null 2>&1 || \
		{ [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null && { apt-get update -qq && \
		DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium chromium-driver >/dev/null; }; } || \
		echo "chromium and chromium-driver are not installed: the browser tests will skip (apt-get install -y chromium chromium-driver)"

lint: $(STAMP)
	$(BIN)/ruff check orchestrator workers results tests bench
	$(BIN)/mypy

# The only way requirements.lock changes: resolve pyproject.toml's ranges (all extras)
# with pip-compile, which uses pip's own resolver and so sees the CPU torch on disk.
lock:
	@test -x $(BIN)/pip-compile || { test -x $(BIN)/python || $(PYTHON) -m venv $(VENV); \
		$(BIN)/python -m pip install --quiet 'pip>=24' 'pip-tools>=7.4'; }
	$(BIN)/pip-compile --quiet --upgrade --all-extras --strip-extras \
		--no-emit-index-url --no-emit-find-links -o $(LOCK) pyproject.toml

bench: $(STAMP)
	$(BIN)/python -m bench

bench-quick: $(STAMP)
	$(BIN)/python -m bench --quick

clean:
	rm -rf $(VENV) runs bench/out
