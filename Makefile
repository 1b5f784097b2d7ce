# The two commands of the README:
#   make all    install everything into .venv, then run `snakemake -j2 all`
#   make test   install everything into .venv, then run the tests
PYTHON ?= python3.11
VENV   ?= .venv
BIN     = $(VENV)/bin
JOBS   ?= 2

.PHONY: all install test

all: install
	$(BIN)/python -m granmix unlock
	$(BIN)/snakemake -j$(JOBS) all

install: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml $(wildcard granmix/engine/lammps_plugin/*.cpp granmix/engine/lammps_plugin/*.h)
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	$(BIN)/python -m granmix.engine.plugin --force
	touch $@

test: install
	$(BIN)/python -m pytest -q
