"""A run directory as `workbench record` writes it: run.json plus one recording per demo."""

from __future__ import annotations

import json
from contextlib import ExitStack
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from ..errors import RecordingError
from ..record.reader import Recording, decode_image


def is_sweep(path: Path) -> bool:
    """A `--multirun` sweep directory: Hydra's multirun.yaml, and jobs with a run.json below it."""
    return (path / "multirun.yaml").is_file() and any(path.glob("*/run.json"))


def find_run(run: str, recordings_dir: str, name: str) -> Path:
    """``run`` as a run or sweep directory (a .mcap/.rrd means its folder); empty = the newest run
    of ``name`` (the whole sweep, when that run is a sweep's job)."""
    if run:
        path = Path(run)
        path = path.parent if path.suffix in (".mcap", ".rrd") else path
        if not (path / "run.json").is_file() and not is_sweep(path):
            raise RecordingError(f"{path}: not a run directory (no run.json) nor a sweep (no */run.json); "
                                 f"pass run=<dir of `workbench record`>")
        return path
    base = Path(recordings_dir) / name
    found = sorted(base.rglob("run.json"), key=lambda p: p.stat().st_mtime) if base.is_dir() else []
    if not found:
        raise RecordingError(f"{base}: no run (no run.json below it); record one with `workbench record`, "
                             f"or pass run=<dir>")
    newest = found[-1].parent
    return newest.parent if is_sweep(newest.parent) else newest


def read_summary(run_dir: Path) -> dict:
    """The run's run.json: {experiment, seed, demos: [{demo, outcome, ..., mcap, rrd}]}."""
    path = Path(run_dir) / "run.json"
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise RecordingError(f"{path}: unreadable run summary ({exc})") from None


@dataclass
class Demo:
    summary: dict  # the demo's entry in run.json
    recording: Recording

    @property
    def index(self) -> int:
        return int(self.summary["demo"])

    @property
    def stem(self) -> str:
        return f"demo_{self.index:03d}"

    @cached_property
    def events(self) -> list[dict]:
        return self.recording.events() if "/events" in self.recording.topics else []

    @cached_property
    def phases(self) -> list[tuple[str, float, float]]:
        """(phase, start, end) in s of sim time; a phase ends where the next one (or the demo) does."""
        marks = [(e["phase"], e["time"]) for e in self.events if e["event"] == "phase"]
        end = max([e["time"] for e in self.events if e["event"] == "demo_end"] or [self.recording.duration])
        return [(name, t0, marks[i + 1][1] if i + 1 < len(marks) else end) for i, (name, t0) in enumerate(marks)]

    def keyframes(self, camera: str, times) -> list[tuple[float, str, np.ndarray]]:
        """(time, phase, RGB image) of the frame nearest each of ``times``, in one pass over the camera."""
        times = np.asarray(times, float)
        best: list = [None] * len(times)
        for t, data in self.recording.frames(camera):  # decode only the frames kept
            for i, target in enumerate(times):
                if best[i] is None or abs(t - target) < abs(best[i][0] - target):
                    best[i] = (t, data)
        return [(t, phase_at(self.phases, t), decode_image(data)) for t, data in filter(None, best)]


def phase_at(phases, t: float) -> str:
    current = ""
    for name, t0, _ in phases:
        if t0 <= t + 1e-9:
            current = name
    return current


class Run:
    """``with Run(dir) as run``: run.json's fields and every demo's recording, open until exit."""

    def __init__(self, run_dir: Path):
        self.dir = Path(run_dir)
        self.info = read_summary(self.dir)
        self.experiment = self.info.get("experiment", self.dir.name)
        self.seed = self.info.get("seed")
        self._stack = ExitStack()
        try:
            self.demos = [Demo(d, self._stack.enter_context(Recording.open(self._mcap(d))))
                          for d in self.info.get("demos", [])]
            if not self.demos:
                raise RecordingError(f"{self.dir / 'run.json'}: the run has no demos")
        except BaseException:
            self.close()
            raise

    def _mcap(self, demo: dict) -> Path:
        if not demo.get("mcap"):
            raise RecordingError(f"{self.dir}: demo {demo.get('demo')} has no MCAP file (record.mcap=false?)")
        path = Path(demo["mcap"])
        return path if path.exists() else self.dir / path.name  # the run dir may have moved

    def close(self) -> None:
        self._stack.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
