"""What Foxglove needs of a recording, checked on the file itself (the schemas and messages as
recorded, read with the plain MCAP reader, not the workbench's): every frame that /scene, the wrench
topics and the cameras refer to is on /tf under the `world` root, and every JSON channel's schema
is a JSON Schema that Foxglove's parser reads, that every message of the channel validates against
(the `jsonschema` package) and that declares every top-level field the messages carry."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from workbench.record.topics import WORLD, json_schema_problems


def _messages(path: Path):
    """(topic, schema record, decoded message or JSON dict) of every message, in log-time order."""
    decoders = {}
    with open(path, "rb") as f:
        for schema, channel, msg in make_reader(f).iter_messages():
            if channel.message_encoding == "json":
                yield channel.topic, schema, json.loads(msg.data)
            else:
                if schema.id not in decoders:
                    decoders[schema.id] = DecoderFactory().decoder_for("protobuf", schema)
                yield channel.topic, schema, decoders[schema.id](msg.data)


def foxglove_problems(path: Path) -> list[str]:
    """Everything in the recording at ``path`` that keeps Foxglove from drawing or decoding it; []."""
    problems: list[str] = []
    tf_frames: set[str] = set()
    referenced: dict[str, str] = {}  # frame -> the first topic that refers to it
    schemas: dict[str, dict] = {}  # JSON topic -> its channel's schema
    validators: dict[str, jsonschema.protocols.Validator] = {}
    mismatches: dict[str, int] = {}  # JSON topic -> messages that do not match its schema
    for topic, schema, msg in _messages(path):
        if topic == "/tf":
            for t in msg.transforms:
                if t.parent_frame_id != WORLD:
                    problems.append(f"/tf: {t.child_frame_id} has parent {t.parent_frame_id!r}, expected {WORLD!r}")
                tf_frames.add(t.child_frame_id)
        elif topic == "/scene":
            for e in msg.entities:
                referenced.setdefault(e.frame_id, f"/scene entity {e.id!r}")
        elif schema.encoding == "protobuf" and hasattr(msg, "frame_id"):  # images, calibrations
            referenced.setdefault(msg.frame_id, topic)
        if schema.encoding != "jsonschema":
            continue
        if topic.startswith("/wrench/"):
            referenced.setdefault(msg["frame"], topic)
        if topic not in validators:
            schemas[topic] = json.loads(schema.data)
            problems += [f"{topic} ({schema.name}): {p}" for p in json_schema_problems(schemas[topic])]
            cls = jsonschema.validators.validator_for(schemas[topic])
            cls.check_schema(schemas[topic])
            validators[topic] = cls(schemas[topic])
        errors = [e.message for e in validators[topic].iter_errors(msg)]
        if errors:
            mismatches[topic] = mismatches.get(topic, 0) + 1
            if mismatches[topic] == 1:  # the first one named, then counted
                problems.append(f"{topic}: a message does not match its schema: {'; '.join(errors[:3])} "
                                f"({json.dumps(msg)[:200]})")
        undeclared = set(msg) - set(schemas[topic].get("properties", {}))
        if undeclared:
            problems.append(f"{topic} ({schema.name}): fields {sorted(undeclared)} are not in its schema")
    problems += [f"{topic}: {n} messages do not match its schema" for topic, n in mismatches.items() if n > 1]
    for frame, topic in sorted(referenced.items()):
        if frame != WORLD and frame not in tf_frames:
            problems.append(f"frame {frame!r} (of {topic}) is not on /tf")
    return sorted(set(problems))
