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
services) still go through the ROS graph. With `emulator.recorder` the recorder node runs here
too, fed the outputs of this process's nodes as they are made (RecorderNode.attach), so that a
recorded step costs no DDS sample either. Exit statuses: the grid's (grid_bus.node_main), 4 also
when the recorder here could not write.
"""
import gc
import sys

from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from grid_bus.node import GridBusNode, run_grid
from grid_bus.node_main import BAD_PARAMETERS, run_node_main
from grid_bus.parameters import descriptor
from wind_emulator.bag.errors import BagError
from wind_emulator.nodes.park import build_park
from wind_emulator.nodes.recorder import RecorderNode, finish_recording

NODE_NAME = "emulator"


class EmulatorNode(Node):
    """The composed process's own node: which park hosts it loads beside the grid, and whether
    the run's recorder runs here too."""

    def __init__(self):
        super().__init__(NODE_NAME)
        self.declare_parameter("hosts", [""], descriptor(
            "park hosts stepped in this process, each configured under /<host> like a park process"))
        self.declare_parameter("recorder", False, descriptor(
            "run the recorder node (configured under /recorder) in this process: it writes the outputs of this "
            "process's nodes as they are made (grid_bus.outputs), and subscribes to the others"))
        self.hosts = [h for h in self.get_parameter("hosts").value if h]
        self.recorder = bool(self.get_parameter("recorder").value)
        if not self.hosts:
            raise ValueError(f"{NODE_NAME}: parameter 'hosts' is empty (list the park hosts in the params file)")


def main(args=None):
    """The emulator executable: its own node, the park hosts it names, the grid node driving
    them and, if asked, the recorder fed by them; run as grid_bus runs, then close the
    recording as the recorder does (exit status 4 when writing failed)."""
    def build(add):
        node = add(EmulatorNode())
        direct = [build_park(add, name, direct=True) for name in node.hosts]
        grid = add(GridBusNode({h.name: h.answer for h in direct}))
        recorder = add(RecorderNode()) if node.recorder else None
        if recorder is not None:
            recorder.attach(grid.outputs + [h.states_pub for h in direct])
        return grid, recorder

    def run(built, executor):
        # the nodes and their data live to the end: a full collection over a 1,000-device park's
        # objects takes about 0.1 s
        gc.freeze()
        return run_grid(built[0], executor)

    def finish(built, code):
        grid, recorder = built
        why = "SIGINT" if grid.state == "stopped" else f"the end of the run ({grid.state})"    # run_grid: Ctrl-C
        return code if recorder is None else finish_recording(recorder, code, why)

    return run_node_main("grid_bus", build, run, args=args, errors={BagError: BAD_PARAMETERS}, finish=finish,
                         signal_handler_options=SignalHandlerOptions.NO)


if __name__ == "__main__":
    sys.exit(main())
