# Defaults of the q_learning trainer and the reward_simulator node, as a ROS 2
# parameter file. The nodes read their defaults from here; override one with
# `--ros-args -p name:=value`, or pass an edited copy with `--ros-args --params-file`.
/**:
  ros__parameters:
    # Topics are /<robot_namespace>/q_learning/...; empty means tbNN from
    # ROS_DOMAIN_ID (tb09 for 9), else tb10.
    robot_namespace: ""

q_learning:
  ros__parameters:
    # The handout's learning rate and discount: converged Q(0, best) = 100 * gamma^2.
    alpha: 1.0
    gamma: 0.8
    # random: any valid action (the handout's); directed: valid actions whose value
    # is still unknown or wrong. Both converge to the same Q*.
    exploration: directed
    seed: 0
    max_episodes: 5000
    q_matrix_path: q_matrix.txt
    # A folder with the course's actions.txt, states.txt, action_matrix.txt;
    # empty means the tables generated from the task's rules.
    matrices_dir: ""
    # Wait this long for the reward simulator to match both topics, checking every
    # discovery_poll_s, before sending the first action.
    discovery_timeout_s: 10.0
    discovery_poll_s: 0.01
    # One action is outstanding at a time; no reward within this long is an error.
    reward_timeout_s: 5.0
    # The simulator's world going out of step (iteration_num changing when the actions
    # sent say it cannot) more often than this is an error: another node sends actions.
    max_resyncs: 10
    progress_every_episodes: 50

reward_simulator:
  ros__parameters:
    # The goal tag of each object: reward 100 once all three stand there.
    goal: "pink:3,green:1,blue:2"
