"""The insertion study's report section (seed 001, Table II, Fig. 10, insertion.csv) on a small real
run: 2 recorded insertion demonstrations, the force constrained action learned from them, the study
executed under attitude B with every stiffness method (each run recorded; `workbench record / learn /
evaluate`, in the background), and the report built from those files; plus Table II over a sweep's jobs."""

import csv
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import background_run, markdown_tables as _tables, record_learn_evaluate, workbench
from tests.helpers import payload_hashes
from tests.record.foxglove_checks import foxglove_problems
from workbench.experiment import for_run
from workbench.experiments.precision.insertion import COLUMNS, insertion_metrics
from workbench.experiments.precision.insertion_report import CSV, TABLE2_COLUMNS, insertion_csv, insertion_sweep_blocks
from workbench.report import build_report
from workbench.report.document import Figure, Table

pytestmark = pytest.mark.slow

OVERRIDES = ("experiment=insertion_stiffness", "demos=2", "record.rerun=false", "evaluate.attitudes=[B]")
FIGURES = ("insertion_fig10a_00.png", "insertion_fig10b_00.png", "insertion_profile_00.png",
           "insertion_fig10c.png", "insertion_fig10d.png", "insertion_fig10e.png")


@background_run
def insertion_run(work: Path) -> Path:
    """Recorded, learned and evaluated for real by `workbench record / learn / evaluate`, the
    study's runs two at a time (``jobs=2``; ``test_the_serial_study_is_the_parallel_one``)."""
    return record_learn_evaluate(work, *OVERRIDES, evaluate=("jobs=2",))


@pytest.fixture(scope="module")
def report(insertion_run, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("insertion_report")
    build_report(insertion_run, out, keyframes=0, experiment=for_run(insertion_run))
    return out


def _evaluation(run_dir: Path) -> dict:
    return json.loads((run_dir / "evaluation.json").read_text())


def _runs(run_dir: Path) -> list[dict]:
    return _evaluation(run_dir)["insertion"]["runs"]


def test_the_recordings_are_foxglove_ready(insertion_run):
    """The demonstrations and the study's executions (force actions: references, gamma, sigma_f)."""
    for path in sorted(insertion_run.glob("demo_*.mcap")) + [Path(r["mcap"]) for r in _runs(insertion_run)]:
        assert foxglove_problems(path) == [], path


def test_table2_and_fig10(insertion_run, report):
    page = (report / "index.html").read_text()
    md = (report / "index.md").read_text()
    assert "Table II" in page and "Fig. 10" in page
    assert "No precision evaluation.json" not in md
    assert _evaluation(insertion_run)["settings"]["attitudes"] == ["B"]
    runs = _runs(insertion_run)
    table = next(t for t in _tables(md) if t[0] == TABLE2_COLUMNS)
    methods = {r["method"] for r in runs}
    assert len(table) - 1 == len(methods)  # one attitude: one row per method
    by_method = {row[0]: row for row in table[1:]}
    for method in methods:
        mine = [r for r in runs if r["method"] == method]
        row = by_method[method]
        assert row[1] == "B" and row[2] == str(len(mine))
        assert row[3] == f"{np.mean([r['time_steps'] for r in mine]):.1f} ± 0.0"
        assert row[4] == f"{np.mean([r['max_force_error_mN'] for r in mine]):.1f} ± 0.0"
    assert by_method["proposed"][6:] == ["39", "82.9"]  # the paper's Table II, attitude B
    for name in FIGURES:
        assert (report / "figures" / name).stat().st_size > 10_000, name


def test_the_study_outcome_at_this_size_is_pinned(insertion_run):
    """The outcome this reduced study gives (seed 0, 2 demonstrations, attitude B; README, "Table II
    on this cell"), pinned so a change that alters it fails here and is re-measured on purpose:
    constant stiffness and the proposed method insert, constant the faster with the larger force
    error (the paper's ordering under B); the stiffness profile learned from 2 demonstrations holds
    γ ≈ 0 in free air and does not move (force control with nothing to push on)."""
    runs = {r["method"]: r for r in _runs(insertion_run)}
    assert {m: r["success"] for m, r in runs.items()} == {"proposed": True, "stiffness_profile": False,
                                                         "constant": True}
    assert runs["constant"]["time_steps"] < runs["proposed"]["time_steps"]
    assert runs["constant"]["max_force_error_mN"] > runs["proposed"]["max_force_error_mN"]
    assert runs["stiffness_profile"]["max_force_error_mN"] < 2.0  # mN: it never touched


def test_csv_matches_recordings(insertion_run, report):
    with open(report / CSV, newline="") as fh:
        lines = list(csv.reader(fh))
    assert tuple(lines[0]) == COLUMNS
    runs = _runs(insertion_run)
    assert len(lines) - 1 == len(runs) == 3  # three methods, one attitude, one execution each
    for line, r in zip(lines[1:], runs):
        row = dict(zip(COLUMNS, line))
        assert (row["method"], row["attitude"], int(row["seed"])) == (r["method"], r["attitude"], r["seed"])
        metrics = insertion_metrics(r["mcap"])  # recomputed from the execution's recording
        assert int(row["time_steps"]) == metrics["time_steps"] == r["time_steps"]
        assert float(row["max_force_error_mN"]) == pytest.approx(metrics["max_force_error_mN"], abs=5e-4)
        assert row["success"] == str(int(bool(r["success"])))


def test_sweep(insertion_run, tmp_path):
    jobs = []
    for i in range(2):  # two jobs of one setting: copies of the run (their runs twice over)
        job = tmp_path / str(i)
        shutil.copytree(insertion_run, job, ignore=shutil.ignore_patterns("*.mcap", "*.rrd"))
        jobs.append(job)
    blocks = insertion_sweep_blocks({"(all jobs)": jobs})
    table = next(b for b in blocks if isinstance(b, Table))
    runs = _runs(insertion_run)
    assert table.columns == ["setting", "jobs", *TABLE2_COLUMNS] and table.rows[0][:2] == ["(all jobs)", "2"]
    assert {row[2] for row in table.rows} == {r["method"] for r in runs}
    assert all(row[4] == str(2 * sum(r["method"] == row[2] for r in runs)) for row in table.rows)
    assert not any(isinstance(b, Figure) for b in blocks)
    path = insertion_csv(jobs, tmp_path / "report")
    lines = path.read_text().splitlines()
    assert lines[0] == ",".join(COLUMNS) and len(lines) == 1 + 2 * len(runs)
    assert insertion_sweep_blocks({"x": [tmp_path / "none"]}) == []


def test_the_serial_study_is_the_parallel_one(insertion_run, tmp_path):
    """The study evaluated again one run at a time (``jobs=1``) on a copy of the run: the same
    evaluation.json (but for the run's path) and the same recorded executions, message for message."""
    serial = tmp_path / "serial"
    shutil.copytree(insertion_run, serial, ignore=shutil.ignore_patterns("executions", "evaluation.json"))
    workbench("evaluate", f"run={serial}", "jobs=1", cwd=tmp_path)
    runs = _runs(insertion_run)
    assert json.loads(json.dumps(_evaluation(serial)).replace(str(serial), str(insertion_run))) == \
        _evaluation(insertion_run)
    assert len(runs) == 3
    for r in runs:
        mcap = Path(r["mcap"])
        assert payload_hashes(mcap) == payload_hashes(serial / "executions" / mcap.name), mcap.name
