"""A run's (or a sweep's) demonstrations as one dataset of (observation, action) frames.

``Dataset(path)`` opens a run folder (its ``run.json``), or any folder above runs (a `--multirun`
sweep, ``recordings/<name>/``): every run beneath, in order. ``outcomes`` is one row per
demonstration; ``frames(i)`` joins a demonstration's streams on its step timeline, one row per
state sample (each /joint_states message):

- ``step`` (physics step), ``sim_time`` (s);
- the states and the command sampled with it, one column per field, named ``<topic>.<field>``
  without the topic's leading slash: ``joint_states.gantry/x.position``, ``io.gripper.width``,
  ``tf.peg.qw``, ``command.gantry/x.target``, ``command.gripper.closed`` (m, rad, m/s, rad/s;
  booleans as 0/1);
- each wrench topic's latest sample at or before the step: ``wrench/wrist.fx``,
  ``wrench/wrist/filtered.tz`` (N, N·m);
- each camera's latest image at or before the step, as a reference into the MCAP:
  ``camera/<name>/image.log_time`` (ns, the message's log time on that topic) and ``.index`` (its
  number on the topic, ``Recording.frames(name)`` order); missing (<NA>) before the first image.
"""

from __future__ import annotations

import json
import numbers
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Iterator

import pandas as pd

from workbench.errors import RecordingError
from workbench.record.reader import Recording
from workbench.record.rundir import RunDir

STATE = "/joint_states"  # the topic whose samples are the frames
WITH_STATE = ("/command", "/io", "/tf")  # sampled at the same steps
EVENT_KEYS = ("event", "demo", "step")  # a demo_end event's fields that are not outcomes


def _columns(table: pd.DataFrame, topic: str) -> pd.DataFrame:
    """A topic's table with ``step`` as a column and its fields named ``<topic>.<field>``."""
    prefix = topic.lstrip("/") + "."
    return table.reset_index(drop=True).rename(columns={c: prefix + c for c in table.columns if c != "step"})


def _latest(frames: pd.DataFrame, other: pd.DataFrame) -> pd.DataFrame:
    """``frames`` joined with ``other``'s latest row at or before each frame's step."""
    other = other.astype({"step": frames["step"].dtype}).sort_values("step")
    return pd.merge_asof(frames, other, on="step", direction="backward")


def frame_table(rec: Recording) -> pd.DataFrame:
    """The per-frame table of one recording (the module's documentation lists its columns)."""
    if STATE not in rec.topics:
        raise RecordingError(f"{rec.path}: no {STATE} topic; the frames are its samples")
    state = rec.table(STATE)
    frames = _columns(state, STATE)
    frames.insert(1, "sim_time", state.index.to_numpy())
    frames["step"] = frames["step"].astype("int64")
    for topic in [*WITH_STATE, *sorted(t for t in rec.topics if t.startswith("/wrench/"))]:
        if topic in rec.topics:
            frames = _latest(frames, _columns(rec.table(topic), topic))
    for camera in rec.cameras:
        topic = f"/camera/{camera}/image"
        refs = pd.DataFrame([(m.step, round(m.time * 1e9), i) for i, m in enumerate(rec.messages(topic))],
                            columns=["step", f"{topic[1:]}.log_time", f"{topic[1:]}.index"])
        frames = _latest(frames, refs)
        for c in refs.columns[1:]:
            frames[c] = frames[c].astype("Int64")
    frames.index.name = "frame"
    return frames


@dataclass(frozen=True)
class Demo:
    """One demonstration of a dataset: its run folder, number and MCAP file."""

    run: Path
    label: str  # the run folder relative to the dataset's root ('.': the root itself)
    demo: int
    mcap: Path

    def open(self) -> Recording:
        return Recording.open(self.mcap)

    def frames(self) -> pd.DataFrame:
        with self.open() as rec:
            return frame_table(rec)

    def __repr__(self) -> str:
        return f"Demo(run={self.label!r}, demo={self.demo}, mcap={str(self.mcap)!r})"


def _runs(root: Path) -> list[RunDir]:
    run = RunDir(root)
    if run.summary_file.is_file():
        return [run]
    if run.is_sweep:
        return run.jobs()
    found = sorted(p.parent for p in root.rglob("run.json")) if root.is_dir() else []
    if not found:
        raise RecordingError(f"{root}: no run.json in or below it; expected a run folder of `workbench record`, "
                             f"a sweep or a folder of runs")
    return [RunDir(p) for p in found]


class Dataset:
    """Every demonstration of a run folder, a sweep, or any folder of runs (see the module)."""

    def __init__(self, path):
        self.root = Path(path)
        self.demos: list[Demo] = []
        for run in _runs(self.root):
            summary = run.summary()
            label = str(run.path.relative_to(self.root)) if run.path != self.root else "."
            for entry, mcap in zip(summary.get("demos", []), run.demo_files()):
                self.demos.append(Demo(run.path, label, int(entry["demo"]), mcap))

    @classmethod
    def open(cls, path) -> "Dataset":
        return cls(path)

    def __len__(self) -> int:
        return len(self.demos)

    def __iter__(self) -> Iterator[Demo]:
        return iter(self.demos)

    def __getitem__(self, i: int) -> Demo:
        return self.demos[i]

    def __repr__(self) -> str:
        runs = len({d.run for d in self.demos})
        return f"<Dataset {self.root}: {len(self)} demos in {runs} run{'s' * (runs != 1)}>"

    def _demo(self, demo) -> Demo:
        if isinstance(demo, Demo):
            return demo
        if not isinstance(demo, numbers.Integral) or not -len(self) <= demo < len(self):
            raise IndexError(f"demo {demo!r}: expected a Demo or a position 0..{len(self) - 1} in the dataset")
        return self.demos[int(demo)]

    def frames(self, demo) -> pd.DataFrame:
        """The per-frame table of ``demo`` (a position in the dataset, or a ``Demo``)."""
        return self._demo(demo).frames()

    @cached_property
    def outcomes(self) -> pd.DataFrame:
        """One row per demonstration, in dataset order: ``run``, ``demo``, ``seed``, ``outcome`` and
        every other field of its demo_end event (the teacher's result: ``inserted``, ``depth_m``, ...),
        ``steps`` (the demo_end step), ``duration`` (s), ``frames`` (state samples), ``mcap``."""
        rows = []
        for d in self.demos:
            with d.open() as rec:
                events = rec.event_list()
                start = next((e for e in events if e.get("event") == "demo_start"), {})
                end = next((e for e in reversed(events) if e.get("event") == "demo_end"), {})
                seed = start.get("seed", rec.manifest.get("seed"))
                rows.append({"run": d.label, "demo": d.demo, "seed": None if seed is None else int(seed),
                             "outcome": end.get("outcome"),
                             **{k: v for k, v in end.items() if k not in EVENT_KEYS + ("outcome", "time")},
                             "steps": max((m.step for m in rec.messages("/events")), default=0),
                             "duration": rec.duration, "frames": rec.topics[STATE].count if STATE in rec.topics else 0,
                             "mcap": str(d.mcap)})
        return pd.DataFrame(rows)


def scalar_columns(df: pd.DataFrame) -> pd.DataFrame:
    """``df`` with every list or dict value as JSON text (a column store's cells hold scalars)."""
    out = df.copy()
    for c in out.columns:
        if out[c].map(lambda v: isinstance(v, (list, dict, tuple))).any():
            out[c] = out[c].map(lambda v: json.dumps(v) if isinstance(v, (list, dict, tuple)) else v)
    return out
