# The subset of control_msgs that bt_executor speaks (GripperCommand), with the
# same package, type names and fields as the real control_msgs so the goals are
# wire-compatible with a Jazzy robot's gripper_controller. Built by `make setup`
# only when no control_msgs is installed; COLCON_IGNORE keeps it out of a
# workspace build so it never shadows the system package.
cmake_minimum_required(VERSION 3.8)
project(control_msgs)

find_package(ament_cmake REQUIRED)
find_package(action_msgs REQUIRED)
find_package(rosidl_default_generators REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/GripperCommand.msg"
  "action/GripperCommand.action"
  DEPENDENCIES action_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
