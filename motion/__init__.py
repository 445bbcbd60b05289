"""Motion planning for the arm, the gripper and the base (no rclpy).

``arm_config`` loads joint limits and named poses, ``arm_trajectory`` and
``gripper_motion`` plan jerk-limited motions with ruckig, and ``base_velocity``
shapes base velocity commands within the Create 3 limits.
"""
