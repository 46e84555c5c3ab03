"""Interrupt and kill a real recording subprocess; the files it leaves must be readable."""

import os
import signal
import subprocess
import time

import pytest
import rerun as rr

from tests.conftest import VENV_BIN
from workbench.errors import RecordingError
from workbench.record.reader import Recording

pytestmark = pytest.mark.slow


def _start(tmp_path, *overrides):
    run_dir = tmp_path / "run"
    proc = subprocess.Popen([str(VENV_BIN / "workbench"), "record", "demos=2", f"hydra.run.dir={run_dir}",
                             *overrides], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True)
    mcap = run_dir / "demo_000.mcap"
    deadline = time.time() + 120
    while not (mcap.exists() and mcap.stat().st_size > 300_000):
        assert proc.poll() is None, proc.communicate()
        assert time.time() < deadline, "the recording did not start"
        time.sleep(0.2)
    return proc, mcap


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_interrupt_leaves_finalized_files_with_every_step(tmp_path, sig):
    proc, mcap = _start(tmp_path)
    os.killpg(proc.pid, sig)  # like Ctrl-C in a terminal: the whole process group
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err.decode()[-2000:]
    assert not (mcap.parent / "demo_001.mcap").exists()
    with Recording.open(mcap) as rec:
        events = rec.events()
        assert events[-1]["event"] == "demo_end" and events[-1]["outcome"] == "interrupted"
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


def _last_step(rec) -> int:
    return max(int(m.step) for t in rec.topics for m in rec.messages(t))


def test_sigkill_then_recover(tmp_path):
    proc, mcap = _start(tmp_path, "record.chunk_size=65536")
    time.sleep(1.0)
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
