# Defaults of the bt_executor node, as a ROS 2 parameter file. Override one with
# `--ros-args -p name:=value`, or pass an edited copy with `--ros-args --params-file`.
# The tree's own numbers live in mission.yaml, arm.yaml, base.yaml and
# perception.yaml; the node exposes the ones a user changes most (tick rate, tag
# size, speed limits, timeouts) as parameters whose defaults are read from those
# files, so each value still has one home.
/**:
  ros__parameters:
    # Relative topic names are /<robot_namespace>/...; empty means the node's own
    # namespace (`--ros-args -r __ns:=/tb01`), else tbNN from ROS_DOMAIN_ID, else tb10.
    robot_namespace: ""

bt_executor:
  ros__parameters:
    # true: configure and activate at once, run the mission from q_matrix_path and exit
    # when it ends (0 success, 1 failed or interrupted, 2 bad input). false: wait
    # unconfigured for the lifecycle's configure and activate, then for ExecuteMission
    # goals on ~/execute_mission, one mission after another, until Ctrl-C or shutdown.
    autostart: true
    # A goal that arrives while a mission runs: reject it, or preempt the running
    # mission (base stopped, arm held, the old goal aborted PREEMPTED) and run the new one.
    second_goal: reject
    # The trained Q-matrix (64 rows x 9 columns), e.g. from `q_learning`; with
    # autostart false, the one a goal without a q_matrix_path or plan runs.
    q_matrix_path: q_matrix.txt
    # A Q-matrix with no positive value along its plan looks untrained and is
    # refused; true drives its (meaningless) plan anyway.
    allow_untrained_q_matrix: false
    # The course's matrices folder (actions.txt, states.txt, action_matrix.txt) the
    # Q-matrix was trained with, as q_learning's matrices_dir; empty: the rules' own.
    matrices_dir: ""
    # The tree's parameter files; empty means the shipped copy under config/.
    mission_config: ""
    arm_config: ""
    base_config: ""
    # HSV ranges of the tubes and the tag size (config/perception.yaml when empty).
    perception_config: ""
    # Where the camera, the lidar and the arm sit on this robot, as measured
    # (config/robot_geometry.yaml, a stock TurtleBot 4's camera, when empty).
    geometry_config: ""
    # Jazzy's cmd_vel takes TwistStamped; false publishes Twist (Humble-style setups).
    cmd_vel_stamped: true
    # cmd_vel is repeated at this rate while the base moves (the Create 3 stops
    # without fresh commands), and zero is published for zero_after_stop_s after.
    cmd_vel_rate_hz: 20.0
    command_hold_s: 0.3
    zero_after_stop_s: 1.0
    # Topic and action names: relative ones resolve under the robot namespace,
    # absolute ones (leading /) are kept. ROBOTIS' OpenMANIPULATOR-X bringup runs
    # the arm's controllers in the root namespace, hence the arm's absolute names
    # (the TurtleBot's own /<ns>/joint_states has the wheels only). With two robots
    # in one domain, namespace the arm (e.g. arm_controller/joint_trajectory) and
    # give world_sim the same names.
    camera_topic: oakd/rgb/preview/image_raw/compressed
    # The raw sensor_msgs/Image preview, taken instead when camera_topic has had no
    # publisher for 3 s (a bringup without image_transport's compressed plugin).
    camera_raw_topic: oakd/rgb/preview/image_raw
    camera_info_topic: oakd/rgb/preview/camera_info
    scan_topic: scan
    odom_topic: odom
    # The Create 3's bumps, cliffs and backup limit (irobot_create_msgs/HazardDetectionVector).
    hazard_topic: hazard_detection
    joint_states_topic: /joint_states
    cmd_vel_topic: cmd_vel
    arm_trajectory_topic: /arm_controller/joint_trajectory
    gripper_action: /gripper_controller/gripper_cmd
    robot_action_topic: q_learning/robot_action
    # When set, the running tree is rendered (dot, and svg/png with Graphviz) here
    # at start, and again each time it is set at run time
    # (`ros2 param set /tb01/bt_executor render_tree_dir /tmp/tree`);
    # `render_tree` does the same offline.
    render_tree_dir: ""
    # When set, the live view of the mission is served there while it runs: the tree
    # (running branch open), the camera with detections, the belief, the plan and the
    # recoveries, in a browser at http://HOST:PORT/ (and as JSON at /state.json).
    # HOST:PORT, or PORT alone for this computer only (127.0.0.1); 0.0.0.0:PORT lets
    # the lab's network see the robot's camera. Empty: off.
    serve: ""
    # Wall seconds the robot gets, after a successful mission, to reach the stow pose
    # before the node exits (after a failure it exits as soon as the stop is sent).
    stow_settle_s: 3.0
    # Wall-clock watchdog on the sensor topics (camera, scan, odom, joint_states):
    # one silent for sensor_watchdog_s, or never heard from within sensor_wait_s of
    # the start, ends the mission. It backs up the tree's own check
    # (sensor_lost_after_s, on the node's clock), which stops with a dead
    # simulator's /clock under use_sim_time.
    sensor_watchdog_s: 5.0
    sensor_wait_s: 30.0
    # The tree judges sensor age on this node's clock: each topic's stamps are moved
    # by the offset learned from their arrivals, so a robot clock seconds off does
    # not matter. A sensor topic whose stamps stay more than clock_skew_warning_s from it, for
    # clock_skew_messages messages in a row, is reported once (a warning, and
    # clock_skews_s in the report): the robot's clock and this computer's disagree.
    clock_skew_warning_s: 1.0
    clock_skew_messages: 10
    # Wall seconds between two health reports on /diagnostics (tick rate, sensor ages,
    # arm controllers, last error), as diagnostic_updater's default period.
    diagnostics_period_s: 1.0
    # When set, what the executor saw (exit code, reason, actions, recoveries,
    # ticks, times) is written here as JSON when the mission ends.
    report_path: ""
    # When set, the mission report a person reads is written into this folder when the
    # mission ends (success, failure or signal): index.html with the summary, the path
    # from odometry, the tubes and tags where the tree last saw them (belief), camera
    # frames at each grasp, place and recovery, the timeline and the tree's overview.
    # Files no report wrote there are never removed or replaced. Empty: none.
    report_dir: ""
