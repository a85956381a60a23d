"""Reading bags, including MCAP files cut short by a killed recorder.

``McapScanner`` walks the records of an MCAP file in file order without the summary section,
opens chunks, and stops cleanly at the first record that is not complete (a file cut short by
SIGKILL ends in the middle of a chunk); it is what ``reindex`` uses. ``BagReader`` builds on it
to iterate decoded messages (``mcap_ros2`` decoding, from the schema text in the file) and to
give the run's ``wind_emulator`` record back.
"""
import struct
import zlib
from io import BytesIO
from pathlib import Path
from typing import Iterator, NamedTuple

import lz4.frame
import zstandard
import yaml
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, Message, Metadata, Schema
from mcap_ros2.decoder import DecoderFactory

from .errors import BagError
from .mcap_file import MAGIC
from .metadata import RUN_RECORD

_RECORD_HEADER = struct.Struct("<BQ")
#: channel id, sequence, log time, publish time
_MESSAGE_FIELDS = struct.Struct("<HIQQ")
_PARSERS = {Opcode.SCHEMA: Schema.read, Opcode.CHANNEL: Channel.read,
            Opcode.METADATA: Metadata.read}
_DECOMPRESS = {
    "": lambda data, size: data,
    "zstd": lambda data, size: zstandard.ZstdDecompressor().decompress(
        data, max_output_size=size),
    "lz4": lambda data, size: lz4.frame.decompress(data),
}


def find_mcap_file(bag_dir) -> Path:
    """The MCAP file of a one-file bag: ``<name>_0.mcap``, else the only ``*.mcap`` in it."""
    bag_dir = Path(bag_dir)
    if not bag_dir.is_dir():
        raise BagError(f"{bag_dir}: no such bag directory")
    expected = bag_dir / f"{bag_dir.resolve().name}_0.mcap"
    if expected.is_file():
        return expected
    found = sorted(bag_dir.glob("*.mcap"))
    if len(found) != 1:
        raise BagError(f"{bag_dir}: expected {expected.name} or exactly one .mcap file, "
                       f"found {[p.name for p in found]}")
    return found[0]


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


class McapScanner:
    """Records of an MCAP file in file order: Schema, Channel, Message and Metadata.

    Iterate ``records()`` once; afterwards ``complete`` says whether the file ended with a
    footer and the closing magic, and ``stop_reason`` why the scan stopped. Records after the
    data section (summary, indexes) are not yielded.
    """

    def __init__(self, path):
        self.path = Path(path)
        self.complete = False
        self.stop_reason = ""
        #: offset just after the last complete record read [bytes]
        self.end_offset = 0

    def _fail(self, offset: int, what: str):
        return BagError(f"{self.path}: {what} at offset {offset}")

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

    def records(self, open_chunks: bool = True) -> Iterator:
        """Yield the records; with ``open_chunks=False``, skip the contents of chunks."""
        try:
            stream = self.path.open("rb")
        except OSError as err:
            raise BagError(f"{self.path}: cannot open: {err.strerror}") from None
        with stream:
            size = self.path.stat().st_size
            if stream.read(len(MAGIC)) != MAGIC:
                raise BagError(f"{self.path}: not an MCAP file (no MCAP magic at the start)")
            offset = self.end_offset = len(MAGIC)
            in_summary = False  # after the data end record: summary and indexes, not yielded
            while True:
                head = stream.read(_RECORD_HEADER.size)
                if not head:
                    self.stop_reason = f"end of file at offset {offset} without a footer"
                    return
                if len(head) < _RECORD_HEADER.size:
                    self.stop_reason = f"record header cut short at offset {offset}"
                    return
                opcode, length = _RECORD_HEADER.unpack(head)
                if offset + _RECORD_HEADER.size + length > size:
                    self.stop_reason = (f"record (opcode 0x{opcode:02x}, {length} bytes) cut "
                                        f"short at offset {offset}")
                    return
                record_offset = offset
                offset += _RECORD_HEADER.size + length
                if opcode == Opcode.FOOTER:
                    stream.seek(length, 1)
                    self.complete = stream.read(len(MAGIC)) == MAGIC
                    self.stop_reason = "footer" if self.complete else \
                        f"footer at offset {record_offset} without the closing magic"
                    self.end_offset = offset
                    return
                in_summary = in_summary or opcode == Opcode.DATA_END
                wanted = not in_summary and (opcode in _PARSERS or opcode == Opcode.MESSAGE
                                             or (opcode == Opcode.CHUNK and open_chunks))
                if not wanted:
                    stream.seek(length, 1)
                elif opcode == Opcode.CHUNK:
                    yield from self._chunk_records(stream.read(length), record_offset)
                elif opcode == Opcode.MESSAGE:
                    yield self._message(stream.read(length), 0, length, record_offset)
                else:
                    yield self._parse(opcode, stream.read(length), record_offset)
                self.end_offset = offset

    def _parse(self, opcode: int, body: bytes, offset: int):
        try:
            return _PARSERS[opcode](ReadDataStream(BytesIO(body)))
        except Exception as err:
            raise self._fail(offset, f"malformed {Opcode(opcode).name} record ({err})") \
                from None

    def _message(self, data: bytes, start: int, length: int, offset: int) -> Message:
        if length < _MESSAGE_FIELDS.size:
            raise self._fail(offset, f"message record of {length} bytes")
        channel_id, sequence, log_time, publish_time = _MESSAGE_FIELDS.unpack_from(data, start)
        return Message(channel_id=channel_id, sequence=sequence, log_time=log_time,
                       publish_time=publish_time,
                       data=data[start + _MESSAGE_FIELDS.size:start + length])

    def _chunk_records(self, body: bytes, offset: int) -> Iterator:
        try:
            chunk = Chunk.read(ReadDataStream(BytesIO(body)))
            data = _DECOMPRESS[chunk.compression](chunk.data, chunk.uncompressed_size)
        except Exception as err:
            raise self._fail(offset, f"chunk that cannot be decompressed ({err!r})") from None
        if len(data) != chunk.uncompressed_size or (
                chunk.uncompressed_crc and zlib.crc32(data) != chunk.uncompressed_crc):
            raise self._fail(offset, "chunk whose size or CRC does not match its header")
        position = 0
        while position < len(data):
            start = position + _RECORD_HEADER.size
            if start > len(data):
                raise self._fail(offset, "chunk ending in a partial record header")
            opcode, length = _RECORD_HEADER.unpack_from(data, position)
            position = start + length
            if position > len(data):
                raise self._fail(offset, "chunk with a record running past its end")
            if opcode == Opcode.MESSAGE:
                yield self._message(data, start, length, offset)
            elif opcode in _PARSERS:
                yield self._parse(opcode, data[start:position], offset)


class BagMessage(NamedTuple):
    """One decoded message of a bag."""

    topic: str
    log_time_ns: int
    publish_time_ns: int
    message: object  # mcap_ros2 decoded message: fields as attributes


class BagReader:
    """Decoded messages and the run record of a bag directory (complete or cut short)."""

    def __init__(self, bag_dir):
        self.bag_dir = Path(bag_dir)
        self.mcap_path = find_mcap_file(self.bag_dir)

    def messages(self, topics=None) -> Iterator[BagMessage]:
        """Messages in file order (log-time order for bags from BagWriter).

        topics : iterable of str, optional  only these topics (default: all)
        """
        wanted = None if topics is None else set(topics)
        factory = DecoderFactory()
        schemas: dict[int, Schema] = {}
        channels: dict[int, Channel] = {}
        decoders = {}
        for record in McapScanner(self.mcap_path).records():
            if isinstance(record, Message):
                decoder = decoders.get(record.channel_id)
                if decoder is None:
                    channel = channels.get(record.channel_id)
                    if channel is None:
                        raise BagError(f"{self.mcap_path}: message on channel "
                                       f"{record.channel_id}, which was never defined")
                    if wanted is not None and channel.topic not in wanted:
                        continue
                    decoder = decoders[record.channel_id] = factory.decoder_for(
                        channel.message_encoding, schemas.get(channel.schema_id))
                    if decoder is None:
                        raise BagError(f"{self.mcap_path}: topic {channel.topic}: no ros2msg "
                                       f"schema to decode its {channel.message_encoding} "
                                       f"messages")
                yield BagMessage(channels[record.channel_id].topic, record.log_time,
                                 record.publish_time, decoder(record.data))
            elif isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel):
                channels[record.id] = record

    def run_record(self) -> dict:
        """The ``wind_emulator`` record: ``scenario_yaml``, ``parameters`` (a dict, from
        ``parameters_yaml``), ``scenario_name`` if known, and any extra keys; {} if absent."""
        for record in McapScanner(self.mcap_path).records(open_chunks=False):
            if isinstance(record, Metadata) and record.name == RUN_RECORD:
                result = dict(record.metadata)
                try:
                    result["parameters"] = yaml.safe_load(result.get("parameters_yaml", ""))
                except yaml.YAMLError as err:
                    raise BagError(f"{self.mcap_path}: {RUN_RECORD} record: "
                                   f"parameters_yaml is not valid YAML: {err}") from None
                return result
        return {}
