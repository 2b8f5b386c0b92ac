# SpaceNav: `make demo` runs the main job on a bundled example, `make test` runs lint + tests.
# Both create the virtual environment .venv on first use.

PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp

.PHONY: demo test lint browser bench clean clean-cache

$(STAMP): pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	@echo "compiling numerical kernels (once, about a minute)"
	@$(BIN)/spacenav simulate examples/five_debris.toml > /dev/null
	@touch $(STAMP)

demo: $(STAMP)
	$(BIN)/spacenav optimize examples/five_debris.toml --seed 0

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks tools

# Debian's Chromium for the web UI's end-to-end test (tests/test_web_e2e.py, Playwright drives
# /usr/bin/chromium; no browser download of Playwright's own). Installed when missing; needs root (or sudo).
browser:
	@command -v chromium >/dev/null 2>&1 || { \
	  echo "installing Debian's chromium (for tests/test_web_e2e.py)"; \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && \
	  $$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; }

test: lint browser
	$(BIN)/python -m pytest -q; status=$$?; if [ $$status -eq 5 ]; then echo "pytest collected no tests (exit 5)"; exit 0; fi; exit $$status

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_evaluate.py
	$(BIN)/python benchmarks/bench_pc.py
	$(BIN)/python benchmarks/bench_cdm.py
	$(BIN)/python benchmarks/bench_screen.py
	$(BIN)/python benchmarks/bench_rescreen.py
	$(BIN)/python benchmarks/bench_batch.py

# numba caches each compiled kernel beside its source and recompiles it when that file changes, not
# when a helper it inlines from another module does (docs/performance.md): after editing such a
# helper, `make clean-cache` before measuring
clean-cache:
	find src -name '*.nbi' -delete -o -name '*.nbc' -delete

clean: clean-cache
	rm -rf $(VENV) build *.egg-info .pytest_cache .ruff_cache
