"""Common `main` of the device executables: init, build nodes, spin one EventsExecutor, end cleanly."""
import gc
import sys
import time

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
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


def run_nodes(build, args=None) -> int:
    """rclpy.init, (nodes, host) = build(), spin them in one EventsExecutor until shutdown, Ctrl-C
    or the end of the run (spin_until_ended).

    A ValueError or ConfigError from build (bad parameters) is logged as one line and gives exit
    status 2; KeyboardInterrupt and ExternalShutdownException are a normal end.
    """
    rclpy.init(args=args)
    nodes, code = [], 0
    try:
        nodes, host = build()
        # the nodes and their data live to the end: keep them out of every later garbage
        # collection (a full one over a 1,000-device park's objects takes about 0.1 s)
        gc.freeze()
        executor = EventsExecutor()
        for n in nodes:
            executor.add_node(n)
        code = spin_until_ended(executor, host)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    finally:
        for n in nodes:
            n.destroy_node()
        rclpy.try_shutdown()
    return code
