"""A run directory as `workbench record` writes it: run.json plus one recording per demo."""

from __future__ import annotations

from contextlib import ExitStack
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from workbench.errors import RecordingError
from workbench.record.reader import Recording, decode_image
from workbench.record.rundir import RunDir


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
        return self.recording.event_list() if "/events" in self.recording.topics else []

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
        self.info = RunDir(self.dir).summary()
        self.experiment = self.info.get("experiment", self.dir.name)
        self.seed = self.info.get("seed")
        self._stack = ExitStack()
        try:
            self.demos = [Demo(d, self._stack.enter_context(Recording.open(self._mcap(d))))
                          for d in self.info.get("demos", [])]
            if not self.demos:
                raise RecordingError(f"{RunDir(self.dir).summary_file}: the run has no demos")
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
