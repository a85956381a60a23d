"""Write throughput of the recorder path: BagWriter.write_raw of a live run's step, against what a real-time run needs.

One step of a recorded live run of N turbines in K device processes is what `run --record` records
(docs/architecture.md section 6): /clock, /grid/bus_voltages, /grid/branch_flows and one
DeviceStates per device process (/park_k/states, N/K devices each), as raw CDR bytes, the way the
recorder gets them from its ``raw=True`` subscriptions. The bench writes S such steps with
BagWriter (including close: the summary and metadata.yaml) and, as a reference, with the bare
``mcap.writer.Writer`` on a plain file, and prints messages/s and MB/s of each and the rate a
real-time run at h = 1/240 s needs.

    .venv/bin/python bench/bag_throughput.py [--quick] [--turbines 1000] [--hosts 1] [--steps 2400]

--quick (seconds): 240 steps (1 s at h = 1/240 s) instead of 2400, the same step. Exit status 1
when a writer failed (raised, or BagWriter's bag does not hold every message given to it), else
0. A benchmark, never a timed assert in a test.
"""
import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from mcap.writer import CompressionType, Writer
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock

from grid_bus import messages as gm
from grid_bus import qos
from wind_emulator import messages as dm
from wind_emulator.bag.cdr import length_function
from wind_emulator.bag.writer import BagWriter, message_type_name
from wind_emulator.model.wind_generator import OUTPUT_FIELDS

STEPS_PER_S = 240     #: h = 1/240 s, the paper's step
BUSES = 30            #: a park's collector network with its feeders


def step_messages(turbines: int, hosts: int) -> list[tuple[str, str, bytes]]:
    """(topic, type, CDR bytes) of one recorded step."""
    rng = np.random.default_rng(1)
    buses = [str(b) for b in range(BUSES)]
    v = 1.0 + 0.01 * rng.normal(size=BUSES) + 0.01j * rng.normal(size=BUSES)
    s = rng.normal(size=BUSES - 1) + 1j * rng.normal(size=BUSES - 1)
    messages = [
        ("/clock", Clock(clock=gm.stamp(1.0))),
        ("/grid/bus_voltages", gm.bus_voltages(1.0, 240, 0, buses, v, [False] * BUSES)),
        ("/grid/branch_flows", gm.branch_flows(1.0, 240, 0, buses[1:], buses[:-1], buses[1:], s, -s,
                                               [True] * (BUSES - 1))),
    ]
    per_host = np.array_split(np.arange(turbines), hosts)
    for k, devices in enumerate(per_host, start=1):
        names = [f"wt{j + 1:04d}" for j in devices]
        out = rng.normal(size=(len(OUTPUT_FIELDS), len(names)))
        host = "park" if hosts == 1 else f"park_{k}"
        messages.append((f"/{host}/states", dm.device_states(host, names, 1.0, 240, 0, out)))
    result = []
    for topic, message in messages:
        type_name = message_type_name(message)
        data = serialize_message(message)
        result.append((topic, type_name, data[:length_function(type_name)(data)]))
    return result


def bag_writer_rate(root: Path, messages, steps: int) -> float:
    """Seconds BagWriter takes for ``steps`` steps, close included; RuntimeError when the bag does
    not hold every message."""
    start = time.perf_counter()
    with BagWriter(root / "bag_writer") as bag:
        for topic, type_name, _ in messages:
            bag.add_topic(topic, type_name, (qos.OUTPUT,))
        for k in range(steps):
            t_ns = k * 1_000_000_000 // STEPS_PER_S
            for topic, _, data in messages:
                bag.write_raw(topic, data, t_ns)
    wall = time.perf_counter() - start
    if bag.failure is not None or bag.message_count != steps * len(messages):
        raise RuntimeError(f"the bag holds {bag.message_count} of {steps * len(messages)} messages"
                           + (f": {bag.failure}" if bag.failure is not None else ""))
    return wall


def library_rate(root: Path, messages, steps: int) -> float:
    """Seconds the bare mcap Writer takes for the same records (no metadata.yaml, no durability)."""
    start = time.perf_counter()
    with open(root / "library.mcap", "wb") as stream:
        writer = Writer(stream, compression=CompressionType.ZSTD)
        writer.start("ros2", "bench")
        schema = writer.register_schema("x", "ros2msg", b"")
        ids = [writer.register_channel(topic, "cdr", schema) for topic, _, _ in messages]
        for k in range(steps):
            t_ns = k * 1_000_000_000 // STEPS_PER_S
            for channel, (_, _, data) in zip(ids, messages):
                writer.add_message(channel, t_ns, data, t_ns)
        writer.finish()
    return time.perf_counter() - start


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="240 steps (seconds)")
    parser.add_argument("--turbines", type=int, default=1000)
    parser.add_argument("--hosts", type=int, default=1, help="device processes (one DeviceStates topic each)")
    parser.add_argument("--steps", type=int, default=None, help="steps written (default 2400; --quick 240)")
    args = parser.parse_args(argv)
    steps = args.steps or (240 if args.quick else 2400)
    messages = step_messages(args.turbines, args.hosts)
    per_step = len(messages)
    step_bytes = sum(len(d) for _, _, d in messages)
    need = per_step * STEPS_PER_S
    print(f"one step: {per_step} messages, {step_bytes / 1e3:.1f} kB ({args.turbines} turbines in {args.hosts} "
          f"device process(es)); real time at h = 1/{STEPS_PER_S} s needs {need} msg/s, "
          f"{step_bytes * STEPS_PER_S / 1e6:.1f} MB/s; {steps} steps written")
    failed = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, run in (("BagWriter.write_raw", bag_writer_rate), ("mcap.writer.Writer alone", library_rate)):
            try:
                wall = run(Path(tmp), messages, steps)
            except Exception as err:        # a writer's failure, of whatever kind, is its row
                failed.append(name)
                print(f"{name:26s} FAILED: {type(err).__name__}: {err}", flush=True)
                continue
            rate = steps * per_step / wall
            print(f"{name:26s} {rate:10.0f} msg/s  {steps * step_bytes / wall / 1e6:7.1f} MB/s  "
                  f"{steps / wall / STEPS_PER_S:6.1f}x real time", flush=True)
    return int(bool(failed))


if __name__ == "__main__":
    sys.exit(main())
