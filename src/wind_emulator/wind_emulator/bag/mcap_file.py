"""MCAP files at the record level, on the `mcap` package (the format's reference implementation,
https://mcap.dev/spec): the output stream that makes its Writer survive a SIGKILL and a full disk,
a scanner that reads a file cut short, and the summary for a file whose writer did not finish.

- ``DurableFile`` is the stream ``mcap.writer.Writer`` writes to: every write goes to the file with
  unbuffered ``os.write`` (the Writer writes a chunk and its message indexes when the chunk is
  full, a metadata record as soon as it is added), so a killed process loses at most the chunk in
  progress; a failed write (a full disk) is cut off the file again, so the file always ends with
  whole records.
- ``McapScanner`` walks the records of the data section in file order (``mcap.stream_reader``,
  chunks opened with their CRC checked) and stops cleanly at the first record that is not
  complete.
- ``finish_in_place`` gives a file without a footer (its writer was killed, or stopped by a
  write error) its summary section: schemas, channels, statistics, chunk and metadata indexes,
  summary offsets and the footer, built from what the file holds, appended after its last
  complete record. When the file was cut among the message indexes of its last chunk, those
  indexes are written again from the chunk's contents (readers that seek, rosbags among them,
  read a chunk's messages through its indexes and miss the channels without one). It needs room
  only for the summary and those indexes, not for a copy of the file.
"""
import os
import struct
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator

from mcap.data_stream import RecordBuilder
from mcap.exceptions import EndOfFile, McapError
from mcap.opcode import Opcode
from mcap.records import (
    Channel, Chunk, ChunkIndex, DataEnd, Footer, Header, Message, MessageIndex, Metadata, MetadataIndex,
    Schema, Statistics, SummaryOffset,
)
from mcap.stream_reader import StreamReader, breakup_chunk, get_chunk_data_stream

from .errors import BagError

MAGIC = b"\x89MCAP0\r\n"
LIBRARY = "wind_emulator.bag"
#: uncompressed size at which a chunk is written [bytes]: 64 KiB, because a chunk is compressed and
#: written by the write that fills it, in the step of a recorder in the grid's process: replaying
#: example 4's 24,020 recorded messages, the slowest write took 11.7 ms at 1 MiB (55 over 2 ms),
#: 1.8 ms at 64 KiB (none over 2 ms), for a file 4 % larger
DEFAULT_CHUNK_SIZE = 1 << 16
#: footer fields covered by the summary CRC: opcode, record length, summary start, offsets start
_FOOTER_CRC_PREFIX = struct.Struct("<BQQQ")


def encode(*records) -> bytes:
    """The bytes of MCAP records (``mcap.records`` objects), back to back."""
    builder = RecordBuilder()
    for record in records:
        record.write(builder)
    return builder.end()


class DurableFile:
    """A write-only file for ``mcap.writer.Writer``: unbuffered appends that never leave a partial record.

    Parameters
    ----------
    path : Path  file to create (replaced if it exists), or to append to with ``append=True``
    """

    def __init__(self, path: Path, append: bool = False):
        self.path = Path(path)
        flags = os.O_WRONLY | (os.O_APPEND if append else os.O_CREAT | os.O_TRUNC)
        try:
            self._fd = os.open(self.path, flags, 0o644)
        except OSError as err:
            raise BagError(f"{self.path}: cannot {'open' if append else 'create'} MCAP file: {err.strerror}") \
                from None
        #: bytes in the file
        self.offset = os.fstat(self._fd).st_size

    def write(self, data) -> int:
        """Append data, or nothing: a failed write (a full disk) is cut off the file again and the
        OSError is raised."""
        view = memoryview(data)
        try:
            while view:
                written = os.write(self._fd, view)
                view = view[written:]
        except OSError:
            os.ftruncate(self._fd, self.offset)
            os.lseek(self._fd, self.offset, os.SEEK_SET)
            raise
        self.offset += len(data)
        return len(data)

    def tell(self) -> int:
        return self.offset

    def flush(self) -> None:
        """Nothing to do: every write is already with the operating system."""

    def truncate(self, size: int) -> None:
        os.ftruncate(self._fd, size)
        os.lseek(self._fd, size, os.SEEK_SET)
        self.offset = size

    def close(self) -> None:
        if self._fd >= 0:
            os.close(self._fd)
            self._fd = -1


class _WholeRecords:
    """A read stream that raises EndOfFile for a read past the end instead of returning fewer bytes,
    so that a record cut short ends the library's record loop cleanly; ``position`` is the offset read to."""

    def __init__(self, stream, size: int):
        self._stream, self._size, self.position = stream, size, 0

    def read(self, n: int) -> bytes:
        if self.position + n > self._size:
            raise EndOfFile()
        self.position += n
        return self._stream.read(n)


@dataclass
class MessageTally:
    """Messages per channel id and their log-time range [ns], counted as a file is read."""
    counts: dict = field(default_factory=dict)
    first_ns: int | None = None
    last_ns: int = 0

    def add(self, message: Message) -> None:
        self.counts[message.channel_id] = self.counts.get(message.channel_id, 0) + 1
        self.first_ns = message.log_time if self.first_ns is None else min(self.first_ns, message.log_time)
        self.last_ns = max(self.last_ns, message.log_time)


@dataclass
class ChunkEntry:
    """A chunk of the data section: where it is and what it holds, for its chunk index."""
    offset: int
    length: int                  # the whole record [bytes]
    chunk: Chunk
    message_indexes: dict = field(default_factory=dict)   # channel id -> offset of its message index
    message_index_length: int = 0


class McapScanner:
    """The data section of an MCAP file in file order, for files with or without a summary.

    Iterate ``records()`` once; afterwards ``complete`` says whether the file ended with a footer and
    the closing magic, ``stop_reason`` why the scan stopped, ``data_end`` is the offset just after the
    last complete record of the data section, and ``chunks`` and ``metadata_indexes`` (when
    ``records`` ran with ``collect=True``) say where its chunks and metadata records are.
    """

    def __init__(self, path):
        self.path = Path(path)
        self.complete = False
        self.stop_reason = ""
        self.data_end = 0
        self.has_header = False
        self.chunks: list[ChunkEntry] = []
        self.metadata_indexes: list[MetadataIndex] = []
        self.tail_chunk: ChunkEntry | None = None   # the last chunk, when only its message indexes follow it

    def channel_messages(self) -> Iterator:
        """Yield (Channel, its Schema or None, Message) for each message (raw CDR in
        ``message.data``), and (None, None, Metadata) for each metadata record, in file order;
        a message on a channel never defined is a BagError."""
        schemas, channels = {}, {}
        for record in self.records():
            if isinstance(record, Message):
                if record.channel_id not in channels:
                    raise BagError(f"{self.path}: message on channel {record.channel_id}, which was never defined")
                channel = channels[record.channel_id]
                yield channel, schemas.get(channel.schema_id), record
            elif isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel):
                channels[record.id] = record
            elif isinstance(record, Metadata):
                yield None, None, record

    def records(self, open_chunks: bool = True, collect: bool = False) -> Iterator:
        """Yield the Schema, Channel, Message and Metadata records of the data section (those inside
        chunks too; with ``open_chunks=False``, chunks are skipped)."""
        try:
            stream = self.path.open("rb")
        except OSError as err:
            raise BagError(f"{self.path}: cannot open: {err.strerror}") from None
        with stream:
            size = os.fstat(stream.fileno()).st_size
            if stream.read(len(MAGIC)) != MAGIC:
                raise BagError(f"{self.path}: not an MCAP file (no MCAP magic at the start)")
            source = _WholeRecords(stream, size)
            source.position = self.data_end = len(MAGIC)
            reader = StreamReader(source, skip_magic=True, emit_chunks=True, record_size_limit=None)
            last_chunk, in_summary, previous = None, False, len(MAGIC)
            try:
                for record in reader.records:
                    start, end = previous, source.position
                    previous = end
                    if isinstance(record, Footer):
                        self.complete = size == end + len(MAGIC) and stream.read(len(MAGIC)) == MAGIC
                        self.stop_reason = "footer" if self.complete else \
                            f"footer at offset {start} without the closing magic after it"
                        return
                    in_summary = in_summary or isinstance(record, DataEnd) or _in_summary(record)
                    if in_summary:            # the summary repeats the schemas and channels (some only it has)
                        if isinstance(record, (Schema, Channel)):
                            yield record
                        continue
                    self.data_end = end
                    if isinstance(record, Header):
                        self.has_header = True
                    elif isinstance(record, Chunk):
                        last_chunk = ChunkEntry(start, end - start, record) if collect else None
                        if collect:
                            self.chunks.append(last_chunk)
                        if open_chunks:
                            yield from self._open(record, start)
                    elif isinstance(record, MessageIndex):
                        if last_chunk is not None:
                            last_chunk.message_indexes[record.channel_id] = start
                            last_chunk.message_index_length += end - start
                    else:
                        last_chunk = None
                        if isinstance(record, Metadata) and collect:
                            self.metadata_indexes.append(MetadataIndex(offset=start, length=end - start,
                                                                       name=record.name))
                        if isinstance(record, (Schema, Channel, Message, Metadata)):
                            yield record
            except EndOfFile:
                self.tail_chunk = last_chunk
                at = source.position if in_summary else self.data_end
                self.stop_reason = (f"end of file at offset {at} without a footer" if at == size
                                    else f"record cut short at offset {at}")
            except (McapError, struct.error, ValueError) as err:
                raise BagError(f"{self.path}: malformed record at offset {self.data_end} ({err})") from None

    def _open(self, chunk: Chunk, offset: int) -> Iterator:
        try:
            records = breakup_chunk(chunk, validate_crc=True)
        except Exception as err:
            raise BagError(f"{self.path}: chunk at offset {offset} cannot be read ({err!r})") from None
        for record in records:
            if isinstance(record, (Schema, Channel, Message)):
                yield record


def message_indexes(chunk: Chunk) -> list:
    """The MessageIndex records of a chunk, one per channel with messages in it, built from its
    contents (each message's log time and offset in the uncompressed records), in channel order."""
    stream, length = get_chunk_data_stream(chunk, validate_crc=True)
    entries = {}
    while stream.count < length:
        at = stream.count
        opcode, size = stream.read1(), stream.read8()
        if opcode == Opcode.MESSAGE:
            message = Message.read(stream, size)
            entries.setdefault(message.channel_id, []).append((message.log_time, at))
        else:
            stream.read(size)
    return [MessageIndex(channel_id=cid, records=entries[cid]) for cid in sorted(entries)]


def _in_summary(record) -> bool:
    """Records that only the summary section holds."""
    return isinstance(record, (Statistics, ChunkIndex, MetadataIndex, SummaryOffset))


def has_footer(path) -> bool:
    """Whether an MCAP file ends with the closing magic (a clean close wrote its summary)."""
    path = Path(path)
    try:
        with path.open("rb") as stream:
            if stream.seek(0, 2) < 2 * len(MAGIC):
                return False
            stream.seek(-len(MAGIC), 2)
            return stream.read() == MAGIC
    except OSError as err:
        raise BagError(f"{path}: cannot read: {err.strerror}") from None


def finish_in_place(path, metadata: tuple = ()) -> Statistics:
    """Give an MCAP file without a footer its summary section, in place.

    Whatever follows the last complete record of the data section (a chunk cut short, a partial
    summary) is cut off; then ``metadata`` ((name, mapping) pairs, e.g. a fresh ``rosbag2``
    record) is appended as metadata records, and the data end, the summary (built from the
    records the file holds: chunks opened to count their messages) and the footer. Returns the
    summary's statistics. A write error (a full disk) raises OSError and leaves the data section as
    it was, so the call can be repeated.
    """
    scanner = McapScanner(path)
    schemas, channels, tally = {}, {}, MessageTally()
    for record in scanner.records(collect=True):
        if isinstance(record, Message):
            tally.add(record)
        elif isinstance(record, Schema):
            schemas.setdefault(record.id, record)
        elif isinstance(record, Channel):
            channels.setdefault(record.id, record)
    tail = scanner.tail_chunk
    # what stays of the data section (a cut last chunk's indexes are written again)
    keep = tail.offset + tail.length if tail is not None else scanner.data_end
    out = DurableFile(path, append=True)
    try:
        out.truncate(keep)
        if not scanner.has_header:          # cut short in its header: an empty file, made whole
            out.truncate(len(MAGIC))
            out.write(encode(Header(profile="ros2", library=LIBRARY)))
        if tail is not None:                # cut after its last chunk: that chunk's indexes, whole
            tail.message_indexes, tail.message_index_length = {}, 0
            for index in message_indexes(tail.chunk):
                record = encode(index)
                tail.message_indexes[index.channel_id] = out.offset
                tail.message_index_length += len(record)
                out.write(record)
        metadata_indexes = list(scanner.metadata_indexes)
        for name, mapping in metadata:
            record = encode(Metadata(name=name, metadata=dict(mapping)))
            metadata_indexes.append(MetadataIndex(offset=out.offset, length=len(record), name=name))
            out.write(record)
        out.write(encode(DataEnd(data_section_crc=0)))
        statistics = Statistics(
            message_count=sum(tally.counts.values()), schema_count=len(schemas), channel_count=len(channels),
            attachment_count=0, metadata_count=len(metadata_indexes), chunk_count=len(scanner.chunks),
            message_start_time=tally.first_ns or 0, message_end_time=tally.last_ns,
            channel_message_counts={cid: tally.counts.get(cid, 0) for cid in channels})
        chunk_indexes = [ChunkIndex(
            message_start_time=c.chunk.message_start_time, message_end_time=c.chunk.message_end_time,
            chunk_start_offset=c.offset, chunk_length=c.length, message_index_offsets=c.message_indexes,
            message_index_length=c.message_index_length, compression=c.chunk.compression,
            compressed_size=len(c.chunk.data), uncompressed_size=c.chunk.uncompressed_size)
            for c in scanner.chunks]
        out.write(summary_and_footer(out.offset, [
            (Opcode.SCHEMA, list(schemas.values())), (Opcode.CHANNEL, list(channels.values())),
            (Opcode.STATISTICS, [statistics]), (Opcode.CHUNK_INDEX, chunk_indexes),
            (Opcode.METADATA_INDEX, metadata_indexes)]))
    except OSError:
        out.truncate(keep if scanner.has_header else len(MAGIC))
        raise
    finally:
        out.close()
    return statistics


def summary_and_footer(summary_start: int, groups) -> bytes:
    """The summary section (groups of (opcode, records)), its summary offsets, the footer with its
    CRC and the closing magic, for a summary starting at byte ``summary_start`` of the file."""
    summary = b""
    offsets = []
    for opcode, records in groups:
        group = encode(*records)
        offsets.append(SummaryOffset(group_opcode=opcode, group_start=summary_start + len(summary),
                                     group_length=len(group)))
        summary += group
    summary_offset_start = summary_start + len(summary)
    summary += encode(*offsets)
    crc = zlib.crc32(_FOOTER_CRC_PREFIX.pack(Opcode.FOOTER, 8 + 8 + 4, summary_start, summary_offset_start),
                     zlib.crc32(summary))
    return summary + encode(Footer(summary_start=summary_start, summary_offset_start=summary_offset_start,
                                   summary_crc=crc)) + MAGIC
