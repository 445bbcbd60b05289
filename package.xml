<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>bt_executor</name>
  <version>0.1.0</version>
  <description>Learns which tube belongs at which ArUco tag by Q-learning and executes the plan on a TurtleBot 4 with an OpenMANIPULATOR-X as a py_trees behaviour tree.</description>
  <maintainer email="dev@bt-executor.invalid">bt_executor developers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_python</buildtool_depend>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>action_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>control_msgs</exec_depend>
  <exec_depend>irobot_create_msgs</exec_depend>
  <exec_depend>q_learning_interfaces</exec_depend>
  <!-- In this repository (interfaces/bt_executor_interfaces): README, "Running on a real TurtleBot 4". -->
  <exec_depend>bt_executor_interfaces</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>py_trees</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- The live view's web server (`serve` parameter); rosdep's key installs Ubuntu's
       python3-aiohttp. Only a node started with `serve` set imports it. -->
  <exec_depend>python3-aiohttp</exec_depend>
  <!-- The mission report (`report_dir` parameter): its page from a Jinja2 template, its
       path and timeline drawn with matplotlib. Only a node started with `report_dir` set
       imports them. -->
  <exec_depend>python3-jinja2</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- ruckig's Python module comes from PyPI: rosdep has no key for it on Jazzy (rosdistro's
       `ruckig` key is the ROS release of the C++ library, ros-jazzy-ruckig 0.9, which is not the
       Python package imported here). The name follows rosdep's convention for pip keys; until a
       key exists, `rosdep install` must be told to skip this key, and ruckig is installed with
       pip (README, "Running on a real TurtleBot 4"). -->
  <exec_depend>python3-ruckig-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
