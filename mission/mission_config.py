"""The mission's parameters (``config/mission.yaml``) as checked, frozen records.

Every number the behaviours and trees act on lives in that file. Each field is
declared with its allowed range (:func:`bounded`), which the loader checks and which
``bt_executor``'s ROS parameter of the same value is checked against; a missing,
unknown or out-of-range value is reported with the file, the dotted key and the range.
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any, get_type_hints

from bt_executor.common.config_fields import Bounds, ConfigFileError, YamlFields, bounded, bounds_of, check_choice
from bt_executor.common.paths import config_file
from bt_executor.mission.operator_requests import OPERATOR_MODES
from bt_executor.motion.base_velocity import ANGULAR_SPEED, LINEAR_SPEED

# The ranges of the tuning values. Each keeps the shipped value well inside and stops
# where a value would waste or endanger a mission rather than tune it. Speeds use the
# Create 3's limits (motion.base_velocity): a step cannot drive faster than the base.

# Base commands go out on every tick and the Create 3 stops 0.5 s after the last one,
# so at least 2 Hz; above 100 Hz the tree's work per tick outruns the sensors (15 Hz
# camera, 7.5 Hz lidar) and the simulator steps a mission for ever.
_TICK_RATE = Bounds(low=2.0, high=100.0, unit="Hz")
# A sensor older than 10 s describes a robot that has moved on.
_STALE = Bounds(low=0.0, high=10.0, low_open=True, unit="s")
# A sensor silent for a minute leaves the robot blind for a minute: stop sooner.
_GIVE_UP = Bounds(low=0.0, high=60.0, low_open=True, unit="s")
_HISTORY = Bounds(low=0.0, high=30.0, low_open=True, unit="s")
# Distances, radii and clearances: nothing farther than the lidar's 12 m is seen.
_DISTANCE = Bounds(low=0.0, high=12.0, low_open=True, unit="m", why="the lidar's range")
_TOLERANCE = Bounds(low=0.0, high=0.5, low_open=True, unit="m")
# Half a radian (about 30 degrees) off is no longer aimed at anything.
_ANGLE_TOLERANCE = Bounds(low=0.0, high=0.5, low_open=True, unit="rad")
# A bearing or window beyond a quarter turn is beside the robot, out of the camera's view.
_BEARING = Bounds(low=0.0, high=math.pi / 2, low_open=True, unit="rad")
# A turn of more than two full turns sees nothing the first two did not.
_TURN = Bounds(low=0.0, high=4 * math.pi, low_open=True, unit="rad")
# A proportional loop with a delay rings above a gain-latency product of about 1
# and is unstable above pi/2.
_GAIN_LATENCY = Bounds(low=0.0, high=1.5, low_open=True)
# Proportional gains per second: at the 20 Hz tick a gain of 20 corrects a whole error
# in one tick, and more overshoots every tick.
_GAIN = Bounds(low=0.0, high=20.0, low_open=True, unit="1/s")
# A share of another value (a turn speed, a marker's width over its height): above 1
# it would exceed what it is a share of.
_FRACTION = Bounds(low=0.0, high=1.0, low_open=True)
_TUBE_SIZE = Bounds(low=0.0, high=0.2, low_open=True, unit="m")
# Image areas and heights: far beyond the 250 x 250 preview, yet finite.
_AREA = Bounds(low=0.0, high=1e6, low_open=True, unit="px")
_PIXELS = Bounds(low=0.0, high=1000.0, low_open=True, unit="px")
_ASPECT = Bounds(low=0.0, high=20.0, low_open=True)
# Frames in a row: 100 is several seconds of camera frames, longer than any step waits.
_FRAMES = Bounds(low=1, high=100, whole=True, unit="frames")
_DIRECTIONS = Bounds(low=1, high=360, whole=True, unit="directions")
# A line fit needs two points.
_FIT_POINTS = Bounds(low=2, high=1000, whole=True, unit="points")
_ATTEMPTS = Bounds(low=1, high=100, whole=True, unit="starts")
# Moves of the arena search (0: none); each one adds a look-around.
_SPOTS = Bounds(low=0, high=20, whole=True, unit="spots")
# Remembered points are checked on every tick by every base controller: beyond ten
# thousand they would cost more than the scan's few hundred.
_MEMORY_POINTS = Bounds(low=1, high=10000, whole=True, unit="points")
# The gripper's travel (arm.yaml: -0.011 to 0.02 m).
_GRIPPER_POSITION = Bounds(low=-0.011, high=0.02, unit="m", why="the gripper's travel")
_GRIPPER_TRAVEL = Bounds(low=0.0, high=0.031, low_open=True, unit="m", why="the gripper's travel")
# Waits within a step, timeouts of a step, of an action and of the mission: each a few
# times the shipped value, so a typo of a digit too many is refused.
_STEP_TIME = Bounds(low=0.0, high=60.0, low_open=True, unit="s")
_STEP_TIMEOUT = Bounds(low=0.0, high=600.0, low_open=True, unit="s")
_ACTION_TIMEOUT = Bounds(low=0.0, high=3600.0, low_open=True, unit="s")
_MISSION_TIMEOUT = Bounds(low=0.0, high=7200.0, low_open=True, unit="s")


class MissionConfigError(ConfigFileError):
    """The mission YAML is missing, unreadable or holds a bad value (the message names the key)."""


@dataclasses.dataclass(frozen=True)
class SensorConfig:
    camera_stale_s: float = bounded(_STALE)
    scan_stale_s: float = bounded(_STALE)
    odometry_stale_s: float = bounded(_STALE)
    joint_states_stale_s: float = bounded(_STALE)
    lost_after_s: float = bounded(_GIVE_UP)
    odometry_history_s: float = bounded(_HISTORY)


@dataclasses.dataclass(frozen=True)
class TubeConfig:
    diameter: float = bounded(_TUBE_SIZE)
    min_area_px: float = bounded(_AREA)
    standing_min_aspect: float = bounded(_ASPECT)
    standing_top_ratio: float = bounded(_FRACTION)
    fallen_frames: int = bounded(_FRAMES)
    fallen_radius: float = bounded(_DISTANCE)
    at_tag_radius: float = bounded(_DISTANCE)
    at_tag_view_min: float = bounded(_DISTANCE)
    at_tag_view_max: float = bounded(_DISTANCE)
    at_tag_view_bearing: float = bounded(_BEARING)
    set_down_by_others_view_max: float = bounded(_DISTANCE)
    present_frames: int = bounded(_FRAMES)
    absent_frames: int = bounded(_FRAMES)
    near_tag_bearing: float = bounded(_BEARING)
    hidden_tag_memory_s: float = bounded(_HISTORY)


@dataclasses.dataclass(frozen=True)
class MotionControlConfig:
    turn_tolerance: float = bounded(_ANGLE_TOLERANCE)
    heading_gain: float = bounded(_GAIN)
    min_turn_speed: float = bounded(ANGULAR_SPEED)
    drive_tolerance: float = bounded(_TOLERANCE)
    distance_gain: float = bounded(_GAIN)
    min_drive_speed: float = bounded(LINEAR_SPEED)
    turn_first_above: float = bounded(_BEARING)
    latency_memory_s: float = bounded(_HISTORY)
    max_gain_latency: float = bounded(_GAIN_LATENCY)


@dataclasses.dataclass(frozen=True)
class SearchConfig:
    turn_speed: float = bounded(ANGULAR_SPEED)
    turn_angle: float = bounded(_TURN)
    confirm_frames: int = bounded(_FRAMES)
    glimpse_turn_fraction: float = bounded(_FRACTION)
    vantage_distance: float = bounded(_DISTANCE)
    vantage_speed: float = bounded(LINEAR_SPEED)
    vantage_clearance: float = bounded(_DISTANCE)
    vantage_window: float = bounded(_BEARING)
    vantage_turn_tolerance: float = bounded(_ANGLE_TOLERANCE)
    vantage_candidates: int = bounded(_DIRECTIONS)
    vantage_open_range: float = bounded(_DISTANCE)
    vantage_visited_radius: float = bounded(_DISTANCE)
    vantage_min_move: float = bounded(_DISTANCE)
    arena_spots: int = bounded(_SPOTS)
    arena_move: float = bounded(_DISTANCE)
    arena_min_gain: float = bounded(_DISTANCE)


@dataclasses.dataclass(frozen=True)
class ApproachConfig:
    stop_range: float = bounded(_DISTANCE)
    range_tolerance: float = bounded(_TOLERANCE)
    slowdown_distance: float = bounded(_DISTANCE)
    cruise_speed: float = bounded(LINEAR_SPEED)
    final_speed: float = bounded(LINEAR_SPEED)
    bearing_gain: float = bounded(_GAIN)
    bearing_tolerance: float = bounded(_ANGLE_TOLERANCE)
    forward_bearing_limit: float = bounded(_BEARING)
    lidar_window: float = bounded(_BEARING)
    lost_after_s: float = bounded(_STEP_TIME)


@dataclasses.dataclass(frozen=True)
class LineUpConfig:
    standoff: float = bounded(_DISTANCE)
    max_off_normal: float = bounded(_BEARING)
    fit_radius: float = bounded(_DISTANCE)
    min_points: int = bounded(_FIT_POINTS)
    min_face_ratio: float = bounded(_FRACTION)
    speed: float = bounded(LINEAR_SPEED)
    goal_tolerance: float = bounded(_TOLERANCE)
    facing_tolerance: float = bounded(_ANGLE_TOLERANCE)


@dataclasses.dataclass(frozen=True)
class AvoidanceConfig:
    corridor_half_width: float = bounded(_DISTANCE)
    min_reading_ahead: float = bounded(_DISTANCE)
    spike_gap: float = bounded(_DISTANCE)
    pass_clearance: float = bounded(_DISTANCE)
    max_detour: float = bounded(_BEARING)
    target_margin: float = bounded(_DISTANCE)
    surface_band: float = bounded(_DISTANCE)
    pass_speed: float = bounded(LINEAR_SPEED)
    min_pass_distance: float = bounded(_DISTANCE)
    exit_narrowing: float = bounded(_DISTANCE)
    clear_for_s: float = bounded(_STEP_TIME)
    lost_while_passing_s: float = bounded(_STEP_TIME)
    progress_min: float = bounded(_DISTANCE)
    progress_window_s: float = bounded(_STEP_TIME)
    stuck_after_s: float = bounded(_STEP_TIME)
    stuck_distance: float = bounded(_DISTANCE)
    swept_radius: float = bounded(_DISTANCE)
    room_gain: float = bounded(_GAIN)
    turn_away_margin: float = bounded(_BEARING)


@dataclasses.dataclass(frozen=True)
class ArmStepConfig:
    carry_pose: str
    joint_tolerance: float = bounded(_ANGLE_TOLERANCE)
    timeout_margin_s: float = bounded(_STEP_TIME)


@dataclasses.dataclass(frozen=True)
class GripperStepConfig:
    position_tolerance: float = bounded(_GRIPPER_TRAVEL)
    timeout_margin_s: float = bounded(_STEP_TIME)
    still_change: float = bounded(_GRIPPER_TRAVEL)
    holding_min_opening: float = bounded(_GRIPPER_POSITION)
    held_min_area_px: float = bounded(_AREA)
    held_max_bearing: float = bounded(_BEARING)
    held_min_rise_px: float = bounded(_PIXELS)
    held_min_lift_px: float = bounded(_PIXELS)
    held_check_s: float = bounded(_STEP_TIME)
    hold_s: float = bounded(_STEP_TIME)


@dataclasses.dataclass(frozen=True)
class FaceWhileHoldingConfig:
    sweep_reach: float = bounded(_DISTANCE)
    sweep_margin: float = bounded(_BEARING)
    held_tube_ahead: float = bounded(_DISTANCE)
    held_tube_radius: float = bounded(_DISTANCE)


@dataclasses.dataclass(frozen=True)
class PlaceConfig:
    back_away_distance: float = bounded(_DISTANCE)
    back_away_speed: float = bounded(LINEAR_SPEED)
    verify_turn_angle: float = bounded(_TURN)
    verify_turn_fraction: float = bounded(_FRACTION)
    verify_s: float = bounded(_STEP_TIME)


@dataclasses.dataclass(frozen=True)
class RecoveryConfig:
    back_up_distance: float = bounded(_DISTANCE)
    back_up_speed: float = bounded(LINEAR_SPEED)
    turn_angle: float = bounded(_TURN)
    rear_clearance: float = bounded(_DISTANCE)
    max_action_starts: int = bounded(_ATTEMPTS)


@dataclasses.dataclass(frozen=True)
class SafetyConfig:
    obstacle_range: float = bounded(_DISTANCE)
    obstacle_window: float = bounded(_BEARING)
    moving_speed: float = bounded(LINEAR_SPEED)
    turning_speed: float = bounded(ANGULAR_SPEED)
    hold_s: float = bounded(_STEP_TIME)
    hazard_age_s: float = bounded(_STALE)
    max_reverse: float = bounded(_DISTANCE)
    backup_blocked_s: float = bounded(_STEP_TIME)


@dataclasses.dataclass(frozen=True)
class TimeoutConfig:
    look_around_s: float = bounded(_STEP_TIMEOUT)
    approach_s: float = bounded(_STEP_TIMEOUT)
    vantage_s: float = bounded(_STEP_TIMEOUT)
    grasp_s: float = bounded(_STEP_TIMEOUT)
    place_s: float = bounded(_STEP_TIMEOUT)
    action_s: float = bounded(_ACTION_TIMEOUT)
    mission_s: float = bounded(_MISSION_TIMEOUT)


@dataclasses.dataclass(frozen=True)
class FloorObstacleConfig:
    memory_s: float = bounded(_HISTORY)
    max_points: int = bounded(_MEMORY_POINTS)
    bump_distance: float = bounded(_DISTANCE)
    edge_points: int = bounded(_FIT_POINTS)


@dataclasses.dataclass(frozen=True)
class MissionConfig:
    """All of ``mission.yaml``; see the comments in that file for each value."""

    tick_rate_hz: float = bounded(_TICK_RATE)
    sensors: SensorConfig
    tubes: TubeConfig
    motion_control: MotionControlConfig
    search: SearchConfig
    approach_tube: ApproachConfig
    approach_tag: ApproachConfig
    line_up: LineUpConfig
    avoidance: AvoidanceConfig
    floor_obstacles: FloorObstacleConfig
    arm: ArmStepConfig
    gripper: GripperStepConfig
    face_while_holding: FaceWhileHoldingConfig
    place: PlaceConfig
    recovery: RecoveryConfig
    safety: SafetyConfig
    timeouts: TimeoutConfig
    operator: str

    @property
    def tick_period(self) -> float:
        """Seconds between ticks."""
        return 1.0 / self.tick_rate_hz


class _MissionFields(YamlFields):
    """One mapping of the mission YAML, read key by key; see ``YamlFields``."""

    error_type = MissionConfigError


def load_mission_config(path: str | Path | None = None) -> MissionConfig:
    """Reads and checks the mission parameters.

    Args:
        path: the YAML file; ``None`` for the shipped ``config/mission.yaml``.

    Returns:
        The parameters.

    Raises:
        MissionConfigError: naming the file and the key for a missing file, a missing or
            unknown key, a value of the wrong type, or a value outside its range.
    """
    fields = _MissionFields.load(config_file("mission.yaml") if path is None else path)
    config = _read_record(MissionConfig, fields)
    try:
        check_choice(config.operator, OPERATOR_MODES)
    except ValueError as error:
        raise fields.error("operator", str(error)) from None
    return config


def _read_record(record_type: type, fields: _MissionFields) -> Any:
    hints = get_type_hints(record_type)
    names = [field.name for field in dataclasses.fields(record_type)]
    fields.reject_unknown(names)
    values: dict[str, Any] = {}
    for name in names:
        if dataclasses.is_dataclass(hints[name]):
            values[name] = _read_record(hints[name], fields.section(name))
        elif hints[name] is str:
            values[name] = fields.string(name)
        else:
            values[name] = fields.bounded(name, bounds_of(record_type, name))
    return record_type(**values)
