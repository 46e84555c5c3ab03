"""Rerun sink: an .rrd beside each .mcap, entities mirroring the topics, timelines step and
sim_time, and a default blueprint (3D scene, cameras, wrench plots, event log; an AMP motion
plot once the recording has /amp/instruction messages)."""

from __future__ import annotations

import rerun as rr
import rerun.blueprint as rrb

from .topics import AMP_MOTION, spec_for

NON_SPATIAL = ("/wrench/**", "/joint_states/**", "/io/**", "/events/**", "/log/**", "/amp/**", "/demo/**",
               "/teleop/**")
AMP_TOPIC = "/amp/instruction"
DEMO_STATE = "/demo/state"


def blueprint(cameras: list[str], sensors: list[str], amp: bool = False, demo: bool = False) -> rrb.Blueprint:
    scene = rrb.Spatial3DView(name="cell", origin="/", contents=["+ /**"] + [f"- {p}" for p in NON_SPATIAL])
    views = [rrb.Spatial2DView(name=c, origin=f"/camera/{c}/image") for c in cameras]
    whole = rrb.TimeAxis(view_range=rrb.TimeRange(start=rrb.TimeRangeBoundary.infinite(),
                                                  end=rrb.TimeRangeBoundary.infinite()))  # the whole demo
    plots = [rrb.TimeSeriesView(name=f"{s} force (N)", origin=f"/wrench/{s}",
                                contents=[f"/wrench/{s}/force", f"/wrench/{s}/filtered/force"], axis_x=whole)
             for s in sensors]
    if amp:
        plots.append(rrb.TimeSeriesView(name="AMP motion", origin=AMP_MOTION, axis_x=whole))
    if demo:  # seed 001: the attended state variables and the segment index
        plots.append(rrb.TimeSeriesView(name="state", origin="/demo", axis_x=whole))
    logs = rrb.TextLogView(name="events", origin="/", contents=["/events", "/log", AMP_TOPIC, "/demo/attention",
                                                                "/demo/segment", "/teleop/input"])
    right = rrb.Vertical(*([rrb.Horizontal(*views)] if views else []), *plots, logs)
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
        self._seen: set[str] = set()
        self._closed = False

    def write(self, topic: str, t_ns: int, step: int, payload) -> None:
        self.rec.set_time("step", sequence=step)
        self.rec.set_time("sim_time", duration=t_ns * 1e-9)
        first = topic not in self._seen
        self._seen.add(topic)
        if first and topic == AMP_TOPIC:  # an AMP demo: the blueprint gains the motion plot
            self.rec.send_blueprint(blueprint(self.cameras, self.sensors, amp=True))
        if first and topic == DEMO_STATE:  # a seed 001 demo: it gains the state plot
            self.rec.send_blueprint(blueprint(self.cameras, self.sensors, demo=True))
        spec_for(topic).kind.to_rerun(self.rec, topic, payload, first)

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            self.rec.flush()
            self.rec.disconnect()
