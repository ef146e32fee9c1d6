# Set-up is part of every target: the virtual environment is created and the
# package installed (editable, with test extras) the first time it is needed,
# with the versions pinned in constraints.txt (those the tests and the README
# figures were made with; bit-identical maps depend on numpy and numba).
PYTHON ?= python3
VENV   ?= .venv
BIN     = $(VENV)/bin
STAMP   = $(VENV)/.installed

.PHONY: demo demo-physical test lint docs bench constraints clean

$(STAMP): pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -c constraints.txt -e '.[test,docs]'
	$(BIN)/python -m geardyn.kernel   # compile the kernels now, not in the first command
	touch $(STAMP)

# The main job: the default (Omega, b) map into results/map.zarr and its figures
# into figures/. Interrupted, it picks up where it stopped the next time
# (--resume-or-start: resume the store if it exists, else start it).
demo: $(STAMP)
	$(BIN)/geardyn map --resume-or-start --out results/map.zarr --figures figures

# The example steel pair (examples/pair.toml) over 2400..6000 rpm and 0..17.5 um
# of half backlash: its map into results/pair.zarr, figures into figures/pair/,
# and the summary in words (the README's "Physical units" sentences).
demo-physical: $(STAMP)
	mkdir -p figures
	$(BIN)/geardyn map --gear examples/pair.toml --speed-rpm 2400:6000:145 --backlash 0:17.5um:71 \
		--resume-or-start --out results/pair.zarr --figures figures/pair
	$(BIN)/geardyn summary results/pair.zarr | tee results/pair_summary.txt

# The tests on every core (pytest-xdist): most tests use one, and on the 2-core CI machine
# the suite took 11-13 minutes one test at a time, at its 15-minute limit.
test: lint
	$(BIN)/python -m pytest -q -n auto

# The manual into build/docs/html (open build/docs/html/index.html): every tutorial is
# executed, and a warning is an error. Offline: nothing is fetched.
docs: $(STAMP)
	$(BIN)/python -m sphinx -b html -W --keep-going -j 1 docs build/docs/html

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks

# After changing a dependency range in pyproject.toml: install the new versions
# into the venv (pip install -U -e '.[test,docs]'), run make test, then pin them here.
constraints: $(STAMP)
	$(BIN)/python -m pip freeze --exclude-editable > constraints.txt

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_core.py
	$(BIN)/python benchmarks/bench_diagram.py
	$(BIN)/python benchmarks/bench_map.py --brute-every 10
	$(BIN)/python benchmarks/bench_rk4.py --lines 3
	$(BIN)/python benchmarks/bench_start.py
	$(BIN)/python benchmarks/bench_command.py --grids 41x21,201x101,41x21c16,curves
	$(BIN)/python benchmarks/bench_compute.py --grid 201x101,41x21,41x21c16
	$(BIN)/python benchmarks/bench_census.py

clean:
	rm -rf $(VENV) build src/*.egg-info
