# Behaviour-tree mission parameters (bt_executor.behaviours, bt_executor.trees).
# Distances in metres, angles in radians, speeds in m/s and rad/s, times in seconds
# of the robot's clock (sim time in the simulator). Arm poses and limits live in
# arm.yaml, base limits in base.yaml, colours and tag size in perception.yaml.

# What the tree does where it would give up on something a person fixes in seconds
# (a tube lying fallen, a tube not found after the search, a grasp that keeps
# slipping): none gives up as ever; ask stops the robot (zero velocity, the arm held),
# publishes a request and waits for an answer (done: retry the step, skip: skip the
# action, abort: fail the mission), see README "Operator requests".
operator: none

# The tree is ticked at this rate; base commands go out on every tick because the
# Create 3 stops without fresh commands (its timeout is 0.5 s).
tick_rate_hz: 20.0

sensors:
  # A sensor is stale when its newest record is older than this. Moving on a stale
  # camera, scan or odometry, or with stale joint states, trips the safety guard.
  camera_stale_s: 1.0
  scan_stale_s: 0.6
  odometry_stale_s: 0.5
  joint_states_stale_s: 0.5
  # A sensor silent for this long (or never heard from) ends the mission.
  lost_after_s: 10.0
  # Odometry kept to look up where the robot was when a frame or scan was taken,
  # so lagging camera frames do not make the robot turn past its target.
  odometry_history_s: 3.0

tubes:
  # The tubes' diameter: a tube too near for its foot to show is ranged by its width.
  diameter: 0.045
  # Tube detections are trusted from this many pixels of blob up.
  min_area_px: 40.0
  # A standing tube (25 cm tall, 4.5 cm across) is a tall blob; a fallen one is not.
  standing_min_aspect: 2.0
  # ... with its top near the horizon row (a tube about as tall as the camera sits):
  # at most this fraction of the way from the horizon down to the blob's bottom. The
  # randomized world's tube heights and camera height and tilt errors put a standing
  # tube's top within 0.3 of the way even 2.5 m off; something 5-8 cm high (the decoy)
  # shows its top over 0.65 of the way down.
  standing_top_ratio: 0.4
  # Seen lying in this many frames since last seen standing, a tube counts as fallen
  # over (it cannot be grasped, so its action is given up on and the rest goes on).
  fallen_frames: 5
  # ... where it was last seen standing: a lying blob of the colour counts only when
  # its foot is within this distance of that spot (a tube falls about its own height,
  # 0.23-0.27 m, from its base), so that a flat object of nearly the tube's colour
  # elsewhere (the randomized world's decoy, at least 0.35 m from every tube; seen
  # lying, it had the tube given up on) is not taken for the fallen tube.
  fallen_radius: 0.32
  # Placement is judged from the camera: a standing tube of the colour whose foot
  # lies within this distance of the tag's spot on the floor is "at the tag". A tube
  # the robot sets down stands about 0.12 m out from the board. The placement box
  # (sim.yaml tags.place_*) reaches 0.35 m out but only 0.2 m along the board either
  # side, so a circle of 0.2 m lies within it: a tube taken as at its tag is in its
  # box. At 0.28 a tube 0.11 m out and 0.21 m along (in no box) was taken as already
  # at tag 2, and its action skipped (nominal seed 2232 with all faults; tuned on it).
  at_tag_radius: 0.2
  # A tag's placement box is judged only when the tag is seen this near, this far
  # and this close to the image centre (so the box is in view), over this many
  # frames in a row: present after present_frames, gone after absent_frames.
  at_tag_view_min: 0.6
  at_tag_view_max: 1.8
  at_tag_view_bearing: 0.3
  # A tube the mission did not set down at a tag is taken as standing there (someone
  # else put it there, or a placement not seen at the time stuck after all) only from
  # a frame showing the tag at most this far off. From 1.3-1.8 m the randomized
  # world's camera tilt, tube height and tag side errors put a tube nudged 0.45 m short
  # of tag 1 (seed 3705; tuned on it) within at_tag_radius, as they do a tube in the box.
  set_down_by_others_view_max: 1.0
  present_frames: 2
  absent_frames: 5
  # A standing blob too near for its foot to show, within near_tag_bearing of a tag's
  # bearing, stands at the tag when its distance (from its width) is within
  # at_tag_radius short of the tag's spot.
  near_tag_bearing: 0.15
  # A tag seen within this many seconds but hidden in a frame (a tube set down in
  # front of it can hide the marker's lower edge from any distance) is judged at its
  # remembered spot: a tube standing there is present (never absent: it is not seen).
  hidden_tag_memory_s: 20.0
  # Distances from the camera use its mount in robot_geometry.yaml.

motion_control:
  # Turning: done within turn_tolerance of the goal; the turn rate is heading_gain
  # times the angle to go, at least min_turn_speed, at most the step's turn speed.
  turn_tolerance: 0.05
  heading_gain: 1.5
  min_turn_speed: 0.25
  # Driving a distance: done within drive_tolerance; the speed is distance_gain
  # times the distance to go, at least min_drive_speed, at most the step's speed.
  drive_tolerance: 0.01
  distance_gain: 2.0
  min_drive_speed: 0.04
  # A heading error above this is turned away on the spot before driving on.
  turn_first_above: 0.3
  # The loop latency (a tick's wait, plus twice the odometry's age: sensors arrive
  # late and commands act late over the same link) caps the gains near a goal so
  # that gain x latency <= max_gain_latency; a latency seen is kept for about
  # latency_memory_s. On a quiet host it is about 0.1 s and changes nothing.
  latency_memory_s: 3.0
  max_gain_latency: 0.6

search:
  turn_speed: 1.5
  # A look-around gives up after turning this far (a full turn and a little).
  turn_angle: 6.6
  # Consecutive frames with the target in view before it counts as found; while it
  # is glimpsed the turn slows to this fraction of the turn speed.
  confirm_frames: 2
  glimpse_turn_fraction: 0.4
  # Moving to a new vantage point: drive this far along the most open direction.
  vantage_distance: 0.6
  vantage_speed: 0.25
  # Free range needed beyond the vantage move, and the window it is measured in.
  vantage_clearance: 0.35
  vantage_window: 0.35
  vantage_turn_tolerance: 0.08
  # Directions examined for it; ranges beyond vantage_open_range count as equally
  # open; points within vantage_visited_radius of an earlier one are avoided; a
  # move shorter than vantage_min_move does not change the view.
  vantage_candidates: 16
  vantage_open_range: 2.0
  vantage_visited_radius: 0.4
  vantage_min_move: 0.15
  # Not found after those moves, the search covers the arena: up to arena_spots
  # moves, each to the reachable spot (at most arena_move away, vantage_clearance
  # left beyond it) farthest from every place a look-around turned at, with a
  # look-around after each; it ends once no spot is arena_min_gain from them all.
  arena_spots: 4
  arena_move: 1.2
  arena_min_gain: 0.5

approach_tube:
  # Lidar range to the tube's surface to stop at. On its way to pre-grasp the
  # gripper comes down past the tube's top 0.326 m ahead of the robot centre, and it
  # grasps 0.339 m ahead; both must be within 18 mm of the tube's axis, so the axis
  # is aimed at about 0.33 m (surface 0.3075 m). The lidar's near-range reading runs
  # about 4 mm short, and the approach stops as soon as it is within tolerance.
  stop_range: 0.303
  range_tolerance: 0.004
  # Speed ramps down to final_speed over the last slowdown_distance, so the
  # lidar's rate does not make the robot overshoot the stop.
  slowdown_distance: 0.35
  cruise_speed: 0.30
  final_speed: 0.03
  bearing_gain: 1.6
  # Centred enough to grasp: the gripper's envelope is +-18 mm at 0.34 m.
  bearing_tolerance: 0.02
  # Forward motion only while the target is within this bearing.
  forward_bearing_limit: 0.20
  lidar_window: 0.04
  lost_after_s: 2.0

approach_tag:
  stop_range: 0.46
  range_tolerance: 0.01
  slowdown_distance: 0.35
  cruise_speed: 0.30
  final_speed: 0.05
  bearing_gain: 1.6
  bearing_tolerance: 0.04
  forward_bearing_limit: 0.25
  lidar_window: 0.05
  lost_after_s: 2.0

line_up:
  # Before approaching a tag the robot lines up in front of its board: the board's
  # face is fitted to the lidar points within fit_radius of the tag's spot, and when
  # the robot sees it more than max_off_normal off its normal it first drives to the
  # point standoff in front of the board, then turns to face the tag.
  standoff: 0.75
  max_off_normal: 0.4
  fit_radius: 0.25
  min_points: 5
  # A board edge-on to the lidar gives too few points to fit. The marker's width over
  # its height is then the cosine of the angle off its normal; below this (about 60
  # degrees off) the tag counts as seen from the side and the line-up fails, so a
  # recovery looks from elsewhere.
  min_face_ratio: 0.5
  speed: 0.30
  goal_tolerance: 0.05
  facing_tolerance: 0.08

avoidance:
  # An approach checks the lidar for something between the robot and its target (a
  # corridor as wide as the body, with a margin) and steers past it on the side
  # nearer the target, keeping this lateral clearance, by at most max_detour off
  # the target's bearing so the camera keeps it in view.
  corridor_half_width: 0.22
  # Readings nearer than min_reading_ahead ahead of the centre are the robot's own;
  # a reading with no neighbouring beam within spike_gap of its range is a lidar
  # spike, not a surface (real things return several neighbouring beams).
  min_reading_ahead: 0.12
  spike_gap: 0.05
  pass_clearance: 0.25
  max_detour: 0.5
  # Obstacles nearer the target than this belong to it (a board, the tube itself).
  target_margin: 0.15
  # Approaching a tag, lidar points within surface_band of its board's fitted face
  # belong to the board or the wall it hangs on, not to something in the way (from
  # an oblique angle the wall beside the board reaches into the corridor).
  surface_band: 0.05
  # Passing speed; an obstacle nearer than min_pass_distance is backed away from first.
  pass_speed: 0.12
  min_pass_distance: 0.35
  # A detour ends once the corridor, narrowed by exit_narrowing, stayed clear this long.
  exit_narrowing: 0.04
  clear_for_s: 1.0
  # A detour may turn the target out of view: from the first detour after a sighting
  # until the next sighting the approach steers by where the target was seen, and
  # gives up only after this long without seeing it (else lost_after_s).
  lost_while_passing_s: 8.0
  # An approach whose distance to go did not shrink by progress_min within
  # progress_window_s fails, so a recovery can try from elsewhere.
  progress_min: 0.05
  progress_window_s: 10.0
  # Commanded forward this long without moving this far: blocked.
  stuck_after_s: 2.0
  stuck_distance: 0.02
  # Whatever an approach steers for (the target, a detour, a heading kept after one),
  # it drives forward only into room: the speed is at most room_gain times the
  # distance left before a circle of swept_radius (the body's 0.17 m and a margin)
  # touches anything the lidar or the floor memory holds (beyond min_reading_ahead
  # of the centre), beside the front of the body too; a detour goes on while that
  # room would hold the robot still. The lidar guard is off on an approach, which
  # ends near its target, and a detour kept on past an obstacle has driven the body
  # into the wall beside a board (nominal seeds 2250, 2272, 2274 with all faults), or
  # ended with the tube it passed beside the front of the body, which then knocked
  # it over (2454). Both kinds of target end farther off (stop ranges 0.30, 0.46).
  swept_radius: 0.19
  room_gain: 1.0
  # Held still so, the robot turns away from what holds it: to max_detour past the
  # target's bearing, and at least until that point lies behind the front of the
  # circle, by this margin. Turning to max_detour alone, the robot already faced that
  # way with a tube beside its front, and stood there until "no progress" (randomized
  # seed 3731; tuned on it).
  turn_away_margin: 0.1

# What the lidar does not see (it scans above flat things on the floor): spots the
# bumper touched and the near edges of lying blobs of a tube's colour (a folder, a
# book, a fallen tube; in the randomized world the decoy, 3-8 cm high, which the
# body hit again and again on the way to a board) are remembered in the odometry
# frame for memory_s, at most max_points of them, and join the scan's points in
# every path check. A bump is put bump_distance ahead of the centre in its frame's
# direction (the Create 3's bumper arc, radius about 0.17 m); a blob's near edge is
# sampled at edge_points columns.
floor_obstacles:
  memory_s: 30.0
  max_points: 400
  bump_distance: 0.2
  edge_points: 5

arm:
  # The named pose (arm.yaml) a tube is carried in between grasp and place.
  carry_pose: stow
  # A pose is reached when every joint is within this of its target.
  joint_tolerance: 0.03
  # An arm motion gets ruckig's duration plus this before it counts as failed.
  timeout_margin_s: 2.0

gripper:
  position_tolerance: 0.002
  timeout_margin_s: 1.0
  # Between two joint-state readings the gripper moving less than this has stopped.
  still_change: 0.0002
  # Holding a tube: the closed gripper stalls on it (about 0.004 m) instead of
  # reaching its closed position (-0.01 m).
  holding_min_opening: -0.003
  # The camera sees the lifted tube as a large blob of its colour near the centre,
  # reaching above the horizon: a tube standing on the floor (0.25 m) is about as
  # tall as the camera is high (0.2435 m, robot_geometry.yaml), so its top is a few
  # pixels above the horizon, while a lifted one rises well above it. The area only
  # keeps small blobs out (the rise tells a held tube from a standing one): at 1500 a
  # lifted 4 cm tube in a dim room, 11-12 px by 128 (1150 px), went unseen twice and
  # its action was given up on (randomized seed 3726; tuned on it).
  held_min_area_px: 800.0
  held_max_bearing: 0.25
  held_min_rise_px: 15.0
  # Better, where the tube was in view as the gripper closed: the lift (arm.yaml's
  # grasp to low_lift) raises its top by about 20 px at the grasp's 0.34 m, whatever
  # the tube's height and the camera's pitch; a tube left standing does not rise.
  held_min_lift_px: 10.0
  # Frames to wait for that view after the lift, seconds.
  held_check_s: 1.0
  # The verified tube is held just off the floor (arm.yaml's low_lift) until this
  # long after the gripper closed on it (the lift and the check count) before it is
  # carried: a grasp that slips soon after closing (the simulator's grasp_slip does
  # within 5 s) sets the tube down standing there, where it can be grasped again,
  # rather than dropping it from the carry pose.
  hold_s: 5.0

face_while_holding:
  # During that hold the robot turns towards where it last saw the tag the tube goes
  # to, so the search after the lift starts facing it. The low gripper and tube then
  # sweep an arc out to sweep_reach from the centre (they reach 0.36 m): the turn goes
  # on only while nothing the lidar or the floor memory holds lies within that reach
  # over the angle still to turn and sweep_margin either side, other than the held
  # tube itself (the lidar sees it within held_tube_radius of held_tube_ahead
  # straight ahead); else the robot stays as it is and the search turns later.
  sweep_reach: 0.5
  sweep_margin: 0.3
  held_tube_ahead: 0.34
  held_tube_radius: 0.08

place:
  back_away_distance: 0.14
  back_away_speed: 0.15
  # After backing away the tag must be in view within this turn either side, swept
  # at this fraction of the search turn speed.
  verify_turn_angle: 1.0
  verify_turn_fraction: 0.5
  # Looking for the tube at the tag gives up after this long.
  verify_s: 8.0

recovery:
  back_up_distance: 0.14
  back_up_speed: 0.15
  turn_angle: 1.57
  # Range behind the robot needed to back up.
  rear_clearance: 0.35
  # An action whose placement keeps failing to stick is started at most this often.
  max_action_starts: 3

safety:
  # Moving with something nearer than this (from the robot centre; the body's radius
  # is 0.17 m) within the window around the direction of travel trips the guard.
  obstacle_range: 0.22
  obstacle_window: 0.6
  # Commands slower than these do not count as travel; odometry slower than these
  # is a base at rest (an approach ends only then).
  moving_speed: 0.005
  turning_speed: 0.05
  # After a trip the robot stays stopped at least this long.
  hold_s: 0.5
  # Hazards count when reported within this age: a bump or cliff stops forward
  # travel, the backup limit may end a reverse (backup_blocked_s).
  hazard_age_s: 0.5
  # The most any one step backs up. The Create 3 with safety on backs up at most
  # 0.15 m since it last drove forward, reporting the backup-limit hazard from
  # 0.05 m left (iRobot's create3_sim); beyond it the base brakes and stays put.
  max_reverse: 0.14
  # A reverse the base has not followed for this long while it reports the backup
  # limit ends (after a slow link's delay the base would have moved by then).
  backup_blocked_s: 0.5

timeouts:
  # Per step (each one also bounded by its own logic), per action, per mission.
  look_around_s: 15.0
  approach_s: 45.0
  vantage_s: 15.0
  grasp_s: 30.0
  place_s: 30.0
  action_s: 400.0
  mission_s: 1500.0
