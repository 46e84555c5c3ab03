"""The topic table: every stream a recording holds, declared once.

The MCAP sink encodes with it, the Rerun sink maps it to entities, the reader decodes with it,
and README's topic table is printed from it (``workbench topics``). Each topic has a *kind* that
knows its payload (plain Python values, SI units), its MCAP schema and its Rerun archetypes.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass

import numpy as np
import rerun as rr
from foxglove_schemas_protobuf.CameraCalibration_pb2 import CameraCalibration
from foxglove_schemas_protobuf.CompressedImage_pb2 import CompressedImage
from foxglove_schemas_protobuf.CubePrimitive_pb2 import CubePrimitive
from foxglove_schemas_protobuf.CylinderPrimitive_pb2 import CylinderPrimitive
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.JointState_pb2 import JointState
from foxglove_schemas_protobuf.JointStates_pb2 import JointStates
from foxglove_schemas_protobuf.Log_pb2 import Log
from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_schemas_protobuf.TriangleListPrimitive_pb2 import TriangleListPrimitive
from google.protobuf.timestamp_pb2 import Timestamp

WORLD = "world"
AMP_MOTION = "/amp/motion"  # Rerun entity of the /amp/instruction motion numbers


def _stamp(t_ns: int) -> Timestamp:
    return Timestamp(seconds=t_ns // 1_000_000_000, nanos=t_ns % 1_000_000_000)


def _flatten(value, prefix: str = "") -> dict[str, float]:
    """Nested dicts of numbers/bools -> {'a.b': float}; strings are left out."""
    out: dict[str, float] = {}
    if isinstance(value, dict):
        for k, v in value.items():
            out.update(_flatten(v, f"{prefix}.{k}" if prefix else str(k)))
    elif isinstance(value, (bool, int, float, np.floating, np.integer)):
        out[prefix] = float(value)
    return out


def _entity(topic: str) -> str:
    return topic.rstrip("/")


class Kind:
    """How one kind of topic is encoded, decoded, tabulated and shown in Rerun."""

    encoding = "json"  # MCAP message encoding: json | protobuf
    schema_name = ""
    proto = None  # protobuf message class
    json_schema: dict = {}

    def encode(self, payload, t_ns: int):
        """A protobuf message (protobuf kinds) or a JSON-able dict (json kinds)."""
        return payload

    def decode(self, message):
        return message

    def rows(self, payload) -> dict[str, float]:
        return _flatten(payload)

    def to_rerun(self, rec: rr.RecordingStream, topic: str, payload, first: bool) -> None:
        """Every numeric field as one series of a single plot entity (``first``: the topic's
        first message in this recording, when static parts such as series names are logged)."""
        rows = self.rows(payload)
        if not rows:
            return
        path = _entity(topic)
        if first:
            rec.log(path, rr.SeriesLines(names=list(rows)), static=True)
        rec.log(path, rr.Scalars(list(rows.values())))


class TransformsKind(Kind):
    """payload: [(child_frame, (x, y, z) m, (qx, qy, qz, qw))], parents are the world."""

    encoding, schema_name, proto = "protobuf", "foxglove.FrameTransforms", FrameTransforms

    def encode(self, payload, t_ns):
        ts = _stamp(t_ns)
        return FrameTransforms(transforms=[
            FrameTransform(timestamp=ts, parent_frame_id=WORLD, child_frame_id=frame,
                           translation=dict(x=pos[0], y=pos[1], z=pos[2]),
                           rotation=dict(x=q[0], y=q[1], z=q[2], w=q[3]))
            for frame, pos, q in payload])

    def decode(self, msg):
        return [(t.child_frame_id, (t.translation.x, t.translation.y, t.translation.z),
                 (t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w)) for t in msg.transforms]

    def rows(self, payload):
        out = {}
        for frame, pos, q in payload:
            out.update({f"{frame}.{k}": float(v) for k, v in zip(("x", "y", "z"), pos)})
            out.update({f"{frame}.{k}": float(v) for k, v in zip(("qx", "qy", "qz", "qw"), q)})
        return out

    def to_rerun(self, rec, topic, payload, first):
        # one entity per frame at /<frame>, so cameras' images (/camera/<name>/image) sit under them
        for frame, pos, q in payload:
            rec.log(f"/{frame}", rr.Transform3D(translation=pos, quaternion=rr.Quaternion(xyzw=q)))


class JointStatesKind(Kind):
    """payload: [(axis, position, velocity, effort)] in m|rad, m/s|rad/s, N|N·m."""

    encoding, schema_name, proto = "protobuf", "foxglove.JointStates", JointStates

    def encode(self, payload, t_ns):
        return JointStates(timestamp=_stamp(t_ns), joints=[
            JointState(name=n, position=q, velocity=v, effort=e) for n, q, v, e in payload])

    def decode(self, msg):
        return [(j.name, j.position, j.velocity, j.effort) for j in msg.joints]

    def rows(self, payload):
        out = {}
        for name, q, v, e in payload:
            out.update({f"{name}.position": q, f"{name}.velocity": v, f"{name}.effort": e})
        return out

    def to_rerun(self, rec, topic, payload, first):
        # one plot per quantity, one series per axis
        for i, quantity in enumerate(("position", "velocity", "effort"), start=1):
            path = f"{topic}/{quantity}"
            if first:
                rec.log(path, rr.SeriesLines(names=[j[0] for j in payload]), static=True)
            rec.log(path, rr.Scalars([j[i] for j in payload]))


class JsonKind(Kind):
    def __init__(self, schema_name: str, json_schema: dict):
        self.schema_name, self.json_schema = schema_name, json_schema


class WrenchKind(JsonKind):
    """payload: {fx, fy, fz (N), tx, ty, tz (N·m), frame}."""

    FIELDS = ("fx", "fy", "fz", "tx", "ty", "tz")

    def __init__(self):
        props = {k: {"type": "number"} for k in self.FIELDS} | {"frame": {"type": "string"}}
        super().__init__("workbench.Wrench", {"type": "object", "properties": props,
                                              "required": list(self.FIELDS) + ["frame"]})

    def to_rerun(self, rec, topic, payload, first):
        for part, fields in (("force", self.FIELDS[:3]), ("torque", self.FIELDS[3:])):
            if first:
                rec.log(f"{topic}/{part}", rr.SeriesLines(names=list(fields)), static=True)
            rec.log(f"{topic}/{part}", rr.Scalars([payload[k] for k in fields]))


class ImageKind(Kind):
    """payload: {frame_id, format ('jpeg'|'png'), data (bytes)}."""

    encoding, schema_name, proto = "protobuf", "foxglove.CompressedImage", CompressedImage

    def encode(self, payload, t_ns):
        return CompressedImage(timestamp=_stamp(t_ns), frame_id=payload["frame_id"],
                               format=payload["format"], data=payload["data"])

    def decode(self, msg):
        return {"frame_id": msg.frame_id, "format": msg.format, "data": msg.data}

    def rows(self, payload):
        return {"bytes": float(len(payload["data"]))}

    def to_rerun(self, rec, topic, payload, first):
        rec.log(topic, rr.EncodedImage(contents=payload["data"], media_type=f"image/{payload['format']}"))


class CalibrationKind(Kind):
    """payload: {frame_id, width, height, K (9, row-major), P (12)}; no distortion."""

    encoding, schema_name, proto = "protobuf", "foxglove.CameraCalibration", CameraCalibration

    def encode(self, payload, t_ns):
        return CameraCalibration(timestamp=_stamp(t_ns), frame_id=payload["frame_id"],
                                 width=payload["width"], height=payload["height"],
                                 distortion_model="plumb_bob", D=[0.0] * 5, K=payload["K"],
                                 R=[1, 0, 0, 0, 1, 0, 0, 0, 1], P=payload["P"])

    def decode(self, msg):
        return {"frame_id": msg.frame_id, "width": msg.width, "height": msg.height,
                "K": list(msg.K), "P": list(msg.P)}

    def rows(self, payload):
        k = payload["K"]
        return {"fx": k[0], "fy": k[4], "cx": k[2], "cy": k[5]}

    def to_rerun(self, rec, topic, payload, first):
        image = topic.rsplit("/", 1)[0] + "/image"
        rec.log(image, rr.Pinhole(image_from_camera=np.reshape(payload["K"], (3, 3)),
                                  resolution=[payload["width"], payload["height"]],
                                  image_plane_distance=0.05), static=True)


class EventsKind(JsonKind):
    """payload: {event: demo_start|phase|demo_end, demo, phase?, outcome?, ...}."""

    def __init__(self):
        super().__init__("workbench.Event", {"type": "object", "required": ["event"],
                                             "properties": {"event": {"type": "string"},
                                                            "demo": {"type": "integer"},
                                                            "phase": {"type": "string"}}})

    def rows(self, payload):
        return {}

    def to_rerun(self, rec, topic, payload, first):
        rest = {k: v for k, v in payload.items() if k != "event"}
        rec.log(_entity(topic), rr.TextLog(f"{payload['event']} {json.dumps(rest, sort_keys=True)}",
                                           level="INFO"))


class AmpInstructionKind(JsonKind):
    """payload: one executed AMP instruction, logged when it ends (see FIELDS); times in sim s."""

    FIELDS = {"index": "integer", "line": "integer", "source": "string", "motion": "integer",
              "name": "string", "args": "object", "start": "number", "end": "number",
              "outcome": "string", "skill": "string", "part": "string", "result": "object",
              "error": "string"}
    NUMERIC = ("index", "line", "motion", "start", "end")
    LEVELS = {"ok": "INFO", "timeout": "WARN", "failed": "ERROR"}

    def __init__(self):
        props = {k: {"type": t} for k, t in self.FIELDS.items()}
        props["outcome"]["enum"] = list(self.LEVELS)
        props["motion"].update(minimum=1, maximum=12)
        super().__init__("workbench.AmpInstruction", {"type": "object", "properties": props,
                                                      "required": list(self.FIELDS)})

    def rows(self, payload):
        """The numbers of the instruction, ``ok`` (1/0) and the numeric fields of its result."""
        return {**{k: float(payload[k]) for k in self.NUMERIC}, "ok": float(payload["outcome"] == "ok"),
                **_flatten(payload.get("result") or {}, "result")}

    def to_rerun(self, rec, topic, payload, first):
        args = " ".join(f"{k}={({True: 'on', False: 'off'}[v] if isinstance(v, bool) else v)}"
                        for k, v in payload["args"].items() if v is not None)
        label = "/".join(x for x in (payload["part"], payload["skill"]) if x) or "-"
        text = (f"#{payload['index']} M{payload['motion']} {payload['name']} {args}".rstrip()
                + f" [{label}] {payload['outcome']}" + (f": {payload['error']}" if payload["error"] else ""))
        rec.log(_entity(topic), rr.TextLog(text, level=self.LEVELS.get(payload["outcome"], "WARN")))
        # the motion sequence as a staircase: each value holds back to the previous instruction's end
        if first:
            rec.log(AMP_MOTION, rr.SeriesLines(names=["motion"], interpolation_mode="StepBefore"), static=True)
        rec.log(AMP_MOTION, rr.Scalars([payload["motion"]]))


class AttentionKind(JsonKind):
    """payload: the teacher's selective attention, on every change (Algorithm 1): segment (index),
    attention (variable names), action_class, controllers, objects (1, 2 -> part), name."""

    def __init__(self):
        props = {"segment": {"type": "integer"}, "attention": {"type": "array", "items": {"type": "string"}},
                 "action_class": {"type": "string"}, "controllers": {"type": "array", "items": {"type": "string"}},
                 "objects": {"type": "object"}, "name": {"type": "string"}}
        super().__init__("workbench.Attention", {"type": "object", "properties": props,
                                                 "required": ["segment", "attention", "action_class"]})

    def rows(self, payload):
        return {"segment": float(payload["segment"])}

    def to_rerun(self, rec, topic, payload, first):
        rec.log(_entity(topic), rr.TextLog(f"segment {payload['segment']} {payload.get('name', '')}: "
                                           f"{payload['action_class']} attention={','.join(payload['attention'])} "
                                           f"controllers={','.join(payload.get('controllers', []))}", level="INFO"))


class SegmentKind(JsonKind):
    """payload: a skill segment opened or closed: event (open | close), segment, action_class,
    controllers, name, start (sim s), end (sim s, on close), steps (teacher steps, on close)."""

    def __init__(self):
        props = {"event": {"type": "string", "enum": ["open", "close"]}, "segment": {"type": "integer"},
                 "action_class": {"type": "string"}, "name": {"type": "string"},
                 "controllers": {"type": "array", "items": {"type": "string"}},
                 "start": {"type": "number"}, "end": {"type": "number"}, "steps": {"type": "integer"}}
        super().__init__("workbench.Segment", {"type": "object", "properties": props,
                                               "required": ["event", "segment", "action_class"]})

    def rows(self, payload):
        return {"segment": float(payload["segment"]), "open": float(payload["event"] == "open")}

    def to_rerun(self, rec, topic, payload, first):
        rec.log(_entity(topic), rr.TextLog(f"{payload['event']} segment {payload['segment']} "
                                           f"{payload.get('name', '')} ({payload['action_class']})", level="INFO"))
        if first:
            rec.log(f"{_entity(topic)}/index", rr.SeriesLines(names=["segment"], interpolation_mode="StepAfter"),
                    static=True)
        rec.log(f"{_entity(topic)}/index", rr.Scalars([payload["segment"] if payload["event"] == "open" else -1]))


class StateKind(JsonKind):
    """payload: the attended state variables at one teacher (or controller) step: segment, t (step
    in the segment) and one list of numbers per attended variable (workbench.learn.actions.VARIABLES);
    an execution adds the reference it sent (``ref_<variable>``)."""

    def __init__(self):
        super().__init__("workbench.State", {"type": "object", "required": ["segment", "t"],
                                             "properties": {"segment": {"type": "integer"},
                                                            "t": {"type": "integer"}}})

    def rows(self, payload):
        out = {"segment": float(payload["segment"]), "t": float(payload["t"])}
        for key, value in payload.items():
            if isinstance(value, list):
                out.update({f"{key}.{i}": float(v) for i, v in enumerate(value)})
        return out

    def to_rerun(self, rec, topic, payload, first):
        for key, value in payload.items():
            if isinstance(value, list) and value:
                rec.log(f"{_entity(topic)}/{key}", rr.Scalars([float(v) for v in value]))


class TeleopInputKind(JsonKind):
    """payload: one key the operator pressed (workbench.teleop.keys): index (in the demonstration),
    key (Textual's name), command; the first (``start``) also has the selection it started with."""

    def __init__(self):
        props = {"index": {"type": "integer"}, "key": {"type": "string"}, "command": {"type": "string"},
                 "selection": {"type": "object"}}
        super().__init__("workbench.TeleopInput", {"type": "object", "properties": props,
                                                   "required": ["index", "key", "command"]})

    def rows(self, payload):
        return {"index": float(payload["index"])}

    def to_rerun(self, rec, topic, payload, first):
        rec.log(_entity(topic), rr.TextLog(f"#{payload['index']} {payload['key']}: {payload['command']}", level="INFO"))


class LogKind(Kind):
    """payload: {level: DEBUG|INFO|WARNING|ERROR|FATAL, message, name}."""

    encoding, schema_name, proto = "protobuf", "foxglove.Log", Log

    def encode(self, payload, t_ns):
        return Log(timestamp=_stamp(t_ns), level=Log.Level.Value(payload["level"]),
                   message=payload["message"], name=payload.get("name", "workbench"))

    def decode(self, msg):
        return {"level": Log.Level.Name(msg.level), "message": msg.message, "name": msg.name}

    def rows(self, payload):
        return {}

    def to_rerun(self, rec, topic, payload, first):
        rec.log(_entity(topic), rr.TextLog(payload["message"], level=payload["level"]))


class SceneKind(Kind):
    """payload: [{frame, primitives: [{kind: box|cylinder|mesh, ...}]}] in m, the frame's pose
    coming from /tf. box: size (3 full lengths), cylinder: radius, length (along z),
    mesh: vertices (n, 3), triangles (m, 3); all with position, orientation (xyzw), color."""

    encoding, schema_name, proto = "protobuf", "foxglove.SceneUpdate", SceneUpdate

    def encode(self, payload, t_ns):
        entities = []
        for ent in payload:
            e = SceneEntity(timestamp=_stamp(t_ns), frame_id=ent["frame"], id=ent["frame"], frame_locked=True)
            for prim in ent["primitives"]:
                pose = dict(position=dict(zip("xyz", prim["position"])),
                            orientation=dict(zip("xyzw", prim["orientation"])))
                color = dict(zip("rgba", prim["color"]))
                if prim["kind"] == "box":
                    e.cubes.append(CubePrimitive(pose=pose, size=dict(zip("xyz", prim["size"])), color=color))
                elif prim["kind"] == "cylinder":
                    d = 2 * prim["radius"]
                    e.cylinders.append(CylinderPrimitive(pose=pose, size=dict(x=d, y=d, z=prim["length"]),
                                                         bottom_scale=1, top_scale=1, color=color))
                else:
                    v = np.asarray(prim["vertices"])[np.asarray(prim["triangles"]).ravel()]
                    e.triangles.append(TriangleListPrimitive(pose=pose, color=color,
                                                             points=[dict(zip("xyz", p)) for p in v]))
            entities.append(e)
        return SceneUpdate(entities=entities)

    def decode(self, msg):
        out = []
        for e in msg.entities:
            prims = []
            pose = lambda p: dict(position=(p.position.x, p.position.y, p.position.z),
                                  orientation=(p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w))
            col = lambda c: (c.r, c.g, c.b, c.a)
            prims += [dict(kind="box", size=(c.size.x, c.size.y, c.size.z), color=col(c.color), **pose(c.pose))
                      for c in e.cubes]
            prims += [dict(kind="cylinder", radius=c.size.x / 2, length=c.size.z, color=col(c.color),
                           **pose(c.pose)) for c in e.cylinders]
            for t in e.triangles:
                pts = np.array([(q.x, q.y, q.z) for q in t.points])
                prims.append(dict(kind="mesh", vertices=pts, triangles=np.arange(len(pts)).reshape(-1, 3),
                                  color=col(t.color), **pose(t.pose)))
            out.append({"frame": e.frame_id, "primitives": prims})
        return out

    def rows(self, payload):
        return {}

    def to_rerun(self, rec, topic, payload, first):
        for ent in payload:
            for i, prim in enumerate(ent["primitives"]):
                path = f"/{ent['frame']}/geometry/{i}"
                color = [int(255 * c) for c in prim["color"]]
                if prim["kind"] == "box":
                    arch = rr.Boxes3D(sizes=[prim["size"]], centers=[prim["position"]],
                                      quaternions=[rr.Quaternion(xyzw=prim["orientation"])], colors=[color],
                                      fill_mode="solid")
                elif prim["kind"] == "cylinder":
                    arch = rr.Cylinders3D(lengths=[prim["length"]], radii=[prim["radius"]],
                                          centers=[prim["position"]],
                                          quaternions=[rr.Quaternion(xyzw=prim["orientation"])],
                                          colors=[color], fill_mode="solid")
                else:
                    arch = rr.Mesh3D(vertex_positions=prim["vertices"], triangle_indices=prim["triangles"],
                                     albedo_factor=color)
                rec.log(path, arch, static=True)


@dataclass(frozen=True)
class TopicSpec:
    pattern: str  # topic name; {sensor} / {camera} are filled per module
    kind: Kind
    rate: str
    units: str
    description: str

    def matches(self, topic: str) -> bool:
        regex = "^" + re.sub(r"\\\{\w+\\\}", r"[^/]+", re.escape(self.pattern)) + "$"
        return re.match(regex, topic) is not None


TOPICS: tuple[TopicSpec, ...] = (
    TopicSpec("/scene", SceneKind(), "once, at t = 0", "m",
              "shapes of every body in its /tf frame (3D panels draw the cell from it)"),
    TopicSpec("/tf", TransformsKind(), "record.rates.state (100 Hz)", "m, quaternion xyzw",
              "pose of every part, manipulator link and camera in `world`"),
    TopicSpec("/joint_states", JointStatesKind(), "record.rates.state (100 Hz)",
              "m or rad, m/s or rad/s, N or N·m", "every axis and gripper finger: position, velocity, effort"),
    TopicSpec("/io", JsonKind("workbench.IO", {"type": "object"}), "record.rates.state (100 Hz)",
              "bool, m, light intensity", "gripper closed/width/holding, light levels"),
    TopicSpec("/wrench/{sensor}", WrenchKind(), "record.rates.wrench (500 Hz)", "N, N·m",
              "raw F/T reading on the tool side, in the sensor frame"),
    TopicSpec("/wrench/{sensor}/filtered", WrenchKind(), "record.rates.wrench (500 Hz)", "N, N·m",
              "the same after the sensor's Butterworth low-pass"),
    TopicSpec("/camera/{camera}/image", ImageKind(), "cell.cameras.<camera>.rate (10 Hz)", "JPEG or PNG",
              "rendered camera image"),
    TopicSpec("/camera/{camera}/calibration", CalibrationKind(), "with every image", "px",
              "intrinsics K and projection P (frame camera/<camera>, OpenCV axes)"),
    TopicSpec("/events", EventsKind(), "on change", "-", "demo_start, phase, demo_end (with outcome)"),
    TopicSpec("/log", LogKind(), "on change", "-", "human-readable log lines"),
    TopicSpec("/amp/instruction", AmpInstructionKind(), "when an instruction ends", "s (sim time)",
              "executed AMP instruction: index, line, source, motion, name, args, start, end, outcome, "
              "skill, part, result, error (Rerun: text log + `/amp/motion` step plot)"),
    TopicSpec("/demo/attention", AttentionKind(), "on change", "-",
              "selective attention (Algorithm 1): segment, attention (variables), action_class, controllers, "
              "objects, name"),
    TopicSpec("/demo/segment", SegmentKind(), "when a segment opens or closes", "s (sim time)",
              "skill segment boundaries: event (open/close), segment, action_class, controllers, name, start, "
              "end, steps"),
    TopicSpec("/demo/state", StateKind(), "every teacher or controller step", "px, deg, m, N, nl",
              "attended state variables (Ip1, Id1, Ip2, Id2, m, f, grip, glue) at step t of a segment; "
              "executions add the references sent (ref_*), force actions gamma and sigma_f"),
    TopicSpec("/teleop/input", TeleopInputKind(), "every key press", "-",
              "`workbench teleop`: the operator's keys: index, key, command (the first, start, with the selection)"),
)


def spec_for(topic: str) -> TopicSpec:
    for spec in TOPICS:
        if spec.matches(topic):
            return spec
    raise KeyError(f"topic {topic!r} is not in the topic table (workbench.record.topics.TOPICS)")


def markdown_table() -> str:
    lines = ["| topic | schema (encoding) | rate | units | content |", "|---|---|---|---|---|"]
    for s in TOPICS:
        lines.append(f"| `{s.pattern}` | {s.kind.schema_name} ({s.kind.encoding}) | {s.rate} | {s.units} "
                     f"| {s.description} |")
    return "\n".join(lines)
