# Two targets do all the set-up (README, Quick start): `make render` and `make test`.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin

$(BIN)/gabor: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --disable-pip-version-check -e '.[test,window]'
	touch $@

.PHONY: render test bench
render: $(BIN)/gabor  ## render the default noise to out/noise.png
	mkdir -p out
	$(BIN)/gabor render --out out/noise.png

test: $(BIN)/gabor  ## the whole test suite
	$(BIN)/python -m pytest

bench: $(BIN)/gabor
	$(BIN)/gabor bench
