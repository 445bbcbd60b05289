"""Recording an in-process mission's topics to an MCAP file (rosbag2 layout).

What the robot saw (camera, camera info, scan, odometry, joint states) is recorded
when it became new to the tree, and what it was told (cmd_vel, arm trajectories,
``q_learning/robot_action``) when it was sent; both at the mission's sim time and
under the robot namespace, as ``world_sim`` and ``bt_executor`` would publish them,
so ``ros2 bag play`` or Foxglove replay the run. The gripper is an action, not a
topic, so its goals are not in the bag.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import py_trees

from bt_executor.robot.types import JointTrajectory
from bt_executor.ros.bag_recorder import BagRecorder
from bt_executor.ros.message_records import joint_trajectory_msg, robot_action_msg, velocity_msg
from bt_executor.ros.namespace import shipped_topics, topic
from bt_executor.ros.ros_conversions import (camera_info_msg, compressed_image_msg, joint_state_msg, laser_scan_msg,
                                         odometry_msg, sim_time_msg)
from bt_executor.sim.robot_adapter import SimRobot
from bt_executor.sim.world import SimWorld

# Recorded under the real robot's names, so a bag replays onto the same graph.
_NAMES = shipped_topics()
CAMERA_TOPIC = _NAMES.camera
CAMERA_INFO_TOPIC = _NAMES.camera_info
SCAN_TOPIC = _NAMES.scan
ODOMETRY_TOPIC = _NAMES.odom
JOINT_STATES_TOPIC = _NAMES.joint_states
CMD_VEL_TOPIC = _NAMES.cmd_vel
ARM_TOPIC = _NAMES.arm_trajectory
ROBOT_ACTION_TOPIC = _NAMES.robot_action


class MissionRecorder:
    """Writes one mission's topics to ``path`` as the mission runs.

    Pass ``robot_factory`` and the recorder itself (as ``on_tick``) to
    ``mission_runner.run_mission``, then ``finish`` it with the world the run left.

    Args:
        path: the ``.mcap`` file (written under a temporary name until closed).
        namespace: the robot namespace, e.g. ``tb10``.
    """

    def __init__(self, path: str | Path, namespace: str) -> None:
        self._topics = {name: topic(namespace, name) for name in (
            CAMERA_TOPIC, CAMERA_INFO_TOPIC, SCAN_TOPIC, ODOMETRY_TOPIC, JOINT_STATES_TOPIC, CMD_VEL_TOPIC,
            ARM_TOPIC, ROBOT_ACTION_TOPIC)}
        self._bag = BagRecorder(path)
        self._last_stamps: dict[str, float] = {}

    @property
    def count(self) -> int:
        """Messages written so far."""
        return self._bag.count

    def robot_factory(self, world: SimWorld) -> SimRobot:
        """Returns the robot the tree drives, recording every command it is sent."""
        return _CommandRecordingRobot(world, self)

    def __call__(self, root: py_trees.behaviour.Behaviour, world: SimWorld) -> None:
        """Records the sensor data that is new since the last tick."""
        self.record_sensors(world)

    def record_sensors(self, world: SimWorld) -> None:
        """Records each sensor's newest record if the tree has not seen it yet."""
        config, now = world.config, world.time
        frame = world.latest_camera_jpeg()
        if frame is not None and self._is_new(CAMERA_TOPIC, frame[0]):
            stamp, jpeg = frame
            self._write(CAMERA_TOPIC, compressed_image_msg(stamp, jpeg, config.camera.frame_id), now)
            self._write(CAMERA_INFO_TOPIC, camera_info_msg(stamp, world.camera_matrix, config.camera.width,
                                                           config.camera.height, config.camera.frame_id,
                                                           world.camera_distortion), now)
        scan = world.latest_scan()
        if scan is not None and self._is_new(SCAN_TOPIC, scan.stamp):
            self._write(SCAN_TOPIC, laser_scan_msg(scan, config.lidar.frame_id, 1.0 / config.lidar.rate_hz), now)
        odometry = world.latest_odometry()
        if odometry is not None and self._is_new(ODOMETRY_TOPIC, odometry.stamp):
            self._write(ODOMETRY_TOPIC, odometry_msg(odometry, config.odometry.frame_id,
                                                     config.odometry.child_frame_id), now)
        joints = world.latest_joint_states()
        if joints is not None and self._is_new(JOINT_STATES_TOPIC, joints.stamp):
            self._write(JOINT_STATES_TOPIC, joint_state_msg(joints), now)

    def record_velocity(self, linear: float, angular: float, time_s: float) -> None:
        """Records a base command as Jazzy's ``TwistStamped``."""
        self._write(CMD_VEL_TOPIC, velocity_msg(linear, angular, stamped=True, stamp=sim_time_msg(time_s)), time_s)

    def record_arm_trajectory(self, trajectory: JointTrajectory, time_s: float) -> None:
        """Records an arm trajectory command."""
        self._write(ARM_TOPIC, joint_trajectory_msg(trajectory), time_s)

    def record_action(self, robot_object: str, tag_id: int, time_s: float) -> None:
        """Records the announcement that an action starts."""
        self._write(ROBOT_ACTION_TOPIC, robot_action_msg(robot_object, tag_id), time_s)

    def finish(self, world: SimWorld) -> Path:
        """Records what the sensors show after the run (the arm stowed), closes the file.

        Returns:
            The bag's path.
        """
        self.record_sensors(world)
        return self.close()

    def close(self) -> Path:
        """Finishes the file; returns its path."""
        return self._bag.close()

    def _is_new(self, name: str, stamp: float) -> bool:
        if self._last_stamps.get(name) == stamp:
            return False
        self._last_stamps[name] = stamp
        return True

    def _write(self, name: str, msg: Any, time_s: float) -> None:
        self._bag.write(self._topics[name], msg, time_s)


class _CommandRecordingRobot(SimRobot):
    """A ``SimRobot`` that hands every command to a recorder before the world gets it."""

    def __init__(self, world: SimWorld, recorder: MissionRecorder) -> None:
        super().__init__(world)
        self._recorder = recorder

    def send_velocity(self, linear: float, angular: float) -> None:
        self._recorder.record_velocity(linear, angular, self.world.time)
        super().send_velocity(linear, angular)

    def send_arm_trajectory(self, trajectory: JointTrajectory) -> None:
        self._recorder.record_arm_trajectory(trajectory, self.world.time)
        super().send_arm_trajectory(trajectory)

    def announce_action(self, robot_object: str, tag_id: int) -> None:
        self._recorder.record_action(robot_object, tag_id, self.world.time)
        super().announce_action(robot_object, tag_id)

