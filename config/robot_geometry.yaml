# The robot's geometry (issue 12, item 11): where the camera, the lidar and the arm sit
# on this TurtleBot 4 + OpenMANIPULATOR-X. The behaviour tree and the simulator both
# read this file, so a measured robot is set here once (README: "Measuring the robot").
# Metres and radians in the robot frame base_link: on the floor between the wheels,
# x forward, z up.

camera:
  # The OAK-D's RGB optical centre. A stock TurtleBot 4 (turtlebot4_description,
  # urdf/standard/turtlebot4.urdf.xacro: camera bracket at x -0.118, z 0.05257 on the
  # shell, itself 0.03 above create3's base_link_z_offset 0.0642; the OAK-D Pro 0.0584
  # ahead of and 0.09676 above the bracket, unrotated) has it at x -0.0596, z 0.2435.
  forward: -0.0596
  height: 0.2435
  # Pitch down from level. The stock mount is level; the tree and the simulator take
  # the camera level, and refuse any other value.
  tilt: 0.0

# The Create 3's four cliff sensors (x, y), as create3_sim's irobot_create_description
# urdf/create3.urdf.xacro places them; their CLIFF hazards name the frame
# cliff_<name> (create3_docs api/hazards.md). The simulator's cliff fault uses them.
cliff_sensors:
  front_left: [0.16, 0.045]
  front_right: [0.16, -0.045]
  side_left: [0.06, 0.145]
  side_right: [0.06, -0.145]

lidar:
  # The RPLIDAR's rplidar_link above the floor (turtlebot4.urdf.xacro: z 0.098715 on
  # the shell, which is 0.0942 above base_link). Its x (-0.04 on a stock robot) is taken
  # as the robot centre: the tree measures ranges from the lidar.
  height: 0.193
  # rplidar_link's yaw on base_link (turtlebot4.urdf.xacro: rpy 0 0 pi/2): its scan's
  # angle 0 points to the robot's left, the robot's front is at -yaw in the scan.
  yaw: 1.5707963267948966

arm:
  # The OpenMANIPULATOR-X's base (joint1's axis) on the robot: no public TurtleBot 4
  # mounting kit gives it; these are this project's mount, to be measured.
  base_forward: 0.0
  base_height: 0.10
  # The arm's own links (ROBOTIS' OMX drawing; open_manipulator_description's
  # open_manipulator_x_arm.urdf.xacro has joint3 at (0.024, 0.128) from joint2, joint4
  # 0.124 on, the end effector 0.126 on).
  joint2_height: 0.077
  link2: [0.024, 0.128]
  link3: 0.124
  link4: 0.126
