"""Bags from BagWriter open in independent readers; reindex and info (docs/architecture.md section 6).

Independent checks: rosbags (its own MCAP parser, types registered from the bag's own schema
text, its own RIHS01 hash of those types against metadata.yaml), mcap_ros2's decoder, and the
mcap library's SeekingReader (summary, CRCs) and StreamReader (record by record). Decoded
fields are compared with the populated samples (roundtrip_samples.py), never raw bytes.
"""
import collections
import os
import select
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from mcap.records import Channel, Message
from mcap.stream_reader import StreamReader
from rclpy.duration import Duration, Infinite
from rclpy.qos import (
    DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile, ReliabilityPolicy,
)
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosgraph_msgs.msg import Clock

import roundtrip_samples as samples
from wind_emulator.bag.cdr import length_function
from wind_emulator.bag.errors import BagError
from wind_emulator.bag.metadata import INFINITE_NS, QosProfile
from wind_emulator.bag.reader import BagReader
from wind_emulator.bag.mcap_file import has_footer
from wind_emulator.bag.reindex import reindex
from wind_emulator.bag.schemas import message_definition
from wind_emulator.bag.writer import BagWriter, message_type_name

with warnings.catch_warnings():
    # mcap_ros2.reader warns on import that it is deprecated (in favour of make_reader with
    # mcap_ros2.decoder.DecoderFactory, which BagReader uses); it is still what users call
    warnings.simplefilter("ignore", DeprecationWarning)
    from mcap_ros2.reader import read_ros2_messages

TEST_DIR = Path(__file__).resolve().parent
WIND_EMULATOR = Path(sys.executable).parent / "wind-emulator"
SCENARIO_YAML = "name: example_1\nstep_s: 0.004\nevents: []\n"
PARAMETERS = {"step_s": 0.004, "devices": {"wt01": {"n_turbines": 1, "rated_mva": 2.0}}}
PER_TOPIC = 3  # messages written on each topic


def metadata_of(bag_dir: Path) -> dict:
    return yaml.safe_load((bag_dir / "metadata.yaml").read_text())["rosbag2_bagfile_information"]


def topic_counts(info: dict) -> dict[str, int]:
    return {t["topic_metadata"]["name"]: t["message_count"]
            for t in info["topics_with_message_count"]}


def rosbags_messages(bag_dir: Path) -> dict[str, list]:
    """topic -> decoded messages, by rosbags with types registered from the bag's schemas."""
    typestore = get_typestore(Stores.EMPTY)
    decoded = collections.defaultdict(list)
    with Reader(bag_dir) as reader:
        for connection in reader.connections:
            typestore.register(get_types_from_msg(connection.msgdef.data, connection.msgtype))
            assert typestore.hash_rihs01(connection.msgtype) == connection.digest, \
                connection.topic
        for connection, _, raw in reader.messages():
            decoded[connection.topic].append(typestore.deserialize_cdr(raw, connection.msgtype))
    return decoded


def mcap_ros2_messages(mcap_path: Path) -> dict[str, list]:
    """topic -> decoded messages, by mcap_ros2."""
    decoded = collections.defaultdict(list)
    for message in read_ros2_messages(str(mcap_path)):
        decoded[message.channel.topic].append(message.ros_msg)
    return decoded


def summary_counts(mcap_path: Path) -> dict[str, int]:
    """topic -> message count from the summary's statistics (mcap SeekingReader, CRCs on)."""
    with mcap_path.open("rb") as stream:
        summary = make_reader(stream, validate_crcs=True).get_summary()
    return {summary.channels[cid].topic: n
            for cid, n in summary.statistics.channel_message_counts.items()}


def stream_counts(mcap_path: Path) -> dict[str, int]:
    """topic -> messages in the complete chunks, read record by record by mcap's StreamReader
    up to the first record it cannot read (the cut-short tail of a killed writer)."""
    topics, counts = {}, collections.Counter()
    with mcap_path.open("rb") as stream:
        try:
            for record in StreamReader(stream, validate_crcs=True).records:
                if isinstance(record, Channel):
                    topics[record.id] = record.topic
                    counts[record.topic] += 0
                elif isinstance(record, Message):
                    counts[topics[record.channel_id]] += 1
        except Exception:  # noqa: BLE001 - any failure marks the incomplete tail
            pass
    return dict(counts)


def message_types() -> list[tuple[str, str, type]]:
    """(topic, type, rclpy class): every wind_emulator_interfaces message, and /clock."""
    result = [(f"/sample/{name}", f"{samples.PACKAGE}/msg/{name}",
               samples.interface_class(f"{samples.PACKAGE}/msg/{name}"))
              for name in samples.MESSAGE_TYPES]
    return result + [("/clock", "rosgraph_msgs/msg/Clock", Clock)]


@pytest.fixture
def sample_bag(tmp_path):
    """A closed bag with PER_TOPIC populated messages of every type; returns (dir, expected)
    with expected = topic -> (rclpy class, messages written)."""
    bag_dir = tmp_path / "every_type"
    expected = {}
    with BagWriter(bag_dir, SCENARIO_YAML, PARAMETERS, {"git_commit": "abc123"}) as writer:
        for i, (topic, type_name, cls) in enumerate(message_types()):
            writer.add_topic(topic, type_name, [QosProfile(depth=10 + i)])
            # the last message is a default one: empty sequences, where rmw_serialize's
            # buffer runs past the CDR data (see wind_emulator/bag/cdr.py)
            expected[topic] = (cls, [samples.populate(cls, 100 * i + j)
                                     for j in range(PER_TOPIC - 1)] + [cls()])
        for j in range(PER_TOPIC):
            for i, (topic, (cls, messages)) in enumerate(expected.items()):
                t_ns = 1_700_000_000_000_000_000 + 4_000_000 * j + i
                if cls is Clock:
                    writer.write_raw(topic, serialize_message(messages[j]), t_ns)
                else:
                    writer.write(topic, messages[j], t_ns)
    return bag_dir, expected


def assert_decoded_equal(decoded: dict[str, list], expected: dict) -> None:
    assert sorted(decoded) == sorted(expected)
    for topic, (cls, messages) in expected.items():
        assert [samples.plain(m, cls) for m in decoded[topic]] == \
            [samples.plain(m, cls) for m in messages], topic


def test_every_type_opens_in_rosbags_with_the_values_written(sample_bag):
    bag_dir, expected = sample_bag
    assert_decoded_equal(rosbags_messages(bag_dir), expected)


def test_every_type_opens_in_mcap_ros2_with_the_values_written(sample_bag):
    bag_dir, expected = sample_bag
    assert_decoded_equal(mcap_ros2_messages(bag_dir / "every_type_0.mcap"), expected)
    decoded = collections.defaultdict(list)
    for message in BagReader(bag_dir).messages():
        decoded[message.topic].append(message.message)
    assert_decoded_equal(decoded, expected)


def test_metadata_counts_equal_the_file(sample_bag):
    bag_dir, expected = sample_bag
    info = metadata_of(bag_dir)
    mcap_path = bag_dir / "every_type_0.mcap"
    assert topic_counts(info) == summary_counts(mcap_path) == stream_counts(mcap_path) == \
        {topic: PER_TOPIC for topic in expected}
    assert info["message_count"] == PER_TOPIC * len(expected)
    assert info["files"] == [{"path": mcap_path.name, "message_count": info["message_count"],
                              "starting_time": info["starting_time"],
                              "duration": info["duration"]}]
    assert info["starting_time"]["nanoseconds_since_epoch"] == 1_700_000_000_000_000_000
    assert info["duration"]["nanoseconds"] == 4_000_000 * (PER_TOPIC - 1) + len(expected) - 1
    assert (info["version"], info["storage_identifier"], info["ros_distro"],
            info["relative_file_paths"]) == (9, "mcap", "jazzy", [mcap_path.name])


def test_mcap_layout_is_rosbag2s(sample_bag):
    bag_dir, _ = sample_bag
    info = metadata_of(bag_dir)
    qos = {t["topic_metadata"]["name"]: t["topic_metadata"]["offered_qos_profiles"]
           for t in info["topics_with_message_count"]}
    with (bag_dir / "every_type_0.mcap").open("rb") as stream:
        reader = make_reader(stream, validate_crcs=True)
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
        records = {m.name: m.metadata for m in reader.iter_metadata()}
    for channel in summary.channels.values():
        schema = summary.schemas[channel.schema_id]
        assert (channel.message_encoding, schema.encoding) == ("cdr", "ros2msg")
        fields = samples.interface_class(schema.name).get_fields_and_field_types()
        nested = {"builtin_interfaces/Time"} if "builtin_interfaces/Time" in fields.values() else set()
        if "std_msgs/Header" in fields.values():             # a Header holds a Time
            nested |= {"std_msgs/Header", "builtin_interfaces/Time"}
        sections = schema.data.decode().split(f"{'=' * 80}\nMSG: ")[1:]
        assert {section.split("\n", 1)[0] for section in sections} == nested, schema.name
        assert yaml.safe_load(channel.metadata["offered_qos_profiles"]) == qos[channel.topic]
        assert channel.metadata["topic_type_hash"].startswith("RIHS01_")
    assert qos["/clock"][0]["deadline"] == {"sec": 9223372036, "nsec": 854775807}
    assert yaml.safe_load(records["rosbag2"]["serialized_metadata"]) == info
    assert records["rosbag2"]["ROS_DISTRO"] == "jazzy"
    assert records["wind_emulator"]["scenario_yaml"] == SCENARIO_YAML


def test_run_record_is_read_back(sample_bag):
    bag_dir, _ = sample_bag
    record = BagReader(bag_dir).run_record()
    assert record["scenario_yaml"] == SCENARIO_YAML
    assert record["parameters"] == PARAMETERS
    assert record["scenario_name"] == "example_1"
    assert record["git_commit"] == "abc123"


def test_reindex_of_a_closed_bag_rebuilds_metadata_exactly(sample_bag):
    bag_dir, _ = sample_bag
    written = metadata_of(bag_dir)
    mcap_bytes = (bag_dir / "every_type_0.mcap").read_bytes()
    (bag_dir / "metadata.yaml").unlink()
    result = reindex(bag_dir)
    assert not result.repaired
    assert metadata_of(bag_dir) == result.information == written
    assert (bag_dir / "every_type_0.mcap").read_bytes() == mcap_bytes


def test_info_lists_topics_counts_and_scenario(sample_bag):
    bag_dir, expected = sample_bag
    done = subprocess.run([str(WIND_EMULATOR), "info", str(bag_dir)], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    for topic, (cls, _) in expected.items():
        type_name = f"{cls.__module__.split('.')[0]}/msg/{cls.__name__}"
        assert f"Topic: {topic} | Type: {type_name} | Count: {PER_TOPIC} |" in done.stdout
    assert f"Messages:          {PER_TOPIC * len(expected)}\n" in done.stdout
    assert "Scenario:          example_1\n" in done.stdout
    assert "Storage id:        mcap\n" in done.stdout
    assert "Warning" not in done.stdout


def test_empty_bag_opens(tmp_path):
    bag_dir = tmp_path / "empty"
    with BagWriter(bag_dir) as writer:
        writer.add_topic("/clock", "rosgraph_msgs/msg/Clock")
    info = metadata_of(bag_dir)
    assert info["message_count"] == 0
    assert info["starting_time"]["nanoseconds_since_epoch"] == INFINITE_NS
    assert topic_counts(info) == {"/clock": 0}
    assert rosbags_messages(bag_dir) == {}
    assert reindex(bag_dir).information == info


def _read_reports(stream, timeout_s: float) -> str:
    ready, _, _ = select.select([stream], [], [], timeout_s)
    return stream.readline() if ready else ""


def test_killed_writer_leaves_a_bag_that_reindex_makes_exact(tmp_path):
    bag_dir = tmp_path / "killed"
    child = subprocess.Popen([sys.executable, str(TEST_DIR / "bag_kill_writer.py"),
                              str(bag_dir), "4096"], stdout=subprocess.PIPE, text=True)
    try:
        assert _read_reports(child.stdout, 60).strip() == "started"
        time.sleep(1.5)
        os.kill(child.pid, signal.SIGKILL)
        child.wait(timeout=10)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    reports = [(int(n), float(t)) for n, t in
               (line.split() for line in child.stdout.read().splitlines())]
    mcap_path = bag_dir / "killed_0.mcap"
    assert not has_footer(mcap_path)

    # metadata.yaml is at most about a second behind (interval 1 s, plus VM stalls)
    before = metadata_of(bag_dir)
    assert before["message_count"] > 0
    t_last = reports[-1][1]
    t_behind = next((t for n, t in reports if n >= before["message_count"]), t_last)
    assert t_last - t_behind <= 1.0 + 0.5
    assert sum(topic_counts(before).values()) == before["message_count"]

    info = subprocess.run([str(WIND_EMULATOR), "info", str(bag_dir)], capture_output=True,
                          text=True, timeout=60)
    assert info.returncode == 0, info.stderr
    assert "has no summary" in info.stdout and "Scenario:          killed" in info.stdout

    flushed = stream_counts(mcap_path)
    done = subprocess.run([str(WIND_EMULATOR), "reindex", str(bag_dir)], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "Repaired" in done.stdout

    after = metadata_of(bag_dir)
    assert topic_counts(after) == flushed == summary_counts(mcap_path)
    assert topic_counts(before).keys() <= topic_counts(after).keys()
    assert all(topic_counts(after)[topic] >= n for topic, n in topic_counts(before).items())
    by_rosbags = rosbags_messages(bag_dir)
    by_mcap_ros2 = mcap_ros2_messages(mcap_path)
    for topic, count in topic_counts(after).items():
        index = (lambda m: m.clock.sec) if topic == "/clock" else (lambda m: m.step)
        assert [index(m) for m in by_rosbags[topic]] == list(range(count)), topic
        assert [index(m) for m in by_mcap_ros2[topic]] == list(range(count)), topic
    assert BagReader(bag_dir).run_record()["scenario_name"] == "killed"


@pytest.mark.parametrize("fraction", [0.0, 0.1, 0.25, 0.5, 0.75, 0.9, 0.999])
def test_reindex_repairs_a_file_cut_anywhere(tmp_path, fraction):
    """A file cut mid-record (as a crash inside a write would leave it): reindex keeps exactly
    the messages of the complete chunks, as mcap's StreamReader counts them, and both readers
    then open it, with each topic's first messages."""
    bag_dir = tmp_path / "cut"
    expected = {}
    with BagWriter(bag_dir, SCENARIO_YAML, chunk_size=1024) as writer:
        for i, (topic, type_name, cls) in enumerate(message_types()):
            writer.add_topic(topic, type_name)
            expected[topic] = (cls, [samples.populate(cls, 100 * i + j) for j in range(20)])
        for j in range(20):
            for topic, (_, messages) in expected.items():
                writer.write(topic, messages[j], 1000 * j)
    mcap_path = bag_dir / "cut_0.mcap"
    data = mcap_path.read_bytes()
    mcap_path.write_bytes(data[:max(13, int(fraction * len(data)))])
    flushed = stream_counts(mcap_path)
    result = reindex(bag_dir)
    assert result.repaired
    assert topic_counts(metadata_of(bag_dir)) == flushed == summary_counts(mcap_path)
    kept = {topic: (cls, messages[:flushed[topic]]) for topic, (cls, messages)
            in expected.items() if topic in flushed}
    assert_decoded_equal(rosbags_messages(bag_dir), {t: v for t, v in kept.items() if v[1]})
    assert_decoded_equal(mcap_ros2_messages(mcap_path), {t: v for t, v in kept.items() if v[1]})


@pytest.mark.parametrize("cut", ["inside the first index", "after one index", "inside the second index"])
def test_reindex_rewrites_the_message_indexes_of_a_last_chunk_cut_among_them(tmp_path, cut):
    """A file cut among the MessageIndex records that follow its last chunk (one index per
    channel; 0.5 of the parametrized file above fell inside the first one in 2 runs of 10, and
    rosbags, which reads a chunk through its indexes, missed the whole chunk): the repaired file's
    last chunk has an index for every channel in it again, so that rosbags gets every message of
    it, as mcap's StreamReader does."""
    from mcap.records import Chunk, MessageIndex
    from mcap.stream_reader import StreamReader

    bag_dir = tmp_path / "cut"
    expected = {}
    with BagWriter(bag_dir, SCENARIO_YAML, chunk_size=1 << 20) as writer:      # one chunk: the last
        for i, (topic, type_name, cls) in enumerate(message_types()):
            writer.add_topic(topic, type_name)
            expected[topic] = (cls, [samples.populate(cls, 100 * i + j) for j in range(5)])
        for j in range(5):
            for topic, (_, messages) in expected.items():
                writer.write(topic, messages[j], 1000 * j)
    mcap_path = bag_dir / "cut_0.mcap"
    data = mcap_path.read_bytes()
    indexes, position = [], 8
    with mcap_path.open("rb") as f:
        reader = StreamReader(f, skip_magic=False, emit_chunks=True)
        for record in reader.records:
            if isinstance(record, (Chunk, MessageIndex)):
                indexes.append((type(record), f.tell()))
    ends = [end for kind, end in indexes if kind is MessageIndex]
    assert len(ends) == len(expected) >= 3, "one chunk with an index per channel"
    mcap_path.write_bytes(data[:{"inside the first index": ends[0] - 3, "after one index": ends[0],
                                 "inside the second index": ends[1] - 3}[cut]])
    assert stream_counts(mcap_path) == {topic: 5 for topic in expected}
    reindex(bag_dir)
    assert topic_counts(metadata_of(bag_dir)) == {topic: 5 for topic in expected} == summary_counts(mcap_path)
    assert_decoded_equal(rosbags_messages(bag_dir), expected)
    assert_decoded_equal(mcap_ros2_messages(mcap_path), expected)


def _standard_messages() -> list:
    """Messages of standard types with nested sequences, fixed arrays and strings."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from geometry_msgs.msg import Point32, PolygonStamped
    from sensor_msgs.msg import CameraInfo

    polygon = PolygonStamped()
    polygon.header.frame_id = "map"
    polygon.polygon.points = [Point32(x=1.0, y=2.0, z=3.0), Point32(x=-1.0)]
    camera = CameraInfo(distortion_model="plumb_bob", d=[0.1, 0.2], height=480)
    camera.k[0] = 500.0
    diagnostics = DiagnosticArray(status=[
        DiagnosticStatus(level=b"\x01", name="a", values=[KeyValue(key="k", value="vv")]),
        DiagnosticStatus(name="bc", values=[])])
    return [polygon, PolygonStamped(), camera, CameraInfo(), diagnostics, DiagnosticArray()]


@pytest.mark.parametrize("message", [
    *[samples.interface_class(f"{samples.PACKAGE}/msg/{n}")() for n in samples.MESSAGE_TYPES],
    *[samples.sample_message(n) for n in samples.MESSAGE_TYPES], *_standard_messages()],
    ids=lambda m: type(m).__name__)
def test_cdr_length_matches_rosbags_serializer(message):
    """length_function cuts rclpy's buffer to the CDR length rosbags' serializer produces."""
    type_name = message_type_name(message)
    cdr = serialize_message(message)
    length = length_function(type_name)(cdr)
    typestore = get_typestore(Stores.EMPTY)
    typestore.register(get_types_from_msg(message_definition(type_name), type_name))
    reference = typestore.serialize_cdr(typestore.deserialize_cdr(cdr[:length], type_name),
                                        type_name)
    assert length == len(reference) <= len(cdr)
    assert deserialize_message(cdr[:length], type(message)) == message



def test_writer_refuses_an_existing_bag(tmp_path):
    bag_dir = tmp_path / "taken"
    bag_dir.mkdir()
    (bag_dir / "metadata.yaml").write_text("")
    with pytest.raises(BagError, match=r"taken: already exists and is not an empty directory"):
        BagWriter(bag_dir)


def test_writer_errors_name_the_topic(tmp_path):
    with BagWriter(tmp_path / "bag") as writer:
        writer.add_topic("/clock", "rosgraph_msgs/msg/Clock")
        with pytest.raises(BagError, match=r"topic /nowhere: not added to .*call add_topic"):
            writer.write_raw("/nowhere", b"", 0)
        with pytest.raises(BagError, match=r"topic /clock: message of type "
                                           r"wind_emulator_interfaces/msg/DeviceInfo, but"):
            writer.write("/clock", samples.sample_message("DeviceInfo"), 0)
        with pytest.raises(BagError, match=r"topic /clock: already added with type "
                                           r"rosgraph_msgs/msg/Clock"):
            writer.add_topic("/clock", "wind_emulator_interfaces/msg/DeviceInfo")
        with pytest.raises(BagError, match=r"package 'no_such_pkg' is not in the ament index"):
            writer.add_topic("/x", "no_such_pkg/msg/X")
        with pytest.raises(BagError, match=r"times must be integers in \[0, 2\*\*64\)"):
            writer.write("/clock", Clock(), -1)
    with pytest.raises(BagError, match=r"bag: bag is closed; cannot write on /clock"):
        writer.write("/clock", Clock(), 0)


def test_qos_from_rclpy_is_rosbag2s_version_9_form():
    """Policy names as rmw's *_to_str give them; infinite = RMW_DURATION_INFINITE."""
    profile = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5,
                         reliability=ReliabilityPolicy.BEST_EFFORT,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL, deadline=Infinite,
                         lifespan=Duration(seconds=1, nanoseconds=500_000_000),
                         liveliness=LivelinessPolicy.AUTOMATIC,
                         liveliness_lease_duration=Infinite)
    infinite = {"sec": 9223372036, "nsec": 854775807}
    assert QosProfile.from_rclpy(profile).to_dict() == {
        "history": "keep_last", "depth": 5, "reliability": "best_effort",
        "durability": "transient_local", "deadline": infinite,
        "lifespan": {"sec": 1, "nsec": 500_000_000}, "liveliness": "automatic",
        "liveliness_lease_duration": infinite, "avoid_ros_namespace_conventions": False}


@pytest.mark.parametrize("command", ["info", "reindex"])
def test_commands_say_which_path_is_wrong(tmp_path, command):
    missing = subprocess.run([str(WIND_EMULATOR), command, str(tmp_path / "absent")],
                             capture_output=True, text=True, timeout=60)
    assert missing.returncode == 1
    assert f"{tmp_path / 'absent'}: no such bag directory" in missing.stderr
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "bad_0.mcap").write_bytes(b"not an mcap file")
    (bad / "metadata.yaml").write_text("rosbag2_bagfile_information: {}\n")
    broken = subprocess.run([str(WIND_EMULATOR), command, str(bad)], capture_output=True,
                            text=True, timeout=60)
    assert broken.returncode == 1
    expected = ("metadata.yaml: missing or malformed entry" if command == "info"
                else "bad_0.mcap: not an MCAP file")
    assert expected in broken.stderr


def test_info_without_metadata_names_the_file(tmp_path):
    done = subprocess.run([str(WIND_EMULATOR), "info", str(tmp_path)], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 1
    assert f"{tmp_path / 'metadata.yaml'}: does not exist" in done.stderr
