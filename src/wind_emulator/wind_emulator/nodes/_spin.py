"""Common `main` of the device executables: init, build nodes, spin one EventsExecutor, end cleanly."""
import gc
import sys

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.task import Future

from grid_bus.supervision import supervisor_gone


def spin_forever(executor):
    """Spin until shutdown. In rclpy 7.1.6 (PyPI wheels) EventsExecutor.spin() never serves
    service requests; spin_until_future_complete on a future that never completes does, and
    costs a quarter less per message than a spin_once loop (measured here)."""
    never = Future()
    while rclpy.ok() and not supervisor_gone():
        executor.spin_until_future_complete(never, timeout_sec=0.1)
    if supervisor_gone():
        print("the wind-emulator run that started this process is gone: stopping", file=sys.stderr, flush=True)


def run_nodes(build, args=None) -> int:
    """rclpy.init, nodes = build(), spin them in one EventsExecutor until shutdown or Ctrl-C.

    A ValueError or ConfigError from build (bad parameters) is logged as one line and gives exit
    status 2; KeyboardInterrupt and ExternalShutdownException are a normal end.
    """
    rclpy.init(args=args)
    nodes = []
    try:
        nodes = build()
        # the nodes and their data live to the end: keep them out of every later garbage
        # collection (a full one over a 1,000-device park's objects takes about 0.1 s)
        gc.freeze()
        executor = EventsExecutor()
        for n in nodes:
            executor.add_node(n)
        spin_forever(executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    finally:
        for n in nodes:
            n.destroy_node()
        rclpy.try_shutdown()
    return 0
