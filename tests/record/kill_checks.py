"""SIGKILL of a real `workbench record` (the recorder and its writer process) at a chosen moment, and
the check of what it leaves: after `workbench recover` (``workbench.record.recover.recover``) every
file opens, its /joint_states are a prefix of an uninterrupted run's with the same seed (recording
is deterministic) and it holds every message of every chunk that was complete on disk.

Shared by tests/record/test_faults.py (a few moments) and bench/kill_anywhere.py (20 and more).
A moment is a condition on the run's progress, not a time, so that it means the same on a busy
machine: the recorder's or the writer's CPU seconds, a demonstration's bytes on disk, the run.json
entries, the last file's summary."""

from __future__ import annotations

import json
import os
import signal
import struct
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import psutil
import zstandard

from tests.conftest import VENV_BIN
from tests.waiting import exited, wait_until
from workbench.errors import RecordingError
from workbench.record.reader import Recording
from workbench.record.recover import recover

# short real demonstrations: the pick-and-insert teacher's approach phase runs out after 1 s of
# simulation (the demo ends `failed`), every topic recorded, in 16 kB chunks
SHORT = ("demo.phase_timeout=1.0", "record.chunk_size=16384", "jobs=1")
MOMENTS = ("start-up", "writer start", "mid-demo", "between demos", "finalization")


def record_command(run_dir: Path, demos: int, seed: int) -> list[str]:
    return [str(VENV_BIN / "workbench"), "record", f"demos={demos}", f"seed={seed}", *SHORT,
            f"hydra.run.dir={run_dir}"]


def record_reference(run_dir: Path, demos: int, seed: int) -> Path:
    """The uninterrupted run the killed ones are compared with."""
    done = subprocess.run(record_command(run_dir, demos, seed), capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    return run_dir


@dataclass(frozen=True)
class Moment:
    """When to kill: ``kind`` (one of MOMENTS) at ``value``: start-up, the recorder's CPU seconds;
    writer start, the writer's; mid-demo, the fraction of demo ``demo``'s bytes on disk; between
    demos, the run.json entries (``demo`` demos ended); finalization, < 0.5: the last file's summary
    begun, else the last file complete (its .rrd closing, the process ending)."""

    kind: str
    value: float
    demo: int = 0

    def __str__(self) -> str:
        return f"{self.kind} ({self.value:.2f}, demo {self.demo})"


def draw_moments(rng: np.random.Generator, n: int, demos: int) -> list[Moment]:
    """``n`` moments, the kinds in turn (each kind n/5 times), each at a random point of its span."""
    out = []
    for i in range(n):
        kind = MOMENTS[i % len(MOMENTS)]
        if kind == "start-up":
            out.append(Moment(kind, float(rng.uniform(0.05, 2.0))))
        elif kind == "writer start":
            out.append(Moment(kind, float(rng.uniform(0.0, 1.0))))
        elif kind == "mid-demo":
            out.append(Moment(kind, float(rng.uniform(0.02, 0.98)), int(rng.integers(demos))))
        elif kind == "between demos":
            out.append(Moment(kind, 0.0, int(rng.integers(1, demos)) if demos > 1 else 1))
        else:
            out.append(Moment(kind, float(rng.uniform(0.0, 1.0)), demos - 1))
    return out


def _cpu(proc: psutil.Process) -> float:
    try:
        t = proc.cpu_times()
        return t.user + t.system
    except psutil.Error:
        return 0.0


def _writer(pid: int) -> psutil.Process | None:
    """The recorder's writer process (a spawned multiprocessing child)."""
    try:
        for child in psutil.Process(pid).children():
            if any("spawn_main" in part for part in child.cmdline()):
                return child
    except psutil.Error:
        pass
    return None


def _size(path: Path) -> int:
    try:
        return path.stat().st_size
    except FileNotFoundError:
        return -1


def _ended(run_dir: Path) -> int:
    try:
        return len(json.loads((run_dir / "run.json").read_text())["demos"])
    except (OSError, ValueError, KeyError):
        return 0


def _trigger(moment: Moment, proc: subprocess.Popen, run_dir: Path, ref: Path):
    """The condition of ``moment`` for the run ``proc`` records into ``run_dir``."""
    me = psutil.Process(proc.pid)
    mcap = run_dir / f"demo_{moment.demo:03d}.mcap"
    ref_mcap = ref / mcap.name
    if moment.kind == "start-up":
        return lambda: _cpu(me) >= moment.value or _writer(proc.pid) is not None
    if moment.kind == "writer start":
        def writer_started():
            writer = _writer(proc.pid)
            return writer is not None and (_cpu(writer) >= moment.value or _size(run_dir / "demo_000.mcap") >= 0)
        return writer_started
    if moment.kind == "mid-demo":
        return lambda: _size(mcap) >= moment.value * _size(ref_mcap)
    if moment.kind == "between demos":
        return lambda: _ended(run_dir) >= moment.demo
    if moment.value < 0.5:
        begun = summary_start(ref_mcap)
        return lambda: _size(mcap) >= begun
    return lambda: _size(mcap) >= _size(ref_mcap)


def kill_at(moment: Moment, run_dir: Path, ref: Path, demos: int, seed: int) -> str:
    """Record into ``run_dir`` and SIGKILL the recorder and its writer at ``moment``; what the
    run had done by then (whether the moment came before the run ended)."""
    proc = subprocess.Popen(record_command(run_dir, demos, seed), stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, start_new_session=True)
    try:
        condition = _trigger(moment, proc, run_dir, ref)
        hit = wait_until(lambda: condition() or proc.poll() is not None, 600, f"the moment {moment}", poll=0.002)
        writer = _writer(proc.pid)
        seen = "writer running" if writer is not None else "no writer"
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate(timeout=60)
    assert hit
    ended = proc.returncode != -signal.SIGKILL
    files = sorted(p.name for p in run_dir.glob("demo_*"))
    return f"{'ran to its end before the kill' if ended else 'killed'}, {seen}, {_ended(run_dir)} ended, files {files}"


# -- what a killed file holds ------------------------------------------------------------------------

MAGIC = b"\x89MCAP0\r\n"
CHUNK, MESSAGE, DATA_END = 0x06, 0x05, 0x0F


def _records(data: bytes, at: int):
    """(opcode, content start, content end) of the complete records from ``at``."""
    while at + 9 <= len(data):
        opcode, length = data[at], struct.unpack_from("<Q", data, at + 1)[0]
        end = at + 9 + length
        if end > len(data):
            return
        yield opcode, at + 9, end
        at = end


def complete_chunk_messages(path: Path) -> int:
    """The messages of the complete chunks of an MCAP file, counted by walking its records as the
    specification lays them out (independently of the mcap package, which recover uses)."""
    data = Path(path).read_bytes()
    assert data[:8] == MAGIC, f"{path}: no MCAP magic"
    count = 0
    for opcode, start, end in _records(data, 8):
        if opcode == DATA_END:
            break
        if opcode != CHUNK:
            continue
        at = start + 8 + 8 + 8 + 4  # start time, end time, uncompressed size, uncompressed crc
        n = struct.unpack_from("<I", data, at)[0]
        compression = data[at + 4:at + 4 + n].decode()
        at += 4 + n
        size = struct.unpack_from("<Q", data, at)[0]
        body = data[at + 8:at + 8 + size]
        if compression == "zstd":
            body = zstandard.ZstdDecompressor().decompressobj().decompress(body)
        count += sum(op == MESSAGE for op, _, _ in _records(body, 0))
    return count


def summary_start(path: Path) -> int:
    """The offset where an MCAP file's data section ends (its DataEnd record, then the summary)."""
    data = Path(path).read_bytes()
    for opcode, start, _ in _records(data, 8):
        if opcode == DATA_END:
            return start - 9
    raise AssertionError(f"{path}: no DataEnd record")


def _payloads(path: Path, topic: str) -> list:
    with Recording.open(path) as rec:
        return [(m.time, m.step, m.payload) for m in rec.messages(topic)] if topic in rec.topics else []


def _last_step(path: Path) -> int:
    with Recording.open(path) as rec:
        return max(int(m.step) for t in rec.topics for m in rec.messages(t))


def _rrd_last_step(path: Path) -> int | None:
    import warnings

    import rerun as rr

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # "RRD file has no footer": a torn .rrd
            df = rr.chunk.RrdReader(path).stream().collect().reader(index="step").to_pandas()
        return int(df["step"].max())
    except Exception:  # noqa: BLE001 - any unreadable .rrd
        return None


def check_killed_run(run_dir: Path, ref: Path) -> list[str]:
    """Every demonstration file of a killed run against the reference run: a complete .mcap holds
    what the reference's does (else it, or its torn .rrd, is recovered), a recovered one a prefix
    of it with every message of its complete chunks. One line per file."""
    lines = []
    for ref_mcap in sorted(p for p in ref.glob("demo_*.mcap") if ".recovered" not in p.name):
        mcap = run_dir / ref_mcap.name
        if not mcap.exists():
            lines.append(f"{mcap.name}: not started")
            continue
        reference = _payloads(ref_mcap, "/joint_states")
        try:
            Recording.open(mcap).close()
            complete = True
        except RecordingError:
            complete = False
        if complete and _rrd_last_step(mcap.with_suffix(".rrd")) == _last_step(mcap):
            assert _payloads(mcap, "/joint_states") == reference, f"{mcap}: differs from {ref_mcap}"
            lines.append(f"{mcap.name}: complete, both files")
            continue
        in_chunks = complete_chunk_messages(mcap)
        try:
            result = recover(mcap)
        except RecordingError as exc:
            assert in_chunks == 0 and "nothing recoverable" in str(exc), f"{mcap}: {exc}"
            lines.append(f"{mcap.name}: no complete chunk on disk, nothing to recover ({_size(mcap)} bytes)")
            continue
        got = _payloads(result.mcap, "/joint_states")
        if in_chunks == 0:  # killed before its first chunk: the recovered file holds the manifest only
            assert result.messages == 0 and not got and "no complete chunk" in result.damaged, result.damaged
            with Recording.open(result.mcap) as rec:
                assert rec.manifest["demo"] == str(int(ref_mcap.stem.split("_")[1]))
            lines.append(f"{mcap.name}: no complete chunk on disk, recovered its manifest ({_size(mcap)} bytes)")
            continue
        assert got == reference[:len(got)], f"{result.mcap}: not a prefix of {ref_mcap}'s /joint_states"
        if complete:
            assert got == reference, f"{result.mcap}: lost messages of a complete file"
        else:
            assert result.messages == in_chunks, (f"{result.mcap}: {result.messages} messages, the complete "
                                                  f"chunks of {mcap.name} hold {in_chunks}")
        assert _rrd_last_step(result.rrd) == _last_step(result.mcap), f"{result.rrd}: not the recovered steps"
        what = ".rrd torn, rebuilt" if complete else f"recovered {result.messages} messages"
        lines.append(f"{mcap.name}: {what}, {len(got)}/{len(reference)} joint states")
    return lines
