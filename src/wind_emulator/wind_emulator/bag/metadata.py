"""rosbag2 ``metadata.yaml`` (version 9, as ROS 2 Jazzy writes it) and QoS profiles.

Version 9 writes QoS policies as names (``keep_last``, ``reliable``, ``transient_local``,
``automatic``) and durations as ``{sec, nsec}``, infinite as ``{sec: 9223372036, nsec:
854775807}`` (RMW_DURATION_INFINITE). A bag without messages has starting time
``nanoseconds::max()`` and duration 0, as rosbag2's SequentialWriter initialises them.
"""
import functools
import json
import os
from dataclasses import dataclass
from pathlib import Path

import yaml

from .errors import BagError

VERSION = 9
ROS_DISTRO = "jazzy"
STORAGE_IDENTIFIER = "mcap"
SERIALIZATION_FORMAT = "cdr"
METADATA_FILE = "metadata.yaml"
#: name of the MCAP metadata record that says how the run was made (see writer.py)
RUN_RECORD = "wind_emulator"
#: name of the MCAP metadata record rosbag2_storage_mcap writes
ROSBAG2_RECORD = "rosbag2"
#: RMW_DURATION_INFINITE, and the starting time of a bag without messages [ns]
INFINITE_NS = 2**63 - 1

DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)   #: libyaml when available: large parks have big records
#: the C YAML loader when PyYAML has libyaml (a 1,000-device run record: 7.6 s pure Python)
LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def _duration(ns: int) -> dict:
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


@dataclass(frozen=True)
class QosProfile:
    """A QoS profile offered by a publisher, in rosbag2's terms (policy names, durations in ns).

    The defaults are what Fast DDS reports for an rclpy publisher with a depth: keep last,
    reliable, volatile, automatic liveliness, infinite deadline, lifespan and lease duration.
    """

    depth: int
    history: str = "keep_last"
    reliability: str = "reliable"
    durability: str = "volatile"
    deadline_ns: int = INFINITE_NS
    lifespan_ns: int = INFINITE_NS
    liveliness: str = "automatic"
    liveliness_lease_duration_ns: int = INFINITE_NS
    avoid_ros_namespace_conventions: bool = False

    @classmethod
    def from_rclpy(cls, qos) -> "QosProfile":
        """From an ``rclpy.qos.QoSProfile`` (e.g. ``TopicEndpointInfo.qos_profile``)."""
        return cls(
            depth=qos.depth, history=qos.history.name.lower(),
            reliability=qos.reliability.name.lower(), durability=qos.durability.name.lower(),
            deadline_ns=qos.deadline.nanoseconds, lifespan_ns=qos.lifespan.nanoseconds,
            liveliness=qos.liveliness.name.lower(),
            liveliness_lease_duration_ns=qos.liveliness_lease_duration.nanoseconds,
            avoid_ros_namespace_conventions=qos.avoid_ros_namespace_conventions)

    def to_dict(self) -> dict:
        """The profile as one entry of ``offered_qos_profiles`` (version 9)."""
        return {
            "history": self.history, "depth": self.depth, "reliability": self.reliability,
            "durability": self.durability, "deadline": _duration(self.deadline_ns),
            "lifespan": _duration(self.lifespan_ns), "liveliness": self.liveliness,
            "liveliness_lease_duration": _duration(self.liveliness_lease_duration_ns),
            "avoid_ros_namespace_conventions": self.avoid_ros_namespace_conventions,
        }


@dataclass(frozen=True)
class TopicMetadata:
    """What metadata.yaml and the MCAP channel say about one topic."""

    name: str
    type: str
    offered_qos_profiles: list  # of QosProfile.to_dict() entries
    type_description_hash: str

    def channel_metadata(self) -> dict[str, str]:
        """The MCAP channel metadata rosbag2_storage_mcap writes for the topic."""
        return {"offered_qos_profiles": dump_qos_profiles(self.offered_qos_profiles),
                "topic_type_hash": self.type_description_hash}

    @classmethod
    def from_channel(cls, topic: str, type_name: str, metadata: dict[str, str]):
        """Back from an MCAP channel's topic, schema name and metadata."""
        try:
            qos = yaml.load(metadata.get("offered_qos_profiles", "") or "[]", Loader=LOADER)
        except yaml.YAMLError as err:
            raise BagError(f"topic {topic}: channel metadata offered_qos_profiles is not valid "
                           f"YAML: {err}") from None
        return cls(name=topic, type=type_name, offered_qos_profiles=qos,
                   type_description_hash=metadata.get("topic_type_hash", ""))


def dump_qos_profiles(profiles: list) -> str:
    """QoS profiles as the YAML string of the channel metadata ``offered_qos_profiles``."""
    return _dump_profiles(json.dumps(profiles))


@functools.lru_cache(maxsize=64)
def _dump_profiles(profiles_json: str) -> str:      # a park's topics share a few profiles
    return yaml.dump(json.loads(profiles_json), Dumper=DUMPER, sort_keys=False, default_flow_style=False)


def bag_information(file_name: str, topics: list[TopicMetadata], counts: dict[str, int],
                    start_ns: int, end_ns: int) -> dict:
    """The ``rosbag2_bagfile_information`` mapping of a one-file bag.

    Parameters
    ----------
    file_name : str  the MCAP file, relative to the bag directory
    topics : list of TopicMetadata  in channel order
    counts : dict  topic -> messages in the file
    start_ns, end_ns : int  first and last log time of the messages [ns] (ignored if none)
    """
    total = sum(counts.get(t.name, 0) for t in topics)
    start = {"nanoseconds_since_epoch": start_ns if total else INFINITE_NS}
    duration = {"nanoseconds": end_ns - start_ns if total else 0}
    return {
        "version": VERSION,
        "storage_identifier": STORAGE_IDENTIFIER,
        "duration": duration,
        "starting_time": start,
        "message_count": total,
        "topics_with_message_count": [
            {"topic_metadata": {"name": t.name, "type": t.type,
                                "serialization_format": SERIALIZATION_FORMAT,
                                "offered_qos_profiles": t.offered_qos_profiles,
                                "type_description_hash": t.type_description_hash},
             "message_count": counts.get(t.name, 0)}
            for t in topics],
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [file_name],
        "files": [{"path": file_name, "starting_time": dict(start),
                   "duration": dict(duration), "message_count": total}],
        "custom_data": None,
        "ros_distro": ROS_DISTRO,
    }


def dump_information(information: dict) -> str:
    """The YAML text of a ``rosbag2_bagfile_information`` mapping (no top-level key)."""
    return yaml.dump(information, Dumper=DUMPER, sort_keys=False, default_flow_style=False)


def write_metadata(bag_dir: Path, information: dict) -> None:
    """Write ``bag_dir/metadata.yaml`` atomically (a reader never sees half a file)."""
    path = Path(bag_dir) / METADATA_FILE
    temporary = path.with_name(f".{METADATA_FILE}.tmp")
    text = dump_information({"rosbag2_bagfile_information": information})
    try:
        temporary.write_text(text, encoding="utf-8")
        os.replace(temporary, path)
    except OSError as err:
        raise BagError(f"{path}: cannot write: {err.strerror}") from None


def read_metadata(bag_dir: Path) -> dict:
    """The ``rosbag2_bagfile_information`` mapping of ``bag_dir/metadata.yaml``."""
    bag_dir = Path(bag_dir)
    path = bag_dir / METADATA_FILE
    if not bag_dir.is_dir():
        raise BagError(f"{bag_dir}: no such bag directory")
    try:
        document = yaml.load(path.read_text(encoding="utf-8"), Loader=LOADER)
    except FileNotFoundError:
        raise BagError(f"{path}: does not exist (not a bag directory, or a recording that "
                       f"never started; `wind-emulator reindex {bag_dir}` rebuilds it from "
                       f"the MCAP file)") from None
    except OSError as err:
        raise BagError(f"{path}: cannot read: {err.strerror}") from None
    except yaml.YAMLError as err:
        raise BagError(f"{path}: not valid YAML: {err}") from None
    information = document.get("rosbag2_bagfile_information") \
        if isinstance(document, dict) else None
    if not isinstance(information, dict):
        raise BagError(f"{path}: has no rosbag2_bagfile_information mapping")
    return information
