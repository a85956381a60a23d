"""Write throughput of BagWriter, for a simulator-like step of 10 messages.

One step writes /clock, /grid/_step, /grid/bus_voltages and 7 devices' /park/wtXX/source, once
as raw CDR bytes (``write_raw``, serialized beforehand) and once as rclpy messages
(``write``, serialized on each call). Run ``.venv/bin/python bench/bag_throughput.py [STEPS]``
to print msgs/s (a benchmark, never a timed assert in a test).
"""
import sys
import tempfile
import time
from pathlib import Path

from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from wind_emulator.bag.metadata import QosProfile
from wind_emulator.bag.writer import BagWriter
from wind_emulator_interfaces.msg import BusVoltages, DeviceSource, StepCommand

DEVICES = [f"wt{i:02d}" for i in range(1, 8)]


def _step_messages() -> list[tuple[str, str, object]]:
    """(topic, type, message) of one step."""
    n = len(DEVICES)
    messages = [
        ("/clock", "rosgraph_msgs/msg/Clock", Clock()),
        ("/grid/_step", "wind_emulator_interfaces/msg/StepCommand",
         StepCommand(devices=DEVICES, v_re_pu=[1.0] * n, v_im_pu=[0.1] * n, step_s=0.004)),
        ("/grid/bus_voltages", "wind_emulator_interfaces/msg/BusVoltages",
         BusVoltages(bus_ids=[str(b) for b in range(9)], v_re_pu=[1.0] * 9,
                     v_im_pu=[0.0] * 9, faulted=[False] * 9)),
    ]
    messages += [(f"/park/{d}/source", "wind_emulator_interfaces/msg/DeviceSource",
                  DeviceSource(device=d, bus="5", i_re_pu=0.5, y_re_pu=1.2)) for d in DEVICES]
    return messages


def measure(bag_root: Path, steps: int) -> dict[str, float]:
    """msgs/s of ``write_raw`` and of ``write`` (including close) over ``steps`` steps."""
    messages = _step_messages()
    rates = {}
    for mode in ("raw", "serialized"):
        with BagWriter(bag_root / mode) as writer:
            for topic, type_name, _ in messages:
                writer.add_topic(topic, type_name, [QosProfile(depth=10)])
            raw = [(topic, serialize_message(m)) for topic, _, m in messages]
            start = time.perf_counter()
            if mode == "raw":
                for k in range(steps):
                    t_ns = k * 4_000_000
                    for topic, cdr in raw:
                        writer.write_raw(topic, cdr, t_ns)
            else:
                for k in range(steps):
                    t_ns = k * 4_000_000
                    for topic, _, message in messages:
                        writer.write(topic, message, t_ns)
        rates[mode] = steps * len(messages) / (time.perf_counter() - start)
    return rates


def main() -> int:
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else 20_000
    with tempfile.TemporaryDirectory() as root:
        rates = measure(Path(root), steps)
    for mode, rate in rates.items():
        print(f"{mode:>10}: {rate:10.0f} msgs/s ({steps} steps of 10 messages)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
