# Embedded simulator defaults (issue 4): a TurtleBot 4 + OpenMANIPULATOR-X world.
# Metres, radians, seconds; colours are BGR. The behaviour tree is tuned against the
# geometry below (see the geometry contract), so change it with care.
# Arm joint limits and named poses are read from arm.yaml (the motion config); where
# the camera, the lidar and the arm sit, from robot_geometry.yaml (the tree reads it too).

physics_dt: 0.01            # fixed physics sub-step

arena:
  size: [3.0, 3.0]          # x, y extent; the world origin is the arena centre
  wall_height: 0.5
  wall_bgr: [205, 205, 200]
  floor_bgr: [120, 132, 140]
  room_bgr: [150, 160, 165]   # what the camera sees above the walls

base:
  body_radius: 0.17
  max_linear: 0.306          # Create 3 with safety on (safety_override none or backup_only)
  max_linear_unsafe: 0.46    # with safety_override full (create3_sim motion_control_node.hpp)
  max_angular: 1.9
  max_linear_acceleration: 1.0
  max_angular_acceleration: 4.0
  command_timeout: 0.5       # the Create 3 stops without fresh cmd_vel
  start_offset_max: 0.2      # start spot within this of the arena centre (each axis)
  tube_knock_probability: 0.5  # a tube the body runs into falls over, else it is pushed
  # The Create 3's backup limit (safety_override "none"): reversing spends a budget
  # that forward travel refills up to backup_limit; with none left a reverse command
  # stops the base. The BACKUP_LIMIT hazard shows from backup_warning left. Figures
  # of iRobot's create3_sim (motion_control_node: 0.15 m stop, 0.05 m warning).
  backup_limit: 0.15
  backup_warning: 0.05
  hazard_rate_hz: 20.0       # hazard_detection vectors
  # The wheels, as create3_sim's irobot_create_description has them (wheel.urdf.xacro:
  # radius 3.575 cm; create3.urdf.xacro: 23.3 cm between the wheels). The TurtleBot 4's
  # joint_state_publisher (turtlebot4_description robot_description.launch.py) publishes
  # their joints on <ns>/joint_states at its default 10 Hz (with no source_list, at their
  # default positions, 0); here their positions follow the wheels' travel, as a
  # simulator's do.
  wheel_radius: 0.03575
  wheel_separation: 0.233
  wheel_state_rate_hz: 10.0

tubes:
  diameter: 0.045
  height: 0.25
  clearance: 0.5             # start spots keep this from walls, boards, tubes, robot start
  colours_bgr:
    pink: [180, 80, 230]
    green: [60, 170, 50]
    blue: [200, 90, 30]

tags:
  ids: [1, 2, 3]
  board_width: 0.30
  board_height: 0.50
  board_thickness: 0.02
  board_bgr: [238, 238, 238]
  board_back_bgr: [170, 175, 180]
  marker_side: 0.20
  marker_centre_height: 0.35
  min_spacing: 0.8           # between board centres
  free_standing_probability: 0.3
  wall_corner_margin: 0.45   # board centre to the nearest corner, along the wall
  free_standing_wall_clearance: 0.9  # free-standing board to the walls in front of it
  free_standing_facing_jitter: 0.5   # free-standing boards face the centre within this
  placement_box:             # a standing tube inside it counts as placed at the tag
    # Out from the board face. 0: a tube standing against the face (its centre a
    # radius out; the physics keeps it out of the board) stands in front of the tag.
    near: 0.0
    far: 0.35
    half_width: 0.20         # along the board

camera:
  width: 250
  height: 250
  fov_x: 1.2
  fov_y: 1.2
  rate_hz: 15.0
  jpeg_quality: 80
  noise_sigma: 3.0           # grey levels
  blur_sigma: 0.6            # optics, pixels
  frame_id: oakd_rgb_camera_optical_frame

lighting:
  ambient: 0.7
  diffuse: 0.3
  azimuth: 0.8               # world-frame direction the light comes from
  gain_range: [0.9, 1.1]     # each world's room brightness, drawn from the seed

lidar:
  angle_min: -3.1241390705108643
  angle_increment: 0.017453292519943295
  beams: 360
  range_min: 0.15
  range_max: 12.0
  rate_hz: 7.5
  noise_sigma: 0.004
  frame_id: rplidar_link

odometry:
  rate_hz: 20.0
  frame_id: odom
  child_frame_id: base_link

arm:
  start_pose: stow           # a named pose of arm.yaml
  joint_state_rate_hz: 50.0

gripper:
  start_position: 0.019
  stall_opening: 0.004       # where the fingers stop on a 4.5 cm tube
  grasp_radius: 0.018        # gripper centre to tube axis for a grasp
  contact_radius: 0.045      # nearer than this (but outside grasp_radius) the tube is hit
  knock_probability: 0.5     # a hit tube falls over, else it is pushed
  standing_release_height: 0.2   # opened (or slipping out) below this, a held tube stands
  # The GripperActionController's stall rule: a goal not yet within goal_tolerance whose
  # finger has moved no faster than stall_velocity_threshold (m/s) for longer than
  # stall_timeout (s) ends ABORTED, stalled, where the finger stands (allow_stalling
  # false). Defaults of ros2_controllers' jazzy gripper_controllers/src/
  # gripper_action_controller_parameters.yaml, which ROBOTIS' open_manipulator jazzy
  # open_manipulator_bringup/config/open_manipulator_x/hardware_controller_manager.yaml
  # keeps (it sets only the joint). goal_tolerance is motion/controller_rules.py's.
  stall_timeout: 1.0
  stall_velocity_threshold: 0.001

faults:
  grasp_slip:
    probability: 0.5         # per grasp
    after_s: [1.5, 5.0]      # time from the grasp to the slip
  tube_nudge:
    at_s: [20.0, 60.0]
    distance: [0.15, 0.30]
  camera_drop:
    probability: 0.25        # per frame
  camera_delay:
    delay_s: 0.3
  lidar_spikes:
    fraction: 0.03           # of the beams in each scan
    range: [0.15, 1.0]
  tag_occlusion:
    at_s: [10.0, 60.0]
    duration_s: [8.0, 20.0]
    cover_fraction: 0.6      # of the marker side covered
    cover_bgr: [95, 105, 115]   # the sheet over it
  lighting_change:
    at_s: [10.0, 60.0]
    dim_gain: [0.5, 0.7]
    bright_gain: [1.3, 1.5]
    tint: 0.12               # largest per-channel colour shift
  link_latency:
    latency_s: 0.3           # each way: sensor records arrive, base commands act this late
  cliff:                     # a square drop in the floor, which only the cliff sensors see
    side: [0.3, 0.45]
    # Its edge keeps this from the robot's start, the tubes and the boards' fronts
    # (beyond the robot's body), so every tube and tag stays reachable around it.
    clearance: 0.35

world_sim:                   # defaults of the world_sim node's parameters
  seed: 0
  faults: none
  real_time_factor: 1.0
  cmd_vel_stamped: true      # TwistStamped on Jazzy; false for Twist
  # The Create 3 motion_control parameter (create3_docs api/safety.md): none (its
  # default), backup_only (no backup limit) or full (no backup limit, no cliff stops,
  # 0.46 m/s). create3_sim's own bringup runs backup_only; a real robot runs none.
  safety_override: none
  world: nominal             # or randomized: drawn from the seed within randomized: below
  step_period: 0.01          # wall seconds between world steps
  max_lag: 0.1               # most wall seconds one step makes up when the host falls behind

topdown:                     # the top-down picture for reports
  pixels_per_metre: 160
  margin: 24

reward:                      # the course's world: 100 when every tube is at its goal tag
  goal: {pink: 3, green: 1, blue: 2}
  value: 100

# --world randomized (issue 13): each seed draws every quantity below uniformly in
# [min, max], as a real lab could show it; --world nominal (the default) uses the values
# above. The tree never reads these: it sees the draws only through its sensors.
randomized:
  arena_x: [2.5, 4.0]        # the arena's sides, drawn apart: rarely a square
  arena_y: [2.5, 4.0]
  tube_diameter: [0.040, 0.050]
  tube_height: [0.23, 0.27]  # above the lidar (robot_geometry.yaml) so it sees them
  tag_side: [0.18, 0.22]     # the marker's black square; the boards stay 0.30 m wide
  # Clutter on the floor, each piece taller than the lidar (which sees it) and kept
  # clutter_clearance from the tubes, the boards' placement boxes and the robot's start,
  # with a path left for the body to every tube and every board's front.
  boxes: [0, 2]              # how many (whole numbers)
  box_side: [0.20, 0.40]
  box_height: [0.25, 0.45]
  chairs: [0, 1]             # a chair shows as its four legs: the seat is above the lidar
  chair_leg_spacing: [0.38, 0.45]  # between the legs' centres, a square
  chair_leg_side: [0.025, 0.04]
  chair_height: [0.42, 0.48]
  bags: [0, 1]
  bag_length: [0.30, 0.45]
  bag_width: [0.20, 0.30]
  bag_height: [0.25, 0.35]
  # Clutter's colour: a grey level warmed towards brown (blue scaled by 1 - warmth,
  # green by 1 - warmth / 2); saturation stays below every tube's HSV range.
  clutter_grey: [60, 170]
  clutter_warmth: [0.0, 0.25]
  clutter_clearance: 0.35    # metres, not drawn
  # The room: floor and walls a grey level warmed (or cooled, below 0) as the clutter is,
  # a light brighter towards one side of the room (gain change per metre, its direction
  # drawn), a colour cast (each BGR channel's gain).
  floor_grey: [90, 170]
  floor_warmth: [-0.10, 0.25]
  wall_grey: [170, 235]
  wall_warmth: [-0.05, 0.15]
  light_gradient: [0.0, 0.15]
  colour_cast: [0.90, 1.10]
  # A decoy: a flat box (a folder, a book) of nearly a tube's colour lying on the floor,
  # below the lidar, placed as the clutter is; the tube's colour mixed with decoy_greying grey.
  decoys: [0, 1]
  decoy_length: [0.20, 0.30]
  decoy_width: [0.15, 0.25]
  decoy_height: [0.03, 0.08]
  decoy_greying: [0.0, 0.2]
  # The base: the floor loses this fraction of the wheels' travel (slip), the odometry
  # misjudges distance and turn by these fractions and drifts in heading (rad/s), and
  # every base command acts this late (seconds; on top of the link_latency fault's).
  wheel_slip: [0.0, 0.05]
  odometry_scale_error: [-0.02, 0.02]
  odometry_turn_error: [-0.03, 0.03]
  odometry_heading_drift: [-0.002, 0.002]
  command_latency: [0.0, 0.12]
  # The camera and the arm as built, against what camera_info and robot_geometry.yaml
  # say: focal lengths off by these fractions (x and y drawn apart), the optical centre
  # off by pixels (u and v), the mount off forward and up (metres), pitched (rad,
  # positive looks down) and rolled; each arm joint's zero off (rad), and the gripper's
  # encoder off (metres: it reads the stall on a tube that much higher).
  camera_focal_error: [-0.03, 0.03]
  camera_centre_error: [-4.0, 4.0]
  camera_forward_error: [-0.01, 0.01]
  camera_height_error: [-0.01, 0.01]
  camera_tilt: [-0.03, 0.03]
  camera_roll: [-0.02, 0.02]
  arm_joint_offset: [-0.02, 0.02]
  gripper_calibration_error: [-0.002, 0.002]
  # The lens's radial distortion (OpenCV's k1 and k2, plumb_bob), which camera_info
  # reports as calibrated: the tree must undistort with it. Negative is barrel: at
  # the preview's corners k1 = -0.1 moves a pixel about 5 px towards the centre.
  lens_k1: [-0.1, 0.1]
  lens_k2: [-0.03, 0.03]
  # Shadows on the floor, cast away from the room light (lighting.azimuth) by the
  # tubes and the clutter: how much a shadow's core darkens the floor, and the light's
  # elevation (rad above the floor; a shadow is its caster's height / tan(elevation)).
  shadow_strength: [0.0, 0.4]
  light_elevation: [0.7, 1.3]
