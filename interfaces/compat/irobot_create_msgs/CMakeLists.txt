# The subset of irobot_create_msgs that bt_executor speaks (HazardDetection and
# HazardDetectionVector), with the same package, type names, constants and fields as
# iRobot's irobot_create_msgs so the Create 3's hazard_detection topic matches on the
# wire. Built by `make setup` only when no irobot_create_msgs is installed; the
# COLCON_IGNORE one folder up keeps it out of a workspace build so it never shadows
# the real package.
cmake_minimum_required(VERSION 3.8)
project(irobot_create_msgs)

find_package(ament_cmake REQUIRED)
find_package(std_msgs REQUIRED)
find_package(rosidl_default_generators REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/HazardDetection.msg"
  "msg/HazardDetectionVector.msg"
  DEPENDENCIES std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
