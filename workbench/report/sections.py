"""Report sections: each is a callable ``section(run) -> blocks``; a report is their concatenation."""

from __future__ import annotations

from functools import partial
from typing import Callable, Iterable, Sequence

import numpy as np
from tqdm import tqdm

from workbench.errors import RecordingError
from workbench.report.document import Block, Figure, Heading, Para, Table
from workbench.report.figures import keyframe_figure, wrench_figure
from workbench.report.format import num
from workbench.report.run import Run

Section = Callable[[Run], Iterable[Block]]


def header(run: Run) -> Iterable[Block]:
    yield Heading(f"{run.experiment}: run report", 1)
    try:
        manifest = run.demos[0].recording.manifest
    except RecordingError:
        manifest = {}
    fields = [("experiment", run.experiment), ("run directory", f"`{run.dir.resolve()}`"),
              ("seed", run.seed), ("demos", len(run.demos)),
              ("git revision", f"`{manifest.get('git_revision', 'unknown')}`"),
              ("recorded", manifest.get("created", "-")), ("python", manifest.get("python", "-")),
              ("platform", manifest.get("platform", "-")), ("units", manifest.get("units", "-"))]
    yield Table(["field", "value"], [[k, str(v)] for k, v in fields])
    packages = manifest.get("packages", {})
    if packages:
        yield Para("Packages: " + ", ".join(f"{k} `{v}`" for k, v in sorted(packages.items())))


def demos_table(run: Run) -> Iterable[Block]:
    yield Heading("Demonstrations")
    rows = [[d.stem, d.summary.get("outcome", "-"), num(d.summary.get("depth_m"), scale=1e3),
             num(d.summary.get("lateral_error_m"), 1, scale=1e6), num(d.summary.get("contact_force_n")),
             num(d.recording.duration)] for d in run.demos]
    yield Table(["demo", "outcome", "insertion depth [mm]", "lateral error [µm]", "peak contact force [N]",
                 "duration [s]"], rows)
    yield Para("Peak contact force: the tared filtered F/T z force when the insertion stopped.")


def topics_table(run: Run) -> Iterable[Block]:
    first = run.demos[0]
    yield Heading(f"Topics of {first.stem}")
    yield Table(["topic", "schema", "count", "rate [Hz]", "time range [s]"],
                [[f"`{t.topic}`", t.schema, str(t.count), f"{t.rate:.1f}", f"{t.start:.3f} – {t.end:.3f}"]
                 for t in first.recording.topics.values()])


def demo_details(run: Run, keyframes: int = 6) -> Iterable[Block]:
    """Per demo: a wrench plot per F/T sensor and a keyframe grid per camera."""
    for demo in tqdm(run.demos, desc=f"report {run.experiment}", unit="demo"):
        rec, phases = demo.recording, demo.phases
        yield Heading(f"{demo.stem}: {demo.summary.get('outcome', '-')}")
        topics = rec.topics
        for sensor in rec.sensors:
            topic = f"/wrench/{sensor}/filtered"
            if topic in topics:
                title = f"{demo.stem} · {topic}"
                yield Figure(f"{demo.stem}_wrench_{sensor}.png", wrench_figure(rec.table(topic), phases, title),
                             f"{demo.stem}: filtered force at `{sensor}` over the phases (insert highlighted)")
        for camera in rec.cameras if keyframes > 0 else ():
            info = topics[f"/camera/{camera}/image"]
            frames = demo.keyframes(camera, np.linspace(info.start, info.end, keyframes))
            yield Figure(f"{demo.stem}_keyframes_{camera}.png",
                         keyframe_figure(frames, f"{demo.stem} · camera {camera}"),
                         f"{demo.stem}: {len(frames)} keyframes of camera `{camera}`")


def default_sections(keyframes: int = 6, experiment: Sequence[Section] = ()) -> list[Section]:
    """The generic sections around an experiment's own (after the topics, before the per-demo details)."""
    return [header, demos_table, topics_table, *experiment, partial(demo_details, keyframes=keyframes)]
