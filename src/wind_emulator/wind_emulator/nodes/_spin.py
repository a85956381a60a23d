"""The run of the device executables (park, turbine) between grid_bus.node_main's start and end."""
import gc
import sys
import time

import rclpy
from rclpy.task import Future

from grid_bus.supervision import supervisor_gone


def spin_until_ended(executor, host):
    """Spin until shutdown, or until the device host says the run has ended for it (the grid's
    final status, or the grid silent too long: DeviceHost.end_of_run); returns the exit status.
    In rclpy 7.1.6 (PyPI wheels) EventsExecutor.spin() never serves service requests;
    spin_until_future_complete on a future that never completes does, and costs a quarter less
    per message than a spin_once loop (measured here)."""
    never = Future()
    while rclpy.ok() and not supervisor_gone():
        executor.spin_until_future_complete(never, timeout_sec=0.1)
        ended = host.end_of_run(time.monotonic())
        if ended is not None:
            code, text = ended
            (host.node.get_logger().info if code == 0 else host.node.get_logger().error)(text)
            print(f"{host.name}: {text}", file=sys.stderr, flush=True)
            return code
    if supervisor_gone():
        print("the wind-emulator run that started this process is gone: stopping", file=sys.stderr, flush=True)
    return 0


def run_device_host(host, executor) -> int:
    """The run of a device process (park, turbine; grid_bus.node_main's `run` hook): keep the
    nodes out of later garbage collections, then spin_until_ended; returns the exit status."""
    # the nodes and their data live to the end: a full collection over a 1,000-device park's
    # objects takes about 0.1 s
    gc.freeze()
    return spin_until_ended(executor, host)
