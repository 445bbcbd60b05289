"""OpenMANIPULATOR-X joint limits, named poses and gripper settings from ``config/arm.yaml``.

The file has two sections: ``arm`` (joint names, per-joint position, velocity,
acceleration and jerk limits, the trajectory sample period and named poses) and
``gripper`` (its joint, limits, open and close positions and effort).
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

from bt_executor.common.paths import config_file
from bt_executor.motion.config_fields import ConfigFields
from bt_executor.motion.jerk_limited_profile import JointLimits

ARM_CONFIG_FILE = "arm.yaml"

_ARM_KEYS = (
    "joints",
    "position_min",
    "position_max",
    "max_velocity",
    "max_acceleration",
    "max_jerk",
    "sample_period",
    "poses",
)
_GRIPPER_KEYS = (
    "joint",
    "position_min",
    "position_max",
    "max_velocity",
    "max_acceleration",
    "max_jerk",
    "open",
    "close",
    "max_effort",
)


@dataclass(frozen=True)
class GripperConfig:
    """The gripper joint (metres of ``gripper_left_joint``), its limits and its two positions."""

    joint: str
    position_min: float
    position_max: float
    max_velocity: float
    max_acceleration: float
    max_jerk: float
    open: float
    close: float
    max_effort: float


@dataclass(frozen=True)
class ArmConfig(JointLimits):
    """Arm joint limits (rad, rad/s, rad/s^2, rad/s^3), as the ruckig planner takes them,
    with the trajectory's sample period (s), the named poses and the gripper.

    All per-joint tuples are ordered as ``joints``; ``poses`` is read-only.
    """

    sample_period: float
    poses: Mapping[str, tuple[float, ...]]
    gripper: GripperConfig

    def pose(self, name: str) -> tuple[float, ...]:
        """Returns the joint positions of a named pose.

        Raises:
            ValueError: ``name`` is not a known pose; the message lists the known ones.
        """
        try:
            return self.poses[name]
        except KeyError:
            raise ValueError(f"unknown arm pose {name!r}; known poses: {', '.join(self.poses)}") from None


def load_arm_config(path: Path | str | None = None) -> ArmConfig:
    """Loads and checks an arm configuration file.

    Args:
        path: the YAML file; ``None`` for the shipped ``config/arm.yaml``.

    Returns:
        The checked configuration.

    Raises:
        ConfigError (a ValueError): naming the file and key for a missing key, a list of the
            wrong length, a non-positive limit, empty limits or a pose outside the limits.
    """
    top = ConfigFields.load(config_file(ARM_CONFIG_FILE) if path is None else path)
    top.reject_unknown(("arm", "gripper"))
    arm = top.section("arm")
    arm.reject_unknown(_ARM_KEYS)
    joints = arm.strings("joints")
    count = len(joints)
    position_min = arm.numbers("position_min", count)
    position_max = arm.numbers("position_max", count)
    for joint, low, high in zip(joints, position_min, position_max):
        if low >= high:
            raise arm.error("position_min", f"{joint}: lower limit {low} is not below upper limit {high}")
    poses = arm.section("poses")
    if not poses.keys():
        raise arm.error("poses", "no poses defined")
    return ArmConfig(
        joints=joints,
        position_min=position_min,
        position_max=position_max,
        max_velocity=arm.numbers("max_velocity", count, positive=True),
        max_acceleration=arm.numbers("max_acceleration", count, positive=True),
        max_jerk=arm.numbers("max_jerk", count, positive=True),
        sample_period=arm.number("sample_period", positive=True),
        poses=MappingProxyType(_read_poses(poses, joints, position_min, position_max)),
        gripper=_read_gripper(top.section("gripper")),
    )


def _read_poses(
    poses: ConfigFields,
    joints: tuple[str, ...],
    position_min: tuple[float, ...],
    position_max: tuple[float, ...],
) -> dict[str, tuple[float, ...]]:
    result = {}
    for name in poses.keys():
        positions = poses.numbers(name, len(joints))
        for joint, value, low, high in zip(joints, positions, position_min, position_max):
            if not low <= value <= high:
                raise poses.error(name, f"{joint} = {value} is outside its limits [{low}, {high}]")
        result[name] = positions
    return result


def _read_gripper(gripper: ConfigFields) -> GripperConfig:
    gripper.reject_unknown(_GRIPPER_KEYS)
    low = gripper.number("position_min")
    high = gripper.number("position_max")
    if low >= high:
        raise gripper.error("position_min", f"lower limit {low} is not below upper limit {high}")
    positions = {}
    for key in ("open", "close"):
        value = gripper.number(key)
        if not low <= value <= high:
            raise gripper.error(key, f"{value} is outside the gripper limits [{low}, {high}]")
        positions[key] = value
    return GripperConfig(
        joint=gripper.string("joint"),
        position_min=low,
        position_max=high,
        max_velocity=gripper.number("max_velocity", positive=True),
        max_acceleration=gripper.number("max_acceleration", positive=True),
        max_jerk=gripper.number("max_jerk", positive=True),
        open=positions["open"],
        close=positions["close"],
        max_effort=gripper.number("max_effort", positive=True),
    )
