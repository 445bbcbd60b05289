"""Specification of loading arm limits and named poses (config/arm.yaml)."""
from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

from bt_executor.common.paths import config_file
from bt_executor.motion.arm_config import load_arm_config
from bt_executor.robot.types import ARM_JOINTS, GRIPPER_JOINT


def shipped_yaml() -> dict:
    return yaml.safe_load(config_file("arm.yaml").read_text())


def write_yaml(folder: Path, data: dict) -> Path:
    path = folder / "arm.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_shipped_file_names_the_robot_joints_and_every_pose_the_tree_uses():
    config = load_arm_config()
    assert config.joints == ARM_JOINTS
    assert config.gripper.joint == GRIPPER_JOINT
    assert {"stow", "pre_grasp", "grasp", "lift", "place"} <= set(config.poses)


def test_shipped_limits_lie_within_the_published_openmanipulator_limits():
    config = load_arm_config()
    published_min = (-3.141592653589793, -1.5, -1.5, -1.7)
    published_max = (3.141592653589793, 1.5, 1.4, 1.97)
    assert all(ours >= theirs for ours, theirs in zip(config.position_min, published_min))
    assert all(ours <= theirs for ours, theirs in zip(config.position_max, published_max))
    assert all(v <= 4.8 for v in config.max_velocity)
    assert -0.011 <= config.gripper.position_min < config.gripper.position_max <= 0.02


def test_pose_returns_the_file_values_in_joint_order(tmp_path):
    data = shipped_yaml()
    data["arm"]["poses"]["wave"] = [0.5, -0.25, 0.125, 1.0]
    config = load_arm_config(write_yaml(tmp_path, data))
    assert config.pose("wave") == (0.5, -0.25, 0.125, 1.0)


def test_unknown_pose_lists_the_known_names():
    config = load_arm_config()
    with pytest.raises(ValueError, match="unknown arm pose 'wave'.*stow.*grasp"):
        config.pose("wave")


def test_poses_cannot_be_changed_through_the_config():
    config = load_arm_config()
    with pytest.raises(TypeError):
        config.poses["stow"] = (0.0, 0.0, 0.0, 0.0)


def test_a_missing_file_is_named(tmp_path):
    missing = tmp_path / "nowhere.yaml"
    with pytest.raises(ValueError, match=rf"^{re.escape(str(missing))}: file not found"):
        load_arm_config(missing)


def test_text_that_is_not_yaml_is_reported_with_its_line(tmp_path):
    path = tmp_path / "arm.yaml"
    path.write_text("arm:\n  joints: [joint1\n  poses: {\n")
    with pytest.raises(ValueError, match=rf"^{re.escape(str(path))}: not valid YAML at line \d+"):
        load_arm_config(path)


def _mutated(tmp_path: Path, change) -> Path:
    data = shipped_yaml()
    change(data)
    return write_yaml(tmp_path, data)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda d: d["arm"].pop("max_jerk"), r"arm\.max_jerk: missing"),
        (lambda d: d.pop("gripper"), r"gripper: missing"),
        (lambda d: d["gripper"].pop("close"), r"gripper\.close: missing"),
        (lambda d: d["arm"].__setitem__("max_velocity", [0.9, 0.9, 0.9]), r"arm\.max_velocity: expected 4 numbers, got 3"),
        (lambda d: d["arm"]["poses"].__setitem__("grasp", [0.0, 0.9, -0.35]), r"arm\.poses\.grasp: expected 4 numbers, got 3"),
        (lambda d: d["arm"]["poses"].__setitem__("grasp", [0.0, 1.6, -0.35, 0.0]), r"arm\.poses\.grasp: joint2 = 1\.6 is outside its limits \[-1\.5, 1\.5\]"),
        (lambda d: d["arm"].__setitem__("max_acceleration", [3.7, 0.0, 3.7, 3.7]), r"arm\.max_acceleration\[1\]: must be positive, got 0"),
        (lambda d: d["arm"].__setitem__("sample_period", -0.02), r"arm\.sample_period: must be positive"),
        (lambda d: d["gripper"].__setitem__("max_jerk", 0), r"gripper\.max_jerk: must be positive"),
        (lambda d: d["arm"].__setitem__("max_jerk", [20.0, "fast", 20.0, 20.0]), r"arm\.max_jerk\[1\]: expected a finite number, got 'fast'"),
        (lambda d: d["arm"].__setitem__("sample_period", True), r"arm\.sample_period: expected a finite number, got True"),
        (lambda d: d["arm"].__setitem__("position_min", [-3.0, 1.5, -1.5, -1.7]), r"arm\.position_min: joint2: lower limit 1\.5 is not below upper limit 1\.5"),
        (lambda d: d["arm"].__setitem__("joints", ["joint1", "joint1", "joint3", "joint4"]), r"arm\.joints: names must be distinct"),
        (lambda d: d["arm"].__setitem__("poses", {}), r"arm\.poses: no poses defined"),
        (lambda d: d["arm"].__setitem__("max_jerks", [1, 1, 1, 1]), r"unknown key max_jerks in arm"),
        (lambda d: d["gripper"].__setitem__("open", 0.03), r"gripper\.open: 0\.03 is outside the gripper limits"),
    ],
    ids=[
        "missing arm key",
        "missing section",
        "missing gripper key",
        "limit list too short",
        "pose too short",
        "pose outside limits",
        "zero acceleration",
        "negative sample period",
        "zero gripper jerk",
        "text for a number",
        "boolean for a number",
        "empty position range",
        "duplicate joint",
        "no poses",
        "misspelt key",
        "gripper open outside limits",
    ],
)
def test_bad_files_are_rejected_naming_file_and_key(tmp_path, change, message):
    path = _mutated(tmp_path, change)
    with pytest.raises(ValueError, match=rf"^{re.escape(str(path))}: {message}"):
        load_arm_config(path)
