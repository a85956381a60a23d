"""`ros2 run wind_emulator turbine --ros-args -r __node:=wt01 --params-file FILE`: one wind
generator (two- or one-inertia, or a park equivalent) as a ROS 2 node (docs/architecture.md section 3-4).

The node's name is the device's name (topics and services under /<name>/); its parameters
(bus, model, n_turbines, turbine_file, generator_file, wind_mps) come from the params file.
"""
import sys

from grid_bus.node_main import run_node_main
from wind_emulator.nodes._spin import run_device_host
from wind_emulator.nodes.device_host import DeviceHost, DeviceNode

DEFAULT_NAME = "turbine"


def main(args=None):
    """The turbine executable (grid_bus.node_main: exit statuses)."""
    def build(add):
        node = add(DeviceNode(DEFAULT_NAME))       # named by -r __node:=NAME
        host = DeviceHost(node, [node])
        node.get_logger().info(f"device {node.device} at bus {node.spec.bus} ({node.spec.model}, "
                               f"{node.spec.n_turbines} turbine(s)) ready")
        return host
    return run_node_main(DEFAULT_NAME, build, run_device_host, args=args)


if __name__ == "__main__":
    sys.exit(main())
