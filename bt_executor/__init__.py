"""The ROS 2 side of bt_executor."""
