"""Damage is contained (issue 18, item 2): a real recording (one demo, 64 KiB chunks) damaged in a
chunk, in its summary or cut anywhere loses only what the damage touched. The reader names a damaged
chunk (file, offset, topics, time range) and reads every other one with ``skip_damaged=True``;
`workbench recover` keeps every message of every intact chunk and reports what was lost."""

from __future__ import annotations

import shutil
import subprocess
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import VENV_BIN, make_config
from workbench.errors import DamagedChunk, RecordingError
from workbench.experiment import record as record_run
from workbench.record.chunks import open_bytes, read_chunk, trusted_summary, walk
from workbench.record.reader import Recording
from workbench.record.recover import recover


@pytest.fixture(scope="module")
def intact(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("damage")
    record_run(make_config("demos=1", "seed=0", "jobs=1", "record.chunk_size=65536"), out)
    return out / "demo_000.mcap"


def _chunks(path: Path) -> list[tuple[int, int, set]]:
    """(offset, end, message keys) of every chunk of an intact file, in file order."""
    buf = open_bytes(path)
    summary, why = trusted_summary(buf)
    assert not why
    out = []
    for ci in summary.chunk_indexes:
        _, records, end = read_chunk(buf, ci.chunk_start_offset)
        out.append((ci.chunk_start_offset, end, _keys(records, summary.channels)))
    return out


def _keys(records, channels) -> set:
    return {(channels[r.channel_id].topic, r.log_time, r.sequence, bytes(r.data))
            for r in records if type(r).__name__ == "Message"}


def _messages(path: Path) -> set:
    """Every message of a (recovered, intact) file as (topic, log time, sequence, data)."""
    buf = open_bytes(path)
    summary, why = trusted_summary(buf)
    assert not why, why
    return _keys([r for piece in walk(buf) for r in piece.records], summary.channels)


def _damaged_copy(intact: Path, tmp_path: Path, offset: int, name: str = "demo_000.mcap") -> Path:
    bad = tmp_path / name
    shutil.copy(intact, bad)
    with open(bad, "r+b") as f:
        f.seek(offset)
        old = f.read(4)
        f.seek(offset)
        f.write(bytes(b ^ 0xFF for b in old))
    return bad


def test_the_recording_has_enough_chunks(intact):
    assert len(_chunks(intact)) >= 10


@pytest.mark.parametrize("which", ["first", "middle", "last"])
def test_a_damaged_chunk_is_named_and_the_others_stay_readable(intact, tmp_path, which):
    chunks = _chunks(intact)
    index = {"first": 0, "middle": len(chunks) // 2, "last": len(chunks) - 1}[which]
    offset, end, lost = chunks[index]
    bad = _damaged_copy(intact, tmp_path, (offset + end) // 2)  # inside the chunk's compressed data
    topic = sorted(lost)[0][0]
    with Recording.open(bad) as rec:
        with pytest.raises(DamagedChunk) as error:
            rec.table(topic)
        times = [t for _, t, _, _ in lost]
        assert error.value.offset == offset and topic in error.value.topics
        assert error.value.start <= min(times) * 1e-9 and max(times) * 1e-9 <= error.value.end
        message = str(error.value)
        assert str(bad) in message and f"byte {offset}" in message and "skip_damaged=True" in message
        assert [d.offset for d in rec.verify()] == [offset]
    with Recording.open(bad, skip_damaged=True) as rec, Recording.open(intact) as whole:
        for name in whole.topics:
            kept = {(m.time, m.step) for m in rec.messages(name)}
            gone = {(t * 1e-9, s) for n, t, s, _ in lost if n == name}
            assert kept == {(m.time, m.step) for m in whole.messages(name)} - gone, name
        assert [d.offset for d in rec.damaged] == [offset]
    result = recover(bad, rerun=False)
    assert _messages(result.mcap) == _messages(intact) - lost  # every message of every intact chunk
    assert [d.offset for d in result.damage] == [offset]
    assert {lost_.topic: lost_.messages for lost_ in result.lost} == Counter(n for n, *_ in lost)


def test_a_damaged_summary_loses_nothing(intact, tmp_path):
    bad = _damaged_copy(intact, tmp_path, intact.stat().st_size - 200)  # in the chunk indexes
    with pytest.raises(RecordingError, match="summary.*workbench recover"):
        Recording.open(bad)
    result = recover(bad, rerun=False)
    assert _messages(result.mcap) == _messages(intact)
    assert "CRC" in result.summary and not result.lost


def test_truncation_anywhere_keeps_every_chunk_before_the_cut(intact, tmp_path):
    chunks = _chunks(intact)
    everything = _messages(intact)
    data = intact.read_bytes()
    rng = np.random.default_rng(18)
    for cut in sorted(int(c) for c in rng.integers(0, len(data), 20)):
        bad = tmp_path / f"cut_{cut}.mcap"
        bad.write_bytes(data[:cut])
        whole = set().union(*(keys for _, end, keys in chunks if end <= cut))
        if not whole:  # cut inside the first chunk: no message survives, the manifest may
            try:
                result = recover(bad, rerun=False)
            except RecordingError as exc:
                assert "nothing recoverable" in str(exc), cut
                continue
            assert result.messages == 0 and "no complete chunk" in result.damaged, cut
            with Recording.open(result.mcap) as rec:  # it opens, with the manifest and no topic
                assert rec.manifest["demo"] == "0" and not rec.topics
            continue
        result = recover(bad, rerun=False)
        kept = _messages(result.mcap)
        assert kept == whole and kept <= everything, cut
        assert result.damaged and result.summary


def test_the_recover_verb_reports_losses_and_survives_a_damaged_rrd(intact, tmp_path):
    """The issue's case: four bytes overwritten in the chunk at a third of the file; the .rrd torn."""
    third = intact.stat().st_size // 3
    offset, end, _ = next(c for c in _chunks(intact) if c[1] > third)
    bad = _damaged_copy(intact, tmp_path, (offset + end) // 2)
    rrd = tmp_path / "demo_000.rrd"
    shutil.copy(intact.with_suffix(".rrd"), rrd)
    rrd.write_bytes(rrd.read_bytes()[: rrd.stat().st_size // 2])  # a torn .rrd: never read
    out = subprocess.run([str(VENV_BIN / "workbench"), "recover", str(rrd)], capture_output=True, text=True,
                         timeout=300, cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-3000:]
    assert "damaged: chunk at bytes" in out.stdout and "lost:" in out.stdout and "/tf:" in out.stdout
    fixed = tmp_path / "demo_000.recovered.mcap"
    with Recording.open(fixed) as rec:
        assert rec.manifest["seed"] == "0" and rec.topics["/tf"].count > 0
    assert fixed.with_suffix(".rrd").stat().st_size > 0
    again = subprocess.run([str(VENV_BIN / "workbench"), "recover", str(bad)], capture_output=True, text=True,
                           timeout=300, cwd=tmp_path)
    assert again.returncode == 2 and "exists" in again.stderr and "Traceback" not in again.stderr
