"""Recover a recording whose writer was killed (SIGKILL, power loss): the .mcap then has no
summary and may end inside a record. Every complete record up to the damage is kept: schemas,
channels, messages of every complete chunk, metadata and attachments. The .rrd is rebuilt from
the recovered messages through the same Rerun sink, since a torn .rrd cannot be trusted."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from mcap.exceptions import McapError
from mcap.records import Attachment, Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap_protobuf.decoder import DecoderFactory

from workbench.errors import RecordingError
from workbench.record.mcap_sink import McapSink
from workbench.record.rerun_sink import RerunSink
from workbench.record.topics import extra_topics, json_fallback, spec_for


@dataclass
class Recovered:
    mcap: Path
    rrd: Path | None
    messages: int
    damaged: str  # "" when the input ended cleanly


def _records(path: Path):
    """Records in file order, stopping quietly at the first torn or corrupt one."""
    reader = StreamReader(str(path), skip_magic=False, validate_crcs=True)
    try:
        yield from reader.records
    except (McapError, EOFError, ValueError, OSError, KeyError, Exception) as exc:  # noqa: BLE001
        yield exc


def _known(topic: str) -> bool:
    try:
        spec_for(topic)
    except KeyError:
        return False
    return True


def _fallback(channel: Channel, schema: Schema | None):
    """A plain JSON spec for a topic in no installed table, under the schema it was recorded with."""
    if schema is None or schema.encoding != "jsonschema":
        return json_fallback(channel.topic, schema.name if schema else "")
    try:
        body = json.loads(schema.data)
    except ValueError:
        body = {"type": "object"}
    if isinstance(body, dict):
        body.pop("title", None)  # the sink adds it back from the name
    return json_fallback(channel.topic, schema.name, body if isinstance(body, dict) else None)


def recover(path, out: Path | None = None, rerun: bool = True) -> Recovered:
    path = Path(path)
    if path.suffix == ".rrd":
        path = path.with_suffix(".mcap")
    if not path.exists():
        raise RecordingError(f"{path}: no such recording")
    out = out or path.with_name(path.stem + ".recovered.mcap")
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    messages: list[Message] = []
    metadata: dict = {}
    config_yaml = ""
    damaged = ""
    for record in _records(path):
        if isinstance(record, Exception):
            damaged = f"{type(record).__name__}: {record}"
            break
        if isinstance(record, Schema):
            schemas[record.id] = record
        elif isinstance(record, Channel):
            channels[record.id] = record
        elif isinstance(record, Message):
            messages.append(record)
        elif isinstance(record, Metadata) and record.name == "manifest":
            metadata = dict(record.metadata)
        elif isinstance(record, Attachment) and record.name == "config.yaml":
            config_yaml = record.data.decode()
    if not channels:
        raise RecordingError(f"{path}: nothing recoverable (no complete channel record); {damaged}")
    decoders = {sid: DecoderFactory().decoder_for("protobuf", s) for sid, s in schemas.items()
                if s.encoding == "protobuf"}
    unknown = [_fallback(ch, schemas.get(ch.schema_id)) for ch in channels.values()
               if ch.message_encoding == "json" and not _known(ch.topic)]
    sinks = [McapSink(out, metadata, config_yaml)]
    rrd = out.with_suffix(".rrd") if rerun else None
    if rerun:
        cams = sorted({c.topic.split("/")[2] for c in channels.values() if c.topic.endswith("/image")})
        sensors = sorted({c.topic.split("/")[2] for c in channels.values()
                          if c.topic.startswith("/wrench/") and c.topic.count("/") == 2})
        rec_id = f"{metadata.get('experiment', 'recovered')}-seed{metadata.get('seed', '?')}-demo{metadata.get('demo', '?')}"
        sinks.append(RerunSink(rrd, rec_id, cams, sensors))
    messages.sort(key=lambda m: (m.log_time, m.channel_id, m.sequence))
    # JSON topics of an experiment that is not installed are copied as they are
    with extra_topics(unknown):
        try:
            for m in messages:
                ch = channels[m.channel_id]
                kind = spec_for(ch.topic).kind
                if ch.message_encoding == "json":
                    payload = json.loads(m.data)
                else:
                    payload = kind.decode(decoders[ch.schema_id](m.data))
                for sink in sinks:
                    sink.write(ch.topic, m.log_time, m.sequence, payload)
        finally:
            for sink in sinks:
                sink.close()
    return Recovered(out, rrd, len(messages), damaged)
