# The two commands of the README: `make study` and `make test`. Both set everything up first.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
export PATH := $(abspath $(BIN)):$(PATH)

.PHONY: study test lint setup demo clean

study: setup
	$(BIN)/flyover study

test: setup lint
	$(BIN)/python -m pytest -n 2 -q

# ruff's lint rules and format, and mypy's settings, are in pyproject.toml; `ruff format .` fixes
# what the format check finds. mypy reads the package through the install's link tree (its errors
# name the links: build/__editable__.*/flyover/solvers/x.py is solvers/x.py).
lint: setup
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	MYPYPATH="$(LINK_TREE)" $(BIN)/mypy

demo: setup
	$(BIN)/flyover demo

setup: $(VENV)/.installed

# The editable install is setuptools' strict mode: build/__editable__.*/flyover/ is a tree of links
# to each file (flyover.solvers.emo.run -> solvers/emo/run.py), which mypy and editors read; the
# default mode's import hook hides flyover.<library> from them. The tree links files, not folders:
# a module added or removed reinstalls, through the list of files below.
LINK_TREE = $(wildcard build/__editable__.*)
FILES := $(VENV)/.files
$(shell mkdir -p $(VENV) && find flyover instances solvers tuning reports -name '*.py' -o -name '*.csv' -o -name py.typed \
  | sort > $(FILES).new && { cmp -s $(FILES).new $(FILES) || mv $(FILES).new $(FILES); }; rm -f $(FILES).new)

# constraints.txt pins every package, so a rerun next year installs the same versions.
$(VENV)/.installed: pyproject.toml constraints.txt $(FILES)
	@$(PYTHON) -c 'import sys; sys.exit(sys.version_info < (3, 11))' 2>/dev/null || \
	  { echo "flyover needs Python 3.11 or newer: run make PYTHON=/path/to/python3.11 ..."; exit 1; }
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade "pip>=24"
	@# an environment made before the distribution was renamed holds it as `flyover`: drop it
	$(BIN)/python -m pip uninstall -q -y flyover 2>/dev/null || true
	$(BIN)/python -m pip install -q -c constraints.txt -e ".[test]" --config-settings editable_mode=strict
	@# compile the numba kernels now, into numba's cache (__pycache__, not committed), so that the
	@# first `flyover exact` or `flyover solve` is as fast as the later ones (flyover/warmup.py)
	$(BIN)/python -m flyover.warmup --quiet
	touch $@

clean:
	rm -rf $(VENV) *.egg-info build
