"""Replay rate: the rate `wind-emulator replay` achieves against the one asked for.

For each bag (the committed reference bag, example 1 cut to 2 s: 969 messages on 4 topics; and
an offline bag of example 4, 21 devices, 2 s, made here with `wind-emulator simulate`) and each
requested rate, a counting subscriber in another process (raw CDR, every topic, reliable, deep
history) listens while `wind-emulator replay BAG --rate X --wait-for-subscribers 1` runs; it
stops when it has every message of the bag, or 3 s after the last one came. The table gives the
player's own figure (bag span / wall time from its first to its last message), its wall time,
and the messages the subscriber received of those published. Rate 0 is "as fast as possible".
A benchmark, not a test: run

    .venv/bin/python bench/replay_rate.py [--quick] [RATE ...]

(default rates 1 2 5 10 0) on ROS_DOMAIN_ID from the environment (default: 200 + pid % 30).
--quick (seconds): rates 10 and 0. Every command is printed before
it runs. Exit status 1 when a measurement failed (`simulate` or `replay` exited non-zero, the
counter did not start, the player's summary could not be parsed), else 0.
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from large_park import scenario_copy  # noqa: E402
from live_lockstep import show  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
WIND_EMULATOR = ROOT / ".venv" / "bin" / "wind-emulator"
REFERENCE = ROOT / "bags" / "reference" / "example1_short"
EXAMPLE4 = ROOT / "config" / "scenarios" / "example4_detailed.yaml"
PLAYER = re.compile(r"(\d+) messages on \d+ topics; bag span ([\d.e+-]+) s in ([\d.e+-]+) s wall: rate ([\d.e+inf]+)")

COUNTER = r'''
import importlib, json, sys, time
import rclpy
from rclpy.experimental import EventsExecutor
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
spec, expected = json.loads(sys.argv[1]), int(sys.argv[2])
rclpy.init()
node = rclpy.create_node("replay_rate_counter")
counts = {t: 0 for t in spec}
def count(t):
    def cb(_raw):
        counts[t] += 1
    return cb
deep = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100000, reliability=ReliabilityPolicy.RELIABLE)
for topic, type_name in spec.items():
    pkg, kind, name = type_name.split("/")
    cls = getattr(importlib.import_module(f"{pkg}.{kind}"), name)
    node.create_subscription(cls, topic, count(topic), deep, raw=True)
executor = EventsExecutor()
executor.add_node(node)
print("subscribed", flush=True)
total = lambda: sum(counts.values())
deadline, last, last_change = time.monotonic() + 300, 0, time.monotonic()
while time.monotonic() < deadline and total() < expected:
    executor.spin_once(timeout_sec=0.05)
    if total() != last:
        last, last_change = total(), time.monotonic()
    elif last and time.monotonic() - last_change > 3.0:
        break
print(json.dumps(counts), flush=True)
'''


def bag_info(bag: Path) -> tuple:
    """(topic -> type, messages) of a bag, from its metadata.yaml."""
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    return ({t["topic_metadata"]["name"]: t["topic_metadata"]["type"] for t in info["topics_with_message_count"]},
            info["message_count"])


def measure(bag: Path, rate: float, env: dict) -> dict:
    topics, messages = bag_info(bag)
    sub = subprocess.Popen([sys.executable, "-c", COUNTER, json.dumps(topics), str(messages)],
                           stdout=subprocess.PIPE, text=True, env=env, start_new_session=True)
    try:
        if sub.stdout.readline().strip() != "subscribed":
            raise RuntimeError(f"the counting subscriber did not start (exit status {sub.wait()})")
        cmd = [WIND_EMULATOR, "replay", bag, "--rate", str(rate), "--wait-for-subscribers", "1"]
        show(cmd)
        res = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, env=env, timeout=600)
        if res.returncode != 0:
            raise RuntimeError(f"replay exited with status {res.returncode}: {(res.stdout + res.stderr).strip()}")
        received = json.loads(sub.communicate(timeout=60)[0].strip().splitlines()[-1])
    finally:
        if sub.poll() is None:
            sub.kill()
            sub.wait()
    m = PLAYER.search(res.stdout)
    if not m:
        raise RuntimeError(f"no summary in the player's output: {res.stdout.strip()[-300:]}")
    published, span, wall, achieved = int(m.group(1)), float(m.group(2)), float(m.group(3)), float(m.group(4))
    return dict(published=published, received=sum(received.values()), span_s=span, wall_s=wall,
                achieved=achieved)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="rates 10 and 0 (seconds)")
    ap.add_argument("rates", type=float, nargs="*", help="requested rates (default 1 2 5 10 0; --quick 10 0)")
    args = ap.parse_args(argv)
    rates = args.rates or ([10.0, 0.0] if args.quick else [1.0, 2.0, 5.0, 10.0, 0.0])
    env = dict(os.environ)
    env.setdefault("ROS_DOMAIN_ID", str(200 + os.getpid() % 30))
    env.pop("_ROS_WHEELS_BOOTSTRAP_COMPLETE", None)
    failed = []
    with tempfile.TemporaryDirectory() as tmp:
        example4 = Path(tmp) / "example4_2s"
        scenario = scenario_copy(EXAMPLE4, Path(tmp) / "example4_2s.yaml", duration_s=2.0)
        cmd = [WIND_EMULATOR, "simulate", scenario, "--out", example4, "--no-progress"]
        show(cmd)
        made = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, env=env, timeout=600)
        if made.returncode != 0:
            print(f"FAILED: simulate exited with status {made.returncode}: {(made.stdout + made.stderr).strip()}")
            return 1
        rows = []
        for bag, label in ((REFERENCE, "example1_short (ref.)"), (example4, "example4 offline 2 s")):
            for rate in rates:
                requested = "max" if rate == 0 else f"{rate:g}"
                try:
                    r = measure(bag, rate, env)
                except (RuntimeError, subprocess.TimeoutExpired) as err:
                    failed.append(f"{label} at {requested}")
                    rows.append(f"{label:<26} {requested:>9} FAILED: {err}")
                    continue
                rows.append(f"{label:<26} {requested:>9} {r['achieved']:>9.4g} {r['wall_s']:>9.3f} "
                            f"{r['published']:>9} {r['received']:>9} {r['published'] / max(r['wall_s'], 1e-9):>9.0f}")
    print(f"\nROS_DOMAIN_ID {env['ROS_DOMAIN_ID']}; achieved = bag span / wall time of the player (first to last "
          f"message)")
    print(f"{'bag':<26} {'requested':>9} {'achieved':>9} {'wall [s]':>9} {'published':>9} {'received':>9} "
          f"{'msgs/s':>9}")
    print("\n".join(rows))
    return int(bool(failed))


if __name__ == "__main__":
    sys.exit(main())
