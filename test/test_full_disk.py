"""A full disk never leaves a torn bag (bag/writer.py) and reindex does not need a second copy's room
on it (bag/reindex.py). Each test mounts its own small tmpfs (root only: skipped otherwise)."""
import contextlib
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String

from wind_emulator.bag.errors import BagError
from wind_emulator.bag.reader import BagReader
from wind_emulator.bag.mcap_file import has_footer
from wind_emulator.bag.reindex import reindex
from wind_emulator.bag.writer import RESERVE_FILE, BagWriter

WIND_EMULATOR = Path(sys.executable).parent / "wind-emulator"
PAYLOAD = bytes(range(256)) * 16      # 4 KiB of incompressible-enough data per message


@contextlib.contextmanager
def small_disk(path: Path, size: str):
    path.mkdir(parents=True, exist_ok=True)
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root")
    res = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)], capture_output=True, text=True)
    if res.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {res.stderr.strip()}")
    try:
        yield path
    finally:
        subprocess.run(["umount", "-l", str(path)], check=False)


def clock_message(i: int) -> Clock:
    m = Clock()
    m.clock.sec, m.clock.nanosec = i, 0
    return m


def fill(writer: BagWriter) -> int:
    """Write, in turn, a 6 kB random String on /blob (it does not compress: the disk fills fast)
    and a Clock on /clock (its sec counts up), until a write fails; returns the writes tried."""
    writer.add_topic("/blob", "std_msgs/msg/String")
    writer.add_topic("/clock", "rosgraph_msgs/msg/Clock")
    tried = 0
    with pytest.raises(BagError, match="No space left on device"):
        while True:
            tried += 1
            writer.write("/blob", String(data=os.urandom(3000).hex()), tried)
            tried += 1
            writer.write("/clock", clock_message(tried // 2 - 1), tried)
    return tried


def test_a_full_disk_leaves_a_closed_bag_whose_metadata_counts_the_file(tmp_path):
    with small_disk(tmp_path / "disk", "3m") as disk:
        bag_dir = disk / "bag"
        writer = BagWriter(bag_dir, "name: full\n", {}, chunk_size=64 * 1024, reserve_bytes=512 * 1024)
        tried = fill(writer)
        assert writer.failure and "recording stopped" in writer.failure
        with pytest.raises(BagError, match="No space left on device"):   # every later write is refused
            writer.write("/clock", clock_message(0), 0)
        tried += 1
        writer.add_metadata("wind_emulator.end", {"state": "finished"})  # the reserve makes room for it
        writer.close()
        assert not (bag_dir / RESERVE_FILE).exists()
        mcap = bag_dir / "bag_0.mcap"
        assert has_footer(mcap)
        info = yaml.safe_load((bag_dir / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
        counts = {t["topic_metadata"]["name"]: t["message_count"] for t in info["topics_with_message_count"]}
        read = [m for m in BagReader(bag_dir).messages() if m.topic == "/clock"]
        assert counts["/clock"] == len(read) > 0
        assert [m.message.clock.sec for m in read] == list(range(len(read)))   # in order, no gap
        assert sum(counts.values()) + writer.lost_messages == tried             # every message accounted for
        assert writer.lost_messages > 1
        assert writer.topic_message_counts()["/clock"] == len(read)             # what the recorder's end record uses


def test_the_stage_0_steps_among_the_messages_a_cut_short_file_holds():
    """The recorder's end record after a write failure (recorder.TopicProgress.stage0_of): of the
    messages handed to the writer, the file holds the first n; steps 0, 1, 1 (stage 2: an event), 2,
    2 again, 3 hold 1, 2, 2, 3, 3, 4 distinct stage-0 steps in their first 1 ... 6."""
    from wind_emulator.nodes.recorder import TopicProgress
    p = TopicProgress()
    for step, stage in ((0, 0), (1, 0), (1, 2), (2, 0), (2, 0), (3, 0)):
        p.add(step, stage)
    assert [p.stage0_of(n) for n in range(7)] == [0, 1, 2, 2, 3, 3, 4]
    assert (p.stage0, p.last_step) == (4, 3)


def test_reindex_on_a_full_disk_says_what_it_needs_and_writes_elsewhere(tmp_path):
    with small_disk(tmp_path / "disk", "3m") as disk:
        bag_dir = disk / "bag"
        writer = BagWriter(bag_dir, "name: full\n", {}, chunk_size=64 * 1024, reserve_bytes=0)
        try:
            fill(writer)
        finally:
            writer._file.close()               # as a killed writer leaves it: no summary
        mcap = bag_dir / "bag_0.mcap"
        assert not has_footer(mcap)
        with pytest.raises(BagError, match=r"needs about [\d.]+ MiB free .* and [\d.]+ MiB are; .* --output DIR"):
            reindex(bag_dir)
        assert sorted(p.name for p in bag_dir.iterdir()) == ["bag_0.mcap", "metadata.yaml"]   # no temporary left
        out = tmp_path / "repaired"
        res = subprocess.run([str(WIND_EMULATOR), "reindex", str(bag_dir), "--output", str(out)],
                             capture_output=True, text=True, timeout=120)
        assert res.returncode == 0, res.stdout + res.stderr
        assert has_footer(out / "repaired_0.mcap") and not has_footer(mcap)
        clocks = [m.message.clock.sec for m in BagReader(out).messages() if m.topic == "/clock"]
        assert clocks == list(range(len(clocks))) and clocks
