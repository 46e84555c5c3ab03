"""Demonstrations recorded at once (``jobs=2``: worker processes, each with its own writer) are the
serial recording (``jobs=1``), message for message; an error in one demonstration names it and
leaves the others' files whole; ``jobs`` resolves to the cores available."""

from __future__ import annotations

import json
import subprocess
from functools import partial

import pytest

from tests.conftest import VENV_BIN, make_config
from tests.helpers import config_lines_differing, payload_hashes, run_demos
from tests.record.parallel_work import fails_oddly, square, ticks
from workbench.errors import ConfigError
from workbench.parallel import UnitFailed, cores, resolve_jobs, run_parallel
from workbench.record.reader import Recording
from workbench.record.recorder import record_run


def _normalised(run: dict, run_dir) -> dict:
    return json.loads(json.dumps(run).replace(str(run_dir), "<run>"))


@pytest.mark.slow  # a serial recording of the session run's 2 demonstrations (~30 s on 2 busy cores)
def test_parallel_recording_is_the_serial_one(recorded_run, tmp_path):
    from workbench.experiment import record

    serial = tmp_path / "serial"
    record(make_config("demos=2", "seed=0", "jobs=1"), serial)  # recorded_run: the same with jobs=2
    parallel_files, serial_files = run_demos(recorded_run), run_demos(serial)
    assert [p.name for p in parallel_files] == [p.name for p in serial_files] == ["demo_000.mcap", "demo_001.mcap"]
    for a, b in zip(parallel_files, serial_files):
        hashes = payload_hashes(a)
        assert len(hashes) >= 10 and hashes == payload_hashes(b), a.name  # every topic, every message
        # the recording's own metadata: the config says how it ran, the manifest when
        assert config_lines_differing(a, b) == ["jobs: 1", "jobs: 2"]
        with Recording.open(a) as ra, Recording.open(b) as rb:
            differ = {k for k in ra.manifest if ra.manifest[k] != rb.manifest[k]}
        assert differ <= {"config", "created"}, differ
    assert _normalised(json.loads((recorded_run / "run.json").read_text()), recorded_run) == \
        _normalised(json.loads((serial / "run.json").read_text()), serial)


def test_an_error_in_one_demo_names_it_and_keeps_the_others_files(tmp_path):
    cfg = make_config("demos=3", "jobs=2", "record.rerun=false")
    # demo 1 runs until demo 0 has failed and its file is finalized (then its worker reports the
    # failure), and 1000 steps more: demo 0's failure comes first, whatever the load
    plan = {0: dict(steps=20, fail=True), 1: dict(steps=1000, wait_for=tmp_path / "demo_000.mcap"),
            2: dict(steps=20)}

    def teacher_for(demo):
        return cfg.cell, partial(ticks, **plan[demo])

    with pytest.raises(ValueError, match="a bug in the teacher") as info:
        record_run(cfg, tmp_path, teacher_for)
    assert "in demo 0, run by a worker process" in info.value.__notes__[0]
    assert "parallel_work.py" in info.value.__notes__[1]  # the worker's traceback
    run = json.loads((tmp_path / "run.json").read_text())
    assert run["interrupted"] and "demo 0" in run["error"] and "a bug in the teacher" in run["error"]
    assert [(d["demo"], d["outcome"]) for d in run["demos"]] == [(1, "success")]
    assert not (tmp_path / "demo_002.mcap").exists()  # no demonstration starts after a failure
    for demo, outcome, steps in ((0, "error", 20), (1, "success", run["demos"][0]["steps"])):
        mcap = tmp_path / f"demo_{demo:03d}.mcap"
        with Recording.open(mcap) as rec:
            end = rec.events().iloc[-1]
            assert (end["event"], end["outcome"]) == ("demo_end", outcome)
            assert int(rec.table("/joint_states").step.iloc[-1]) == steps // 10 * 10  # state at 100 Hz
        check = subprocess.run([str(VENV_BIN / "rerun"), "mcap", "check", str(mcap)], capture_output=True, text=True)
        assert check.returncode == 0, check.stdout
    # (demo 1 steps 1000 times after demo 0's file is finalized; it waits for it only when its worker
    # started first, which depends on the load: its step count is not asserted)


def test_jobs_resolve_to_the_cores_and_refuse_a_negative_count():
    assert resolve_jobs(0) == cores() >= 1
    assert resolve_jobs(0, units=1) == 1 and resolve_jobs(8, units=3) == 3 and resolve_jobs(1, units=5) == 1
    with pytest.raises(ConfigError, match=r"^jobs: got -1, expected >= 0"):
        resolve_jobs(-1)


def test_results_come_in_item_order_and_a_units_own_error_comes_back(tmp_path):
    ended = []
    units = [(0, tmp_path, 1), (1, tmp_path, None), (2, tmp_path, None)]  # 0 ends after 1
    assert run_parallel(square, units, 2, "squares", done=lambda i, r: ended.append(i)) == [0, 1, 4]
    assert ended[0] == 1 and sorted(ended) == [0, 1, 2]
    with pytest.raises(ConfigError, match="^demo.item: three is refused") as info:  # its own type, pickled back
        run_parallel(square, [(i, tmp_path, None) for i in (3, 0, 1, 2)], 2, "squares", label=lambda i: f"item {i}")
    assert info.value.key == "demo.item" and info.value.__notes__[0].startswith("in item 0, run by a worker")


def test_an_error_that_cannot_come_back_as_it_is_comes_back_with_its_text():
    with pytest.raises(UnitFailed, match=r"^TwoPartError: gripper: jammed") as info:
        run_parallel(fails_oddly, [0], 1, "odd", label=lambda i: f"item {i}")
    assert info.value.__notes__[0].startswith("in item 0, run by a worker")
