"""`ros2 run wind_emulator park --ros-args --params-file FILE [-r __node:=NAME]`: many
wind-generator nodes in one process and one EventsExecutor, advanced together as arrays by one
device host (docs/architecture.md section 3-4; nodes/device_host.py).

The park node (`park`, or NAME: `wind-emulator run --device-processes K` starts park_1 ..
park_K) lists the device names in its parameter `devices`; each device is its own node of that
name, with its parameters under /<name> in the same params file. The park node is the host:
its /<park>/_sources, /<park>/states and /<park>/_initialise_devices carry all its devices.
"""
import sys

import yaml
from rclpy.node import Node
from rclpy.parameter import Parameter

from grid_bus.lockstep import name_list
from grid_bus.node_main import run_node_main
from grid_bus.parameters import descriptor
from wind_emulator.live import LARGE_PARK
from wind_emulator.nodes._spin import run_device_host
from wind_emulator.nodes.device_host import DeviceHost, DeviceNode


class ParkNode(Node):
    """The park process's own node: which devices it hosts; it receives /grid/_step for all."""


    def __init__(self, name: str = "park"):
        super().__init__(name)
        self.declare_parameter("devices", [""], descriptor(
            "names of the device nodes this process hosts (each configured under /<name>)"))
        self.declare_parameter("device_services", True, descriptor(
            "start each device node's own services (/<device>/set_wind, brake_pulse, initialise and `ros2 param`): "
            "about 4 ms of start-up each and the most of a large park's; wind-emulator run turns them off above "
            f"{LARGE_PARK} devices, where the park's /<park>/set_wind and /<park>/brake_pulse take the device's name"))
        self.device_services = bool(self.get_parameter("device_services").value)
        self.devices = [d for d in self.get_parameter("devices").value if d]
        if not self.devices:
            raise ValueError(f"{self.get_name()}: parameter 'devices' is empty (list the device names in the params file)")


def device_overrides(argv, names) -> dict | None:
    """{device: its parameters} read once from the one parameter file of argv, when it is laid out
    as `wind-emulator run` writes it (sections `/**/<node>` and `/**`, no `-p` on the command
    line); None otherwise. rcl matches every section of the file against each node as the node is
    made, about 10 ms a node for a 1,000-device file (a quadratic start-up): the nodes of a large
    park take their parameters from this instead, with the process's other arguments ignored."""
    ros, inside = [], False
    for a in argv or ():               # the ROS arguments: after each --ros-args, up to a lone --
        inside = True if a == "--ros-args" else False if a == "--" else inside
        if inside and a != "--ros-args":
            ros.append(a)
    files = [ros[i + 1] for i, a in enumerate(ros[:-1]) if a == "--params-file"]
    if len(files) != 1 or any(a in ("-p", "--param") for a in ros):
        return None
    try:
        with open(files[0]) as f:
            sections = yaml.safe_load(f)
    except (OSError, yaml.YAMLError):
        return None
    if not isinstance(sections, dict) or not all(k == "/**" or k.startswith("/**/") for k in sections):
        return None
    common = sections.get("/**", {}).get("ros__parameters", {})
    return {n: [Parameter(k, value=v) for k, v in {**common, **sections.get(f"/**/{n}", {}).get(
        "ros__parameters", {})}.items()] for n in names}


def build_park(add, name: str = "park", direct: bool = False) -> DeviceHost:
    """The park node `name`, its device nodes and their DeviceHost (direct: driven by the grid
    node of this process, nodes/emulator.py), each node passed to add (grid_bus.node_main).
    In a large park (parameter device_services false: `wind-emulator run` above
    LARGE_PARK devices) the device nodes start without parameter services and type description
    service, with their parameters from device_overrides when it can read them (their namespace
    the park's; other command-line arguments are then not applied to them)."""
    park = add(ParkNode(name))
    overrides = None if park.device_services else device_overrides(sys.argv, park.devices)
    options = {} if park.device_services else dict(start_parameter_services=False)

    def device(name):
        if overrides is None:
            return DeviceNode(name, enable_rosout=False, **options)
        return DeviceNode(name, enable_rosout=False, use_global_arguments=False, namespace=park.get_namespace(),
                          parameter_overrides=overrides[name] + [Parameter("start_type_description_service",
                                                                           value=False)], **options)
    devices = [add(device(name)) for name in park.devices]  # the park node logs
    host = DeviceHost(park, devices, direct=direct, device_services=park.device_services)
    park.get_logger().info(f"{park.get_name()}: {len(devices)} devices ready: {name_list(park.devices)}")
    return host


def main(args=None):
    """The park executable (grid_bus.node_main: exit statuses)."""
    return run_node_main("park", build_park, run_device_host, args=args)


if __name__ == "__main__":
    sys.exit(main())
