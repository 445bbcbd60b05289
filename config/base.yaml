# iRobot Create 3 base limits (TurtleBot 4) for shaping cmd_vel.
# Speeds: the Create 3 limits in ROBOT_FACTS.md (0.306 m/s with safety on, 1.9 rad/s).
# Accelerations are ours, chosen so a full-speed stop takes about 0.6 s and the
# camera image stays steady; the base publishes no acceleration limit.
base:
  max_linear: 0.306
  max_angular: 1.9
  max_linear_acceleration: 0.5
  max_angular_acceleration: 3.0
  # Backing away after a release needs reverse motion.
  allow_reverse: true
