"""MCAP sink: one file per demonstration, zstd chunks, indexed summary, manifest as metadata."""

from __future__ import annotations

import errno
import json
import os

from mcap.writer import CompressionType, Writer
from mcap_protobuf.schema import build_file_descriptor_set

from workbench.record.topics import spec_for


DISK_FULL_AFTER = "WORKBENCH_DISK_FULL_AFTER"  # test hook: bytes the MCAP files of a process may take


class _DiskBudget:
    """The fault-injection hook of the full-disk tests: with ``WORKBENCH_DISK_FULL_AFTER=N`` in the
    environment, the MCAP files a process writes (its writer process's, for a recording) take N
    bytes in all, then every write raises ``OSError(ENOSPC)`` as a full disk does (after a short
    write). Unset (always, outside the tests), it costs one comparison per write."""

    def __init__(self):
        value = os.environ.get(DISK_FULL_AFTER, "")
        self.left = int(value) if value else None

    def take(self, n: int, path: str) -> int:
        """How many of ``n`` bytes fit; raises ENOSPC when none does."""
        if self.left is None:
            return n
        if self.left <= 0:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), path)
        n = min(n, self.left)
        self.left -= n
        return n


_budget: _DiskBudget | None = None


def _disk_budget() -> _DiskBudget:
    global _budget
    if _budget is None:
        _budget = _DiskBudget()
    return _budget


class _WriteThrough:
    """An unbuffered file for mcap's Writer: every finished chunk reaches the OS at once, so a
    killed process leaves every complete chunk on disk for `workbench recover`; ``close`` syncs it
    to the disk (a power loss keeps every finalized file). An OSError names the file."""

    def __init__(self, path):
        self.path = str(path)
        self._f = open(path, "xb", buffering=0)  # exclusive: never over an existing file
        self._budget = _disk_budget()

    def write(self, data) -> int:
        view = memoryview(data)
        try:
            while view:
                view = view[self._f.write(view[:self._budget.take(len(view), self.path)]):]
        except OSError as exc:
            if exc.filename is None:
                exc.filename = self.path
            raise
        return len(data)

    def tell(self) -> int:
        return self._f.tell()

    def flush(self) -> None:
        pass

    def close(self) -> None:
        os.fsync(self._f.fileno())
        self._f.close()

    def abandon(self) -> None:
        """Close without another write: what reached the file stays as it is."""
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
            self._stream.close()

    def abandon(self) -> None:
        """Stop writing (a full disk): the file keeps its complete chunks, for `workbench recover`."""
        if not self._closed:
            self._closed = True
            self._stream.abandon()
