# `make demo`: set up .venv; every experiment end to end at a reduced size (`workbench reproduce
# size=quick`): the default pick-and-insert demonstrations and their report; seed 000 (AMP
# demonstrations of parts 1, 4 and 5, skill models, BLEU, one closed-loop run, report); seed 001
# (sleeve-cavity demonstrations by Algorithm 1, SEDS + coupled GMR actions, Table I; the
# coil-cylinder demonstrations; the insertion study under attitudes A-E x three stiffness
# modulations, Table II). Each experiment's sizes: its `protocols()` (README, "Reproduce").
# `make reproduce`: the same at the papers' full protocols (`workbench reproduce size=full`).
# `make test`: set up .venv (with test extras), check the layers' imports (lint-imports) and run every test,
# one pytest-xdist worker per core, each file's tests in one worker (the files with slow runs first).
# `make test-fast`: the unit tests only (pytest -m "not slow"), one pytest-xdist worker per core, each
# file's tests in one worker (its module fixtures made once).
# `make bench`: set up .venv with the bench extra (cvxpy, for bench/seds_lasa.py) and run every benchmark.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
BENCH_STAMP := $(VENV)/.bench-installed

.PHONY: demo reproduce test test-fast bench venv clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e ".[test]"
	touch $(STAMP)

$(BENCH_STAMP): $(STAMP)
	$(BIN)/pip install -q -e ".[test,bench]"
	touch $(BENCH_STAMP)

venv: $(STAMP)

demo: $(STAMP)
	$(BIN)/workbench reproduce size=quick

reproduce: $(STAMP)
	$(BIN)/workbench reproduce size=full

test: $(STAMP)
	$(BIN)/lint-imports
	$(BIN)/python -m pytest -q -n auto --dist loadfile --no-loadscope-reorder

test-fast: $(STAMP)
	$(BIN)/lint-imports
	$(BIN)/python -m pytest -q -m "not slow" -n auto --dist loadfile --no-loadscope-reorder

bench: $(BENCH_STAMP)
	$(BIN)/python bench/record_throughput.py
	$(BIN)/python bench/amp_hmm.py
	$(BIN)/python bench/part_bodies.py
	$(BIN)/python bench/writer.py
	$(BIN)/python bench/microscope_pixels.py
	$(BIN)/python bench/pipeline.py
	$(BIN)/python bench/seds_lasa.py --no-baseline
	$(BIN)/python bench/parallel.py
	$(BIN)/python bench/rrd_compaction.py
	$(BIN)/python bench/soak.py
	$(BIN)/python bench/kill_anywhere.py

clean:
	rm -rf recordings/*/ reports/*/ outputs multirun
