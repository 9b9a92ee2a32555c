# Two commands on a fresh machine with Python 3.11 and make: `make run` and `make test`.
PYTHON ?= $(shell command -v python3.11 2>/dev/null || command -v python3)
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: run test bench docs install clean peer

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,docs]'
	touch $(STAMP)

install: $(STAMP)

run: $(STAMP)
	@$(BIN)/octospar mission

test: $(STAMP)
	$(BIN)/ruff check src tests
	$(BIN)/ruff format --check src tests
	$(BIN)/mypy
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	@$(BIN)/octospar bench

# The peer benchmark against acados (docs/peer.md) in its own venv .venv-peer (Python 3.12); never part of `make test`.
peer: $(STAMP)
	@bash bench/peer/run.sh

# The documentation site, offline, into build/docs (open build/docs/index.html); a warning fails it.
docs: $(STAMP)
	$(BIN)/python -m sphinx -b html -W --keep-going -q docs build/docs
	@echo "site: build/docs/index.html"

clean:
	rm -rf $(VENV) build src/*.egg-info .pytest_cache
