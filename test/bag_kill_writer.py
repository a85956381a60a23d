"""Child process of test_bag_writer.py's SIGKILL test: writes a bag until it is killed.

Usage: bag_kill_writer.py BAG_DIR CHUNK_SIZE. It writes DeviceState, StepCommand and Clock
messages in a loop (``step`` / ``clock.sec`` = the message's index on its topic, so a reader
can tell that no message in the middle is missing), and prints ``started`` once the bag is
open, then about every 50 ms a line ``<messages written> <time.monotonic()>``.
"""
import sys
import time

from rosgraph_msgs.msg import Clock
from wind_emulator.bag.metadata import QosProfile
from wind_emulator.bag.writer import BagWriter
from wind_emulator_interfaces.msg import DeviceState, StepCommand

TOPICS = {"/park/wt01/state": DeviceState, "/grid/_step": StepCommand, "/clock": Clock}
TYPES = {"/park/wt01/state": "wind_emulator_interfaces/msg/DeviceState",
         "/grid/_step": "wind_emulator_interfaces/msg/StepCommand",
         "/clock": "rosgraph_msgs/msg/Clock"}


def main() -> int:
    bag_dir, chunk_size = sys.argv[1], int(sys.argv[2])
    writer = BagWriter(bag_dir, scenario_yaml="name: killed\n", chunk_size=chunk_size)
    for topic, type_name in TYPES.items():
        writer.add_topic(topic, type_name, [QosProfile(depth=10)])
    state = DeviceState(device="wt01", bus="5", p_mw=1.5)
    step = StepCommand(devices=["wt01", "wt02"], v_re_pu=[1.0, 0.99], v_im_pu=[0.0, -0.1])
    clock = Clock()
    print("started", flush=True)
    written, k, next_report = 0, 0, time.monotonic()
    while True:
        state.step = step.step = k
        clock.clock.sec = k
        for topic, message in (("/park/wt01/state", state), ("/grid/_step", step),
                               ("/clock", clock)):
            writer.write(topic, message, k * 4_000_000)
        written += 3
        k += 1
        if time.monotonic() >= next_report:
            print(written, time.monotonic(), flush=True)
            next_report += 0.05


if __name__ == "__main__":
    sys.exit(main())
