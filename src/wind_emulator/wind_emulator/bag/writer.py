"""The bag writer used by everything that records (docs/architecture.md section 6).

A bag is a rosbag2 directory ``DIR/`` holding ``DIR/<name>_0.mcap`` (name = basename of DIR)
and ``DIR/metadata.yaml``. The MCAP file, written with ``mcap.writer.Writer``, has header profile
``ros2``; one schema per message type (``pkg/msg/Type``, encoding ``ros2msg``, full definition
text) and one channel per topic (message encoding ``cdr``, metadata ``offered_qos_profiles`` and
``topic_type_hash``), as rosbag2_storage_mcap writes them; zstd chunks with a CRC. Two kinds of
metadata records:

- ``wind_emulator`` (written first): how the run was made, keys ``scenario_yaml``,
  ``parameters_yaml`` (the resolved parameters as YAML), ``scenario_name`` (the scenario's
  ``name``, top-level or under ``scenario:``, if any) and whatever else the caller passes;
- ``rosbag2``: keys ``serialized_metadata`` (the metadata.yaml mapping) and ``ROS_DISTRO``,
  written at the start and again at ``close()``, as rosbag2 does.

A killed run leaves a readable bag: the file is a ``mcap_file.DurableFile``, so chunks reach the
file as they fill, and about once a second (wall clock, checked on every write) the chunk in
progress is written too and ``metadata.yaml`` is rewritten, so its counts are those of the file
and at most about a second old. ``close()`` writes the summary, the index and the final
metadata.yaml; ``wind-emulator reindex`` gives a killed run's file its summary.

A full disk (or any write error) never leaves a torn bag: the failed write is cut off the file,
the chunk in progress is dropped (its messages counted as lost), and the writer gives back a
reserve it took at the start (``.reserve`` in the bag directory, RESERVE_BYTES) so that the
metadata.yaml, an end record, the summary and the footer still fit; then ``failure`` says what
happened and every later write raises BagError with that text. ``close()`` finishes the bag
(``mcap_file.finish_in_place``: the summary of what the file holds).
"""
import os
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import yaml
from mcap.records import Message, Metadata
from mcap.writer import CompressionType, Writer
from rclpy.serialization import serialize_message

from .cdr import length_function
from .errors import BagError
from .mcap_file import DEFAULT_CHUNK_SIZE, LIBRARY, DurableFile, McapScanner, MessageTally, encode, finish_in_place
from .metadata import (
    DUMPER, ROS_DISTRO, ROSBAG2_RECORD, RUN_RECORD, SERIALIZATION_FORMAT, QosProfile, TopicMetadata,
    bag_information, dump_information, write_metadata,
)
from .schemas import message_definition, split_type_name, topic_type_hash


TOPICS_PER_INTERVAL = 200
#: disk space held back for closing a bag when the disk fills [bytes]: metadata.yaml, the end record,
#: and a summary of about 100 bytes per chunk and per topic (4 MiB: over 10,000 topics or 10 GB of chunks)
RESERVE_BYTES = 4 << 20
RESERVE_FILE = ".reserve"


def message_type_name(message) -> str:
    """``pkg/msg/Type`` of an rclpy message object."""
    cls = type(message)
    package, kind = cls.__module__.split(".")[:2]
    return f"{package}/{kind}/{cls.__name__}"


def run_record(scenario_yaml: str, parameters: dict | None, extra: dict | None) -> dict:
    """String mapping of the ``wind_emulator`` metadata record."""
    record = {"scenario_yaml": scenario_yaml,
              "parameters_yaml": yaml.dump(parameters or {}, Dumper=DUMPER, sort_keys=False)}
    try:
        scenario = yaml.safe_load(scenario_yaml) if scenario_yaml else None
    except yaml.YAMLError as err:
        raise BagError(f"scenario_yaml is not valid YAML: {err}") from None
    if isinstance(scenario, dict) and isinstance(scenario.get("scenario"), dict):
        scenario = scenario["scenario"]          # a scenario file: `scenario: {name: ...}`
    if isinstance(scenario, dict) and "name" in scenario:
        record["scenario_name"] = str(scenario["name"])
    for key, value in (extra or {}).items():
        if key in record or not isinstance(value, str):
            raise BagError(f"run record: extra key {key!r} (value {value!r}) must be a new "
                           f"key with a string value; taken keys: {sorted(record)}")
        record[key] = value
    return record


class BagWriter:
    """Write a bag directory; use as a context manager or call ``close()``. Not thread-safe:
    call it from one thread (e.g. the recorder's executor).

    Parameters
    ----------
    bag_dir : path  directory to create; it must not exist or be empty
    scenario_yaml : str  text of the scenario file the run was made from
    parameters : dict  the run's resolved parameters (stored as YAML)
    extra : dict of str  more keys of the ``wind_emulator`` record
    chunk_size : int  uncompressed chunk size at which a chunk is written [bytes]
    metadata_interval_s : float  wall-clock period of flushing the chunk in progress and
        rewriting metadata.yaml [s] (per TOPICS_PER_INTERVAL topics, for bags with more)
    """

    def __init__(self, bag_dir, scenario_yaml: str = "", parameters: dict | None = None,
                 extra: dict | None = None, *, chunk_size: int = DEFAULT_CHUNK_SIZE,
                 metadata_interval_s: float = 1.0, reserve_bytes: int = RESERVE_BYTES):
        self.bag_dir = Path(bag_dir)
        if self.bag_dir.exists() and (not self.bag_dir.is_dir() or any(self.bag_dir.iterdir())):
            raise BagError(f"{self.bag_dir}: already exists and is not an empty directory; "
                           f"a bag is never overwritten")
        record = run_record(scenario_yaml, parameters, extra)
        try:
            self.bag_dir.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise BagError(f"{self.bag_dir}: cannot create bag directory: {err.strerror}") \
                from None
        self.file_name = f"{self.bag_dir.resolve().name}_0.mcap"
        self.path = self.bag_dir / self.file_name
        self._file = DurableFile(self.path)
        self._writer = Writer(self._file, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        self._writer.start(profile="ros2", library=LIBRARY)
        self._writer.add_metadata(RUN_RECORD, record)
        self._topics: dict[str, TopicMetadata] = {}
        self._channel_ids: dict[str, int] = {}
        self._schema_ids: dict[str, int] = {}
        self._serializers: dict[str, tuple] = {}  # topic -> (message class, CDR length)
        self._counts: dict[int, int] = {}         # channel id -> messages in the bag (or in the chunk in progress)
        self._time_range = (0, 0)                 # (first, last) log time of those messages [ns]
        self._interval_s = metadata_interval_s
        self._next_metadata_s = time.monotonic() + metadata_interval_s
        self._closed = False
        self.failure = None          #: why writing stopped (a full disk), else None
        self.lost_messages = 0       #: messages given to the writer that a write failure dropped
        self._reserve = self.bag_dir / RESERVE_FILE
        self._take_reserve(reserve_bytes)
        self._writer.add_metadata(ROSBAG2_RECORD, self._rosbag2_record())
        write_metadata(self.bag_dir, self._information())

    def topic_message_counts(self) -> dict:
        """topic -> messages in the bag: after a write failure, those the file holds (counted in it,
        and once closed counted again in the finished file)."""
        return {topic: self._counts.get(cid, 0) for topic, cid in self._channel_ids.items()}

    @property
    def message_count(self) -> int:
        """Messages in the bag (written or in the chunk in progress; those a write failure dropped not counted)."""
        return sum(self._counts.values())

    def _take_reserve(self, size: int) -> None:
        if size <= 0:
            return
        try:
            fd = os.open(self._reserve, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
            try:
                os.posix_fallocate(fd, 0, size)
            finally:
                os.close(fd)
        except OSError as err:
            self._reserve.unlink(missing_ok=True)
            raise BagError(f"{self.bag_dir}: no room for the {size} bytes held back to close the bag "
                           f"on a full disk ({err.strerror})") from None

    def _write_failed(self, err: Exception):
        """A write found no room (or failed): the file ends with its last whole record; drop the
        chunk in progress, give the reserve back, write metadata.yaml of what the file holds, and
        raise BagError saying so."""
        reason = getattr(err, "strerror", None) or str(err)
        if self.failure is None:
            self._reserve.unlink(missing_ok=True)
            given = self.message_count
            self._count_file()
            dropped = given - self.message_count
            self.lost_messages += dropped
            self.failure = (f"{self.bag_dir}: cannot write ({reason}); recording stopped: the bag holds the "
                            f"{self.message_count} messages written before, the {dropped} of the chunk "
                            f"in progress are lost")
            try:
                write_metadata(self.bag_dir, self._information())
            except BagError:
                pass
        raise BagError(self.failure)

    def _count_file(self) -> None:
        """Counts and time range from the messages the file holds."""
        tally = MessageTally()
        for record in McapScanner(self.path).records():
            if isinstance(record, Message):
                tally.add(record)
        self._counts = {cid: tally.counts.get(cid, 0) for cid in self._counts}
        self._time_range = (tally.first_ns or 0, tally.last_ns)

    def _refuse_if_failed(self):
        if self.failure is not None:
            self.lost_messages += 1
            raise BagError(self.failure)

    def __enter__(self) -> "BagWriter":
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()

    def add_topic(self, name: str, type_name: str, qos_profiles: Sequence = ()) -> None:
        """Declare a topic before writing on it.

        Parameters
        ----------
        name : str  topic, e.g. ``/park/wt01/state``
        type_name : str  ``pkg/msg/Type``
        qos_profiles : sequence of QosProfile or rclpy.qos.QoSProfile
            profiles offered by the topic's publishers (empty: not known)
        """
        package, kind, type_short = split_type_name(type_name)
        type_name = f"{package}/{kind}/{type_short}"
        if name in self._topics:
            if self._topics[name].type != type_name:
                raise BagError(f"topic {name}: already added with type "
                               f"{self._topics[name].type}, not {type_name}")
            return
        profiles = [p if isinstance(p, QosProfile) else QosProfile.from_rclpy(p)
                    for p in qos_profiles]
        topic = TopicMetadata(name=name, type=type_name,
                              offered_qos_profiles=[p.to_dict() for p in profiles],
                              type_description_hash=topic_type_hash(type_name))
        if type_name not in self._schema_ids:
            self._schema_ids[type_name] = self._writer.register_schema(
                type_name, "ros2msg", message_definition(type_name).encode())
        channel_id = self._writer.register_channel(
            name, SERIALIZATION_FORMAT, self._schema_ids[type_name], topic.channel_metadata())
        self._channel_ids[name] = channel_id
        self._counts[channel_id] = 0
        self._topics[name] = topic

    def _channel(self, topic: str) -> int:
        if self._closed:
            raise BagError(f"{self.bag_dir}: bag is closed; cannot write on {topic}")
        channel_id = self._channel_ids.get(topic)
        if channel_id is None:
            raise BagError(f"topic {topic}: not added to {self.bag_dir} (call add_topic first); "
                           f"added: {sorted(self._channel_ids)}")
        return channel_id

    def _add(self, channel_id: int, log_time_ns: int, data: bytes, publish_time_ns: int) -> None:
        """One message to the chunk in progress (the chunk is written once full)."""
        if not isinstance(log_time_ns, (int, np.integer)) or not 0 <= log_time_ns < 2**64 \
                or not isinstance(publish_time_ns, (int, np.integer)) or not 0 <= publish_time_ns < 2**64:
            raise BagError(f"{self.bag_dir}: cannot write a message at log time {log_time_ns!r} ns (publish time "
                           f"{publish_time_ns!r} ns): times must be integers in [0, 2**64)")
        self._counts[channel_id] += 1
        first, last = self._time_range
        self._time_range = ((log_time_ns, log_time_ns) if self.message_count == 1
                            else (min(first, log_time_ns), max(last, log_time_ns)))
        try:
            self._writer.add_message(channel_id, int(log_time_ns), data, int(publish_time_ns))
        except OSError as err:
            self._write_failed(err)

    def write_raw(self, topic: str, cdr: bytes, log_time_ns: int,
                  publish_time_ns: int | None = None) -> None:
        """Write one CDR-serialized message (e.g. from a ``raw=True`` subscription).

        log_time_ns is the receive (or sim) time [ns]; publish_time_ns defaults to it.
        """
        channel_id = self._channel(topic)
        self._refuse_if_failed()
        self._add(channel_id, log_time_ns, cdr, log_time_ns if publish_time_ns is None else publish_time_ns)
        if time.monotonic() >= self._next_metadata_s:
            self.flush_metadata()

    def write(self, topic: str, message, log_time_ns: int,
              publish_time_ns: int | None = None) -> None:
        """Serialize an rclpy message (``rclpy.serialization``) and write it.

        The serialized bytes are cut to their exact CDR length (see cdr.py: rmw_serialize
        may return uninitialised bytes past the end).
        """
        cls, length = self._serializers.get(topic, (None, None))
        if cls is not type(message):
            length = self._serializer_for(topic, message)
        cdr = serialize_message(message)
        self.write_raw(topic, cdr[:length(cdr)], log_time_ns, publish_time_ns)

    def write_rows(self, groups: Sequence, log_time_ns) -> None:
        """Write n rows of messages at once, row r logged (and published) at log_time_ns[r].

        groups : (topics, encoders, columns) triples; encoders one cdr.RowEncoder per topic, all
        with the same `key`; columns {field path: array (n, len(topics)) or (n, len(topics),
        count)}: the values of row r for each topic. Row r holds one message per topic, in the
        order given, the prototype's bytes with those fields set (filled with numpy, row by row
        and field by field, not message by message); the file reads as if the messages had been
        written one by one in row order.
        """
        log_ns = np.ascontiguousarray(log_time_ns, dtype=np.uint64)
        n = log_ns.size
        ids = [self._channel(t) for g in groups for t in g[0]]
        encoders = [e for g in groups for e in g[1]]
        widths = np.array([e.size for e in encoders], dtype=np.int64)
        starts = np.concatenate([[0], np.cumsum(widths)[:-1]]).astype(np.int64)   # message offsets in a row
        row_bytes = int(widths.sum())
        block = np.empty((n, row_bytes), dtype=np.uint8)
        block[:] = np.concatenate([e.prototype for e in encoders])
        first = 0
        for group_topics, group_encoders, columns in groups:
            k = len(group_topics)
            payload = starts[first:first + k]
            for path, values in columns.items():
                offset, dtype, count = group_encoders[0].layout[path]
                width = np.dtype(dtype).itemsize * count
                values = np.ascontiguousarray(np.asarray(values).astype(dtype, copy=False).reshape(n, k, count))
                cols = (payload[:, None] + offset + np.arange(width)).ravel()
                block[:, cols] = values.view(np.uint8).reshape(n, k * width)
            first += k
        self._refuse_if_failed()
        data = memoryview(block.tobytes())
        spans = [(channel_id, int(a), int(a + w)) for channel_id, a, w in zip(ids, starts, widths)]
        done = 0
        try:
            for r in range(n):
                t, row = int(log_ns[r]), r * row_bytes
                for channel_id, a, b in spans:
                    self._add(channel_id, t, bytes(data[row + a:row + b]), t)
                    done += 1
        except BagError:                  # a write failed: the failed message is counted lost, and those after it
            self.lost_messages += n * len(spans) - done - 1
            raise
        if time.monotonic() >= self._next_metadata_s:
            self.flush_metadata()

    def _serializer_for(self, topic: str, message):
        """Check the message type against the topic's; returns the CDR length function."""
        expected = self._topics[topic].type if topic in self._topics else None
        if expected is None:
            raise BagError(f"topic {topic}: not added to {self.bag_dir} (call add_topic first)")
        if message_type_name(message) != expected:
            raise BagError(f"topic {topic}: message of type {message_type_name(message)}, "
                           f"but the topic was added with type {expected}")
        length = length_function(expected)
        self._serializers[topic] = (type(message), length)
        return length

    def _information(self) -> dict:
        """The ``rosbag2_bagfile_information`` of the messages counted (call after flushing the chunk)."""
        start_ns, end_ns = self._time_range
        return bag_information(
            self.file_name, list(self._topics.values()),
            {name: self._counts.get(channel_id, 0) for name, channel_id in self._channel_ids.items()},
            start_ns, end_ns)

    def _rosbag2_record(self) -> dict:
        return {"serialized_metadata": dump_information(self._information()),
                "ROS_DISTRO": ROS_DISTRO}

    def add_metadata(self, name: str, record: dict) -> None:
        """Add an MCAP metadata record (string keys and values), e.g. an end-of-run summary
        (also after a write failure: the reserve given back makes room for it)."""
        mapping = {str(k): str(v) for k, v in record.items()}
        try:
            if self.failure is None:
                self._writer.add_metadata(name, mapping)
            else:
                self._file.write(encode(Metadata(name=name, metadata=mapping)))
        except OSError as err:
            raise BagError(f"{self.bag_dir}: metadata record {name!r} not written ({err.strerror})") from None

    def flush_metadata(self) -> None:
        """Write the chunk in progress to the file and rewrite metadata.yaml to match."""
        if self.failure is None:
            try:
                self._writer.flush()
                write_metadata(self.bag_dir, self._information())
            except (OSError, BagError) as err:
                self._write_failed(err)
        # describing a bag costs a fraction of a millisecond per topic: past TOPICS_PER_INTERVAL topics the period
        # grows with their number, so that rewriting metadata.yaml stays a small part of the time
        stretch = max(1.0, len(self._topics) / TOPICS_PER_INTERVAL)
        self._next_metadata_s = time.monotonic() + self._interval_s * stretch

    def close(self) -> None:
        """Write the last chunk, the summary and the final metadata.yaml (idempotent)."""
        if self._closed:
            return
        self._closed = True
        if self.failure is None:
            try:
                self._writer.flush()
                self._writer.add_metadata(ROSBAG2_RECORD, self._rosbag2_record())
                self._writer.finish()
            except OSError as err:
                try:
                    self._write_failed(err)
                except BagError:
                    pass
        self._file.close()
        if self.failure is not None:
            self._reserve.unlink(missing_ok=True)
            try:
                statistics = finish_in_place(self.path, [(ROSBAG2_RECORD, self._rosbag2_record())])
            except OSError as err:
                raise BagError(f"{self.bag_dir}: the bag could not be closed ({err.strerror}); its messages are "
                               f"readable, `wind-emulator reindex` adds the summary") from None
            self._counts = dict(statistics.channel_message_counts)
        self._reserve.unlink(missing_ok=True)
        write_metadata(self.bag_dir, self._information())
