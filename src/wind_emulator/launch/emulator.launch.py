"""Launch the grid-bus node and one park node (architecture sections 4 and 5).

    ros2 launch wind_emulator emulator.launch.py params_file:=config/....yaml

One parameter file configures all nodes: ROS 2 parameter files are keyed by node name
(`/**/grid_bus:`, `/**/park:` and one section per device: valid in any namespace).
`wind-emulator run SCENARIO --run-dir DIR` writes such a file from a scenario (DIR/params.yaml)
and starts the same nodes itself; this file is for a real ROS 2 install with `ros2 launch`.
"""
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description():
    params_file = LaunchConfiguration("params_file")
    return LaunchDescription([
        DeclareLaunchArgument(
            "params_file",
            description="YAML parameter file with the grid_bus and park nodes' parameters"),
        Node(
            package="grid_bus", executable="grid_bus", name="grid_bus", output="screen",
            parameters=[params_file]),
        # no name= here: a node-name remapping would rename every device node the park hosts
        Node(
            package="wind_emulator", executable="park", output="screen",
            parameters=[params_file]),
    ])
