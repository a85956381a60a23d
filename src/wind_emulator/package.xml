<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>wind_emulator</name>
  <version>0.1.0</version>
  <description>Device half of the wind-park emulator: fixed-speed wind generators (two-inertia
    turbine and induction generator, Trudnowski et al. 2004), park equivalencing, the turbine and
    park nodes, the offline simulator, the bag recorder and player, and the wind-emulator CLI.</description>
  <maintainer email="dev@wind-emulator.invalid">wind-park emulator developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>wind_emulator_interfaces</exec_depend>
  <exec_depend>grid_bus</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-zstandard</exec_depend>
  <exec_depend>python3-lz4</exec_depend>
  <!-- mcap and mcap-ros2-support (the bag reader's decoder) come from PyPI: setup.py's
       install_requires, pinned in scripts/requirements.lock -->
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
