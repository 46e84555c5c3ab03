"""The topics of the precision-assembly experiment (seed 001): selective attention, skill
segments and the attended state.

A plug-in topic table (entry point ``workbench.topics``: ``precision``); see
``workbench.record.topics``.
"""

from __future__ import annotations

import rerun as rr

from workbench.record.topics import JsonKind, TopicSpec, entity


class AttentionKind(JsonKind):
    """payload: the teacher's selective attention, on every change (Algorithm 1): segment (index),
    attention (variable names), action_class, controllers, objects (1, 2 -> part), name."""

    text_log = True

    def __init__(self):
        props = {"segment": {"type": "integer"}, "attention": {"type": "array", "items": {"type": "string"}},
                 "action_class": {"type": "string"}, "controllers": {"type": "array", "items": {"type": "string"}},
                 "objects": {"type": "object"}, "name": {"type": "string"}}
        super().__init__("workbench.Attention", {"type": "object", "properties": props,
                                                 "required": ["segment", "attention", "action_class"]})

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
        props = {"event": {"type": "string", "enum": ["open", "close"]}, "segment": {"type": "integer"},
                 "action_class": {"type": "string"}, "name": {"type": "string"},
                 "controllers": {"type": "array", "items": {"type": "string"}},
                 "start": {"type": "number"}, "end": {"type": "number"}, "steps": {"type": "integer"}}
        super().__init__("workbench.Segment", {"type": "object", "properties": props,
                                               "required": ["event", "segment", "action_class"]})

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
                rec.scalars(f"{entity(topic)}/{key}", [float(v) for v in value])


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
