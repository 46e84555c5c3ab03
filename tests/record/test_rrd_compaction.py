"""The .rrd is compacted when the Rerun sink closes it (`rerun rrd optimize`), atomically: a
recorded demonstration's file has a few chunks, not one per step, and Rerun's own reader gets the
same data from it as the MCAP holds; a compaction that fails or is cut short leaves the file as it
was."""

from __future__ import annotations

import re
import subprocess

import numpy as np
import pytest
import rerun as rr

from tests.helpers import run_demos
from workbench.record.reader import Recording
from workbench.record.rerun_sink import RerunSink, compact, rerun_cli


def _chunks(path, entity: str = "") -> int:
    """Chunks of every store of an .rrd (recordings and blueprints), or of one entity's."""
    reader = rr.chunk.RrdReader(path)
    return sum(1 for s in reader.recordings() + reader.blueprints() for c in reader.stream(store=s).to_chunks()
               if not entity or c.entity_path == entity)


def _series(df, entity: str) -> tuple[list[int], np.ndarray]:
    """(steps, rows) of a Scalars entity in Rerun's dataframe of a recording."""
    column = f"{entity}:Scalars:scalars"
    rows = df[["step", column]].dropna()
    return rows["step"].tolist(), np.stack([np.asarray(v, float).ravel() for v in rows[column]])


def test_a_closed_recording_is_compacted_and_reads_back_the_same(recorded_run):
    mcap = run_demos(recorded_run)[0]
    rrd = mcap.with_suffix(".rrd")
    assert not list(recorded_run.glob("*.part"))
    with Recording.open(mcap) as rec:
        steps = rec.table("/joint_states")
        commands = rec.table("/command")
        end = rec.table("/wrench/wrist/filtered")
    n_steps = int(steps["step"].iloc[-1])
    assert _chunks(rrd) < n_steps / 20, (_chunks(rrd), n_steps)
    stats = subprocess.run([rerun_cli(), "rrd", "stats", str(rrd)], capture_output=True, text=True).stdout
    effective = float(re.search(r"effective:\s+[\d,]+ chunks \(([\d.]+)×\)", stats).group(1))
    assert effective <= 1.2, stats  # Rerun's own check finds nothing left to compact
    assert "consider running `rerun rrd optimize`" not in stats

    df = rr.chunk.RrdReader(rrd).stream().collect().reader(index="step").to_pandas()
    axes = [c[: -len(".position")] for c in steps.columns if c.endswith(".position")]
    got_steps, position = _series(df, "/joint_states/position")
    assert got_steps == steps["step"].tolist()
    assert np.array_equal(position, steps[[f"{a}.position" for a in axes]].to_numpy())
    commanded = [c[: -len(".target")] for c in commands.columns if c.endswith(".target")]
    got_steps, target = _series(df, "/command/target")
    assert got_steps == commands["step"].tolist() == steps["step"].tolist()
    assert np.array_equal(target, commands[[f"{a}.target" for a in commanded]].to_numpy())
    got_steps, force = _series(df, "/wrench/wrist/filtered/force")
    assert got_steps == end["step"].tolist()
    assert np.array_equal(force, end[["fx", "fy", "fz"]].to_numpy())


def _uncompacted(path) -> None:
    sink = RerunSink(path, "test-compact", [], ["wrist"], compact=False)
    for i in range(400):
        sink.write("/wrench/wrist", i * 2_000_000, i, {"fx": 0.1 * i, "fy": 0.0, "fz": 1.0, "tx": 0.0, "ty": 0.0,
                                                      "tz": 0.0, "frame": "gantry/palm"})
        if i % 4 == 0:
            sink.log.flush()  # many small chunks, as a slow recording writes them
    sink.close()


def _force(path) -> list:
    df = rr.chunk.RrdReader(path).stream().collect().reader(index="step").to_pandas()
    return _series(df, "/wrench/wrist/force")[1].tolist()


def test_a_compaction_cut_short_or_failing_leaves_the_file_as_it_was(tmp_path):
    rrd = tmp_path / "demo.rrd"
    _uncompacted(rrd)
    written, force = rrd.read_bytes(), _force(rrd)
    assert _chunks(rrd, "/wrench/wrist/force") >= 100  # one per flush (and the static series names)
    with pytest.raises(subprocess.TimeoutExpired):  # killed mid-way
        compact(rrd, timeout=1e-3)
    assert rrd.read_bytes() == written and not (tmp_path / "demo.rrd.part").exists()
    (tmp_path / "demo.rrd.part").mkdir()  # the output cannot be written
    (tmp_path / "demo.rrd.part" / "x").touch()
    with pytest.raises(RuntimeError, match="demo.rrd"):
        compact(rrd)
    assert rrd.read_bytes() == written
    (tmp_path / "demo.rrd.part" / "x").unlink()
    (tmp_path / "demo.rrd.part").rmdir()
    compact(rrd)
    assert _chunks(rrd, "/wrench/wrist/force") <= 2 and _force(rrd) == force and not (tmp_path / "demo.rrd.part").exists()
