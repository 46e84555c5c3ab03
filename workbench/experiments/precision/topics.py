"""The topics of the precision-assembly experiment (seed 001): selective attention, skill
segments and the attended state.

A plug-in topic table (entry point ``workbench.topics``: ``precision``); see
``workbench.record.topics``.
"""

from __future__ import annotations

import rerun as rr

from workbench.experiments.precision.actions import VARIABLES
from workbench.record.topics import JsonKind, TopicSpec, entity, field, obj


class AttentionKind(JsonKind):
    """payload: the teacher's selective attention, on every change (Algorithm 1): segment (index),
    attention (variable names), action_class, controllers, objects (1, 2 -> part), name."""

    text_log = True

    def __init__(self):
        props = {"segment": field("integer", "segment index"),
                 "attention": field("array:string", "attended variables (of /demo/state)"),
                 "action_class": field("string", "the action class the attention selects"),
                 "controllers": field("array:string", "the manipulators moving"),
                 "objects": obj({k: field("string", f"object {k}: a part") for k in "12"}, "objects 1 and 2"),
                 "name": field("string", "the stage")}
        super().__init__("workbench.Attention", obj(props, "the teacher's selective attention",
                                                    required=("segment", "attention", "action_class")))

    def rows(self, payload):
        return {"segment": float(payload["segment"])}

    def to_rerun(self, rec, topic, payload, first):
        rec.log(entity(topic), rr.TextLog(f"segment {payload['segment']} {payload.get('name', '')}: "
                                          f"{payload['action_class']} attention={','.join(payload['attention'])} "
                                          f"controllers={','.join(payload.get('controllers', []))}", level="INFO"))


class SegmentKind(JsonKind):
    """payload: a skill segment opened or closed: event (open | close), segment, action_class,
    controllers, name, start (sim s), end (sim s, on close), steps (teacher steps, on close)."""

    text_log = True

    def __init__(self):
        props = {"event": field("string", "open or close", enum=["open", "close"]),
                 "segment": field("integer", "segment index"), "action_class": field("string", "its action class"),
                 "name": field("string", "the stage"), "controllers": field("array:string", "the manipulators moving"),
                 "start": field("number", "start (sim s)"), "end": field("number", "end (sim s, close)"),
                 "steps": field("integer", "teacher steps (close)")}
        super().__init__("workbench.Segment", obj(props, "a skill segment opened or closed",
                                                  required=("event", "segment", "action_class")))

    def rows(self, payload):
        return {"segment": float(payload["segment"]), "open": float(payload["event"] == "open")}

    def to_rerun(self, rec, topic, payload, first):
        rec.log(entity(topic), rr.TextLog(f"{payload['event']} segment {payload['segment']} "
                                          f"{payload.get('name', '')} ({payload['action_class']})", level="INFO"))
        if first:
            rec.log(f"{entity(topic)}/index", rr.SeriesLines(names=["segment"], interpolation_mode="StepAfter"),
                    static=True)
        rec.scalars(f"{entity(topic)}/index", [payload["segment"] if payload["event"] == "open" else -1])


class StateKind(JsonKind):
    """payload: the attended state variables at one teacher (or controller) step: segment, t (step
    in the segment) and one list of numbers per attended variable (workbench.experiments.precision.actions.VARIABLES);
    an execution adds the reference it sent (``ref_<variable>``)."""

    plot = ("state", "/demo")  # the attended state variables and the segment index (/demo/segment/index)

    def __init__(self):
        props = {"segment": field("integer", "segment index"), "t": field("integer", "step in the segment")}
        props |= {k: field("array:number", d) for k, d in VARIABLES.items()}
        props |= {f"ref_{k}": field("array:number", f"reference sent for {k} (execution)") for k in VARIABLES}
        props |= {"xi": field("array:number", "the IFDS state ξ = [u1, u2, v2]: object 1's position in the image "
                                              "frames on object 2, epipolar-reduced (execution, px)"),
                  "ref_xi": field("array:number", "the reference ξ sent (execution, px)"),
                  "gamma": field("array:number", "force action: coupling factor per axis (execution)"),
                  "sigma_f": field("array:number", "force action: force deviation allowed per axis (execution, N)")}
        super().__init__("workbench.State", obj(props, "the attended state variables", required=("segment", "t")))

    def rows(self, payload):
        out = {"segment": float(payload["segment"]), "t": float(payload["t"])}
        for key, value in payload.items():
            if isinstance(value, list):
                out.update({f"{key}.{i}": float(v) for i, v in enumerate(value)})
        return out

    def to_rerun(self, rec, topic, payload, first):
        for key, value in payload.items():
            if isinstance(value, list) and value:
                rec.scalars(f"{entity(topic)}/{key}", [float(v) for v in value])


_UM = {k: field("number", f"{k} (µm)") for k in "xyz"}
_ACTION = obj({"index": field("integer", "action number"), "name": field("string", "action name"),
               "ok": field("boolean", "it succeeded"), "steps": field("integer", "controller steps"),
               "error": field("string", "why it failed"),
               "final_xi": field("array:number", "image feature error at the end (px)"),
               "error_px": field("array:number", "error against the target features (px)"),
               "final_um": field("array:number", "position error at the end (µm)"),
               "force_mN": field("array:number", "force at the end (mN)"),
               "volume_nl": field("number", "glue dispensed (nl)")}, "one executed action")

# the demo_end fields of a demonstration (teacher.PrecisionTeacher), an execution (execution.SkillExecutor) and a
# teleoperated demonstration (operator.PrecisionOperator)
EVENT_FIELDS = {
    "task": field("string", "precision: the task (sleeve_cavity, coil_cylinder, sleeve_insertion)"),
    "stages": field("array:string", "precision: the stages demonstrated"),
    "start": obj({"x": field("number", "start offset x (mm)"), "y": field("number", "start offset y (mm)"),
                  "z": field("number", "start offset z (mm)"), "rx": field("number", "m3 start tilt rx (deg)"),
                  "ry": field("number", "m3 start tilt ry (deg)"),
                  "attitude": field("array:number", "start attitude of object 1 in the two views (deg)")},
                 "precision: the start pose's axis offsets"),
    "aligned_error_um": {"type": "array", "items": obj(_UM, "one pose alignment's error"),
                         "description": "precision: error left by each pose alignment (µm)"},
    "glue_nl": field("number", "precision: glue dispensed (nl)"),
    "failure": field("string", "precision: why a stage failed"),
    "inserted": field("boolean", "every stage (or action) done"),
    "actions": {"type": "array", "items": _ACTION, "description": "precision execution: the actions run"},
    "stiffness_method": field("string", "precision execution: the stiffness modulation"),
    "height_mm": field("number", "precision execution: object 1 above object 2 at the end (mm)"),
    "lateral_um": field("number", "precision execution: lateral offset at the end (µm)"),
    "segments": field("integer", "teleoperation: skill segments demonstrated"),
    "operations": field("integer", "teleoperation: operator commands that moved something"),
}

TOPICS: tuple[TopicSpec, ...] = (
    TopicSpec("/demo/attention", AttentionKind(), "on change", "-",
              "selective attention (Algorithm 1): segment, attention (variables), action_class, controllers, "
              "objects, name"),
    TopicSpec("/demo/segment", SegmentKind(), "when a segment opens or closes", "s (sim time)",
              "skill segment boundaries: event (open/close), segment, action_class, controllers, name, start, "
              "end, steps"),
    TopicSpec("/demo/state", StateKind(), "every teacher or controller step", "px, deg, m, N, nl",
              "attended state variables (Ip1, Id1, Ip2, Id2, m, f, grip, glue) at step t of a segment; "
              "executions add the references sent (ref_*), force actions gamma and sigma_f"),
)
