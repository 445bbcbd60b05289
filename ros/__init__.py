"""The ROS 2 side: the nodes (executor, world_sim, q_learning, reward_simulator) and the
conversions between messages and the core's plain types. The only folder that imports rclpy."""
