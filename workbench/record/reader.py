"""Read a recording back: topics and rates from the MCAP summary, one topic at a time through
the index (other topics' messages are never decoded), tables as pandas DataFrames."""

from __future__ import annotations

import heapq
import json
import struct
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

import cv2
import numpy as np
import pandas as pd
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Message as McapMessage
from mcap.stream_reader import MAGIC_SIZE
from mcap.writer import MCAP0_MAGIC as MCAP_MAGIC
from mcap_protobuf.decoder import DecoderFactory

from workbench.errors import DamagedChunk, RecordingError
from workbench.record.chunks import ChunkDamaged, message_index, open_bytes, read_chunk, trusted_summary
from workbench.record.topics import TopicSpec, spec_or_fallback


def decode_image(data: bytes) -> np.ndarray:
    """JPEG/PNG bytes -> RGB image (H, W, 3) uint8."""
    return cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)[:, :, ::-1]


@dataclass(frozen=True)
class TopicInfo:
    topic: str
    schema: str
    encoding: str
    count: int
    start: float  # s of sim time
    end: float

    @property
    def rate(self) -> float:
        """Mean message rate in Hz (0 for a topic with a single message)."""
        span = self.end - self.start
        return (self.count - 1) / span if self.count > 1 and span > 0 else 0.0


@dataclass(frozen=True)
class Message:
    topic: str
    time: float  # s of sim time
    step: int
    payload: object


class Recording:
    """``Recording.open(path)`` on a ``.mcap`` (or its ``.rrd`` sibling's stem).

    Messages are read chunk by chunk through the summary's chunk index, each chunk's CRC checked.
    A damaged chunk raises ``DamagedChunk`` (a ``RecordingError`` naming the file, the chunk's byte
    offset, and the topics and time range it held) when a read reaches it; with
    ``skip_damaged=True`` it is skipped instead (listed in ``.damaged``) and every other chunk is
    read. ``verify()`` checks every chunk at once. A file whose summary is missing or fails its
    CRC is refused: `workbench recover` rebuilds it (``workbench.record.recover``)."""

    def __init__(self, path: Path, skip_damaged: bool = False):
        self.path = path
        self.skip_damaged = skip_damaged
        self.damaged: list[DamagedChunk] = []  # chunks skipped so far (skip_damaged=True)
        self._buf = open_bytes(path)
        if self._buf[:MAGIC_SIZE] != MCAP_MAGIC:
            self.close()
            raise RecordingError(f"{path}: not an MCAP file (no MCAP magic at its start)")
        summary, why = trusted_summary(self._buf)
        if summary is None or summary.statistics is None:
            self.close()
            raise RecordingError(f"{path}: the MCAP summary is unusable: {why or 'it has no statistics'}; "
                                 f"`workbench recover {path}` rebuilds it from the intact chunks")
        self._summary = summary
        self._file = open(path, "rb")
        self._reader = make_reader(self._file)
        self._decoders = {}
        self._topics: dict[str, TopicInfo] | None = None

    @classmethod
    def open(cls, path, skip_damaged: bool = False) -> "Recording":
        path = Path(path)
        if path.suffix == ".rrd":
            path = path.with_suffix(".mcap")
        if not path.exists():
            raise RecordingError(f"{path}: no such recording")
        return cls(path, skip_damaged)

    def close(self) -> None:
        if getattr(self, "_file", None) is not None:
            self._file.close()
        if hasattr(self._buf, "close"):
            self._buf.close()

    def __repr__(self) -> str:
        """File, experiment, demo, seed, duration, then each topic with its message count."""
        if self._file.closed:
            return f"<Recording {self.path}, closed>"
        try:
            m = self.manifest
            what = f"{m.get('experiment', '?')} demo {m.get('demo', '?')} (seed {m.get('seed', '?')})"
        except RecordingError:
            what = "no manifest"
        width = max((len(t) for t in self.topics), default=0)
        lines = [f"<Recording {self.path}: {what}, {self.duration:.2f} s, {len(self.topics)} topics"]
        lines += [f"  {t:{width}s} {info.count:7d}  {info.schema}" for t, info in self.topics.items()]
        return "\n".join(lines) + ">"

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # -- summary -----------------------------------------------------------------------------
    @property
    def topics(self) -> dict[str, TopicInfo]:
        stats = self._summary.statistics
        if self._topics is not None:
            return self._topics
        out = {}
        for cid, ch in sorted(self._summary.channels.items()):
            schema = self._summary.schemas.get(ch.schema_id)
            count = stats.channel_message_counts.get(cid, 0)
            t0, t1 = self._time_range(cid) if count else (0.0, 0.0)
            out[ch.topic] = TopicInfo(ch.topic, schema.name if schema else "", ch.message_encoding, count, t0, t1)
        self._topics = out
        return out

    def _time_range(self, channel_id: int) -> tuple[float, float]:
        """First and last log time of a channel, from its message index records (nothing is
        decompressed); a chunk whose index is unreadable counts with its chunk index's range."""
        times = []
        for ci in self._summary.chunk_indexes:
            if channel_id in ci.message_index_offsets:
                index = message_index(self._buf, ci.message_index_offsets[channel_id])
                times += [t for t, _ in index.records] if index else [ci.message_start_time, ci.message_end_time]
        return (min(times) * 1e-9, max(times) * 1e-9) if times else (0.0, 0.0)

    # -- chunks --------------------------------------------------------------------------------
    def _damage(self, ci, reason: str) -> DamagedChunk:
        channels = self._summary.channels
        topics = tuple(sorted(channels[c].topic for c in ci.message_index_offsets if c in channels))
        return DamagedChunk(self.path, ci.chunk_start_offset, reason, topics, ci.message_start_time * 1e-9,
                            ci.message_end_time * 1e-9)

    def _chunk(self, ci) -> list:
        """The records of an indexed chunk; a damaged one raises DamagedChunk, or is skipped
        (listed in ``damaged``, no records) with ``skip_damaged``."""
        try:
            _, records, end = read_chunk(self._buf, ci.chunk_start_offset)
            if end - ci.chunk_start_offset != ci.chunk_length:
                raise ChunkDamaged(ci.chunk_start_offset, f"its length differs from the chunk index's "
                                                          f"({end - ci.chunk_start_offset} != {ci.chunk_length} bytes)")
            return records
        except ChunkDamaged as exc:
            error = self._damage(ci, exc.reason)
        if not self.skip_damaged:
            raise error
        if all(d.offset != error.offset for d in self.damaged):
            self.damaged.append(error)
        return []

    def verify(self) -> list[DamagedChunk]:
        """Every damaged chunk of the file (each chunk decompressed and its CRC checked), raising none."""
        found = []
        for ci in self._summary.chunk_indexes:
            try:
                read_chunk(self._buf, ci.chunk_start_offset)
            except ChunkDamaged as exc:
                found.append(self._damage(ci, exc.reason))
        return found

    def _raw_messages(self, channel_ids: set[int]):
        """The channels' messages in log-time order (ties in file order), reading a chunk only when
        its first log time comes up, as mcap's SeekingReader does."""
        heap = [(ci.message_start_time, 0, i, ci) for i, ci in enumerate(self._summary.chunk_indexes)
                if not ci.message_index_offsets or channel_ids & ci.message_index_offsets.keys()]
        heapq.heapify(heap)
        while heap:
            _, kind, order, item = heapq.heappop(heap)
            if kind:
                yield item
                continue
            for j, record in enumerate(self._chunk(item)):
                if isinstance(record, McapMessage) and record.channel_id in channel_ids:
                    heapq.heappush(heap, (record.log_time, 1, (order, j), record))

    @property
    def duration(self) -> float:
        s = self._summary.statistics
        return (s.message_end_time - s.message_start_time) * 1e-9

    @property
    def manifest(self) -> dict:
        """The run manifest; ``config`` is the resolved YAML, ``packages`` a dict of versions."""
        try:
            for meta in self._reader.iter_metadata():
                if meta.name == "manifest":
                    out = dict(meta.metadata)
                    out["packages"] = json.loads(out.get("packages", "{}"))
                    return out
        except (McapError, ValueError, struct.error) as exc:  # a metadata record has no CRC
            raise RecordingError(f"{self.path}: the manifest metadata record is damaged ({exc})") from None
        raise RecordingError(f"{self.path}: no manifest metadata record")

    def attachment(self, name: str) -> bytes:
        try:
            for att in self._reader.iter_attachments():
                if att.name == name:
                    return att.data
        except (McapError, ValueError, struct.error) as exc:
            raise RecordingError(f"{self.path}: the attachment records are damaged ({exc})") from None
        raise RecordingError(f"{self.path}: no attachment named {name!r}")

    # -- messages ------------------------------------------------------------------------------
    def spec(self, topic: str) -> TopicSpec:
        """The topic's spec in the topic table; a JSON topic in no installed table (a recording of
        an experiment that is not installed) gets a plain JSON spec under its recorded schema name."""
        info = self.topics.get(topic)
        return spec_or_fallback(topic, info.encoding if info else "", info.schema if info else "")

    def messages(self, topic: str) -> Iterator[Message]:
        if topic not in self.topics:
            raise RecordingError(f"{self.path}: no topic {topic!r}; it has: {', '.join(self.topics)}")
        return self._messages(topic)

    def _messages(self, topic: str) -> Iterator[Message]:
        kind = self.spec(topic).kind
        channels = {cid: ch for cid, ch in self._summary.channels.items() if ch.topic == topic}
        for msg in self._raw_messages(set(channels)):
            channel = channels[msg.channel_id]
            if channel.message_encoding == "json":
                decoded = json.loads(msg.data)
            else:
                if channel.schema_id not in self._decoders:
                    schema = self._summary.schemas[channel.schema_id]
                    self._decoders[channel.schema_id] = DecoderFactory().decoder_for("protobuf", schema)
                decoded = kind.decode(self._decoders[channel.schema_id](msg.data))
            yield Message(topic, msg.log_time * 1e-9, msg.sequence, decoded)

    def table(self, topic: str) -> pd.DataFrame:
        """Numeric fields of every message of a topic, indexed by sim time (s); plus ``step``."""
        messages = self.messages(topic)
        kind = self.spec(topic).kind
        rows, index = [], []
        for m in messages:
            rows.append({"step": m.step, **kind.rows(m.payload)})
            index.append(m.time)
        return pd.DataFrame(rows, index=pd.Index(index, name="sim_time"))

    def event_list(self) -> list[dict]:
        """The /events messages as dicts: ``time`` (s of sim time) and the event's fields."""
        return [{"time": m.time, **m.payload} for m in self.messages("/events")]

    def events(self) -> pd.DataFrame:
        """The /events messages, one row each, indexed by sim time (s): ``step``, ``event``, ``demo``
        and every other field an event has (NaN where it has none); ``event_list()`` gives dicts."""
        messages = list(self.messages("/events"))
        df = pd.DataFrame([{"step": m.step, "event": None, "demo": None, **m.payload} for m in messages],
                          index=pd.Index([m.time for m in messages], name="sim_time"))
        return df if messages else df.reindex(columns=["step", "event", "demo"])

    def frames(self, camera: str) -> Iterator[tuple[float, bytes]]:
        """(sim time, encoded JPEG/PNG bytes) for every frame of a camera, not decoded."""
        topic = f"/camera/{camera}/image"
        if topic not in self.topics:
            raise RecordingError(f"{self.path}: no camera {camera!r}; it has: {', '.join(self.cameras)}")
        return ((m.time, m.payload["data"]) for m in self.messages(topic))

    def images(self, camera: str) -> Iterator[tuple[float, np.ndarray]]:
        """(sim time, RGB image) for every frame of a camera, decoded."""
        return ((t, decode_image(data)) for t, data in self.frames(camera))

    @property
    def cameras(self) -> list[str]:
        return [t.split("/")[2] for t in self.topics if t.startswith("/camera/") and t.endswith("/image")]

    @property
    def sensors(self) -> list[str]:
        return [t.split("/")[2] for t in self.topics if t.startswith("/wrench/") and t.count("/") == 2]
