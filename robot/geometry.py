"""Where the robot's sensors and arm sit: one record, read from ``config/robot_geometry.yaml``.

The tree (distances from the camera, the approach's offsets) and the simulator (what
the camera renders, where the lidar and the arm are) read the same file, so a
measured robot is set once. Every length is in metres in the robot frame
(``base_link``: on the floor, between the wheels; x forward, z up).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from bt_executor.common.config_fields import ConfigFileError, YamlFields
from bt_executor.common.paths import config_file

ROBOT_GEOMETRY_FILE = "robot_geometry.yaml"


class GeometryError(ConfigFileError):
    """The geometry file is missing, unreadable or malformed; the message names file and key."""


class _Fields(YamlFields):
    error_type = GeometryError


@dataclass(frozen=True)
class CameraMount:
    """The OAK-D's RGB optical centre, and its pitch.

    Attributes:
        forward: ahead of the robot centre (negative: behind it).
        height: above the floor.
        tilt: pitch down from level (rad); the tree and the simulator take a level camera.
    """

    forward: float
    height: float
    tilt: float


@dataclass(frozen=True)
class ArmMount:
    """The OpenMANIPULATOR-X's base on the robot and its link lengths.

    Attributes:
        base_forward: the arm base (joint1's axis) ahead of the robot centre.
        base_height: the arm base above the floor.
        joint2_height: joint2's axis above the arm base.
        link2_forward, link2_up: joint2 to joint3 at joint2 = 0.
        link3: joint3 to joint4.
        link4: joint4 to the gripper centre.
    """

    base_forward: float
    base_height: float
    joint2_height: float
    link2_forward: float
    link2_up: float
    link3: float
    link4: float


@dataclass(frozen=True)
class RobotGeometry:
    """The camera, the lidar, the arm and the base's cliff sensors on the robot.

    Attributes:
        lidar_yaw: the lidar's scan frame turned counter-clockwise from the robot's (rad).
        cliff_sensors: each cliff sensor's ``(x, y)`` by the frame its hazards name
            (``cliff_front_left``, ...).
    """

    camera: CameraMount
    lidar_height: float
    lidar_yaw: float
    arm: ArmMount
    cliff_sensors: dict[str, tuple[float, float]]

    @property
    def scan_front_angle(self) -> float:
        """The scan-frame angle of the robot's front (the lidar turned by ``lidar_yaw``)."""
        return -self.lidar_yaw


def load_robot_geometry(path: Path | str | None = None) -> RobotGeometry:
    """Loads and checks a robot geometry file.

    Args:
        path: the YAML file; ``None`` for the shipped ``config/robot_geometry.yaml``.

    Raises:
        GeometryError: naming the file and key for a missing, unknown or bad value.
    """
    top = _Fields.load(config_file(ROBOT_GEOMETRY_FILE) if path is None else path)
    top.reject_unknown(("camera", "cliff_sensors", "lidar", "arm"), "section")
    sensors = top.section("cliff_sensors")
    if not sensors.keys():
        raise top.error("cliff_sensors", "must name at least one sensor")
    camera, lidar, arm = top.section("camera"), top.section("lidar"), top.section("arm")
    camera.reject_unknown(("forward", "height", "tilt"))
    lidar.reject_unknown(("height", "yaw"))
    arm.reject_unknown(("base_forward", "base_height", "joint2_height", "link2", "link3", "link4"))
    tilt = camera.number("tilt")
    if tilt != 0.0:
        # Both the tree's distances (a tube's foot below the horizon row) and the
        # renderer take the optical axis level, as on a stock TurtleBot 4.
        raise camera.error("tilt", f"must be 0 (a level camera, as the tree and the simulator take it), got {tilt}")
    link2_forward, link2_up = arm.numbers("link2", 2)
    return RobotGeometry(
        camera=CameraMount(forward=camera.number("forward", -0.5, 0.5), height=camera.number("height", 0.0, 1.0,
                                                                                             positive=True),
                           tilt=tilt),
        lidar_height=lidar.number("height", 0.0, 1.0, positive=True),
        lidar_yaw=lidar.number("yaw", -math.pi, math.pi),
        arm=ArmMount(base_forward=arm.number("base_forward", -0.5, 0.5),
                     base_height=arm.number("base_height", 0.0, 1.0),
                     joint2_height=arm.number("joint2_height", 0.0, 1.0),
                     link2_forward=link2_forward, link2_up=link2_up,
                     link3=arm.number("link3", positive=True), link4=arm.number("link4", positive=True)),
        cliff_sensors={f"cliff_{name}": sensors.numbers(name, 2) for name in sensors.keys()},
    )
