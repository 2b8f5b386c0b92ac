# SpaceNav: `make demo` runs the main job on a bundled example, `make test` runs lint + tests.
# Both create the virtual environment .venv on first use.

PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp

.PHONY: demo test lint bench clean

$(STAMP): pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	@touch $(STAMP)

demo: $(STAMP)
	$(BIN)/spacenav optimize examples/five_debris.toml --agent ce-out-of-plane-auto --seed 0

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks tools

test: lint
	$(BIN)/python -m pytest -q; status=$$?; if [ $$status -eq 5 ]; then echo "pytest collected no tests (exit 5)"; exit 0; fi; exit $$status

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_evaluate.py
	$(BIN)/python benchmarks/bench_pc.py
	$(BIN)/python benchmarks/bench_cdm.py
	$(BIN)/python benchmarks/bench_screen.py
	$(BIN)/python benchmarks/bench_rescreen.py

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache .ruff_cache
