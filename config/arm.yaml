# OpenMANIPULATOR-X limits and named poses (joint1..joint4 in rad, gripper in m).
# Limits: URDF positions; velocity and acceleration at the hardware profile
# (about 0.48 rad/s, 3.7 rad/s^2 in ROBOT_FACTS.md) with headroom kept for ruckig.
# No jerk limit is published; the value below is ours, chosen for smooth motion.
arm:
  joints: [joint1, joint2, joint3, joint4]
  position_min: [-3.141592653589793, -1.5, -1.5, -1.7]
  position_max: [3.141592653589793, 1.5, 1.4, 1.97]
  max_velocity: [0.9, 0.9, 0.9, 0.9]
  max_acceleration: [3.7, 3.7, 3.7, 3.7]
  max_jerk: [20.0, 20.0, 20.0, 20.0]
  sample_period: 0.02
  # Named poses. The arm base sits on the robot's centre, 0.10 m above the floor;
  # at `grasp` the gripper centre is 0.339 m ahead of the robot centre, 0.13 m up.
  poses:
    stow: [0.0, -0.7, -0.35, 0.0]
    pre_grasp: [0.0, 0.6, -0.35, 0.05]
    grasp: [0.0, 0.9, -0.35, -0.2]
    lift: [0.0, 0.6, -0.35, 0.05]
    # Straight up from grasp by 4.7 cm: the tube is off the floor and seen above the
    # horizon, and low enough that, slipping out, it lands on its foot.
    low_lift: [0.0, 0.72, -0.35, -0.08]
    carry: [1.3, 0.6, -0.35, 0.05]
    place: [0.0, 0.9, -0.35, -0.2]
gripper:
  joint: gripper_left_joint
  position_min: -0.011
  position_max: 0.02
  max_velocity: 0.05
  max_acceleration: 0.5
  max_jerk: 5.0
  open: 0.019
  close: -0.01
  max_effort: 1.0
