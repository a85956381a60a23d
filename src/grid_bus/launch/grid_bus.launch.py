"""Launch the grid-bus node alone (docs/architecture.md section 4).

    ros2 launch grid_bus grid_bus.launch.py params_file:=FILE   (wind-emulator params SCENARIO -o FILE)

The devices (park or turbine nodes of wind_emulator, or any other node speaking the
interfaces) are started separately; `wind_emulator`'s emulator.launch.py starts both halves.
grid_bus does not depend on wind_emulator, so neither does this file.
"""
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description():
    params_file = LaunchConfiguration("params_file")
    return LaunchDescription([
        DeclareLaunchArgument(
            "params_file", description="YAML parameter file of the grid_bus node"),
        Node(
            package="grid_bus", executable="grid_bus", name="grid_bus", output="screen",
            parameters=[params_file]),
    ])
