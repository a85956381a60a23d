cmake_minimum_required(VERSION 3.8)
project(wind_emulator_interfaces)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/StepCommand.msg"
  "msg/BusVoltages.msg"
  "msg/DeviceState.msg"
  "msg/BranchFlows.msg"
  "msg/Machines.msg"
  "msg/GridEvent.msg"
  "msg/GridStatus.msg"
  "msg/DeviceInfo.msg"
  "msg/DeviceGroup.msg"
  "msg/DeviceSources.msg"
  "msg/DeviceStates.msg"
  "msg/RecorderProgress.msg"
  "srv/ApplyFault.srv"
  "srv/ClearFault.srv"
  "srv/SwitchBranch.srv"
  "srv/SwitchBank.srv"
  "srv/SetWind.srv"
  "srv/BrakePulse.srv"
  "srv/Initialise.srv"
  "srv/InitialiseDevices.srv"
  DEPENDENCIES builtin_interfaces std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
