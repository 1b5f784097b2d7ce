# The two commands of the README:
#   make all    install everything into .venv, probe this machine's speed, then run `snakemake -j2 all`
#   make test   install everything into .venv, then run the tests
PYTHON ?= python3.11
VENV   ?= .venv
BIN     = $(VENV)/bin
JOBS   ?= 2

.PHONY: all install test liggghts

# before the runs: this machine's speed (granmix probe, 30 s) and the cost of `all` priced at it,
# shown and kept in results/estimate_before.txt to hold the runs' times against (neither stops
# the run: a refused case is refused again by snakemake, in one line, before anything runs)
all: install
	$(BIN)/python -m granmix unlock
	-$(BIN)/python -m granmix probe
	@mkdir -p results
	-$(BIN)/python -m granmix estimate | tee results/estimate_before.txt
	$(BIN)/snakemake -j$(JOBS) all

install: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml $(wildcard granmix/engines/lammps/plugin_src/*.cpp granmix/engines/lammps/plugin_src/*.h)
	@command -v $(PYTHON) >/dev/null || { echo "granmix needs Python >= 3.11: $(PYTHON) not found (make PYTHON=python3.12 ... picks another)"; exit 1; }
	@$(PYTHON) -c 'import sys; sys.exit(sys.version_info < (3, 11))' || { echo "granmix needs Python >= 3.11: $(PYTHON) is $$($(PYTHON) -V)"; exit 1; }
	@command -v $${CXX:-g++} >/dev/null || { echo "granmix needs a C++ compiler for its LAMMPS plugin: apt-get install g++ (or set CXX)"; exit 1; }
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --upgrade pip --progress-bar off
	@echo "installing granmix and its dependencies (LAMMPS, Snakemake, numpy, ...) into $(VENV): a few minutes"
	$(BIN)/pip install --progress-bar off -e '.[test,cluster]'
	$(BIN)/python -m granmix.engines.lammps.plugin --force
	@$(MAKE) --no-print-directory liggghts
	touch $@

# LIGGGHTS 3.8 from Debian, the second engine (`engines` target, engine: liggghts): installed when
# this runs as root with apt-get; otherwise one line says how, and everything else still works
liggghts:
	@if command -v liggghts >/dev/null; then echo "LIGGGHTS: $$(command -v liggghts) (Debian $$(dpkg-query -W -f '$${Version}' liggghts 2>/dev/null))"; \
	elif [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	  echo "LIGGGHTS: installing Debian's liggghts (apt-get, a few minutes)"; \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends liggghts openmpi-bin) >/dev/null \
	    || { echo "LIGGGHTS: apt-get install liggghts failed; engine: liggghts will not run (tests skip it)"; }; \
	else echo "LIGGGHTS: not installed and not root: run 'sudo apt-get install liggghts' for engine: liggghts (tests skip it)"; fi

test: install
	$(BIN)/python -m pytest -q
