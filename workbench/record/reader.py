"""Read a recording back: topics and rates from the MCAP summary, one topic at a time through
the index (other topics' messages are never decoded), tables as pandas DataFrames."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

import cv2
import numpy as np
import pandas as pd
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from workbench.errors import RecordingError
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
    """``Recording.open(path)`` on a ``.mcap`` (or its ``.rrd`` sibling's stem)."""

    def __init__(self, path: Path):
        self.path = path
        self._file = open(path, "rb")
        try:
            self._reader = make_reader(self._file, decoder_factories=[DecoderFactory()])
            self._summary = self._reader.get_summary()
        except (McapError, ValueError, OSError, EOFError) as exc:
            self._file.close()
            raise RecordingError(f"{path}: not a readable MCAP file ({exc}); "
                                 f"`workbench recover {path}` rebuilds a truncated one") from None
        if self._summary is None or self._summary.statistics is None:
            self._file.close()
            raise RecordingError(f"{path}: the MCAP file has no summary (was the recording killed?); "
                                 f"`workbench recover {path}` rebuilds it")
        self._decoders = {}
        self._topics: dict[str, TopicInfo] | None = None

    @classmethod
    def open(cls, path) -> "Recording":
        path = Path(path)
        if path.suffix == ".rrd":
            path = path.with_suffix(".mcap")
        if not path.exists():
            raise RecordingError(f"{path}: no such recording")
        return cls(path)

    def close(self) -> None:
        self._file.close()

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
            t0, t1 = self._time_range(ch.topic) if count else (0.0, 0.0)
            out[ch.topic] = TopicInfo(ch.topic, schema.name if schema else "", ch.message_encoding, count, t0, t1)
        self._topics = out
        return out

    def _time_range(self, topic: str) -> tuple[float, float]:
        """First and last log time of a topic: one message read from each end of the index."""
        ends = [next(self._reader.iter_messages(topics=[topic], reverse=rev))[2].log_time for rev in (False, True)]
        return ends[0] * 1e-9, ends[1] * 1e-9

    @property
    def duration(self) -> float:
        s = self._summary.statistics
        return (s.message_end_time - s.message_start_time) * 1e-9

    @property
    def manifest(self) -> dict:
        """The run manifest; ``config`` is the resolved YAML, ``packages`` a dict of versions."""
        for meta in self._reader.iter_metadata():
            if meta.name == "manifest":
                out = dict(meta.metadata)
                out["packages"] = json.loads(out.get("packages", "{}"))
                return out
        raise RecordingError(f"{self.path}: no manifest metadata record")

    def attachment(self, name: str) -> bytes:
        for att in self._reader.iter_attachments():
            if att.name == name:
                return att.data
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
        for schema, channel, msg in self._reader.iter_messages(topics=[topic]):
            if channel.message_encoding == "json":
                decoded = json.loads(msg.data)
            else:
                if schema.id not in self._decoders:
                    self._decoders[schema.id] = DecoderFactory().decoder_for("protobuf", schema)
                decoded = kind.decode(self._decoders[schema.id](msg.data))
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
