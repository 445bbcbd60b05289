"""The parameter bundle every mission behaviour is built with.

One record gathers the five shipped files the tree acts on, so a factory passes one
object down instead of five: ``mission.yaml`` (steps, timeouts, safety), ``arm.yaml``
(limits, named poses, gripper), ``base.yaml`` (Create 3 limits),
``perception.yaml`` (colours, tag size, lidar mounting) and ``robot_geometry.yaml``
(where the camera, the lidar and the arm sit, which the simulator reads too).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from bt_executor.common.paths import config_file
from bt_executor.mission.mission_config import MissionConfig, MissionConfigError, load_mission_config
from bt_executor.motion.arm_config import ArmConfig, load_arm_config
from bt_executor.motion.base_velocity import BaseLimits, load_base_limits
from bt_executor.perception.perception_config import PerceptionConfig, load_perception_config
from bt_executor.robot.geometry import RobotGeometry, load_robot_geometry


@dataclass(frozen=True)
class Parameters:
    """Everything the behaviours are configured with.

    Args:
        mission: the mission steps' parameters.
        arm: arm limits, named poses and the gripper.
        base: base speed and acceleration limits.
        perception: colour ranges, tag size, lidar mounting.
        geometry: the camera's, the lidar's and the arm's places on the robot.
    """

    mission: MissionConfig
    arm: ArmConfig
    base: BaseLimits
    perception: PerceptionConfig
    geometry: RobotGeometry


def load_parameters(
    mission_path: str | Path | None = None,
    arm_path: str | Path | None = None,
    base_path: str | Path | None = None,
    perception_path: str | Path | None = None,
    geometry_path: str | Path | None = None,
) -> Parameters:
    """Loads the five files, each defaulting to its shipped copy under ``config/``.

    Raises:
        ValueError: the loaders' errors, each naming its file and key; a carry pose
            that ``arm.yaml`` does not name.
    """
    mission = load_mission_config(mission_path)
    arm = load_arm_config(arm_path)
    if mission.arm.carry_pose not in arm.poses:
        raise MissionConfigError(f"{mission_path or config_file('mission.yaml')}: arm.carry_pose "
                                 f"{mission.arm.carry_pose!r} is not a pose of the arm config "
                                 f"(known: {', '.join(sorted(arm.poses))})")
    return Parameters(
        mission=mission,
        arm=arm,
        base=load_base_limits(base_path),
        perception=load_perception_config(config_file("perception.yaml") if perception_path is None
                                          else perception_path),
        geometry=load_robot_geometry(geometry_path),
    )
