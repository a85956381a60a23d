"""Append-only MCAP file writer for many small messages (MCAP format: https://mcap.dev/spec).

``mcap.writer.Writer`` encodes every message record field by field (about 150k small
messages/s here); this writer packs a message record and its index entry with one struct call
and one array append (about 4x faster), and it writes to the file in a way that survives a
SIGKILL:

- each finished chunk (and its message indexes) goes to the file with one unbuffered
  ``os.write``, so a killed process loses at most the chunk in progress;
- schema, channel and metadata records are written outside chunks as soon as they are added,
  so a file cut short still names every topic and keeps the run's metadata.

Chunks are zstd-compressed with a CRC of their uncompressed data. ``finish()`` writes the
summary section (schemas, channels, statistics, chunk and metadata indexes, summary offsets)
and the footer. Every record other than a message is encoded with ``mcap.records``.
"""
import os
import struct
import sys
import zlib
from array import array
from pathlib import Path

import numpy as np
import zstandard
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Channel, Chunk, ChunkIndex, DataEnd, Footer, Header, Metadata, MetadataIndex, Schema,
    Statistics, SummaryOffset,
)

from .errors import BagError

MAGIC = b"\x89MCAP0\r\n"
LIBRARY = "wind_emulator.bag"
#: uncompressed size at which a chunk is written [bytes]
DEFAULT_CHUNK_SIZE = 1 << 20

#: opcode, record length, channel id, sequence, log time, publish time (then the data)
_MESSAGE_HEADER = struct.Struct("<BQHIQQ")
_MESSAGE_FIXED_LENGTH = 2 + 4 + 8 + 8
#: opcode, record length, channel id, byte length of the (log time, offset) pairs
_MESSAGE_INDEX_HEADER = struct.Struct("<BQHI")
#: footer fields covered by the summary CRC: opcode, record length, summary start, offsets start
_FOOTER_CRC_PREFIX = struct.Struct("<BQQQ")


def _encode(*records) -> bytes:
    builder = RecordBuilder()
    for record in records:
        record.write(builder)
    return builder.end()


class McapFileWriter:
    """Write one MCAP file: ``add_schema``/``add_channel``, ``add_message``, ``finish``.

    Parameters
    ----------
    path : Path  file to create (replaced if it exists)
    chunk_size : int  a chunk is written once its uncompressed records reach this size [bytes]
    profile : str  MCAP header profile
    """

    def __init__(self, path: Path, chunk_size: int, profile: str = "ros2"):
        self.path = Path(path)
        try:
            self._fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        except OSError as err:
            raise BagError(f"{self.path}: cannot create MCAP file: {err.strerror}") from None
        self._offset = 0
        self.chunk_size = chunk_size
        self._compressor = zstandard.ZstdCompressor()
        self._chunk = bytearray()
        self._chunk_index: dict[int, array] = {}
        self._chunk_start_ns = 0
        self._chunk_end_ns = 0
        self._schemas: list[Schema] = []
        self._channels: list[Channel] = []
        self._chunk_indexes: list[ChunkIndex] = []
        self._metadata_indexes: list[MetadataIndex] = []
        #: channel id -> messages added (including those of the chunk in progress)
        self.channel_message_counts: dict[int, int] = {}
        self._start_ns = 0
        self._end_ns = 0
        #: called with no argument after each chunk is in the file (e.g. to note what is durable)
        self.on_chunk_written = None
        self._write(MAGIC + _encode(Header(profile=profile, library=LIBRARY)))

    def _write(self, data: bytes) -> None:
        """Append data, or nothing: a failed write (a full disk) is cut off the file again, so
        the file ends with whole records, and the OSError is raised."""
        view = memoryview(data)
        try:
            while view:
                written = os.write(self._fd, view)
                view = view[written:]
        except OSError:
            os.ftruncate(self._fd, self._offset)
            os.lseek(self._fd, self._offset, os.SEEK_SET)
            raise
        self._offset += len(data)

    def discard_chunk(self) -> int:
        """Drop the chunk in progress (one the disk had no room for); returns how many messages it held."""
        dropped = 0
        for channel_id, entries in self._chunk_index.items():
            self.channel_message_counts[channel_id] -= len(entries) // 2
            dropped += len(entries) // 2
        self._chunk = bytearray()
        self._chunk_index = {}
        return dropped

    @property
    def message_count(self) -> int:
        """Messages added so far."""
        return sum(self.channel_message_counts.values())

    @property
    def flushed_time_range_ns(self) -> tuple[int, int]:
        """(first, last) log time of the messages in written chunks [ns]; (0, 0) if none."""
        return self._start_ns, self._end_ns

    def add_schema(self, name: str, encoding: str, data: bytes) -> int:
        """Write a schema record; returns its id."""
        schema = Schema(id=len(self._schemas) + 1, name=name, encoding=encoding, data=data)
        self._schemas.append(schema)
        self._write(_encode(schema))
        return schema.id

    def add_channel(self, topic: str, message_encoding: str, schema_id: int,
                    metadata: dict[str, str]) -> int:
        """Write a channel record; returns its id."""
        channel = Channel(id=len(self._channels) + 1, topic=topic, schema_id=schema_id,
                          message_encoding=message_encoding, metadata=metadata)
        self._channels.append(channel)
        self.channel_message_counts[channel.id] = 0
        self._write(_encode(channel))
        return channel.id

    def add_metadata(self, name: str, metadata: dict[str, str]) -> None:
        """Write a metadata record (and index it in the summary)."""
        record = _encode(Metadata(name=name, metadata=metadata))
        self._metadata_indexes.append(
            MetadataIndex(offset=self._offset, length=len(record), name=name))
        self._write(record)

    def add_message(self, channel_id: int, log_time_ns: int, data: bytes,
                    publish_time_ns: int, sequence: int = 0) -> None:
        """Append a message record to the chunk in progress (written once the chunk is full)."""
        chunk = self._chunk
        try:
            header = _MESSAGE_HEADER.pack(Opcode.MESSAGE, _MESSAGE_FIXED_LENGTH + len(data),
                                          channel_id, sequence, log_time_ns, publish_time_ns)
            self.channel_message_counts[channel_id] += 1
        except (struct.error, KeyError):
            raise BagError(
                f"{self.path}: cannot write message on channel {channel_id!r} at log time "
                f"{log_time_ns!r} ns (publish time {publish_time_ns!r} ns): times must be "
                f"integers in [0, 2**64) and the channel must have been added") from None
        index = self._chunk_index.get(channel_id)
        if index is None:
            index = self._chunk_index[channel_id] = array("Q")
        if not chunk:
            self._chunk_start_ns = self._chunk_end_ns = log_time_ns
        elif log_time_ns < self._chunk_start_ns:
            self._chunk_start_ns = log_time_ns
        elif log_time_ns > self._chunk_end_ns:
            self._chunk_end_ns = log_time_ns
        index.append(log_time_ns)
        index.append(len(chunk))
        chunk += header
        chunk += data
        if len(chunk) >= self.chunk_size:
            self.flush_chunk()

    def add_records(self, data: bytes, channel_ids, log_times, row_offsets, record_offsets) -> None:
        """Append pre-encoded MESSAGE records (back to back in ``data``) to the chunk in progress:
        rows of one record per channel, row r at byte row_offsets[r] with log time log_times[r],
        channel channel_ids[c]'s record at record_offsets[c] within its row (uint64 arrays).
        Written once the chunk is full."""
        chunk = self._chunk
        start_ns, end_ns = int(log_times.min()), int(log_times.max())
        if not chunk:
            self._chunk_start_ns, self._chunk_end_ns = start_ns, end_ns
        else:
            self._chunk_start_ns = min(self._chunk_start_ns, start_ns)
            self._chunk_end_ns = max(self._chunk_end_ns, end_ns)
        pairs = np.empty((len(channel_ids), len(log_times), 2), dtype=np.uint64)
        pairs[:, :, 0] = log_times
        pairs[:, :, 1] = (np.asarray(record_offsets, dtype=np.uint64)[:, None] + row_offsets + len(chunk))
        for c, channel_id in enumerate(channel_ids):
            if channel_id not in self.channel_message_counts:
                raise BagError(f"{self.path}: channel {channel_id!r} has not been added")
            self._chunk_index.setdefault(channel_id, array("Q")).frombytes(pairs[c].tobytes())
            self.channel_message_counts[channel_id] += len(log_times)
        chunk += data
        if len(chunk) >= self.chunk_size:
            self.flush_chunk()

    def flush_chunk(self) -> None:
        """Write the chunk in progress and its message indexes, if it holds any message."""
        if not self._chunk:
            return
        data = bytes(self._chunk)
        compressed = self._compressor.compress(data)
        chunk_record = _encode(Chunk(
            compression="zstd", data=compressed, uncompressed_size=len(data),
            uncompressed_crc=zlib.crc32(data), message_start_time=self._chunk_start_ns,
            message_end_time=self._chunk_end_ns))
        chunk_start = self._offset
        parts = [chunk_record]
        offsets = {}
        position = chunk_start + len(chunk_record)
        for channel_id, entries in self._chunk_index.items():
            if sys.byteorder != "little":
                entries.byteswap()
            body = entries.tobytes()
            offsets[channel_id] = position
            parts.append(_MESSAGE_INDEX_HEADER.pack(
                Opcode.MESSAGE_INDEX, 2 + 4 + len(body), channel_id, len(body)))
            parts.append(body)
            position += _MESSAGE_INDEX_HEADER.size + len(body)
        self._write(b"".join(parts))
        self._chunk_indexes.append(ChunkIndex(
            message_start_time=self._chunk_start_ns, message_end_time=self._chunk_end_ns,
            chunk_start_offset=chunk_start, chunk_length=len(chunk_record),
            message_index_offsets=offsets, message_index_length=position - chunk_start
            - len(chunk_record), compression="zstd", compressed_size=len(compressed),
            uncompressed_size=len(data)))
        if len(self._chunk_indexes) == 1:
            self._start_ns, self._end_ns = self._chunk_start_ns, self._chunk_end_ns
        else:
            self._start_ns = min(self._start_ns, self._chunk_start_ns)
            self._end_ns = max(self._end_ns, self._chunk_end_ns)
        self._chunk = bytearray()
        self._chunk_index = {}
        if self.on_chunk_written is not None:
            self.on_chunk_written()

    def finish(self) -> None:
        """Write the last chunk, the summary section and the footer, and close the file."""
        self.flush_chunk()
        self._write(_encode(DataEnd(data_section_crc=0)))
        summary_start = self._offset
        groups = [
            (Opcode.SCHEMA, self._schemas),
            (Opcode.CHANNEL, self._channels),
            (Opcode.STATISTICS, [Statistics(
                message_count=self.message_count, schema_count=len(self._schemas),
                channel_count=len(self._channels), attachment_count=0,
                metadata_count=len(self._metadata_indexes),
                chunk_count=len(self._chunk_indexes), message_start_time=self._start_ns,
                message_end_time=self._end_ns,
                channel_message_counts=dict(self.channel_message_counts))]),
            (Opcode.CHUNK_INDEX, self._chunk_indexes),
            (Opcode.METADATA_INDEX, self._metadata_indexes),
        ]
        summary = b""
        offsets = []
        for opcode, records in groups:
            group = _encode(*records)
            offsets.append(SummaryOffset(group_opcode=opcode, group_start=summary_start
                                         + len(summary), group_length=len(group)))
            summary += group
        summary_offset_start = summary_start + len(summary)
        summary += _encode(*offsets)
        crc = zlib.crc32(_FOOTER_CRC_PREFIX.pack(Opcode.FOOTER, 8 + 8 + 4, summary_start,
                                                 summary_offset_start), zlib.crc32(summary))
        footer = _encode(Footer(summary_start=summary_start,
                                summary_offset_start=summary_offset_start, summary_crc=crc))
        self._write(summary + footer + MAGIC)
        self.close()

    def close(self) -> None:
        """Close the file as it is (without a summary unless ``finish`` wrote one)."""
        if self._fd >= 0:
            os.close(self._fd)
            self._fd = -1
