"""The topic table: every stream a recording holds, declared once.

The MCAP sink encodes with it, the Rerun sink maps it to entities and builds its default
blueprint from it, the reader decodes with it, and README's topic table is printed from it
(``workbench topics``). Each topic has a *kind* that knows its payload (plain Python values, SI
units), its MCAP schema, its Rerun archetypes and what it adds to the default blueprint.

``TOPICS`` holds the generic topics (the cell's, the events, the log, teleoperation). An
experiment adds its own as a plug-in: a tuple of :class:`TopicSpec` named by an entry point of the
group ``workbench.topics`` (pyproject.toml: ``[project.entry-points."workbench.topics"]``,
e.g. ``name = "package.module:TOPICS"``). ``all_topics()`` is the whole
table (generic, then the plug-ins by entry-point name), loaded once per process on first use, so
the spawned writer process finds the plug-ins by itself. Nothing here names an experiment's topic.

Every JSON topic's schema is a complete JSON Schema (every field typed and described, units in
``description``) in the subset Foxglove's JSON Schema parser reads (``json_schema_problems``): each
object lists its ``properties``, each field has one ``type``, arrays hold one type of scalars or
objects, and nothing is null. A plug-in's topic module may also define ``EVENT_FIELDS``
(``{field: JSON Schema}``): the fields its teachers add to the ``demo_end`` event of ``/events``.
"""

from __future__ import annotations

import json
import re
import sys
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass
from functools import cache
from importlib import metadata
from typing import TYPE_CHECKING, Iterable, Iterator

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

if TYPE_CHECKING:
    from workbench.record.rerun_sink import RerunLog

WORLD = "world"
ENTRY_POINTS = "workbench.topics"  # entry points naming plug-in topic tables (tuples of TopicSpec)


def _stamp(t_ns: int) -> Timestamp:
    return Timestamp(seconds=t_ns // 1_000_000_000, nanos=t_ns % 1_000_000_000)


def flatten(value, prefix: str = "") -> dict[str, float]:
    """Nested dicts of numbers/bools -> {'a.b': float}; strings are left out."""
    out: dict[str, float] = {}
    if isinstance(value, dict):
        for k, v in value.items():
            out.update(flatten(v, f"{prefix}.{k}" if prefix else str(k)))
    elif isinstance(value, (bool, int, float, np.floating, np.integer)):
        out[prefix] = float(value)
    return out


def field(type_: str, description: str, **extra) -> dict:
    """One JSON Schema field: a scalar (``type_`` = number | integer | string | boolean) or
    ``array:T`` (an array of scalars T)."""
    if type_.startswith("array:"):
        return {"type": "array", "items": {"type": type_[6:]}, "description": description, **extra}
    return {"type": type_, "description": description, **extra}


def obj(properties: dict, description: str = "", required=(), additional: bool = False) -> dict:
    """A JSON Schema object with these ``properties`` (``additional``: other keys allowed)."""
    out = {"type": "object", "properties": properties, "additionalProperties": additional}
    if description:
        out["description"] = description
    if required:
        out["required"] = list(required)
    return out


_SCALARS = ("number", "integer", "string", "boolean")


def json_schema_problems(schema: dict, path: str = "") -> list[str]:
    """What keeps Foxglove from reading a JSON Schema (its parser of channel schemas takes objects
    with ``properties``, one ``type`` per field among object, array, number, integer, string and
    boolean, arrays of one scalar type or of objects, and no null); [] when it reads it."""
    where = path or "the schema"
    if schema.get("type") != "object" or not isinstance(schema.get("properties"), dict):
        return [f"{where}: expected an object with properties, got {schema}"]
    out = []
    for name, sub in schema["properties"].items():
        here = f"{path}.{name}" if path else name
        kind = sub.get("type")
        if kind == "object":
            out += json_schema_problems(sub, here)
        elif kind == "array":
            items = sub.get("items", {})
            if items.get("type") == "object":
                out += json_schema_problems(items, here + "[]")
            elif items.get("type") not in _SCALARS:
                out.append(f"{here}: array items must be one scalar type or objects, got {items}")
        elif kind not in _SCALARS:
            out.append(f"{here}: expected one type of {', '.join(('object', 'array') + _SCALARS)}, got {kind!r}")
    return out


def entity(topic: str) -> str:
    """The Rerun entity path of a topic."""
    return topic.rstrip("/")


class Kind:
    """How one kind of topic is encoded, decoded, tabulated and shown in Rerun.

    What its topics add to the Rerun sink's default blueprint: ``spatial`` topics stay in the 3D
    view (every other topic's entities are left out of it), ``text_log`` topics are shown in the
    events text log, and ``plot`` = (view name, entity origin) is a time-series view the
    blueprint gains when the topic's first message arrives."""

    encoding = "json"  # MCAP message encoding: json | protobuf
    schema_name = ""
    proto = None  # protobuf message class
    json_schema: dict = {}
    spatial = False  # drawn in the 3D view (scene, transforms, images, calibrations)
    text_log = False  # a TextLog in the events view
    plot: tuple[str, str] | None = None  # (view name, entity origin) of a TimeSeriesView

    def schema_for(self, payload) -> dict:
        """The JSON Schema of a channel whose first message is ``payload`` (json kinds)."""
        return self.json_schema

    def encode(self, payload, t_ns: int):
        """A protobuf message (protobuf kinds) or a JSON-able dict (json kinds)."""
        return payload

    def decode(self, message):
        return message

    def rows(self, payload) -> dict[str, float]:
        return flatten(payload)

    def to_rerun(self, rec: "RerunLog", topic: str, payload, first: bool) -> None:
        """Every numeric field as one series of a single plot entity (``first``: the topic's
        first message in this recording, when static parts such as series names are logged).
        ``rec``: the sink's :class:`workbench.record.rerun_sink.RerunLog`, at the sample's time."""
        rows = self.rows(payload)
        if not rows:
            return
        path = entity(topic)
        if first:
            rec.log(path, rr.SeriesLines(names=list(rows)), static=True)
        rec.scalars(path, list(rows.values()))


class TransformsKind(Kind):
    """payload: [(child_frame, (x, y, z) m, (qx, qy, qz, qw))], parents are the world."""

    encoding, schema_name, proto = "protobuf", "foxglove.FrameTransforms", FrameTransforms
    spatial = True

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
            rec.transform(f"/{frame}", pos, q)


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
            rec.scalars(path, [j[i] for j in payload])


class JsonKind(Kind):
    def __init__(self, schema_name: str, json_schema: dict):
        self.schema_name, self.json_schema = schema_name, json_schema


class CommandKind(JsonKind):
    """payload: {axes: [{name, target, speed, reference, reference_velocity}], grippers: [{name,
    manipulator, closed}]}: what the cell is commanded (a policy's output), m or rad, m/s or rad/s."""

    AXIS = {"target": "commanded setpoint of the axis (m or rad)",
            "speed": "speed the axis is commanded to move at (m/s or rad/s)",
            "reference": "the servo's reference on its way to the target, the position it tracks (m or rad)",
            "reference_velocity": "velocity of that reference (m/s or rad/s)"}
    QUANTITIES = tuple(AXIS)

    def __init__(self):
        axis = obj({"name": field("string", "the axis, as on /joint_states (e.g. gantry/x)"),
                    **{k: field("number", d) for k, d in self.AXIS.items()}},
                   "one axis's command", required=("name", *self.AXIS))
        gripper = obj({"name": field("string", "the gripper, as on /io (e.g. gripper)"),
                       "manipulator": field("string", "the manipulator it is on"),
                       "closed": field("boolean", "commanded closed (false: open)")},
                      "one gripper's command", required=("name", "manipulator", "closed"))
        props = {"axes": {"type": "array", "items": axis, "description": "every servoed axis"},
                 "grippers": {"type": "array", "items": gripper, "description": "every gripper"}}
        super().__init__("workbench.Command", obj(props, "the cell's commanded setpoints at this step",
                                                  required=("axes", "grippers")))

    def rows(self, payload):
        out = {f"{a['name']}.{q}": float(a[q]) for a in payload["axes"] for q in self.QUANTITIES}
        out |= {f"{g['name']}.closed": float(g["closed"]) for g in payload["grippers"]}
        return out

    def to_rerun(self, rec, topic, payload, first):
        # one plot per quantity, one series per axis; the grippers' commands as 0/1
        parts = [(q, [a["name"] for a in payload["axes"]], [a[q] for a in payload["axes"]]) for q in self.QUANTITIES]
        if payload["grippers"]:
            parts.append(("closed", [g["name"] for g in payload["grippers"]],
                          [float(g["closed"]) for g in payload["grippers"]]))
        for part, names, values in parts:
            if not names:  # a cell without servoed axes
                continue
            path = f"{entity(topic)}/{part}"
            if first:
                rec.log(path, rr.SeriesLines(names=names), static=True)
            rec.scalars(path, values)


class WrenchKind(JsonKind):
    """payload: {fx, fy, fz (N), tx, ty, tz (N·m), frame}."""

    FIELDS = ("fx", "fy", "fz", "tx", "ty", "tz")

    def __init__(self):
        props = {k: field("number", f"force along the frame's {k[1]} axis (N)") for k in self.FIELDS[:3]}
        props |= {k: field("number", f"torque about the frame's {k[1]} axis, about its origin (N·m)")
                  for k in self.FIELDS[3:]}
        props["frame"] = field("string", "the sensor frame on /tf the wrench is expressed in (the palm "
                                         "link it is mounted at, e.g. m3/palm)")
        super().__init__("workbench.Wrench", obj(props, "the wrench the tool side exerts on the sensor",
                                                 required=list(self.FIELDS) + ["frame"]))

    def to_rerun(self, rec, topic, payload, first):
        for part, fields in (("force", self.FIELDS[:3]), ("torque", self.FIELDS[3:])):
            if first:
                rec.log(f"{topic}/{part}", rr.SeriesLines(names=list(fields)), static=True)
            rec.scalars(f"{topic}/{part}", [payload[k] for k in fields])


class IOKind(JsonKind):
    """payload: {device: state} of the cell's I/O, per device kind: a gripper {closed, width (m),
    holding}, a fixture {closed, holding}, a switch {on}, a dispenser {on, volume_nl}, and
    ``lights`` {light: intensity}. Its schema is the cell's: derived from the first message."""

    DEVICES = {
        "gripper": obj({"closed": field("boolean", "commanded closed"),
                        "width": field("number", "opening between the fingers (m)"),
                        "holding": field("string", "the part it holds ('' for none)")},
                       "a gripper", required=("closed", "width", "holding")),
        "fixture": obj({"closed": field("boolean", "clamped"),
                        "holding": field("string", "the parts it clamps, comma-separated ('' for none)")},
                       "a fixture", required=("closed", "holding")),
        "switch": obj({"on": field("boolean", "switched on")}, "a switch (e.g. a screwdriver)", required=("on",)),
        "dispenser": obj({"on": field("boolean", "dispensing"),
                          "volume_nl": field("number", "volume dispensed so far (nl)")},
                         "a dispenser (e.g. glue)", required=("on", "volume_nl")),
    }

    def __init__(self):
        super().__init__("workbench.IO", obj({}, "the cell's I/O: one entry per device, and lights", additional=True))

    def schema_for(self, payload):
        props = {}
        for name, state in payload.items():
            if name == "lights":
                props[name] = obj({k: field("number", f"intensity of light {k} (0 = off, 1 = full)")
                                   for k in state}, "light intensities", required=list(state))
                continue
            kind = next((k for k, s in self.DEVICES.items() if set(s["properties"]) == set(state)), None)
            if kind is None:
                raise ValueError(f"/io: device {name!r} has fields {sorted(state)}, expected those of a "
                                 + ", ".join(f"{k} {sorted(s['properties'])}" for k, s in self.DEVICES.items()))
            props[name] = dict(self.DEVICES[kind], description=f"{kind} {name}")
        return obj(props, "the cell's I/O: one entry per device, and lights", required=list(props))


class ImageKind(Kind):
    """payload: {frame_id, format ('jpeg'|'png'), data (bytes)}."""

    encoding, schema_name, proto = "protobuf", "foxglove.CompressedImage", CompressedImage
    spatial = True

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
    spatial = True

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
    """payload: {event: demo_start|phase|demo_end, demo, seed (demo_start), phase (phase),
    outcome and the teacher's result fields (demo_end)}; the plug-ins' ``EVENT_FIELDS`` are in its
    schema (other keys are allowed: a plug-in that is not installed)."""

    text_log = True
    COMMON = {
        "event": field("string", "demo_start, phase or demo_end", enum=["demo_start", "phase", "demo_end"]),
        "demo": field("integer", "demonstration number in the run"),
        "seed": field("integer", "the run's seed (demo_start)"),
        "phase": field("string", "the phase that starts now (phase)"),
        "outcome": field("string", "how the demonstration ended (demo_end)",
                         enum=["success", "failed", "interrupted", "error"]),
        "finished_by": field("string", "teleoperation: what ended the demonstration (demo_end)"),
    }

    schema_name = "workbench.Event"

    def __init__(self):
        pass

    @property
    def json_schema(self) -> dict:
        return obj(self.COMMON | plugin_event_fields(), "a demonstration's events", required=("event", "demo"),
                   additional=True)

    def rows(self, payload):
        return {}

    def to_rerun(self, rec, topic, payload, first):
        rest = {k: v for k, v in payload.items() if k != "event"}
        rec.log(entity(topic), rr.TextLog(f"{payload['event']} {json.dumps(rest, sort_keys=True)}",
                                          level="INFO"))


class TeleopInputKind(JsonKind):
    """payload: one key the operator pressed (workbench.teleop.keys): index (in the demonstration),
    key (Textual's name), command; the first (``start``) also has the selection it started with."""

    text_log = True

    def __init__(self):
        selection = obj({"manipulator": field("string", "selected manipulator"),
                         "axis": field("string", "selected axis"),
                         "step": field("integer", "index of the jog step (teleop.steps_mm / steps_deg)"),
                         "io": field("string", "selected I/O device"),
                         "attention": field("array:string", "attended variables"),
                         "skill": field("string", "skill label of what follows ('' for none)")},
                        "the selection the demonstration started with (start)")
        props = {"index": field("integer", "key press number in the demonstration (0: start)"),
                 "key": field("string", "the key (Textual's name)"),
                 "command": field("string", "the command it gave"), "selection": selection}
        super().__init__("workbench.TeleopInput", obj(props, "a key the operator pressed",
                                                      required=("index", "key", "command")))

    def rows(self, payload):
        return {"index": float(payload["index"])}

    def to_rerun(self, rec, topic, payload, first):
        rec.log(entity(topic), rr.TextLog(f"#{payload['index']} {payload['key']}: {payload['command']}", level="INFO"))


class LogKind(Kind):
    """payload: {level: DEBUG|INFO|WARNING|ERROR|FATAL, message, name}."""

    text_log = True

    encoding, schema_name, proto = "protobuf", "foxglove.Log", Log

    def encode(self, payload, t_ns):
        return Log(timestamp=_stamp(t_ns), level=Log.Level.Value(payload["level"]),
                   message=payload["message"], name=payload.get("name", "workbench"))

    def decode(self, msg):
        return {"level": Log.Level.Name(msg.level), "message": msg.message, "name": msg.name}

    def rows(self, payload):
        return {}

    def to_rerun(self, rec, topic, payload, first):
        rec.log(entity(topic), rr.TextLog(payload["message"], level=payload["level"]))


class SceneKind(Kind):
    """payload: [{frame, primitives: [{kind: box|cylinder|mesh, ...}]}] in m, the frame's pose
    coming from /tf. box: size (3 full lengths), cylinder: radius, length (along z),
    mesh: vertices (n, 3), triangles (m, 3); all with position, orientation (xyzw), color."""

    encoding, schema_name, proto = "protobuf", "foxglove.SceneUpdate", SceneUpdate
    spatial = True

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
              "pose of the table, every part, manipulator link and camera in `world` (the root)"),
    TopicSpec("/joint_states", JointStatesKind(), "record.rates.state (100 Hz)",
              "m or rad, m/s or rad/s, N or N·m", "every axis and gripper finger: position, velocity, effort"),
    TopicSpec("/command", CommandKind(), "record.rates.state (100 Hz), with /joint_states",
              "m or rad, m/s or rad/s, bool",
              "every axis and gripper's commanded setpoints (a policy's output): per axis target, speed and the "
              "servo's reference; per gripper closed. At step k: the command in force during physics step k"),
    TopicSpec("/io", IOKind(), "record.rates.state (100 Hz)",
              "bool, m, light intensity", "gripper closed/width/holding, light levels"),
    TopicSpec("/wrench/{sensor}", WrenchKind(), "record.rates.wrench (500 Hz)", "N, N·m",
              "raw F/T reading on the tool side, in the sensor frame (`frame`: the palm link on /tf)"),
    TopicSpec("/wrench/{sensor}/filtered", WrenchKind(), "record.rates.wrench (500 Hz)", "N, N·m",
              "the same after the sensor's Butterworth low-pass"),
    TopicSpec("/camera/{camera}/image", ImageKind(), "cell.cameras.<camera>.rate (10 Hz)", "JPEG or PNG",
              "rendered camera image"),
    TopicSpec("/camera/{camera}/calibration", CalibrationKind(), "with every image", "px",
              "intrinsics K and projection P (frame camera/<camera>, OpenCV axes)"),
    TopicSpec("/events", EventsKind(), "on change", "-", "demo_start, phase, demo_end (with outcome)"),
    TopicSpec("/log", LogKind(), "on change", "-", "human-readable log lines"),
    TopicSpec("/teleop/input", TeleopInputKind(), "every key press", "-",
              "`workbench teleop`: the operator's keys: index, key, command (the first, start, with the selection)"),
)


@cache
def plugin_topics() -> tuple[TopicSpec, ...]:
    """The topic tables of the installed plug-ins (entry points of ``workbench.topics``, by name)."""
    out: list[TopicSpec] = []
    for ep in sorted(metadata.entry_points(group=ENTRY_POINTS), key=lambda e: e.name):
        try:
            table = ep.load()
        except Exception as exc:  # noqa: BLE001 - name the plug-in that failed
            raise ImportError(f"topic table {ep.name!r} ({ep.value}, entry point group {ENTRY_POINTS}) "
                              f"does not load: {type(exc).__name__}: {exc}") from exc
        if not isinstance(table, (tuple, list)) or not all(isinstance(t, TopicSpec) for t in table):
            raise TypeError(f"topic table {ep.name!r} ({ep.value}): expected a tuple of TopicSpec, "
                            f"got {type(table).__name__}")
        out.extend(table)
    return tuple(out)


@cache
def plugin_event_fields() -> dict[str, dict]:
    """The ``demo_end`` fields the installed plug-ins' teachers add to /events: the ``EVENT_FIELDS``
    of each entry point's module (by name). A field several plug-ins declare must have one schema;
    its description then names each plug-in's meaning."""
    out: dict[str, dict] = {}
    by: dict[str, list[tuple[str, str]]] = {}  # field -> (plug-in, description) of each declaration
    plugin_topics()  # loads (and checks) every plug-in module
    for ep in sorted(metadata.entry_points(group=ENTRY_POINTS), key=lambda e: e.name):
        for name, schema in getattr(sys.modules[ep.module], "EVENT_FIELDS", {}).items():
            bare = {k: v for k, v in schema.items() if k != "description"}
            if name in out and {k: v for k, v in out[name].items() if k != "description"} != bare:
                raise ValueError(f"event field {name!r}: {ep.name} ({ep.module}.EVENT_FIELDS) declares {bare}, "
                                 f"{by[name][0][0]} {out[name]}")
            out.setdefault(name, schema)
            by.setdefault(name, []).append((ep.name, schema.get("description", "")))
    for name, declared in by.items():
        if len(declared) > 1:
            out[name] = dict(out[name], description="; ".join(f"{plugin}: {d}" for plugin, d in declared))
    return out


@cache
def all_topics() -> tuple[TopicSpec, ...]:
    """The whole topic table: the generic ``TOPICS``, then every plug-in's (by entry-point name)."""
    specs = TOPICS + plugin_topics()
    seen: set[str] = set()
    for spec in specs:
        if spec.pattern in seen:
            raise ValueError(f"topic {spec.pattern!r} is declared twice in the topic table "
                             f"(generic TOPICS and the {ENTRY_POINTS} entry points)")
        seen.add(spec.pattern)
    check_json_schemas(specs)
    return specs


def check_json_schemas(specs: Iterable[TopicSpec]) -> None:
    """Raise ValueError naming the topic and the fields when a JSON topic's schema is not one
    Foxglove reads (checked once per process, when the table loads)."""
    for spec in specs:
        if spec.kind.encoding == "json":
            problems = json_schema_problems(spec.kind.json_schema)
            if problems:
                raise ValueError(f"topic {spec.pattern!r} ({spec.kind.schema_name}): its JSON Schema is not one "
                                 f"Foxglove reads: {'; '.join(problems)}")


@cache
def _table_spec(topic: str) -> TopicSpec | None:
    return next((spec for spec in all_topics() if spec.matches(topic)), None)


_extra: ContextVar[tuple[TopicSpec, ...]] = ContextVar("workbench_extra_topics", default=())


@contextmanager
def extra_topics(specs: Iterable[TopicSpec]) -> Iterator[None]:
    """Inside the block ``spec_for`` also knows ``specs`` (after the table): e.g. the fallbacks
    of a recording's topics that no installed table declares, while it is rewritten."""
    token = _extra.set(_extra.get() + tuple(specs))
    try:
        yield
    finally:
        _extra.reset(token)


def spec_for(topic: str) -> TopicSpec:
    spec = _table_spec(topic)
    if spec is None:
        spec = next((s for s in _extra.get() if s.matches(topic)), None)
    if spec is None:
        tables = ", ".join(sorted(ep.name for ep in metadata.entry_points(group=ENTRY_POINTS))) or "none"
        raise KeyError(f"topic {topic!r} is not in the topic table (workbench.record.topics.TOPICS "
                       f"and the {ENTRY_POINTS} tables installed: {tables})")
    return spec


def json_fallback(topic: str, schema_name: str = "", json_schema: dict | None = None) -> TopicSpec:
    """A plain JSON spec for a topic no table declares (a recording of an experiment that is not
    installed): payloads as recorded, their numeric fields as rows, one Rerun plot."""
    return TopicSpec(topic, JsonKind(schema_name or "json", dict(json_schema or {"type": "object"})), "-", "-",
                     "not in the installed topic tables")


def spec_or_fallback(topic: str, encoding: str, schema_name: str = "", json_schema: dict | None = None) -> TopicSpec:
    """``spec_for(topic)``, or ``json_fallback`` for a JSON topic that is in no table (a protobuf
    one still raises KeyError: its payload needs its kind to decode)."""
    try:
        return spec_for(topic)
    except KeyError:
        if encoding != "json":
            raise
        return json_fallback(topic, schema_name, json_schema)


def markdown_table() -> str:
    lines = ["| topic | schema (encoding) | rate | units | content |", "|---|---|---|---|---|"]
    for s in all_topics():
        lines.append(f"| `{s.pattern}` | {s.kind.schema_name} ({s.kind.encoding}) | {s.rate} | {s.units} "
                     f"| {s.description} |")
    return "\n".join(lines)
