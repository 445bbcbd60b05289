"""Shared fixtures for the simulator's tests: configurations and small measuring tools."""
from __future__ import annotations

import dataclasses
import math
from types import SimpleNamespace

import cv2
import numpy as np
import pytest

from bt_executor.robot.types import ARM_JOINTS, JointTrajectory, TrajectoryPoint
from bt_executor.sim.config import SimConfig
from bt_executor.sim.world import SimWorld


@pytest.fixture(scope="session")
def sim_config() -> SimConfig:
    """The shipped configuration."""
    return SimConfig.load()


@pytest.fixture(scope="session")
def exact_config(sim_config: SimConfig) -> SimConfig:
    """The shipped configuration without lidar noise, for exact geometry checks."""
    return dataclasses.replace(sim_config, lidar=dataclasses.replace(sim_config.lidar, noise_sigma=0.0))


def _detect_ids(image: np.ndarray) -> set[int]:
    detector = cv2.aruco.ArucoDetector(cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50))
    _, ids, _ = detector.detectMarkers(image)
    return set() if ids is None else {int(i) for i in ids.ravel()}


def _range_at(scan, robot_angle: float) -> float:
    """Range of the beam nearest a bearing in the robot frame (0 = straight ahead)."""
    scan_angle = robot_angle - math.pi / 2.0
    index = int(round((scan_angle - scan.angle_min) / scan.angle_increment)) % len(scan.ranges)
    return float(scan.ranges[index])


def _ahead(world: SimWorld, distance: float, lateral: float = 0.0) -> tuple[float, float]:
    """World point ``distance`` ahead of the robot centre and ``lateral`` to its left."""
    x, y, yaw = world.robot_pose()
    return (x + math.cos(yaw) * distance - math.sin(yaw) * lateral,
            y + math.sin(yaw) * distance + math.cos(yaw) * lateral)


def _park_tubes_behind(world: SimWorld, keep: tuple[str, ...] = ()) -> None:
    """Stands the tubes not in ``keep`` in a row behind the robot, out of view and reach."""
    for index, name in enumerate(n for n in world.config.tubes.names if n not in keep):
        world.set_tube(name, *_ahead(world, -0.3, -0.1 + 0.1 * index))


def _move_arm(world: SimWorld, pose: str | tuple[float, ...], duration: float = 2.0, settle: float = 0.3) -> None:
    """Sends a one-point trajectory to a named pose (or joint positions) and waits for it."""
    positions = world.config.arm.limits.poses[pose] if isinstance(pose, str) else pose
    world.command_arm(JointTrajectory(ARM_JOINTS, (TrajectoryPoint(duration, tuple(positions), (), ()),)))
    world.step(duration + settle)


def _gripper(world: SimWorld, position: float, wait: float = 1.0):
    goal = world.command_gripper(position, 1.0)
    world.step(wait)
    return goal


def _clear_lane(world: SimWorld, x_from: float = -1.0, x_to: float = 0.6) -> float:
    """A y at which the robot can drive along +x from ``x_from`` to ``x_to`` past no board."""
    reach = world.config.base.body_radius + 0.05
    for y in np.linspace(-0.6, 0.6, 25):
        if all(board.distance_to(x, y) > reach and math.hypot(x - board.x, y - board.y) > reach + board.width
               for board in world.layout.boards for x in np.linspace(x_from, x_to, 40)):
            return float(y)
    raise AssertionError("no clear lane in this layout")


def _project_drawn(draw, camera, lateral: float, depth: float, z: float) -> tuple[float, float]:
    """Where the drawn camera puts a point ``lateral`` to the right, ``depth`` ahead of the
    nominal lens and ``z`` above the floor: its mount moved, turned, its intrinsics off."""
    x, y, ahead = lateral, camera.mount_height + draw.camera_height_error - z, depth - draw.camera_forward_error
    # Pitched down by tilt: a point ahead sits higher in the picture.
    c, s = math.cos(draw.camera_tilt), math.sin(draw.camera_tilt)
    y, ahead = c * y - s * ahead, s * y + c * ahead
    c, s = math.cos(draw.camera_roll), math.sin(draw.camera_roll)
    x, y = c * x + s * y, -s * x + c * y
    fx, fy = camera.fx * (1 + draw.camera_focal_error[0]), camera.fy * (1 + draw.camera_focal_error[1])
    return (camera.cx + draw.camera_centre_error[0] + fx * x / ahead,
            camera.cy + draw.camera_centre_error[1] + fy * y / ahead)


@pytest.fixture(scope="session")
def tools() -> SimpleNamespace:
    """Measuring and driving helpers used across the simulator tests."""
    return SimpleNamespace(detect_ids=_detect_ids, range_at=_range_at, ahead=_ahead,
                           park_tubes_behind=_park_tubes_behind, clear_lane=_clear_lane, move_arm=_move_arm,
                           gripper=_gripper, project_drawn=_project_drawn)
