"""`ros2 run wind_emulator emulator --ros-args --params-file FILE`: the grid-bus node and park
hosts in one process, one executor (the composed placement of docs/architecture.md section 4;
`wind-emulator run` starts it on one machine by default).

Like a ROS 2 component container, the process has a node of its own, `emulator`, whose
parameter `hosts` names the park hosts it loads beside the grid. Every other node is the one its
own executable would make, under its own name, with its topics, services and parameters
(grid_bus, each park node and its device nodes, from the sections of FILE): a user sees the
same graph. Only the lockstep differs: the grid calls these hosts'
device half directly (grid_bus.exchange.DirectHosts) instead of publishing /grid/_step and
waiting for their /<host>/_sources, which cost more than 90 % of a step in processes apart
(bench/live_lockstep.py); hosts the file names that are not started here (park_2 .. park_K of
`run --device-processes K`) are reached over DDS as before. The start-up calls (initialise
services) still go through the ROS graph. Exit statuses: the grid's (grid_bus.node_main).
"""
import gc
import sys

from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from grid_bus.node import GridBusNode, run_grid
from grid_bus.node_main import run_node_main
from grid_bus.parameters import descriptor
from wind_emulator.nodes.park import build_park

NODE_NAME = "emulator"


class EmulatorNode(Node):
    """The composed process's own node: which park hosts it loads beside the grid."""

    def __init__(self):
        super().__init__(NODE_NAME)
        self.declare_parameter("hosts", [""], descriptor(
            "park hosts stepped in this process, each configured under /<host> like a park process"))
        self.hosts = [h for h in self.get_parameter("hosts").value if h]
        if not self.hosts:
            raise ValueError(f"{NODE_NAME}: parameter 'hosts' is empty (list the park hosts in the params file)")


def main(args=None):
    """The emulator executable: its own node, the park hosts it names, then the grid node
    driving them; run as grid_bus runs."""
    def build(add):
        hosts = add(EmulatorNode()).hosts
        direct = [build_park(add, name, direct=True) for name in hosts]
        return add(GridBusNode({h.name: h.answer for h in direct}))

    def run(grid, executor):
        # the nodes and their data live to the end: a full collection over a 1,000-device park's
        # objects takes about 0.1 s
        gc.freeze()
        return run_grid(grid, executor)

    return run_node_main("grid_bus", build, run, args=args, signal_handler_options=SignalHandlerOptions.NO)


if __name__ == "__main__":
    sys.exit(main())
