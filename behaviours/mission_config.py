"""The mission's parameters (``config/mission.yaml``) as checked, frozen records.

Every number the behaviours and trees act on lives in that file; a missing, unknown
or non-positive value is reported with the file and the dotted key at fault.
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any, get_type_hints

import yaml

from bt_executor.common.config_fields import text_number_hint
from bt_executor.common.input_files import read_input_text
from bt_executor.common.paths import config_file


class MissionConfigError(ValueError):
    """The mission YAML is missing, unreadable or holds a bad value (the message names the key)."""


@dataclasses.dataclass(frozen=True)
class SensorConfig:
    camera_stale_s: float
    scan_stale_s: float
    odometry_stale_s: float
    joint_states_stale_s: float
    lost_after_s: float
    odometry_history_s: float


@dataclasses.dataclass(frozen=True)
class TubeConfig:
    diameter: float
    min_area_px: float
    standing_min_aspect: float
    fallen_frames: int
    at_tag_radius: float
    at_tag_view_min: float
    at_tag_view_max: float
    at_tag_view_bearing: float
    present_frames: int
    absent_frames: int
    near_tag_bearing: float
    camera_height: float
    camera_forward_offset: float


@dataclasses.dataclass(frozen=True)
class MotionControlConfig:
    turn_tolerance: float
    heading_gain: float
    min_turn_speed: float
    drive_tolerance: float
    distance_gain: float
    min_drive_speed: float
    turn_first_above: float


@dataclasses.dataclass(frozen=True)
class SearchConfig:
    turn_speed: float
    turn_angle: float
    confirm_frames: int
    glimpse_turn_fraction: float
    vantage_distance: float
    vantage_speed: float
    vantage_clearance: float
    vantage_window: float
    vantage_turn_tolerance: float
    vantage_candidates: int
    vantage_open_range: float
    vantage_visited_radius: float
    vantage_min_move: float


@dataclasses.dataclass(frozen=True)
class ApproachConfig:
    stop_range: float
    range_tolerance: float
    slowdown_distance: float
    cruise_speed: float
    final_speed: float
    bearing_gain: float
    bearing_tolerance: float
    forward_bearing_limit: float
    lidar_window: float
    lost_after_s: float


@dataclasses.dataclass(frozen=True)
class LineUpConfig:
    standoff: float
    max_off_normal: float
    fit_radius: float
    min_points: int
    min_face_ratio: float
    speed: float
    goal_tolerance: float
    facing_tolerance: float


@dataclasses.dataclass(frozen=True)
class AvoidanceConfig:
    corridor_half_width: float
    min_reading_ahead: float
    spike_gap: float
    pass_clearance: float
    max_detour: float
    target_margin: float
    surface_band: float
    pass_speed: float
    min_pass_distance: float
    exit_narrowing: float
    clear_for_s: float
    lost_while_passing_s: float
    progress_min: float
    progress_window_s: float
    stuck_after_s: float
    stuck_distance: float


@dataclasses.dataclass(frozen=True)
class ArmStepConfig:
    carry_pose: str
    joint_tolerance: float
    timeout_margin_s: float


@dataclasses.dataclass(frozen=True)
class GripperStepConfig:
    position_tolerance: float
    timeout_margin_s: float
    still_change: float
    holding_min_opening: float
    held_min_area_px: float
    held_max_bearing: float
    held_min_rise_px: float
    held_check_s: float
    hold_s: float


@dataclasses.dataclass(frozen=True)
class PlaceConfig:
    back_away_distance: float
    back_away_speed: float
    verify_turn_angle: float
    verify_turn_fraction: float
    verify_s: float


@dataclasses.dataclass(frozen=True)
class RecoveryConfig:
    back_up_distance: float
    back_up_speed: float
    turn_angle: float
    rear_clearance: float
    max_action_starts: int


@dataclasses.dataclass(frozen=True)
class SafetyConfig:
    obstacle_range: float
    obstacle_window: float
    moving_speed: float
    turning_speed: float
    hold_s: float


@dataclasses.dataclass(frozen=True)
class TimeoutConfig:
    look_around_s: float
    approach_s: float
    vantage_s: float
    grasp_s: float
    place_s: float
    action_s: float
    mission_s: float


@dataclasses.dataclass(frozen=True)
class MissionConfig:
    """All of ``mission.yaml``; see the comments in that file for each value."""

    tick_rate_hz: float
    sensors: SensorConfig
    tubes: TubeConfig
    motion_control: MotionControlConfig
    search: SearchConfig
    approach_tube: ApproachConfig
    approach_tag: ApproachConfig
    line_up: LineUpConfig
    avoidance: AvoidanceConfig
    arm: ArmStepConfig
    gripper: GripperStepConfig
    place: PlaceConfig
    recovery: RecoveryConfig
    safety: SafetyConfig
    timeouts: TimeoutConfig

    @property
    def tick_period(self) -> float:
        """Seconds between ticks."""
        return 1.0 / self.tick_rate_hz


# Values allowed to be zero or negative (everything else must be positive).
_SIGNED_KEYS = {"gripper.holding_min_opening"}


def load_mission_config(path: str | Path | None = None) -> MissionConfig:
    """Reads and checks the mission parameters.

    Args:
        path: the YAML file; ``None`` for the shipped ``config/mission.yaml``.

    Returns:
        The parameters.

    Raises:
        MissionConfigError: naming the file and the key for a missing file, a missing or
            unknown key, a value of the wrong type, or a non-positive value.
    """
    path = Path(config_file("mission.yaml") if path is None else path)
    try:
        data = yaml.safe_load(read_input_text(path))
    except OSError as error:
        raise MissionConfigError(f"{path}: cannot read the mission config ({error.strerror})") from None
    except UnicodeDecodeError as error:
        raise MissionConfigError(f"{path}: the mission config is not UTF-8 text ({error.reason} at byte "
                                 f"{error.start})") from None
    except yaml.YAMLError as error:
        raise MissionConfigError(f"{path}: not valid YAML ({error})") from None
    return _read_record(MissionConfig, data, path, prefix="")


def _read_record(record_type: type, data: Any, path: Path, prefix: str) -> Any:
    where = prefix.rstrip(".") or "the top level"
    if not isinstance(data, dict):
        raise MissionConfigError(f"{path}: {where} must be a mapping of keys to values")
    hints = get_type_hints(record_type)
    names = [f.name for f in dataclasses.fields(record_type)]
    unknown = sorted(set(data) - set(names))
    if unknown:
        raise MissionConfigError(f"{path}: unknown key {prefix}{unknown[0]} (expected one of {', '.join(names)})")
    values = {}
    for name in names:
        key = prefix + name
        if name not in data:
            raise MissionConfigError(f"{path}: missing key {key}")
        values[name] = _read_value(hints[name], data[name], path, key)
    return record_type(**values)


def _read_value(value_type: type, value: Any, path: Path, key: str) -> Any:
    if dataclasses.is_dataclass(value_type):
        return _read_record(value_type, value, path, key + ".")
    if value_type is str:
        if not isinstance(value, str) or not value:
            raise MissionConfigError(f"{path}: {key} must be a name, got {value!r}")
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise MissionConfigError(f"{path}: {key} must be a number, got {value!r}{text_number_hint(value)}")
    if value_type is int and not float(value).is_integer():
        raise MissionConfigError(f"{path}: {key} must be a whole number, got {value!r}")
    if not math.isfinite(value):
        raise MissionConfigError(f"{path}: {key} must be finite, got {value!r}")
    if key not in _SIGNED_KEYS and value <= 0:
        raise MissionConfigError(f"{path}: {key} must be positive, got {value!r}")
    return value_type(value)
