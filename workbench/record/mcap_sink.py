"""MCAP sink: one file per demonstration, zstd chunks, indexed summary, manifest as metadata."""

from __future__ import annotations

import json
import os

from mcap.writer import CompressionType, Writer
from mcap_protobuf.schema import build_file_descriptor_set

from workbench.record.topics import spec_for


class _WriteThrough:
    """An unbuffered file for mcap's Writer: every finished chunk reaches the OS at once, so a
    killed process leaves every complete chunk on disk for `workbench recover`."""

    def __init__(self, path):
        self._f = open(path, "xb", buffering=0)  # exclusive: never over an existing file

    def write(self, data) -> int:
        view = memoryview(data)
        while view:
            view = view[self._f.write(view):]
        return len(data)

    def tell(self) -> int:
        return self._f.tell()

    def flush(self) -> None:
        pass

    def close(self) -> None:
        os.fsync(self._f.fileno())
        self._f.close()


class McapSink:
    def __init__(self, path, manifest: dict[str, str], config_yaml: str, chunk_size: int = 1 << 20):
        self.path = str(path)
        self._stream = _WriteThrough(self.path)
        self.writer = Writer(self._stream, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        self.writer.start(profile="", library="assembly-workbench")
        self.writer.add_metadata("manifest", manifest)
        self.writer.add_attachment(0, 0, "config.yaml", "application/yaml", config_yaml.encode())
        self._channels: dict[str, int] = {}
        self._schemas: dict[str, int] = {}
        self._closed = False

    def _channel(self, topic: str, payload) -> int:
        if topic not in self._channels:
            kind = spec_for(topic).kind
            if kind.schema_name not in self._schemas:
                if kind.encoding == "protobuf":
                    data, enc = build_file_descriptor_set(kind.proto).SerializeToString(), "protobuf"
                else:
                    schema = dict(kind.schema_for(payload), title=kind.schema_name)  # the first message's
                    data, enc = json.dumps(schema, sort_keys=True).encode(), "jsonschema"
                self._schemas[kind.schema_name] = self.writer.register_schema(kind.schema_name, enc, data)
            self._channels[topic] = self.writer.register_channel(
                topic, kind.encoding, self._schemas[kind.schema_name])
        return self._channels[topic]

    def write(self, topic: str, t_ns: int, step: int, payload) -> None:
        kind = spec_for(topic).kind
        msg = kind.encode(payload, t_ns)
        data = (msg.SerializeToString(deterministic=True) if kind.encoding == "protobuf"
                else json.dumps(msg, sort_keys=True, separators=(",", ":")).encode())
        self.writer.add_message(self._channel(topic, payload), log_time=t_ns, data=data, publish_time=t_ns,
                                sequence=step & 0xFFFFFFFF)

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            self.writer.finish()
