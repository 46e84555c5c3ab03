"""Recover a damaged recording: a killed writer (SIGKILL, power loss: no summary, a torn last
record), a truncated copy, or bytes damaged anywhere (a chunk, the summary).

API (`workbench recover FILE` and the crash tests use it)::

    recover(path, out=None, rerun=True) -> Recovered

reads ``path`` (a .mcap; a .rrd means its .mcap sibling) and writes ``out`` (default
``<stem>.recovered.mcap``) and, with ``rerun``, ``<out stem>.rrd`` rebuilt from the recovered
messages through the same Rerun sink (a torn or damaged .rrd is never read). Neither output may
exist yet. Kept: every chunk whose CRC matches (``workbench.record.chunks.walk`` resynchronises on
the next intact chunk after damage), schemas and channels from the summary when its CRC matches,
else from the intact chunks, the manifest and config.yaml. ``Recovered`` says what was kept
(``messages``), what was damaged (``damage``: byte ranges and why; ``damaged``: the same in one
line, "" when the input was complete) and what was lost (``lost``: per topic, messages and time
range, from the summary's statistics and the damaged chunks' message indexes where readable).
"""

from __future__ import annotations

import json
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from mcap.records import Attachment, Channel, Message, MessageIndex, Metadata, Schema
from mcap_protobuf.decoder import DecoderFactory

from workbench.errors import RecordingError
from workbench.record.chunks import Piece, message_index, open_bytes, trusted_summary, walk
from workbench.record.mcap_sink import McapSink
from workbench.record.rerun_sink import RerunSink
from workbench.record.topics import extra_topics, json_fallback, spec_for


@dataclass(frozen=True)
class Damage:
    """A damaged stretch of the input: bytes ``offset``-``end`` and why (a chunk, unreadable bytes,
    a torn tail, the summary)."""

    offset: int
    end: int
    reason: str
    chunk: bool = False

    def __str__(self) -> str:
        if not self.end:  # the summary
            return self.reason
        return f"{'chunk' if self.chunk else 'bytes'} at bytes {self.offset}-{self.end}: {self.reason}"


@dataclass(frozen=True)
class Lost:
    """What a topic lost: ``messages`` (None: unknown, e.g. a torn tail without its index) between
    ``start`` and ``end`` (s of sim time; None: unknown)."""

    topic: str
    messages: int | None
    start: float | None
    end: float | None

    def __str__(self) -> str:
        count = "an unknown number of messages" if self.messages is None else f"{self.messages} messages"
        span = (f" from {self.start:.3f} s to {self.end:.3f} s" if self.start is not None and self.end is not None
                else f" after {self.start:.3f} s" if self.start is not None else "")
        return f"{self.topic}: {count}{span}"


@dataclass
class Recovered:
    mcap: Path
    rrd: Path | None
    messages: int
    damaged: str  # "" when the input ended cleanly; else what was damaged, in one line
    damage: list[Damage] = field(default_factory=list)
    lost: list[Lost] = field(default_factory=list)
    summary: str = ""  # why the input's summary was not used ("" when it was)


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


@dataclass
class _Salvage:
    """What the walk over the input kept."""

    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    messages: list[Message] = field(default_factory=list)
    metadata: dict = field(default_factory=dict)
    config_yaml: str = ""
    intact_chunks: set[int] = field(default_factory=set)
    damaged: list[tuple[Piece, list[MessageIndex]]] = field(default_factory=list)  # with their indexes


def _salvage(buf) -> _Salvage:
    out = _Salvage()
    for piece in walk(buf):
        if piece.damage:
            out.damaged.append((piece, []))
            continue
        if piece.is_chunk:
            out.intact_chunks.add(piece.offset)
        for record in piece.records:
            if isinstance(record, Schema):
                out.schemas[record.id] = record
            elif isinstance(record, Channel):
                out.channels[record.id] = record
            elif isinstance(record, Message):
                out.messages.append(record)
            elif isinstance(record, Metadata) and record.name == "manifest":
                out.metadata = dict(record.metadata)
            elif isinstance(record, Attachment) and record.name == "config.yaml":
                out.config_yaml = record.data.decode(errors="replace")
            elif isinstance(record, MessageIndex) and out.damaged and out.damaged[-1][0].end >= piece.end:
                out.damaged[-1][1].append(record)  # the index of the damaged chunk it follows
    return out


def _lost(salvage: _Salvage, summary, buf) -> list[Lost]:
    """Per topic: the messages lost and their time range."""
    kept = Counter(m.channel_id for m in salvage.messages if m.channel_id in salvage.channels)
    ranges: dict[int, list[int]] = {}  # channel -> log times known lost
    unknown_spans: list[tuple[int | None, int | None]] = []  # damage whose channels are unknown
    if summary is not None:
        for ci in summary.chunk_indexes:
            if ci.chunk_start_offset in salvage.intact_chunks:
                continue
            for cid, offset in ci.message_index_offsets.items():
                index = message_index(buf, offset)
                times = [t for t, _ in index.records] if index else [ci.message_start_time, ci.message_end_time]
                ranges.setdefault(cid, []).extend(times)
        expected = dict(summary.statistics.channel_message_counts) if summary.statistics else {}
    else:
        expected = {}
        last = max((m.log_time for m in salvage.messages), default=None)
        for piece, indexes in salvage.damaged:
            for index in indexes:
                ranges.setdefault(index.channel_id, []).extend(t for t, _ in index.records)
                expected[index.channel_id] = expected.get(index.channel_id, kept[index.channel_id]) + len(index.records)
            if not indexes:
                chunk = piece.chunk
                unknown_spans.append((chunk.message_start_time, chunk.message_end_time) if chunk else (last, None))
    out = []
    channels = {**(summary.channels if summary else {}), **salvage.channels}
    orphans = Counter(m.channel_id for m in salvage.messages if m.channel_id not in salvage.channels)
    for cid in sorted(set(ranges) | set(orphans) | {c for c in expected if expected[c] > kept[c]}):
        topic = channels[cid].topic if cid in channels else f"channel {cid} (its channel record was lost)"
        count = expected[cid] - kept[cid] if cid in expected else None
        if count == 0 and not orphans[cid]:
            continue
        times = ranges.get(cid, [])
        out.append(Lost(topic, count, min(times) * 1e-9 if times else None, max(times) * 1e-9 if times else None))
    for start, end in unknown_spans:
        out.append(Lost("(unknown topics)", None, None if start is None else start * 1e-9,
                        None if end is None else end * 1e-9))
    return out


def _write(out: Path, rrd: Path | None, salvage: _Salvage, messages: list[Message]) -> None:
    schemas, channels, metadata = salvage.schemas, salvage.channels, salvage.metadata
    decoders = {sid: DecoderFactory().decoder_for("protobuf", s) for sid, s in schemas.items()
                if s.encoding == "protobuf"}
    unknown = [_fallback(ch, schemas.get(ch.schema_id)) for ch in channels.values()
               if ch.message_encoding == "json" and not _known(ch.topic)]
    sinks = [McapSink(out, metadata, salvage.config_yaml)]
    if rrd is not None:
        cams = sorted({c.topic.split("/")[2] for c in channels.values() if c.topic.endswith("/image")})
        sensors = sorted({c.topic.split("/")[2] for c in channels.values()
                          if c.topic.startswith("/wrench/") and c.topic.count("/") == 2})
        rec_id = f"{metadata.get('experiment', 'recovered')}-seed{metadata.get('seed', '?')}-demo{metadata.get('demo', '?')}"
        sinks.append(RerunSink(rrd, rec_id, cams, sensors))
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


def recover(path, out: Path | None = None, rerun: bool = True) -> Recovered:
    path = Path(path)
    if path.suffix == ".rrd":
        path = path.with_suffix(".mcap")
        if not path.exists():
            raise RecordingError(f"{path}: no such recording (a .rrd is rebuilt from its .mcap; the .rrd "
                                 f"itself is not read)")
    if not path.exists():
        raise RecordingError(f"{path}: no such recording")
    out = Path(out) if out else path.with_name(path.stem + ".recovered.mcap")
    rrd = out.with_suffix(".rrd") if rerun else None
    for target in (out, rrd):
        if target is not None and target.exists():
            raise RecordingError(f"{target}: exists; remove it (or pass another output) to recover {path} again")
    buf = open_bytes(path)
    try:
        summary, why = trusted_summary(buf)
        salvage = _salvage(buf)
        if summary is not None:  # its schemas and channels are CRC-checked: they name every channel
            salvage.schemas = {**summary.schemas, **salvage.schemas}
            salvage.channels = {**summary.channels, **salvage.channels}
        lost = _lost(salvage, summary, buf)
    finally:
        if hasattr(buf, "close"):
            buf.close()
    damage = [Damage(p.offset, p.end, p.damage, p.is_chunk) for p, _ in salvage.damaged]
    if summary is None:
        damage.append(Damage(0, 0, f"summary: {why}"))
    damaged = "; ".join(map(str, damage))
    if not salvage.channels and not salvage.metadata:
        raise RecordingError(f"{path}: nothing recoverable (no intact channel record in the chunks or the "
                             f"summary, no manifest); {damaged}")
    if not salvage.channels:  # killed before its first chunk was written: the manifest, no messages
        damage.append(Damage(0, 0, "no complete chunk: no messages"))
        damaged = "; ".join(map(str, damage))
    messages = sorted((m for m in salvage.messages if m.channel_id in salvage.channels),
                      key=lambda m: (m.log_time, m.channel_id, m.sequence))
    _write(out, rrd, salvage, messages)
    return Recovered(out, rrd, len(messages), damaged, damage, lost, why)
