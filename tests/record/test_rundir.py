"""RunDir: a run folder's paths in one place, finding the newest run (skipping runs that recorded
nothing) and a sweep's jobs."""

from __future__ import annotations

import json
import os

import pytest

from workbench.errors import RecordingError
from workbench.record.rundir import RunDir


def make_run(path, demos=1, mtime=None):
    path.mkdir(parents=True)
    (path / "run.json").write_text(json.dumps({"experiment": "x", "demos": [{"demo": i} for i in range(demos)]}))
    if mtime is not None:
        os.utime(path / "run.json", (mtime, mtime))


def test_find(tmp_path):
    base = tmp_path / "pick_insert"
    for i, name in enumerate(("2026-01-01_00-00-00", "multirun_x/0", "2026-01-02_00-00-00")):
        make_run(base / name, mtime=1_000 + i)
    assert RunDir.find("", str(tmp_path), "pick_insert").path == base / "2026-01-02_00-00-00"
    assert RunDir.find(str(base / "multirun_x/0/demo_000.mcap"), "", "").path == base / "multirun_x/0"
    with pytest.raises(RecordingError, match="other"):
        RunDir.find("", str(tmp_path), "other")
    with pytest.raises(RecordingError, match="no run.json"):
        RunDir.find(str(tmp_path), "", "")
    # the newest run is a sweep's job: the sweep is found; an experiment folder is no sweep
    (base / "multirun_x" / "multirun.yaml").write_text("{}")
    os.utime(base / "multirun_x/0/run.json", (2_000, 2_000))
    found = RunDir.find("", str(tmp_path), "pick_insert")
    assert found.path == base / "multirun_x" and found.is_sweep
    assert [j.path for j in found.jobs()] == [base / "multirun_x/0"]
    assert RunDir.find(str(base / "multirun_x"), "", "").path == base / "multirun_x"
    with pytest.raises(RecordingError, match="nor a sweep"):
        RunDir.find(str(base), "", "")


def test_newest_skips_runs_that_recorded_nothing(tmp_path):
    base = tmp_path / "exp"
    make_run(base / "a", demos=2, mtime=1_000)
    make_run(base / "b", demos=0, mtime=2_000)  # an aborted start: {"demos": [], "interrupted": true}
    (base / "c").mkdir()
    (base / "c" / "run.json").write_text("{not json")  # unreadable: skipped too
    assert RunDir.newest(base).path == base / "a"
    with pytest.raises(RecordingError, match="no run with a demonstration"):
        RunDir.newest(base / "b")


def test_paths_and_summary_round_trip(tmp_path):
    run = RunDir(tmp_path)
    assert run.models == tmp_path / "models" and run.skill == tmp_path / "models" / "skill"
    assert run.evaluation == tmp_path / "evaluation.json" and run.executions == tmp_path / "executions"
    assert run.demo_stem(7) == tmp_path / "demo_007" and run.script("demo_007") == tmp_path / "scripts" / "demo_007.amp"
    run.write_summary({"experiment": "x", "seed": 3, "demos": []})
    assert run.summary()["seed"] == 3 and not run.has_demos()
    assert run.config() is None and run.overrides() == []
    run.write_config("seed: 3\ndemo: {name: pick_insert}\n")
    assert run.config()["demo"]["name"] == "pick_insert"
    (tmp_path / "run.json").write_text("[broken")
    with pytest.raises(RecordingError, match="run.json"):
        run.summary()
