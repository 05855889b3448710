# The two commands of the README: `make demo` and `make test`. Nothing else is needed
# on a fresh machine but Python 3.11 and make.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
TESTSTAMP := $(VENV)/.installed-test

.PHONY: demo test test-all derive report bench golden verify conformance clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e .
	touch $@

$(TESTSTAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP) $@

demo: $(STAMP)
	$(BIN)/eo-reference example 357

test: $(TESTSTAMP)
	$(BIN)/python -m pytest -m "not slow"

test-all: $(TESTSTAMP)
	$(BIN)/python -m pytest

derive: $(STAMP)
	$(BIN)/python -m derivations

report: $(STAMP)
	$(BIN)/eo-reference report

bench: $(STAMP)
	$(BIN)/python -m pip install --quiet -e ".[speed,peers]"
	$(BIN)/python -m benchmarks

golden: $(STAMP)
	$(BIN)/eo-reference golden generate --jobs 2

verify: $(STAMP)
	$(BIN)/eo-reference golden verify --jobs 2

conformance: $(STAMP)
	$(BIN)/python -m pip install --quiet -e ".[peers]"
	$(BIN)/python -m benchmarks.conformance

clean:
	rm -rf $(VENV) build *.egg-info
