"""Camera, lidar and arm agree with the geometry contract: a controller that sees only
what ``SimRobot`` delivers turns to a tube by its colour, drives until the lidar reads
the contract's grasp range, and grasps it with the named poses."""
from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from bt_executor.robot.types import ARM_JOINTS, JointTrajectory, TrajectoryPoint
from bt_executor.sim.robot_adapter import SimRobot
from bt_executor.sim.world import SimWorld

GRASP_RANGE = 0.3165  # lidar straight ahead to the tube surface at the grasp spot (contract)
TICK = 0.05
HUE = {"pink": (140, 175), "green": (35, 85), "blue": (95, 125)}


def _front(scan) -> float:
    index = int(round((-math.pi / 2 - scan.angle_min) / scan.angle_increment))
    return float(scan.ranges[index])


def _centroid_column(image: np.ndarray, colour: str) -> float | None:
    low, high = HUE[colour]
    mask = cv2.inRange(cv2.cvtColor(image, cv2.COLOR_BGR2HSV), (low, 80, 60), (high, 255, 255))
    columns = np.nonzero(mask)[1]
    return None if columns.size < 20 else float(columns.mean())


def _approach(robot: SimRobot, world: SimWorld, colour: str, timeout: float = 60.0) -> bool:
    centre = world.camera_matrix[0, 2]
    for _ in range(int(timeout / TICK)):
        column = _centroid_column(robot.latest_camera().image, colour)
        if column is None:
            robot.send_velocity(0.0, 0.5)
        else:
            error = (centre - column) / centre
            distance = _front(robot.latest_scan())
            if distance <= GRASP_RANGE and abs(error) < 0.05:
                robot.send_velocity(0.0, 0.0)
                return True
            forward = min(0.1, max(0.0, distance - GRASP_RANGE) * 0.5) if abs(error) < 0.15 else 0.0
            robot.send_velocity(forward, 1.2 * error)
        world.step(TICK)
    return False


def _arm(robot: SimRobot, world: SimWorld, pose: str) -> None:
    positions = world.config.arm.limits.poses[pose]
    robot.send_arm_trajectory(JointTrajectory(ARM_JOINTS, (TrajectoryPoint(2.0, positions, (), ()),)))
    world.step(2.3)


@pytest.mark.parametrize("seed, colour", [(1, "green"), (2, "pink")])
def test_a_sensor_driven_approach_ends_in_a_grasp(sim_config, seed, colour):
    world = SimWorld(sim_config, seed=seed)
    robot = SimRobot(world)
    world.step(0.2)
    assert _approach(robot, world, colour)
    world.step(0.6)
    robot.send_gripper(0.019, 1.0)
    world.step(1.0)
    _arm(robot, world, "pre_grasp")
    _arm(robot, world, "grasp")
    robot.send_gripper(-0.01, 1.0)
    world.step(1.0)
    _arm(robot, world, "lift")
    assert world.held_tube() == colour
    assert robot.gripper_goal.result.stalled
    assert robot.latest_joint_states().positions["gripper_left_joint"] == pytest.approx(
        sim_config.gripper.stall_opening)
