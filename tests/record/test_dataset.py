"""Actions and datasets: /command per state step, Recording's repr and events table, the run-level
Dataset (outcomes, per-frame tables, iteration), and `workbench export` read back with pandas and
pyarrow. On the session's recorded run (pick_insert, 2 demonstrations)."""

from __future__ import annotations

import json
import re
import shutil
import subprocess

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from tests.conftest import VENV_BIN
from tests.helpers import run_demos
from workbench.errors import RecordingError
from workbench.record import Dataset, Recording


def test_every_state_step_has_the_command_of_every_axis_and_gripper(recorded_run):
    with Recording.open(run_demos(recorded_run)[0]) as rec:
        states, commands = rec.table("/joint_states"), rec.table("/command")
        first = next(rec.messages("/command")).payload
        closed = commands["gripper.closed"]
    assert commands["step"].tolist() == states["step"].tolist()
    assert list(commands.index) == list(states.index)
    axes = [c[: -len(".position")] for c in states.columns if c.endswith(".position") and "finger" not in c]
    assert [a["name"] for a in first["axes"]] == axes == ["gantry/x", "gantry/y", "gantry/z", "gantry/rz"]
    assert [g["name"] for g in first["grippers"]] == ["gripper"]
    # the setpoint leads, the servo's reference follows it, the joint the reference
    x = "gantry/x"
    moving = commands[f"{x}.target"].diff().abs() > 0
    assert moving.any()
    settled = states[f"{x}.position"].iloc[-1]
    assert commands[f"{x}.reference"].iloc[-1] == pytest.approx(commands[f"{x}.target"].iloc[-1])
    assert settled == pytest.approx(commands[f"{x}.target"].iloc[-1], abs=1e-4)
    assert closed.iloc[0] == 0.0 and closed.max() == 1.0  # open at the start, closed to carry the peg


def test_recording_repr_and_events_table(recorded_run):
    path = run_demos(recorded_run)[0]
    with Recording.open(path) as rec:
        text = repr(rec)
        assert text.startswith(f"<Recording {path}: pick_insert demo 0 (seed 0), {rec.duration:.2f} s, ")
        for topic, info in rec.topics.items():
            assert re.search(rf"^  {re.escape(topic)} +{info.count} ", text, re.M), topic
        events, listed = rec.events(), rec.event_list()
    assert "closed" in repr(rec)
    assert isinstance(events, pd.DataFrame) and events.index.name == "sim_time"
    assert list(events.columns[:3]) == ["step", "event", "demo"]
    assert list(events.index) == [e["time"] for e in listed]
    assert list(events["event"]) == [e["event"] for e in listed]
    assert events["event"].iloc[0] == "demo_start" and events["event"].iloc[-1] == "demo_end"
    assert events["outcome"].iloc[-1] == "success" and events["inserted"].iloc[-1] == True  # noqa: E712
    assert list(events.loc[events["event"] == "phase", "phase"]) == [e["phase"] for e in listed if e["event"] == "phase"]


def test_dataset_outcomes_frames_and_iteration(recorded_run):
    ds = Dataset(recorded_run)
    run = json.loads((recorded_run / "run.json").read_text())
    assert len(ds) == 2 and [d.demo for d in ds] == [0, 1] and repr(ds).endswith("2 demos in 1 run>")
    out = ds.outcomes
    assert list(out[["run", "demo", "seed", "outcome"]].itertuples(index=False, name=None)) == \
        [(".", 0, 0, "success"), (".", 1, 0, "success")]
    for row, summary in zip(out.to_dict("records"), run["demos"]):
        assert row["steps"] == summary["steps"]
        assert row["duration"] == pytest.approx(summary["steps"] * 1e-3)
        for key in ("inserted", "depth_m", "lateral_error_m", "contact_force_n", "start_yaw_deg"):
            assert row[key] == summary[key], key
    frames = ds.frames(1)
    with Recording.open(ds[1].mcap) as rec:
        states, commands = rec.table("/joint_states"), rec.table("/command")
        wrench = rec.table("/wrench/wrist/filtered")
        images = [(m.step, round(m.time * 1e9)) for m in rec.messages("/camera/closeup/image")]
    assert len(frames) == len(states) == out["frames"][1]
    assert frames["step"].tolist() == states["step"].tolist()
    assert np.array_equal(frames["sim_time"], states.index)
    assert np.array_equal(frames["joint_states.gantry/z.position"], states["gantry/z.position"])
    assert np.array_equal(frames["command.gantry/z.target"], commands["gantry/z.target"])
    assert np.array_equal(frames["command.gripper.closed"], commands["gripper.closed"])
    # the wrench and the images: the latest sample at or before each frame's step
    at = wrench.set_index("step")["fz"]
    for i in (0, 100, len(frames) - 1):
        step = frames["step"][i]
        assert frames["wrench/wrist/filtered.fz"][i] == at[at.index <= step].iloc[-1]
        index = max(j for j, (s, _) in enumerate(images) if s <= step)
        assert (frames["camera/closeup/image.index"][i], frames["camera/closeup/image.log_time"][i]) == \
            (index, images[index][1])
    with pytest.raises(IndexError, match="0..1"):
        ds.frames(2)


def test_dataset_of_a_folder_of_runs(recorded_run, tmp_path):
    for name in ("a", "b"):
        (tmp_path / name).mkdir()
        for f in ["run.json", *(p.name for p in run_demos(recorded_run))]:
            shutil.copy(recorded_run / f, tmp_path / name / f)
    ds = Dataset(tmp_path)
    assert [(d.label, d.demo) for d in ds] == [("a", 0), ("a", 1), ("b", 0), ("b", 1)]
    assert list(ds.outcomes["run"]) == ["a", "a", "b", "b"]
    with pytest.raises(RecordingError, match="no run.json"):
        Dataset(tmp_path / "a" / "nothing")


def test_export_parquet_reads_back_as_the_recordings_tables(recorded_run, tmp_path):
    out = tmp_path / "export"
    done = subprocess.run([str(VENV_BIN / "workbench"), "export", str(recorded_run), "format=parquet",
                           f"export_dir={out}"], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    ds = Dataset(recorded_run)
    frames = pd.read_parquet(out / "frames.parquet")
    table = pq.read_table(out / "frames.parquet")
    info = json.loads((out / "info.json").read_text())
    assert info["columns"] == {f.name: str(f.type) for f in table.schema} and info["frames"] == len(frames)
    assert list(frames.columns[:5]) == ["run", "demo", "frame", "step", "sim_time"]
    for camera in ("overview", "closeup"):
        assert {f"camera/{camera}/image.{k}" for k in ("log_time", "index", "path")} <= set(frames.columns)
    for d in ds:
        rows = frames[frames["demo"] == d.demo].reset_index(drop=True)
        with d.open() as rec:
            states, commands = rec.table("/joint_states"), rec.table("/command")
            wrench = rec.table("/wrench/wrist")
            encoded = dict((round(t * 1e9), data) for t, data in rec.frames("overview"))
        assert len(rows) == rec.topics["/joint_states"].count == len(states)
        assert rows["frame"].tolist() == list(range(len(rows))) and rows["step"].tolist() == states["step"].tolist()
        for column in states.columns.drop("step"):
            assert np.array_equal(rows[f"joint_states.{column}"], states[column]), column
        for column in commands.columns.drop("step"):
            assert np.array_equal(rows[f"command.{column}"], commands[column]), column
        last = rows["step"].iloc[-1]
        assert rows["wrench/wrist.fx"].iloc[-1] == wrench.loc[wrench["step"] <= last, "fx"].iloc[-1]
        paths = rows["camera/overview/image.path"]
        assert paths.iloc[0] != "" and paths.nunique() == len(encoded)
        for t_ns, path in zip(rows["camera/overview/image.log_time"], paths):
            assert (out / path).read_bytes() == encoded[int(t_ns)]
    outcomes = pd.read_parquet(out / "outcomes.parquet")
    assert outcomes["outcome"].tolist() == ds.outcomes["outcome"].tolist()
    assert [json.loads(v) for v in outcomes["start_xy_m"]] == ds.outcomes["start_xy_m"].tolist()
