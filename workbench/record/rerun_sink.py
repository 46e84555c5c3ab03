"""Rerun sink: an .rrd beside each .mcap, entities mirroring the topics, timelines step and
sim_time, and a default blueprint built from the topic table (``workbench.record.topics``): the
3D scene (the ``spatial`` topics), cameras, wrench plots, the event log (the ``text_log``
topics), and each ``plot`` a topic's kind declares, once the recording has that topic's messages
(e.g. an experiment's own plot, sent as a new blueprint with the topic's first message).

A kind writes to a :class:`RerunLog`: scalars and transforms (the streams sampled every few
steps) are gathered into columns and sent with ``send_columns``, one chunk per entity and flush,
instead of one ``log`` call (and one chunk) per sample; everything else is logged as a row.

Closing the sink compacts the file with Rerun's own optimisation (``compact``: `rerun rrd optimize`
of the wheel's CLI), written beside it and renamed over it, so the file is always a valid one."""

from __future__ import annotations

import errno
import os
import shutil
import subprocess
import time
import warnings
from pathlib import Path
from typing import Iterable

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from workbench.record.rundir import create_exclusive
from workbench.record.topics import TopicSpec, all_topics, entity, spec_for


def _root(path: str) -> str:
    return "/" + path.strip("/").split("/")[0]


def _fixed(pattern: str) -> bool:
    return "{" not in pattern


def non_spatial(specs: Iterable[TopicSpec] | None = None) -> tuple[str, ...]:
    """Entity filters the 3D view leaves out: ``/<root>/**`` for the first path segment of every
    non-spatial topic and of its plot's origin (today /wrench, /joint_states, /io, /events, ...);
    where a spatial topic shares the root, only the topic's own subtree (a fixed name)."""
    specs = tuple(all_topics() if specs is None else specs)
    spatial_roots = {_root(s.pattern) for s in specs if s.kind.spatial}
    out: list[str] = []
    for spec in specs:
        if spec.kind.spatial:
            continue
        for path in (spec.pattern, *((spec.kind.plot[1],) if spec.kind.plot else ())):
            if _root(path) not in spatial_roots:
                rule = f"{_root(path)}/**"
            elif _fixed(path):
                rule = f"{entity(path)}/**"
            else:
                continue  # no entity filter names it without its spatial neighbours
            if rule not in out:
                out.append(rule)
    return tuple(out)


def text_logs(specs: Iterable[TopicSpec] | None = None) -> list[str]:
    """Entities of the events text log: every ``text_log`` topic (a placeholder's subtree)."""
    specs = all_topics() if specs is None else specs
    out = []
    for spec in specs:
        if spec.kind.text_log:
            path = entity(spec.pattern) if _fixed(spec.pattern) else \
                entity(spec.pattern.split("{", 1)[0]) + "/**"
            if path not in out:
                out.append(path)
    return out


def plots(topics: Iterable[str]) -> list[tuple[str, str]]:
    """(view name, origin) of the plots the kinds of ``topics`` declare, in table order."""
    order = {s.pattern: i for i, s in enumerate(all_topics())}
    found: dict[tuple[str, str], int] = {}
    for topic in topics:
        try:
            spec = spec_for(topic)
        except KeyError:
            continue
        if spec.kind.plot:
            rank = order.get(spec.pattern, len(order))
            found[spec.kind.plot] = min(rank, found.get(spec.kind.plot, rank))
    return sorted(found, key=lambda p: (found[p], p))


def blueprint(cameras: list[str], sensors: list[str], topics: Iterable[str] = ()) -> rrb.Blueprint:
    """The default blueprint of a recording with ``cameras``, ``sensors`` and messages on ``topics``."""
    scene = rrb.Spatial3DView(name="cell", origin="/", contents=["+ /**"] + [f"- {p}" for p in non_spatial()])
    views = [rrb.Spatial2DView(name=c, origin=f"/camera/{c}/image") for c in cameras]
    whole = rrb.TimeAxis(view_range=rrb.TimeRange(start=rrb.TimeRangeBoundary.infinite(),
                                                  end=rrb.TimeRangeBoundary.infinite()))  # the whole demo
    series = [rrb.TimeSeriesView(name=f"{s} force (N)", origin=f"/wrench/{s}",
                                 contents=[f"/wrench/{s}/force", f"/wrench/{s}/filtered/force"], axis_x=whole)
              for s in sensors]
    series += [rrb.TimeSeriesView(name=name, origin=origin, axis_x=whole) for name, origin in plots(topics)]
    logs = rrb.TextLogView(name="events", origin="/", contents=text_logs())
    right = rrb.Vertical(*([rrb.Horizontal(*views)] if views else []), *series, logs)
    return rrb.Blueprint(rrb.Horizontal(scene, right, column_shares=[3, 2]), collapse_panels=True)


class RerunLog:
    """The stream a topic kind's ``to_rerun`` writes one sample to, at the sample's time (``at``).

    ``log`` sends a row at once (images, text logs, static parts); ``scalars`` and ``transform``
    rows wait in per-entity columns until ``flush`` (the sink flushes every ``MAX_ROWS`` rows or
    ``interval`` wall seconds, and on close)."""

    MAX_ROWS = 4096

    def __init__(self, rec: rr.RecordingStream, interval: float):
        self.rec, self.interval = rec, interval
        self.step, self.t_ns = 0, 0
        self._timed = False  # the stream's clock is at (step, t_ns)
        self._columns: dict[tuple[str, str], tuple[list[int], list[int], list]] = {}
        self._rows, self._flushed = 0, time.monotonic()

    def at(self, step: int, t_ns: int) -> None:
        if (step, t_ns) != (self.step, self.t_ns):
            self.step, self.t_ns, self._timed = step, t_ns, False

    def log(self, path: str, *archetypes, static: bool = False) -> None:
        if not static and not self._timed:
            self.rec.set_time("step", sequence=self.step)
            self.rec.set_time("sim_time", duration=self.t_ns * 1e-9)
            self._timed = True
        self.rec.log(path, *archetypes, static=static)

    def scalars(self, path: str, values) -> None:
        """One row of a Scalars entity (one value per series)."""
        self._add(path, "scalars", np.asarray(values, np.float64).ravel())

    def transform(self, path: str, translation, xyzw) -> None:
        """One row of a Transform3D entity: translation and quaternion (x, y, z, w)."""
        self._add(path, "transform", (*translation, *xyzw))

    def _add(self, path: str, archetype: str, row) -> None:
        steps, times, rows = self._columns.setdefault((path, archetype), ([], [], []))
        steps.append(self.step)
        times.append(self.t_ns)
        rows.append(row)
        self._rows += 1
        if self._rows >= self.MAX_ROWS or time.monotonic() - self._flushed >= self.interval:
            self.flush()

    def flush(self) -> None:
        for (path, archetype), (steps, times, rows) in self._columns.items():
            if archetype == "scalars":
                columns = rr.Scalars.columns(scalars=np.concatenate(rows)).partition([len(r) for r in rows])
            else:
                a = np.asarray(rows, np.float64)
                columns = rr.Transform3D.columns(translation=a[:, :3], quaternion=a[:, 3:])
            self.rec.send_columns(path, indexes=[rr.TimeColumn("step", sequence=steps),
                                                 rr.TimeColumn("sim_time", duration=np.asarray(times) * 1e-9)],
                                  columns=columns)
        self._columns.clear()
        self._rows, self._flushed = 0, time.monotonic()


def rerun_cli() -> str:
    """The `rerun` binary the rerun-sdk wheel ships (``rerun_cli/rerun``; the venv's ``bin/rerun``
    starts Python to run it)."""
    import rerun_cli

    return str(Path(rerun_cli.__file__).with_name("rerun"))


def compact(path, timeout: float = 600.0) -> None:
    """Compact an .rrd in place with Rerun's own optimisation: `rerun rrd optimize` (its default
    ``object-store`` profile; the ``RERUN_CHUNK_MAX_*`` variables apply) writes ``PATH.part``, which
    is synced and renamed over ``PATH``. A compaction that fails or is cut short leaves ``PATH`` as
    it was (uncompacted, valid); the error is raised as a RuntimeError naming the file."""
    path = Path(path)
    part = path.with_name(path.name + ".part")
    try:
        done = subprocess.run([rerun_cli(), "rrd", "optimize", str(path), "-o", str(part)],
                              capture_output=True, text=True, timeout=timeout)
        if done.returncode != 0 or not part.is_file():
            tail = " ".join(done.stderr.strip().splitlines()[-2:])
            raise RuntimeError(f"{path}: `rerun rrd optimize` exited {done.returncode}: {tail}")
        with open(part, "rb") as f:
            os.fsync(f.fileno())
        os.replace(part, path)
    finally:
        if part.is_file():
            part.unlink()


class RerunSink:
    FLUSH_S, LIVE_FLUSH_S = 1.0, 0.1  # wall seconds a column waits at most (to the file / a live viewer)

    def __init__(self, path, recording_id: str, cameras: list[str], sensors: list[str], live: str = "",
                 compact: bool = True):
        """``live``: a Rerun gRPC URL (a viewer, or `workbench teleop`'s server) that gets the stream too;
        ``compact``: compact the file when it is closed (``compact``)."""
        self.path = str(path)
        self.compact = compact
        create_exclusive(self.path)  # claimed before Rerun's file sink writes to it: never an existing file
        self.rec = rr.RecordingStream("assembly-workbench", recording_id=recording_id)
        self.cameras, self.sensors = list(cameras), list(sensors)
        sinks = [rr.FileSink(self.path)] + ([rr.GrpcSink(live)] if live else [])
        self.rec.set_sinks(*sinks, default_blueprint=blueprint(self.cameras, self.sensors))
        self.rec.log("/", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        self.log = RerunLog(self.rec, self.LIVE_FLUSH_S if live else self.FLUSH_S)
        self._seen: dict[str, None] = {}  # topics in order of their first message
        self._plots: set[tuple[str, str]] = set()
        self._closed = False

    def write(self, topic: str, t_ns: int, step: int, payload) -> None:
        self.log.at(step, t_ns)
        kind = spec_for(topic).kind
        first = topic not in self._seen
        if first:
            self._seen[topic] = None
            if kind.plot and kind.plot not in self._plots:  # the blueprint gains the kind's plot
                self._plots.add(kind.plot)
                self.rec.send_blueprint(blueprint(self.cameras, self.sensors, self._seen))
        kind.to_rerun(self.log, topic, payload, first)

    def close(self) -> None:
        """Send what waits, write the file to its end and sync it to the disk. Rerun writes the file
        in a thread of its own, which stops on a write error (a full disk) and logs it on stderr;
        its flush then fails: that is an OSError here (ENOSPC when the disk has no room left)."""
        if not self._closed:
            self._closed = True
            self.log.flush()
            try:
                self.rec.flush()
            except RuntimeError as exc:  # "File-writer thread shut down prematurely"
                self.abandon()
                raise self._write_error(exc) from None
            self.rec.disconnect()
            self._release()
            if self.compact:
                try:
                    compact(self.path)  # synced as it replaces the file
                    return
                except (OSError, RuntimeError, subprocess.SubprocessError) as exc:  # the file stays as written
                    warnings.warn(f"{exc}; the .rrd is kept uncompacted", RuntimeWarning, stacklevel=2)
            with open(self.path, "rb") as f:
                os.fsync(f.fileno())

    def _release(self) -> None:
        """Drop the recording's native stream. Rerun 0.41 keeps a dropped stream's two threads and
        buffers until a sweep that only ``rr.init`` runs; this sweep frees a stream no blueprint
        was made for, not ours (measured: ~1 MB and 2 threads per demonstration stay in the writer
        process), so a worn writer is also replaced between takes (``Writer.renewed``)."""
        self.rec = self.log.rec = None  # the last references: the stream is orphaned now
        rr.bindings.flush_and_cleanup_orphaned_recordings()

    def _write_error(self, exc: RuntimeError) -> OSError:
        usage = shutil.disk_usage(os.path.dirname(os.path.abspath(self.path)))
        code = errno.ENOSPC if usage.free < self.ROOM else errno.EIO
        return OSError(code, f"{os.strerror(code)} (Rerun's file writer stopped: {exc})", self.path)

    ROOM = 1 << 20  # bytes: less free space than this after a failed write means the disk was full

    def abandon(self) -> None:
        """Stop writing (a full disk): `workbench recover` rebuilds the file from the .mcap."""
        if self.rec is None:
            return
        self._closed = True
        try:
            self.rec.disconnect()
        except RuntimeError:
            pass
        self._release()
