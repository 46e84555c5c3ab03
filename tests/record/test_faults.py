"""Faults a recording survives (README, "Crash safety"): SIGKILL of the recorder and its writer at
any moment, a writer killed under a running recorder, a full disk (the test hook
``WORKBENCH_DISK_FULL_AFTER`` and, where mounting is permitted, a real 6 MB tmpfs). The recordings
are real `workbench record` runs, compared with an uninterrupted run of the same seed."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import time

import numpy as np
import psutil
import pytest

from tests.record.kill_checks import (check_killed_run, complete_chunk_messages, draw_moments, kill_at,
                                      record_command, record_reference)
from tests.waiting import exited, wait_until
from workbench.errors import RecordingError
from workbench.record.manifest import build_manifest
from workbench.record.mcap_sink import DISK_FULL_AFTER
from workbench.record.reader import Recording
from workbench.record.recover import recover
from workbench.record.writer import Writer

SEED, DEMOS = 3, 3


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """Three short demonstrations, seed 3, recorded without a fault."""
    return record_reference(tmp_path_factory.mktemp("reference") / "run", DEMOS, SEED)


def _log(i: int) -> dict:
    return {"level": "INFO", "message": f"line {i}", "name": "test"}


def test_a_killed_writer_stops_the_recorder_within_a_second(tmp_path):
    """The next batch after the writer's death raises a RecordingError naming the writer and the
    folder, and every later call raises it again: the recorder never waits for a dead writer."""
    with Writer(queue_size=16, batch=8) as writer:
        writer.wait_ready()
        stem = tmp_path / "demo_000"
        writer.open([dict(type="mcap", path=str(stem.with_suffix(".mcap")), config_yaml="{}\n",
                          manifest=build_manifest("{}\n", 0, 0, "faults"), chunk_size=4096),
                     dict(type="rerun", path=str(stem.with_suffix(".rrd")), recording_id="faults", cameras=[],
                          sensors=[])])
        for i in range(100):
            writer.put("/log", i * 1000, i, _log(i))
        writer.flush()
        os.kill(writer.proc.pid, signal.SIGKILL)
        killed = time.monotonic()
        sent = iter(range(100, 10**9))

        def raised() -> RecordingError | None:
            i = next(sent)
            try:
                writer.put("/log", i * 1000, i, _log(i))
            except RecordingError as exc:
                return exc
            return None

        error = wait_until(raised, 10, "a RecordingError after the writer's death", poll=0.001)
        stopped = time.monotonic() - killed
        assert stopped < 1.0, f"noticed after {stopped:.2f} s"
        message = str(error)
        assert f"writer process (pid {writer.proc.pid}) died (killed by SIGKILL)" in message
        assert str(tmp_path) in message and "demo_000.mcap" in message and "workbench recover" in message
        with pytest.raises(RecordingError, match="died"):
            writer.close_files()


@pytest.mark.slow
def test_workbench_record_exits_with_one_line_when_its_writer_is_killed(tmp_path, reference):
    run_dir = tmp_path / "run"
    proc = subprocess.Popen(record_command(run_dir, 2, SEED), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True)
    try:
        mcap = run_dir / "demo_000.mcap"
        wait_until(lambda: mcap.exists() and mcap.stat().st_size > 20_000, 300, "the first demonstration's file",
                   failing=lambda: exited(proc))
        writer = next(c for c in psutil.Process(proc.pid).children() if "spawn_main" in " ".join(c.cmdline()))
        writer.kill()
        killed = time.monotonic()
        wait_until(lambda: proc.poll() is not None, 30, "the recorder's exit after its writer's death")
        took = time.monotonic() - killed
        _, err = proc.communicate()
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    lines = [line for line in err.decode().splitlines() if line.startswith("workbench record: error:")]
    assert proc.returncode == 2 and len(lines) == 1, err.decode()[-2000:]
    assert f"(pid {writer.pid}) died (killed by SIGKILL) in {run_dir}" in lines[0], lines[0]
    assert "Traceback" not in err.decode()
    run = json.loads((run_dir / "run.json").read_text())
    assert run["interrupted"] and "died" in run["error"] and run["demos"] == []
    print(f"the recorder exited {took:.2f} s after its writer's death")
    assert check_killed_run(run_dir, reference)[0].startswith("demo_000.mcap: recovered")


@pytest.mark.slow
def test_sigkill_at_five_moments_leaves_recoverable_files(tmp_path, reference):
    """One kill at each kind of moment (bench/kill_anywhere.py makes 20 and more): every file
    opens after recover and holds a prefix of the reference with every complete chunk."""
    for i, moment in enumerate(draw_moments(np.random.default_rng(SEED), 5, 2)):
        run_dir = tmp_path / f"kill{i}"
        seen = kill_at(moment, run_dir, reference, 2, SEED)
        lines = check_killed_run(run_dir, reference)
        print(moment, seen, *lines, sep="\n  ")


def _record_with_disk(run_dir, env=None) -> subprocess.CompletedProcess:
    return subprocess.run(record_command(run_dir, DEMOS, SEED), capture_output=True, text=True, timeout=600,
                          env={**os.environ, **(env or {})})


def _check_full_disk(run_dir, done, reference, out) -> int:
    """The run stopped with one line naming the folder; the demonstrations run.json lists are
    whole (the reference's messages), the one that was being written recovers (into ``out``) to
    every complete chunk, a prefix of the reference. Returns the demos that were finished."""
    lines = [line for line in done.stderr.splitlines() if line.startswith("workbench record: error:")]
    assert done.returncode == 2 and len(lines) == 1, done.stderr[-3000:]
    assert f"the disk is full in {run_dir}" in lines[0] and "No space left on device" in lines[0], lines[0]
    assert "Traceback" not in done.stderr
    run = json.loads((run_dir / "run.json").read_text()) if (run_dir / "run.json").exists() else {"demos": []}
    finished = len(run["demos"])
    for d in range(finished):
        name = f"demo_{d:03d}.mcap"
        with Recording.open(run_dir / name) as rec, Recording.open(reference / name) as ref:
            assert [m.payload for m in rec.messages("/joint_states")] == [
                m.payload for m in ref.messages("/joint_states")]
    current = run_dir / f"demo_{finished:03d}.mcap"
    with pytest.raises(RecordingError):
        Recording.open(current)
    result = recover(current, out / current.name)
    assert result.messages == complete_chunk_messages(current) > 0
    with Recording.open(result.mcap) as rec, Recording.open(reference / current.name) as ref:
        got, whole = ([m.payload for m in r.messages("/joint_states")] for r in (rec, ref))
    assert 0 < len(got) < len(whole) and got == whole[:len(got)]
    return finished


@pytest.mark.slow
def test_a_full_disk_stops_with_the_folder_named_and_keeps_the_finished_demos(tmp_path, reference):
    """The MCAP files may take the reference's first two and half the third (the test hook)."""
    sizes = [(reference / f"demo_{d:03d}.mcap").stat().st_size for d in range(DEMOS)]
    run_dir = tmp_path / "run"
    done = _record_with_disk(run_dir, {DISK_FULL_AFTER: str(sizes[0] + sizes[1] + sizes[2] // 2)})
    assert _check_full_disk(run_dir, done, reference, tmp_path) == 2


@pytest.fixture
def small_disk(tmp_path):
    """A real 6 MB filesystem (tmpfs); skipped where mounting is not permitted."""
    disk = tmp_path / "disk"
    disk.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=6m", "tmpfs", str(disk)], capture_output=True,
                             text=True)
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {mounted.stderr.strip()}")
    try:
        yield disk
    finally:
        subprocess.run(["umount", "-l", str(disk)], check=True)


@pytest.mark.slow
def test_a_full_tmpfs_stops_with_the_folder_named_and_keeps_the_finished_demos(tmp_path, reference, small_disk):
    """Three demonstrations (~2.5 MB each, .mcap and .rrd) onto 6 MB: the third fills it."""
    run_dir = small_disk / "run"
    done = _record_with_disk(run_dir)
    finished = _check_full_disk(run_dir, done, reference, tmp_path)
    assert finished == 2
    for d in range(finished):  # the finished demonstrations' .rrd were flushed whole
        assert (run_dir / f"demo_{d:03d}.rrd").stat().st_size > 100_000
