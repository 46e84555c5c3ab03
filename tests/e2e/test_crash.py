"""Interrupt and kill a real recording subprocess, serial (``jobs=1``) or two demonstrations at once
(``jobs=2``); the files it leaves must be readable."""

import json
import os
import signal
import subprocess

import psutil
import pytest
import rerun as rr

from tests.conftest import VENV_BIN
from tests.waiting import exited, wait_until
from workbench.errors import RecordingError
from workbench.record.reader import Recording

pytestmark = pytest.mark.slow


def _start(tmp_path, *overrides, demos: int = 2, jobs: int = 1):
    """`workbench record` in its own session; returns once its first ``jobs`` demonstrations are
    being written."""
    run_dir = tmp_path / "run"
    proc = subprocess.Popen([str(VENV_BIN / "workbench"), "record", f"demos={demos}", f"jobs={jobs}",
                             f"hydra.run.dir={run_dir}", *overrides], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, start_new_session=True)
    mcaps = [run_dir / f"demo_{i:03d}.mcap" for i in range(jobs)]
    wait_until(lambda: all(_size(m) > 300_000 for m in mcaps), 180, "the recording's start", failing=lambda: exited(proc))
    return proc, mcaps[0]


def _size(path) -> int:
    return path.stat().st_size if path.exists() else 0


def _check_interrupted(mcap) -> None:
    """The demonstration ends with demo_end interrupted, every step up to it is in the MCAP and in
    the .rrd, and both pass their readers' checks."""
    with Recording.open(mcap) as rec:
        end = rec.events().iloc[-1]
        assert end["event"] == "demo_end" and end["outcome"] == "interrupted"
        wrench = rec.table("/wrench/wrist")
        last = int(wrench.step.iloc[-1])
        assert list(wrench.step) == list(range(0, last + 1, 2))  # no step missing up to the end
        assert rec.table("/tf").step.iloc[-1] >= last - 10
        final = _last_step(rec)
        assert final - last <= 1  # the demo_end event is stamped at the interrupted step
    check = subprocess.run([str(VENV_BIN / "rerun"), "mcap", "check", str(mcap)], capture_output=True, text=True)
    assert check.returncode == 0, check.stdout
    df = rr.chunk.RrdReader(mcap.with_suffix(".rrd")).stream().collect().reader(index="step").to_pandas()
    assert int(df["step"].max()) == final


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_interrupt_leaves_finalized_files_with_every_step(tmp_path, sig):
    proc, mcap = _start(tmp_path)
    os.killpg(proc.pid, sig)  # like Ctrl-C in a terminal: the whole process group
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err.decode()[-2000:]
    assert not (mcap.parent / "demo_001.mcap").exists()
    _check_interrupted(mcap)


@pytest.mark.parametrize("sig, group", [(signal.SIGINT, True), (signal.SIGTERM, False)],
                         ids=["ctrl-c to the group", "sigterm to the parent"])
def test_interrupt_of_parallel_demos_finalizes_each_workers_files(tmp_path, sig, group):
    """jobs=2: Ctrl-C reaches every process of the group, a SIGTERM (a cluster, `kill`) only the
    parent, which forwards it; either way each worker ends its demonstration between steps."""
    proc, mcap = _start(tmp_path, demos=4, jobs=2)
    (os.killpg if group else os.kill)(proc.pid, sig)
    _, err = proc.communicate(timeout=90)
    assert proc.returncode == 130, err.decode()[-2000:]
    run_dir = mcap.parent
    run = json.loads((run_dir / "run.json").read_text())
    assert run["interrupted"] and run["demos"] == []  # the two it recorded were interrupted
    assert not (run_dir / "demo_002.mcap").exists()  # none started after the signal
    for demo in (0, 1):
        _check_interrupted(run_dir / f"demo_{demo:03d}.mcap")


def test_a_killed_parent_leaves_its_workers_to_finalize_and_exit(tmp_path):
    """SIGKILL of the parent alone (jobs=2): each worker notices, ends its demonstration between
    steps as on a signal, and exits; its writer finalizes the files."""
    proc, mcap = _start(tmp_path, demos=4, jobs=2)
    descendants = psutil.Process(proc.pid).children(recursive=True)  # workers, writers, loky's tracker
    os.kill(proc.pid, signal.SIGKILL)
    proc.communicate(timeout=30)
    _, alive = psutil.wait_procs(descendants, timeout=60)
    assert not alive, [p.cmdline()[-3:] for p in alive]
    assert not (mcap.parent / "run.json").exists()  # no demonstration had ended
    for demo in (0, 1):
        _check_interrupted(mcap.parent / f"demo_{demo:03d}.mcap")


def _last_step(rec) -> int:
    return max(int(m.step) for t in rec.topics for m in rec.messages(t))


def test_sigkill_then_recover(tmp_path):
    proc, mcap = _start(tmp_path, "record.chunk_size=65536")
    size = _size(mcap)
    wait_until(lambda: _size(mcap) >= size + 4 * 65536, 120, "four more chunks", failing=lambda: exited(proc))
    os.killpg(proc.pid, signal.SIGKILL)  # recorder and writer process alike
    proc.wait(timeout=30)
    with pytest.raises(RecordingError, match="workbench recover"):
        Recording.open(mcap)
    out = subprocess.run([str(VENV_BIN / "workbench"), "recover", str(mcap)], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    fixed = mcap.with_name("demo_000.recovered.mcap")
    with Recording.open(fixed) as rec:
        assert rec.topics["/tf"].count > 50 and rec.topics["/camera/overview/image"].count > 5
        assert rec.manifest["seed"] == "0"
        steps = rec.table("/wrench/wrist").step
        assert list(steps) == list(range(0, int(steps.iloc[-1]) + 1, 2))  # complete chunks only, no gaps
        last = _last_step(rec)
    check = subprocess.run([str(VENV_BIN / "rerun"), "mcap", "check", str(fixed)], capture_output=True, text=True)
    assert check.returncode == 0, check.stdout
    df = rr.chunk.RrdReader(fixed.with_suffix(".rrd")).stream().collect().reader(index="step").to_pandas()
    assert int(df["step"].max()) == last
