"""Run folders are claimed exclusively and no recording is written over (issue 18, item 1)."""

from __future__ import annotations

import json
import subprocess
import threading

import pytest

from tests.conftest import VENV_BIN, make_config
from workbench.errors import RecordingError
from workbench.experiment import record as record_run
from workbench.record.mcap_sink import McapSink
from workbench.record.reader import Recording
from workbench.record.rerun_sink import RerunSink
from workbench.record.rundir import RunDir, claim_dir


def test_callers_at_once_each_claim_their_own_folder(tmp_path):
    start, claimed = threading.Barrier(8), []

    def claim():
        start.wait()
        claimed.append(claim_dir(tmp_path / "pick_insert" / "2026-01-01_00-00-00"))

    threads = [threading.Thread(target=claim) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    names = sorted(p.rsplit("/", 1)[1] for p in claimed)
    assert names == ["2026-01-01_00-00-00"] + [f"2026-01-01_00-00-00-{n}" for n in range(1, 8)]


def test_no_recording_file_is_written_over(tmp_path):
    existing = tmp_path / "demo_000.mcap"
    existing.write_bytes(b"someone else's")
    with pytest.raises(FileExistsError):
        McapSink(existing, {}, "")
    rrd = existing.with_suffix(".rrd")
    rrd.write_bytes(b"someone else's")
    with pytest.raises(RecordingError, match="exists; a recording is never written over"):
        RerunSink(rrd, "x", [], [])
    assert existing.read_bytes() == rrd.read_bytes() == b"someone else's"
    RunDir(tmp_path).write_summary({"experiment": "other", "seed": 7, "demos": []})
    with pytest.raises(RecordingError, match="run.json: exists"):
        record_run(make_config("demos=1"), tmp_path)
    assert json.loads((tmp_path / "run.json").read_text())["seed"] == 7


@pytest.mark.slow
def test_records_started_at_once_into_one_folder_name_each_get_their_own(tmp_path):
    """Three `workbench record` runs at once whose run folder pattern is the same name (as two
    runs started in the same second get from the default ``<out_dir>/<name>/<time>``)."""
    pattern = f"hydra.run.dir='${{claim_dir:{tmp_path}/pick_insert/same}}'"
    seeds = (1, 2, 3)
    procs = [subprocess.Popen([str(VENV_BIN / "workbench"), "record", "demos=1", f"seed={s}", pattern],
                              cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for s in seeds]
    for proc in procs:
        out, err = proc.communicate(timeout=900)
        assert proc.returncode == 0, err[-3000:]
    runs = sorted((tmp_path / "pick_insert").iterdir())
    assert [r.name for r in runs] == ["same", "same-1", "same-2"]
    found = []
    for run in runs:
        summary = json.loads((run / "run.json").read_text())
        assert [d["demo"] for d in summary["demos"]] == [0]
        assert sorted(p.name for p in run.glob("demo_*")) == ["demo_000.mcap", "demo_000.rrd"]
        with Recording.open(run / "demo_000.mcap") as rec:
            assert rec.manifest["seed"] == str(summary["seed"])
            assert rec.event_list()[0]["seed"] == summary["seed"]
        found.append(summary["seed"])
    assert sorted(found) == list(seeds)
