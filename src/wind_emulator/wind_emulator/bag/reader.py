"""Reading bags, including MCAP files cut short by a killed recorder.

``BagReader`` iterates a bag's decoded messages (``mcap_ros2`` decoding, from the schema text in
the file) in file order, reading the data section with ``mcap_file.McapScanner`` (so a file
without a summary reads up to its last complete chunk), and gives the run's ``wind_emulator``
record back.
"""
from pathlib import Path
from typing import Iterator, NamedTuple

import yaml
from mcap.records import Channel, Message, Metadata, Schema
from mcap_ros2.decoder import DecoderFactory

from .errors import BagError
from .mcap_file import McapScanner
from .metadata import LOADER, RUN_RECORD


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
                    result["parameters"] = yaml.load(result.get("parameters_yaml", ""), Loader=LOADER)
                except yaml.YAMLError as err:
                    raise BagError(f"{self.mcap_path}: {RUN_RECORD} record: "
                                   f"parameters_yaml is not valid YAML: {err}") from None
                return result
        return {}
