"""Rebuild a bag's metadata.yaml from its MCAP file, repairing a file cut short.

The counts, times, topics, types, QoS profiles and type hashes all come from the records of the
MCAP file (``McapScanner``: chunk by chunk, stopping at the first incomplete record), so they
are exact for what the file holds. A file without a footer (its writer was killed) is also
rewritten with a summary section, in place (temporary file + rename), because readers that
start from the summary (rosbags, ``mcap`` SeekingReader) cannot open it otherwise. The rewrite
keeps every schema, channel and metadata record and every message of the complete chunks; its
``rosbag2`` record is replaced by one that matches the rebuilt metadata.yaml.

That rewrite needs room for a second copy of the file. On a full disk it is not started: the
error says how much is needed and how much is free, and ``output`` writes the repaired bag to
another directory (another disk) instead, leaving the original untouched. The 4 MiB a killed
recorder held back (writer.RESERVE_FILE) is given back first.
"""
import os
from dataclasses import dataclass
from pathlib import Path

from mcap.records import Channel, Message, Metadata, Schema

from .errors import BagError
from .mcap_file import DEFAULT_CHUNK_SIZE, McapFileWriter
from .metadata import (
    ROS_DISTRO, ROSBAG2_RECORD, TopicMetadata, bag_information, dump_information,
    write_metadata,
)
from .reader import McapScanner, find_mcap_file
from .writer import RESERVE_FILE


@dataclass(frozen=True)
class ReindexResult:
    """What ``reindex`` found and did."""

    mcap_path: Path
    information: dict  # the rebuilt rosbag2_bagfile_information
    repaired: bool  # the file had no summary and was rewritten with one
    stop_reason: str  # why reading the original file stopped (incomplete tail, footer)
    dropped_bytes: int  # bytes after the last complete record, left out by the rewrite


#: room a rewrite needs beyond a copy of the records it keeps (summary, metadata.yaml) [bytes]
REWRITE_MARGIN_BYTES = 1 << 20


def _survey(path: Path, file_name: str) -> tuple[McapScanner, dict]:
    """Scan ``path``; returns the scanner (for its end state) and the bag information (of a
    file named file_name)."""
    scanner = McapScanner(path)
    schemas: dict[int, str] = {}
    channels: dict[int, Channel] = {}
    counts: dict[str, int] = {}
    start_ns, end_ns = 2**64, 0
    for record in scanner.records():
        if isinstance(record, Message):
            channel = channels.get(record.channel_id)
            if channel is None:
                raise BagError(f"{path}: message on channel {record.channel_id}, which was "
                               f"never defined")
            counts[channel.topic] += 1
            start_ns = min(start_ns, record.log_time)
            end_ns = max(end_ns, record.log_time)
        elif isinstance(record, Schema):
            schemas[record.id] = record.name
        elif isinstance(record, Channel):
            channels[record.id] = record
            counts.setdefault(record.topic, 0)
    topics = {}
    for channel in channels.values():
        if channel.topic not in topics:
            try:
                topics[channel.topic] = TopicMetadata.from_channel(
                    channel.topic, schemas.get(channel.schema_id, ""), channel.metadata)
            except BagError as err:
                raise BagError(f"{path}: {err}") from None
    information = bag_information(file_name, list(topics.values()), counts, start_ns, end_ns)
    return scanner, information


def _rewrite(path: Path, information: dict, target: Path) -> None:
    """Write ``target`` (``path`` itself, or a new file) with everything ``path`` holds and a summary section."""
    temporary = target.with_name(f".{target.name}.reindex.tmp")
    writer = McapFileWriter(temporary, DEFAULT_CHUNK_SIZE)
    try:
        schema_ids: dict[int, int] = {}
        channel_ids: dict[int, int] = {}
        for record in McapScanner(path).records():
            if isinstance(record, Message):
                writer.add_message(channel_ids[record.channel_id], record.log_time,
                                   record.data, record.publish_time, record.sequence)
            elif isinstance(record, Schema):
                schema_ids[record.id] = writer.add_schema(record.name, record.encoding,
                                                          record.data)
            elif isinstance(record, Channel):
                channel_ids[record.id] = writer.add_channel(
                    record.topic, record.message_encoding,
                    schema_ids.get(record.schema_id, 0), record.metadata)
            elif isinstance(record, Metadata) and record.name != ROSBAG2_RECORD:
                writer.add_metadata(record.name, record.metadata)
        writer.add_metadata(ROSBAG2_RECORD, {
            "serialized_metadata": dump_information(information), "ROS_DISTRO": ROS_DISTRO})
        writer.finish()
        os.replace(temporary, target)
    except BaseException:
        writer.close()
        temporary.unlink(missing_ok=True)
        raise


def _check_room(path: Path, needed: int, bag_dir: Path) -> None:
    st = os.statvfs(path.parent)
    free = st.f_bavail * st.f_frsize
    if free < needed:
        raise BagError(f"{path}: repairing it needs about {needed / 2**20:.1f} MiB free on its file system "
                       f"(a rewritten copy), and {free / 2**20:.1f} MiB are; free some space there, or write the "
                       f"repaired bag to another disk with `wind-emulator reindex {bag_dir} --output DIR`")


def reindex(bag_dir, output=None) -> ReindexResult:
    """Rebuild ``bag_dir/metadata.yaml`` exactly from the MCAP file (repairing it if cut short);
    output: write the repaired bag (MCAP file and metadata.yaml) into this new directory instead.
    """
    bag_dir = Path(bag_dir)
    path = find_mcap_file(bag_dir)
    (bag_dir / RESERVE_FILE).unlink(missing_ok=True)      # a killed recorder's reserve: room to repair
    dest_dir, target = bag_dir, path
    if output is not None:
        dest_dir = Path(output)
        if dest_dir.exists() and (not dest_dir.is_dir() or any(dest_dir.iterdir())):
            raise BagError(f"--output {dest_dir}: exists and is not an empty directory; a bag is never overwritten")
        dest_dir.mkdir(parents=True, exist_ok=True)
        target = dest_dir / f"{dest_dir.resolve().name}_0.mcap"
    scanner, information = _survey(path, target.name)
    dropped = path.stat().st_size - scanner.end_offset if not scanner.complete else 0
    rewrite = output is not None or not scanner.complete
    if rewrite:
        _check_room(target, scanner.end_offset + REWRITE_MARGIN_BYTES, bag_dir)
        _rewrite(path, information, target)
    write_metadata(dest_dir, information)
    return ReindexResult(mcap_path=target, information=information, repaired=rewrite,
                         stop_reason=scanner.stop_reason, dropped_bytes=dropped)
