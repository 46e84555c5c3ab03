"""Rerun sink: an .rrd beside each .mcap, entities mirroring the topics, timelines step and
sim_time, and a default blueprint built from the topic table (``workbench.record.topics``): the
3D scene (the ``spatial`` topics), cameras, wrench plots, the event log (the ``text_log``
topics), and each ``plot`` a topic's kind declares, once the recording has that topic's messages
(e.g. an experiment's own plot, sent as a new blueprint with the topic's first message)."""

from __future__ import annotations

from typing import Iterable

import rerun as rr
import rerun.blueprint as rrb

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


class RerunSink:
    def __init__(self, path, recording_id: str, cameras: list[str], sensors: list[str], live: str = ""):
        """``live``: a Rerun gRPC URL (a viewer, or `workbench teleop`'s server) that gets the stream too."""
        self.path = str(path)
        self.rec = rr.RecordingStream("assembly-workbench", recording_id=recording_id)
        self.cameras, self.sensors = list(cameras), list(sensors)
        sinks = [rr.FileSink(self.path)] + ([rr.GrpcSink(live)] if live else [])
        self.rec.set_sinks(*sinks, default_blueprint=blueprint(self.cameras, self.sensors))
        self.rec.log("/", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        self._seen: dict[str, None] = {}  # topics in order of their first message
        self._plots: set[tuple[str, str]] = set()
        self._closed = False

    def write(self, topic: str, t_ns: int, step: int, payload) -> None:
        self.rec.set_time("step", sequence=step)
        self.rec.set_time("sim_time", duration=t_ns * 1e-9)
        kind = spec_for(topic).kind
        first = topic not in self._seen
        if first:
            self._seen[topic] = None
            if kind.plot and kind.plot not in self._plots:  # the blueprint gains the kind's plot
                self._plots.add(kind.plot)
                self.rec.send_blueprint(blueprint(self.cameras, self.sensors, self._seen))
        kind.to_rerun(self.rec, topic, payload, first)

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            self.rec.flush()
            self.rec.disconnect()
