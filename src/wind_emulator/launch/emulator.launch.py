"""Launch a whole emulation from one parameter file (docs/architecture.md sections 4 and 5).

    wind-emulator params config/scenarios/park7_fig7.yaml -o park7.yaml [--record BAG] [--device-processes K]
    ros2 launch wind_emulator emulator.launch.py params_file:=park7.yaml

The file says what to start (wind_emulator.live.launch_plan, the same plan `wind-emulator run`
starts from): the recorder when it has a recorder section, one park process per device host
(or one turbine process per device), and the grid_bus node. Sections are keyed `/**/<node>`,
so the file works in any namespace: add `namespace:=NS` to run the emulation under /NS.
A launched run has no run key unless WIND_EMULATOR_RUN_KEY is exported (docs/security.md).
"""
import yaml
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from wind_emulator.live import launch_plan


def _nodes(context):
    params_file = LaunchConfiguration("params_file").perform(context)
    namespace = LaunchConfiguration("namespace").perform(context)
    with open(params_file) as f:
        params = yaml.safe_load(f)
    # no name= on a park: a node-name remapping would rename every device node it hosts; the
    # plan's own remapping (park:__node:=park_2) renames the park node alone
    return [Node(package=package, executable=executable, namespace=namespace, output="screen",
                 parameters=[params_file], ros_arguments=extra)
            for _, package, executable, extra in launch_plan(params)]


def generate_launch_description():
    return LaunchDescription([
        DeclareLaunchArgument(
            "params_file", description="parameter file of the run (wind-emulator params SCENARIO -o FILE)"),
        DeclareLaunchArgument("namespace", default_value="", description="namespace of every node (default: none)"),
        OpaqueFunction(function=_nodes),
    ])
