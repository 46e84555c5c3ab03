# `make demo`: set up .venv; record the default experiment and write its report; then seed 000
# end to end: AMP demonstrations of 13 parts, skill models, BLEU and the closed loop, report; then
# seed 001: sleeve-cavity demonstrations by Algorithm 1, action learning (SEDS + coupled GMR),
# execution by Algorithm 2 (Table I), report; the coil-cylinder demonstrations; and the insertion
# study (compliant insertion under attitudes A-E with three stiffness modulations, Table II).
# `make test`: set up .venv (with test extras), check the layers' imports (lint-imports) and run every test
# (one process: the slow end-to-end runs are made in the background while the unit tests run).
# `make test-fast`: the unit tests only (pytest -m "not slow"), one pytest-xdist worker per core, each
# file's tests in one worker (its module fixtures made once).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test test-fast bench venv clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e ".[test]"
	touch $(STAMP)

venv: $(STAMP)

demo: $(STAMP)
	$(BIN)/workbench record
	$(BIN)/workbench report
	$(BIN)/workbench record experiment=amp_hmm
	$(BIN)/workbench learn experiment=amp_hmm
	$(BIN)/workbench evaluate experiment=amp_hmm
	$(BIN)/workbench report experiment=amp_hmm
	$(BIN)/workbench record experiment=precision_align
	$(BIN)/workbench learn experiment=precision_align
	$(BIN)/workbench evaluate experiment=precision_align
	$(BIN)/workbench report experiment=precision_align
	$(BIN)/workbench record experiment=precision_coil
	$(BIN)/workbench learn experiment=precision_coil
	$(BIN)/workbench report experiment=precision_coil
	$(BIN)/workbench record experiment=insertion_stiffness
	$(BIN)/workbench learn experiment=insertion_stiffness
	$(BIN)/workbench evaluate experiment=insertion_stiffness
	$(BIN)/workbench report experiment=insertion_stiffness

test: $(STAMP)
	$(BIN)/lint-imports
	$(BIN)/python -m pytest -q

test-fast: $(STAMP)
	$(BIN)/lint-imports
	$(BIN)/python -m pytest -q -m "not slow" -n auto --dist loadfile --no-loadscope-reorder

bench: $(STAMP)
	$(BIN)/python bench/record_throughput.py
	$(BIN)/python bench/amp_hmm.py
	$(BIN)/python bench/part_bodies.py
	$(BIN)/python bench/writer.py

clean:
	rm -rf recordings/*/ reports/*/ outputs multirun
