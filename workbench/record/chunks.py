"""Chunk-level access to an MCAP file that survives damage.

An MCAP data section is a run of records (opcode, u64 length, body); our writer puts every message,
schema and channel in zstd chunks whose uncompressed bytes carry a CRC (``Chunk.uncompressed_crc``),
follows each chunk with its message index records, and ends with a summary (schemas, channels,
statistics, one chunk index per chunk) guarded by the footer's ``summary_crc``. Here:

- ``trusted_summary(buf)``: the summary if the footer is there and its CRC matches, else the reason;
- ``read_chunk(buf, offset)``: the records of the chunk at ``offset``, or ``ChunkDamaged`` (its
  length runs past the end, its fields do not add up, it does not decompress, its CRC differs);
- ``walk(buf)``: every record of the data section in file order (the ``mcap`` library's record
  classes, up to DataEnd: the summary is read only through ``trusted_summary``); where a record
  is unreadable it says so (``Piece.damage``) and resynchronises on the next chunk opcode whose
  record has a plausible length, consistent fields and a matching CRC;
- ``message_index(buf, offset)``: a chunk's per-channel message index record (log times), which
  tells what a damaged chunk held.

``buf`` is the file's bytes (``open_bytes`` maps a file read-only).
"""

from __future__ import annotations

import io
import mmap
import struct
import zlib
from dataclasses import dataclass, field
from pathlib import Path

from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.reader import SeekingReader
from mcap.records import Chunk, DataEnd, Footer, McapRecord, MessageIndex
from mcap.stream_reader import MAGIC_SIZE, CRCValidationError, StreamReader, breakup_chunk
from mcap.summary import Summary

HEAD = 9  # a record's opcode (1 byte) and length (8)
FOOTER_LENGTH = 8 + 8 + 4
CHUNK_FIXED = 8 + 8 + 8 + 4 + 4 + 8  # a chunk body without its compression name and data
KNOWN = {int(op) for op in Opcode}


class ChunkDamaged(Exception):
    """The chunk at ``offset`` cannot be read; ``reason`` says why, ``chunk`` holds its header
    fields when they were readable (times, compression), else None."""

    def __init__(self, offset: int, reason: str, chunk: Chunk | None = None):
        super().__init__(f"chunk at byte {offset}: {reason}")
        self.offset, self.reason, self.chunk = offset, reason, chunk


def open_bytes(path) -> bytes | mmap.mmap:
    """The file's bytes, mapped read-only (an empty file: b"")."""
    with open(path, "rb") as f:
        if Path(path).stat().st_size == 0:
            return b""
        return mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ)


def _u64(buf, pos: int) -> int:
    return struct.unpack_from("<Q", buf, pos)[0]


def _chunk_header(buf, offset: int) -> tuple[Chunk, int]:
    """The chunk record at ``offset`` with its fields checked against its length; its end offset."""
    if offset + HEAD > len(buf) or buf[offset] != Opcode.CHUNK:
        raise ChunkDamaged(offset, "no chunk record starts there")
    length = _u64(buf, offset + 1)
    end = offset + HEAD + length
    if end > len(buf):
        times = None  # a torn chunk's header still tells the time range it held
        if offset + HEAD + 16 <= len(buf):
            start, stop = struct.unpack_from("<QQ", buf, offset + HEAD)
            times = Chunk(compression="", data=b"", message_end_time=stop, message_start_time=start,
                          uncompressed_crc=0, uncompressed_size=0)
        raise ChunkDamaged(offset, f"its length ({length} bytes) runs past the end of the file "
                                   f"({len(buf) - offset - HEAD} bytes follow): torn", times)
    if length < CHUNK_FIXED:
        raise ChunkDamaged(offset, f"its length ({length} bytes) is too short for a chunk")
    # start, end, uncompressed size and CRC, then the compression name and the data, each length-prefixed
    name_length = struct.unpack_from("<I", buf, offset + HEAD + 28)[0]
    if name_length > 16 or CHUNK_FIXED + name_length > length:
        raise ChunkDamaged(offset, "its compression name is unreadable")
    data_length = _u64(buf, offset + HEAD + 32 + name_length)
    if CHUNK_FIXED + name_length + data_length != length:
        raise ChunkDamaged(offset, "its fields do not add up to its length")
    try:
        chunk = Chunk.read(ReadDataStream(io.BytesIO(buf[offset + HEAD:end])))
    except (McapError, UnicodeDecodeError, struct.error) as exc:
        raise ChunkDamaged(offset, f"its header is unreadable ({type(exc).__name__})") from None
    return chunk, end


def read_chunk(buf, offset: int) -> tuple[Chunk, list[McapRecord], int]:
    """The chunk at ``offset``, its records (schemas, channels, messages) and its end offset;
    ``ChunkDamaged`` unless it decompresses and its CRC matches."""
    chunk, end = _chunk_header(buf, offset)
    try:
        records = breakup_chunk(chunk, validate_crc=True)
    except CRCValidationError as exc:
        raise ChunkDamaged(offset, f"its CRC does not match (stored {exc.expected:#010x}, "
                                   f"computed {exc.actual:#010x})", chunk) from None
    except Exception as exc:  # noqa: BLE001 - zstd, lz4 and the record parser raise their own
        raise ChunkDamaged(offset, f"it does not decompress ({type(exc).__name__}: {exc})", chunk) from None
    return chunk, records, end


def trusted_summary(buf) -> tuple[Summary | None, str]:
    """The summary section and "" if the footer is there and its ``summary_crc`` matches; else None
    and why it cannot be trusted."""
    footer_at = len(buf) - MAGIC_SIZE - HEAD - FOOTER_LENGTH
    if footer_at < MAGIC_SIZE or buf[footer_at] != Opcode.FOOTER or _u64(buf, footer_at + 1) != FOOTER_LENGTH:
        return None, "no footer at the end (the writer did not finish: killed, or the file was cut)"
    summary_start, _, summary_crc = struct.unpack_from("<QQI", buf, footer_at + HEAD)
    if summary_start == 0:
        return None, "the footer names no summary"
    if not MAGIC_SIZE <= summary_start < footer_at:
        return None, f"the footer's summary offset ({summary_start}) is outside the file: damaged"
    crc_end = footer_at + HEAD + 16  # the CRC covers the summary and the footer up to the CRC itself
    if summary_crc and zlib.crc32(buf[summary_start:crc_end]) != summary_crc:
        return None, f"the summary (bytes {summary_start}-{len(buf)}) fails its CRC: damaged"
    try:
        summary = SeekingReader(io.BytesIO(buf)).get_summary()
    except (McapError, ValueError, struct.error) as exc:
        return None, f"the summary is unreadable ({type(exc).__name__}: {exc})"
    return summary, ""


def message_index(buf, offset: int) -> MessageIndex | None:
    """The message index record at ``offset`` (None if no readable one is there)."""
    record = _record_at(buf, offset)
    return record if isinstance(record, MessageIndex) else None


def _record_at(buf, offset: int) -> McapRecord | None:
    """The non-chunk record at ``offset`` if it is whole and parses to exactly its length."""
    if offset + HEAD > len(buf) or buf[offset] not in KNOWN or buf[offset] == Opcode.CHUNK:
        return None
    end = offset + HEAD + _u64(buf, offset + 1)
    if end > len(buf):
        return None
    stream = io.BytesIO(buf[offset:end])
    try:
        record = next(StreamReader(stream, skip_magic=True).records)
    except (McapError, StopIteration, UnicodeDecodeError, struct.error, ValueError):
        return None
    return record if stream.tell() == end - offset else None


@dataclass
class Piece:
    """One stretch of the file in order: a record (``records``: its records, a chunk's inner ones),
    or a damaged stretch (``damage``: why; ``chunk``: a damaged chunk's header fields if readable)."""

    offset: int
    end: int
    records: list[McapRecord] = field(default_factory=list)
    damage: str = ""
    chunk: Chunk | None = None
    is_chunk: bool = False


def _resync(buf, start: int) -> int:
    """The offset of the next intact chunk at or after ``start`` (len(buf) if none)."""
    pos = start
    while True:
        pos = buf.find(bytes([Opcode.CHUNK]), pos)
        if pos < 0:
            return len(buf)
        try:
            _chunk_header(buf, pos)  # cheap: fields against length
            read_chunk(buf, pos)  # the CRC
            return pos
        except ChunkDamaged:
            pos += 1


def walk(buf):
    """Every record of the file in order, as ``Piece``s; damaged stretches included (see module)."""
    pos = MAGIC_SIZE
    size = len(buf)
    while pos < size:
        if buf[pos] == Opcode.CHUNK:
            try:
                chunk, records, end = read_chunk(buf, pos)
                yield Piece(pos, end, records, chunk=chunk, is_chunk=True)
                pos = end
                continue
            except ChunkDamaged as exc:
                nxt = _resync(buf, pos + 1)
                yield Piece(pos, nxt, damage=exc.reason, chunk=exc.chunk, is_chunk=True)
                # a damaged chunk of intact length: its message indexes follow it
                end = pos + HEAD + _u64(buf, pos + 1) if pos + HEAD <= size else size
                while end < nxt and (index := message_index(buf, end)) is not None:
                    yield Piece(end, end + HEAD + _u64(buf, end + 1), [index])
                    end += HEAD + _u64(buf, end + 1)
                pos = nxt
                continue
        record = _record_at(buf, pos)
        if record is not None:
            end = pos + HEAD + _u64(buf, pos + 1)
            yield Piece(pos, end, [record])
            pos = end
            if isinstance(record, (DataEnd, Footer)):  # the summary follows: see trusted_summary
                return
            continue
        nxt = _resync(buf, pos + 1)
        torn = nxt == size and (pos + HEAD > size or pos + HEAD + _u64(buf, pos + 1) > size)
        yield Piece(pos, nxt, damage="the file ends inside a record: torn" if torn else "unreadable bytes")
        pos = nxt
