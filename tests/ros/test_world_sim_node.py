"""``world_sim`` serves the simulator as a TurtleBot 4: its conversions turn the world's
records into the robot's messages, and run as a process it answers a plain rclpy peer
over DDS with images, scans, odometry, joint states, hazards and the clock, drives on
cmd_vel (within the Create 3's backup limit), moves the arm on trajectories and runs
gripper goals."""
from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import cv2
import numpy as np
import pytest
import rclpy
from action_msgs.msg import GoalStatus
from builtin_interfaces.msg import Duration
from control_msgs.action import GripperCommand
from geometry_msgs.msg import Twist, TwistStamped
from irobot_create_msgs.msg import HazardDetection, HazardDetectionVector
from nav_msgs.msg import Odometry as OdometryMsg
from rcl_interfaces.msg import Log
from rclpy.action import ActionClient
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, CompressedImage, Image, JointState, LaserScan
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg
from trajectory_msgs.msg import JointTrajectoryPoint

from bt_executor.motion.controller_rules import GRIPPER_GOAL_TOLERANCE
from bt_executor.robot.types import ARM_JOINTS, JointStates, LaserScan as ScanRecord, Odometry
from bt_executor.ros.message_records import distortion_from_info
from bt_executor.ros.ros_conversions import (
    camera_info_msg, clock_msg, joint_state_msg, laser_scan_msg, odometry_msg, reward_msg, sim_time_msg,
    trajectory_from_msg, velocity_from_msg,
)
from bt_executor.ros.world_sim_node import WorldSimNode
from bt_executor.sim.arm import gripper_pose
from bt_executor.sim.cliff import CliffDrop
from bt_executor.sim.config import load_randomized_ranges
from bt_executor.sim.world import SimWorld
from dds_test_peer import DdsTestPeer, next_domain
from polling import wait_for

# Real DDS traffic between nodes or processes: `make test-fast` leaves these out.
pytestmark = pytest.mark.dds

BIN = Path(sys.executable).parent
NAMESPACE = "tbtest"
RELIABLE = QoSProfile(depth=10)


def test_sim_time_splits_into_seconds_and_nanoseconds():
    stamp = sim_time_msg(12.3456789)
    assert (stamp.sec, stamp.nanosec) == (12, 345678900)
    assert clock_msg(0.5).clock.nanosec == 500_000_000


def test_a_scan_record_becomes_a_laser_scan_with_its_angle_max():
    ranges = np.array([1.0, math.inf, 0.5], dtype=np.float32)
    msg = laser_scan_msg(ScanRecord(2.0, -3.124, 0.01, 0.15, 12.0, ranges), "rplidar_link", 0.125)
    assert msg.header.frame_id == "rplidar_link" and msg.header.stamp.sec == 2
    assert msg.angle_max == pytest.approx(-3.124 + 0.02)
    assert list(msg.ranges)[0] == 1.0 and math.isinf(list(msg.ranges)[1])
    assert msg.time_increment == pytest.approx(0.125 / 3)


def test_odometry_yaw_becomes_a_quaternion_about_z():
    msg = odometry_msg(Odometry(1.0, 0.5, -0.25, math.pi / 2, 0.2, -0.3), "odom", "base_link")
    q = msg.pose.pose.orientation
    assert (q.x, q.y) == (0.0, 0.0) and 2 * math.atan2(q.z, q.w) == pytest.approx(math.pi / 2)
    assert (msg.header.frame_id, msg.child_frame_id) == ("odom", "base_link")
    assert (msg.twist.twist.linear.x, msg.twist.twist.angular.z) == (0.2, -0.3)


def test_joint_states_keep_names_and_positions_together():
    msg = joint_state_msg(JointStates(0.1, {"joint1": 0.3, "gripper_left_joint": 0.004}, {"joint1": -0.1}))
    assert dict(zip(msg.name, msg.position)) == {"joint1": 0.3, "gripper_left_joint": 0.004}
    assert dict(zip(msg.name, msg.velocity)) == {"joint1": -0.1, "gripper_left_joint": 0.0}


def test_camera_info_carries_k_and_the_matching_projection():
    k = np.array([[182.6, 0, 125], [0, 182.6, 125], [0, 0, 1]])
    msg = camera_info_msg(1.0, k, 250, 250, "oakd_rgb_camera_optical_frame")
    assert list(msg.k) == pytest.approx(k.ravel().tolist())
    assert (msg.p[0], msg.p[2], msg.p[5], msg.p[6]) == (182.6, 125, 182.6, 125)
    assert (msg.width, msg.height) == (250, 250)
    assert (msg.distortion_model, list(msg.d)) == ("plumb_bob", [0.0] * 5)


def test_camera_info_carries_the_lens_distortion_the_executor_reads_back():
    k = np.array([[182.6, 0, 125], [0, 182.6, 125], [0, 0, 1]])
    msg = camera_info_msg(1.0, k, 250, 250, "oakd_rgb_camera_optical_frame", (-0.08, 0.02, 0.0, 0.0, 0.0))
    assert distortion_from_info(msg, "/tb/oakd/rgb/preview/camera_info") == pytest.approx((-0.08, 0.02, 0.0, 0.0, 0.0))


def test_reward_message_holds_reward_and_iteration():
    msg = reward_msg(3.5, 100, 2)
    assert (msg.reward, msg.iteration_num, msg.header.stamp.sec) == (100, 2, 3)


def test_velocity_commands_are_read_from_twist_and_twist_stamped():
    stamped = TwistStamped()
    stamped.twist.linear.x, stamped.twist.angular.z = 0.1, -0.5
    plain = Twist()
    plain.linear.x = 0.2
    assert velocity_from_msg(stamped, "cmd_vel") == (0.1, -0.5)
    assert velocity_from_msg(plain, "cmd_vel") == (0.2, 0.0)
    plain.angular.z = math.nan
    with pytest.raises(ValueError, match="cmd_vel"):
        velocity_from_msg(plain, "cmd_vel")


def _trajectory(points: list[tuple[float, list[float]]]) -> JointTrajectoryMsg:
    msg = JointTrajectoryMsg()
    msg.joint_names = ["joint1", "joint2", "joint3", "joint4"]
    for seconds, positions in points:
        whole = int(seconds)
        msg.points.append(JointTrajectoryPoint(positions=positions, time_from_start=Duration(
            sec=whole, nanosec=int(round((seconds - whole) * 1e9)))))
    return msg


def test_trajectory_messages_become_records_as_they_are():
    record = trajectory_from_msg(_trajectory([(0.5, [0.1, 0.2, 0.3, 0.4]), (1.25, [0, 0, 0, 0])]))
    assert record.joint_names == ("joint1", "joint2", "joint3", "joint4")
    assert [p.time_from_start for p in record.points] == [0.5, 1.25]
    assert record.points[0].positions == (0.1, 0.2, 0.3, 0.4) and record.points[0].velocities == ()
    # Whether the controller takes it is the controller rules' call, not the conversion's.
    assert len(trajectory_from_msg(_trajectory([(1.0, [0] * 3)])).points[0].positions) == 3


class Peer(DdsTestPeer):
    """A peer that keeps the latest message heard on each topic it listens to.

    Args:
        domain: the test's ROS domain id.
    """

    def __init__(self, domain: int) -> None:
        super().__init__(domain, "world_sim_test_peer", spin_slice_s=0.02)
        self.latest: dict[str, object] = {}

    def listen(self, kind: type, name: str, qos: QoSProfile) -> None:
        """Subscribes to ``name``, keeping its latest message in ``latest[name]``."""
        self.node.create_subscription(kind, name, lambda msg: self.latest.__setitem__(name, msg), qos)


def _start_world_sim(domain: int, log: Path, *parameters: str) -> subprocess.Popen:
    arguments = [str(BIN / "world_sim"), "--ros-args", "-p", "seed:=3", "-p", f"robot_namespace:={NAMESPACE}"]
    for parameter in parameters:
        arguments += ["-p", parameter]
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain))
    return subprocess.Popen(arguments, env=env, stdout=subprocess.DEVNULL, stderr=log.open("w"))


def _stop_world_sim(process: subprocess.Popen) -> int:
    """Stops world_sim as Ctrl-C does; returns its exit code (it is killed if it will not stop)."""
    process.send_signal(signal.SIGINT)
    try:
        return process.wait(timeout=10)
    except subprocess.TimeoutExpired:
        process.kill()
        raise


def _stamp(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def test_world_sim_over_dds_publishes_the_turtlebot_topics_and_obeys_commands(tmp_path):
    domain = next_domain()
    log = tmp_path / "world_sim.log"
    process = _start_world_sim(domain, log)
    peer = Peer(domain)
    ns = f"/{NAMESPACE}"
    topics = {
        f"{ns}/oakd/rgb/preview/image_raw/compressed": (CompressedImage, qos_profile_sensor_data),
        f"{ns}/oakd/rgb/preview/camera_info": (CameraInfo, RELIABLE),
        f"{ns}/scan": (LaserScan, qos_profile_sensor_data),
        f"{ns}/odom": (OdometryMsg, RELIABLE),
        "/joint_states": (JointState, RELIABLE),
        f"{ns}/joint_states": (JointState, RELIABLE),
        "/clock": (Clock, RELIABLE),
    }
    try:
        for name, (kind, qos) in topics.items():
            peer.listen(kind, name, qos)
        assert peer.spin_until(lambda: len(peer.latest) == len(topics), 15), \
            f"topics never heard: {sorted(set(topics) - set(peer.latest))}; log: {log.read_text()}"
        assert peer.node.count_publishers(f"{ns}/q_learning/reward") == 1
        assert peer.node.count_subscribers(f"{ns}/cmd_vel") == 1
        image = peer.latest[f"{ns}/oakd/rgb/preview/image_raw/compressed"]
        assert image.format == "jpeg"
        decoded = cv2.imdecode(np.frombuffer(bytes(image.data), np.uint8), cv2.IMREAD_COLOR)
        assert decoded.shape == (250, 250, 3)
        info = peer.latest[f"{ns}/oakd/rgb/preview/camera_info"]
        assert info.k[0] == pytest.approx(125 / math.tan(0.6)) and info.k[2] == 125.0
        scan = peer.latest[f"{ns}/scan"]
        assert scan.header.frame_id == "rplidar_link" and len(scan.ranges) == 360
        assert scan.angle_min == pytest.approx(-3.124, abs=1e-3) and scan.range_max == 12.0
        joints = peer.latest["/joint_states"]
        assert set(joints.name) == {"joint1", "joint2", "joint3", "joint4", "gripper_left_joint"}
        # The TurtleBot's own joint states: the Create 3's wheel joints only, in its URDF's order.
        wheels = peer.latest[f"{ns}/joint_states"]
        assert list(wheels.name) == ["wheel_drop_left_joint", "left_wheel_joint",
                                     "wheel_drop_right_joint", "right_wheel_joint"]
        wheels_before = dict(zip(wheels.name, wheels.position))
        clock = peer.latest["/clock"].clock
        first_clock = clock.sec + clock.nanosec * 1e-9
        assert peer.spin_until(lambda: (lambda c: c.sec + c.nanosec * 1e-9)(peer.latest["/clock"].clock)
                               > first_clock + 0.3, 3)

        drive = peer.node.create_publisher(TwistStamped, f"{ns}/cmd_vel", RELIABLE)
        start = peer.latest[f"{ns}/odom"].pose.pose.position.x
        command = TwistStamped()
        command.twist.linear.x = 0.2
        deadline = time.monotonic() + 1.5
        while time.monotonic() < deadline:
            drive.publish(command)
            peer.spin_until(lambda: False, 0.05)
        odom = peer.latest[f"{ns}/odom"]
        assert odom.twist.twist.linear.x == pytest.approx(0.2, abs=0.01)
        assert math.hypot(odom.pose.pose.position.x - start, odom.pose.pose.position.y) > 0.1
        # Stopped (the command timed out), the wheels have turned by the distance driven over their radius.
        assert peer.spin_until(lambda: peer.latest[f"{ns}/odom"].twist.twist.linear.x == 0.0
                               and peer.latest[f"{ns}/joint_states"].velocity[1] == 0.0, 5)
        peer.spin_until(lambda: False, 0.3)
        travelled = peer.latest[f"{ns}/odom"].pose.pose.position.x - start
        wheels_after = dict(zip(peer.latest[f"{ns}/joint_states"].name, peer.latest[f"{ns}/joint_states"].position))
        for wheel in ("left_wheel_joint", "right_wheel_joint"):
            turned = (wheels_after[wheel] - wheels_before[wheel]) * 0.03575
            assert turned == pytest.approx(travelled, rel=0.02), wheel
        assert wheels_after["wheel_drop_left_joint"] == wheels_after["wheel_drop_right_joint"] == 0.0

        arm = peer.node.create_publisher(JointTrajectoryMsg, "/arm_controller/joint_trajectory", RELIABLE)
        peer.spin_until(lambda: arm.get_subscription_count() > 0, 3)
        arm.publish(_trajectory([(1.0, [0.5, -0.7, -0.35, 0.0])]))
        assert peer.spin_until(lambda: abs(dict(zip(peer.latest["/joint_states"].name,
                                                    peer.latest["/joint_states"].position))["joint1"] - 0.5)
                               < 1e-3, 5)

        gripper = ActionClient(peer.node, GripperCommand, "/gripper_controller/gripper_cmd")
        assert gripper.wait_for_server(timeout_sec=5)
        goal = GripperCommand.Goal()
        goal.command.position, goal.command.max_effort = -0.01, 1.0
        sent = gripper.send_goal_async(goal)
        assert peer.spin_until(lambda: sent.done(), 5) and sent.result().accepted
        result = sent.result().get_result_async()
        assert peer.spin_until(lambda: result.done(), 5)
        outcome = result.result().result
        # SUCCEEDED as soon as the finger is within the controller's goal tolerance; it goes on closing.
        assert result.result().status == GoalStatus.STATUS_SUCCEEDED
        assert outcome.reached_goal and not outcome.stalled
        assert abs(outcome.position - -0.01) < GRIPPER_GOAL_TOLERANCE
        assert peer.spin_until(lambda: abs(dict(zip(peer.latest["/joint_states"].name,
                                                    peer.latest["/joint_states"].position))["gripper_left_joint"]
                                           - -0.01) < 1e-6, 5)
        gripper.destroy()
    finally:
        peer.close()
        code = _stop_world_sim(process)
    assert code == 0, log.read_text()


@pytest.mark.parametrize("override", ["none", "backup_only"])
def test_world_sim_refuses_to_back_up_beyond_the_backup_limit_and_publishes_the_hazard_unless_overridden(
        tmp_path, override):
    domain = next_domain()
    log = tmp_path / "world_sim.log"
    process = _start_world_sim(domain, log, f"safety_override:={override}")
    peer = Peer(domain)
    hazards, odom = f"/{NAMESPACE}/hazard_detection", f"/{NAMESPACE}/odom"
    try:
        peer.listen(HazardDetectionVector, hazards, qos_profile_sensor_data)
        peer.listen(OdometryMsg, odom, RELIABLE)
        assert peer.spin_until(lambda: hazards in peer.latest and odom in peer.latest, 15), log.read_text()
        # As the Create 3 publishes it: sensor-data QoS, best effort.
        (publisher,) = peer.node.get_publishers_info_by_topic(hazards)
        assert publisher.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT
        assert list(peer.latest[hazards].detections) == []

        drive = peer.node.create_publisher(TwistStamped, f"/{NAMESPACE}/cmd_vel", RELIABLE)
        start = peer.latest[odom].pose.pose.position
        command = TwistStamped()
        command.twist.linear.x = -0.15
        deadline = time.monotonic() + 2.5
        while time.monotonic() < deadline:
            drive.publish(command)
            peer.spin_until(lambda: False, 0.05)

        now = peer.latest[odom]
        backed = math.hypot(now.pose.pose.position.x - start.x, now.pose.pose.position.y - start.y)
        vector = peer.latest[hazards]
        assert vector.header.frame_id == "base_link"
        if override == "backup_only":
            # The limit and its hazard lifted (create3_docs api/safety.md): the reverse goes on.
            assert backed > 0.25 and now.twist.twist.linear.x == pytest.approx(-0.15, abs=0.01)
            assert list(vector.detections) == []
            return
        assert 0.15 <= backed < 0.18  # 0.15 m of room, then the base brakes
        assert now.twist.twist.linear.x == pytest.approx(0.0, abs=1e-6)
        assert [(d.type, d.header.frame_id) for d in vector.detections] == [(HazardDetection.BACKUP_LIMIT, "base_link")]
    finally:
        peer.close()
        code = _stop_world_sim(process)
    assert code == 0, log.read_text()


@pytest.mark.parametrize("argument, error", [
    ("faults:=grasp_slip,camera_blur", "parameter world_sim.faults: unknown fault 'camera_blur'; valid faults:"),
    ("safety_override:=partial",
     "parameter world_sim.safety_override: must be one of none, backup_only, full, got 'partial'"),
    ("world:=moon", "parameter world_sim.world: must be one of nominal, randomized, got 'moon'"),
    ("knocked_over:=pink,red", "parameter world_sim.knocked_over: no tube named 'red'; tubes: pink, green, blue"),
], ids=["fault", "safety override", "world", "tube to knock over"])
def test_an_unknown_value_exits_2_naming_the_parameter_and_what_it_may_be(tmp_path, argument, error):
    log = tmp_path / "world_sim.log"
    process = _start_world_sim(next_domain(), log, argument)
    # A start-up on a busy machine takes its time: the deadline only ends a hang.
    assert process.wait(timeout=120) == 2
    errors = log.read_text().strip().splitlines()
    assert len(errors) == 1 and errors[0].startswith(f"world_sim: error: {error}"), errors


def test_tubes_knocked_over_start_lying_where_they_stand(tmp_path):
    log, truth_path = tmp_path / "world_sim.log", tmp_path / "truth.json"
    process = _start_world_sim(next_domain(), log, "knocked_over:=pink, blue", f"truth_path:={truth_path}")
    standing = SimWorld(seed=3).tube_records()
    try:
        # Up (its start-up line logged) before it is stopped; deadlines for a busy host.
        wait_for(lambda: "world_sim: seed 3" in log.read_text(), "world_sim's start-up line", 120)
        truth = json.loads(wait_for(lambda: truth_path.exists() and truth_path.read_text(), "the truth file", 120))
    finally:
        code = _stop_world_sim(process)
    assert code == 0, log.read_text()
    assert {name: record["standing"] for name, record in truth["tubes"].items()} == \
        {"pink": False, "green": True, "blue": False}
    assert all((truth["tubes"][name]["x"], truth["tubes"][name]["y"]) == (standing[name]["x"], standing[name]["y"])
               for name in standing)


def test_a_randomized_world_sim_draws_the_world_an_in_process_mission_draws_from_the_seed(tmp_path):
    domain = next_domain()
    log, truth_path = tmp_path / "world_sim.log", tmp_path / "truth.json"
    process = _start_world_sim(domain, log, "world:=randomized", f"truth_path:={truth_path}")
    in_process = SimWorld(seed=3, randomized=load_randomized_ranges())
    peer = Peer(domain)
    try:
        peer.listen(LaserScan, f"/{NAMESPACE}/scan", qos_profile_sensor_data)
        assert peer.spin_until(lambda: f"/{NAMESPACE}/scan" in peer.latest, 15), log.read_text()
        truth = json.loads(wait_for(lambda: truth_path.exists() and truth_path.read_text(), "the truth file", 15))
        assert truth["world"] == in_process.world_record() and truth["world"]["kind"] == "randomized"
        assert truth["tubes"] == in_process.tube_records()
        # The lidar over DDS sees the drawn walls where the in-process world's lidar does.
        in_process.step(0.2)
        over_dds = np.array(peer.latest[f"/{NAMESPACE}/scan"].ranges)
        expected = in_process.latest_scan().ranges
        seen = np.isfinite(over_dds) & np.isfinite(expected)
        assert seen.sum() > 300
        assert np.abs(over_dds[seen] - expected[seen]).max() < 0.03
        nominal = SimWorld(seed=3)
        nominal.step(0.2)
        assert np.abs(nominal.latest_scan().ranges[seen] - over_dds[seen]).max() > 0.1
    finally:
        peer.close()
        code = _stop_world_sim(process)
    assert code == 0, log.read_text()


def test_world_sim_can_stamp_its_sensors_ahead_of_its_clock_and_publish_the_raw_preview_only(tmp_path):
    domain = next_domain()
    log = tmp_path / "world_sim.log"
    process = _start_world_sim(domain, log, "stamp_offset_s:=5.0", "camera_raw:=true")
    peer = Peer(domain)
    ns = f"/{NAMESPACE}"
    raw_topic = f"{ns}/oakd/rgb/preview/image_raw"
    topics = {raw_topic: (Image, qos_profile_sensor_data), f"{ns}/scan": (LaserScan, qos_profile_sensor_data),
              f"{ns}/odom": (OdometryMsg, RELIABLE), "/joint_states": (JointState, RELIABLE),
              f"{ns}/oakd/rgb/preview/camera_info": (CameraInfo, RELIABLE), "/clock": (Clock, RELIABLE)}
    try:
        for name, (kind, qos) in topics.items():
            peer.listen(kind, name, qos)
        assert peer.spin_until(lambda: len(peer.latest) == len(topics), 15), \
            f"topics never heard: {sorted(set(topics) - set(peer.latest))}; log: {log.read_text()}"
        clock = peer.latest["/clock"].clock
        now = clock.sec + clock.nanosec * 1e-9
        for name in topics:
            if name != "/clock":
                # The newest stamp is 5 s ahead of /clock, give or take a frame period.
                assert _stamp(peer.latest[name]) - now == pytest.approx(5.0, abs=0.5), name
        image = peer.latest[raw_topic]
        assert (image.width, image.height, image.encoding, image.step) == (250, 250, "bgr8", 750)
        assert len(image.data) == 250 * 750
        assert peer.node.count_publishers(f"{raw_topic}/compressed") == 0
    finally:
        peer.close()
        code = _stop_world_sim(process)
    assert code == 0, log.read_text()


def test_a_stamp_offset_beyond_ten_minutes_exits_2_naming_it(tmp_path):
    log = tmp_path / "world_sim.log"
    process = _start_world_sim(next_domain(), log, "stamp_offset_s:=3600.0")
    assert process.wait(timeout=20) == 2
    errors = log.read_text().strip().splitlines()
    assert len(errors) == 1 and "stamp_offset_s" in errors[0] and "3600" in errors[0], errors


def test_world_sim_answers_commands_as_the_ros2_controllers_do():
    """Rejected trajectories change nothing, a new one replaces the old, a stall on a tube
    ends ABORTED at the stall position once it has lasted the stall timeout. The node runs in this process so the test can stand a tube between the
    fingers; it is driven over DDS by a plain rclpy peer all the same."""
    domain = next_domain()
    context = Context()
    rclpy.init(context=context, domain_id=domain, args=["world_sim", "--ros-args", "-p", "seed:=3",
                                                        "-p", f"robot_namespace:={NAMESPACE}"])
    world_sim = WorldSimNode(context=context)
    sim_executor = SingleThreadedExecutor(context=context)
    sim_executor.add_node(world_sim)
    peer = Peer(domain)
    rejections: list[str] = []

    def spin_until(condition, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > deadline:
                return False
            sim_executor.spin_once(timeout_sec=0.005)
            peer.executor.spin_once(timeout_sec=0.005)
        return True

    def joint(name: str) -> float:
        states = peer.latest["/joint_states"]
        return dict(zip(states.name, states.position))[name]

    def arm_to(joint1: float, seconds: float) -> JointTrajectoryMsg:
        return _trajectory([(seconds, [joint1, -0.7, -0.35, 0.0])])

    try:
        peer.listen(JointState, "/joint_states", RELIABLE)
        peer.node.create_subscription(Log, "/rosout", lambda msg: rejections.append(msg.msg)
                                      if msg.name.endswith(".arm_controller") else None, QoSProfile(depth=100))
        arm = peer.node.create_publisher(JointTrajectoryMsg, "/arm_controller/joint_trajectory", RELIABLE)
        assert spin_until(lambda: arm.get_subscription_count() > 0 and "/joint_states" in peer.latest, 15)

        arm.publish(arm_to(0.5, 2.0))
        assert spin_until(lambda: joint("joint1") > 0.05, 10)
        arm.publish(JointTrajectoryMsg(joint_names=list(ARM_JOINTS)))
        arm.publish(_trajectory([(1.0, [0.0, -0.7, -0.35, 0.0]), (1.0, [-0.5, -0.7, -0.35, 0.0])]))
        assert spin_until(lambda: len(rejections) == 2, 10), rejections
        assert rejections[0] == "Empty trajectory received."
        assert rejections[1].startswith("Time between points 0 and 1 is not strictly increasing")
        # Neither changed the motion: the arm still gets to the first trajectory's target.
        assert spin_until(lambda: abs(joint("joint1") - 0.5) < 1e-3, 10)

        arm.publish(arm_to(-0.5, 3.0))
        assert spin_until(lambda: joint("joint1") < 0.4, 10)
        arm.publish(arm_to(0.2, 1.0))
        assert spin_until(lambda: abs(joint("joint1") - 0.2) < 1e-3, 10)
        spin_until(lambda: False, 1.0)
        assert abs(joint("joint1") - 0.2) < 1e-3, "the replaced trajectory still pulled the arm"
        assert world_sim.commands["arm_trajectory_rejected"] == 2

        world = world_sim.world
        world.set_robot_pose(0.0, 0.0, 0.0)
        for index, name in enumerate(n for n in world.config.tubes.names if n != "pink"):
            world.set_tube(name, -0.3, -0.1 + 0.1 * index)
        reach = gripper_pose(world.config.arm.limits.poses["grasp"], world.config.arm.mount).x
        world.set_tube("pink", reach, 0.0)
        for pose in ("pre_grasp", "grasp"):
            positions = list(world.config.arm.limits.poses[pose])
            arm.publish(_trajectory([(1.5, positions)]))
            assert spin_until(lambda: abs(joint("joint2") - positions[1]) < 1e-3, 10)
        gripper = ActionClient(peer.node, GripperCommand, "/gripper_controller/gripper_cmd")
        assert spin_until(gripper.server_is_ready, 10)
        goal = GripperCommand.Goal()
        goal.command.position, goal.command.max_effort = -0.01, 1.0
        sent = gripper.send_goal_async(goal)
        assert spin_until(lambda: sent.done(), 10) and sent.result().accepted
        result = sent.result().get_result_async()
        stall = world.config.gripper.stall_opening
        on_the_tube: list[float] = []

        def stalled_and_done() -> bool:
            states = peer.latest["/joint_states"]
            if not on_the_tube and abs(joint("gripper_left_joint") - stall) < 1e-6:
                on_the_tube.append(states.header.stamp.sec + states.header.stamp.nanosec * 1e-9)
            return result.done()

        assert spin_until(stalled_and_done, 10)
        ended_at = world.time
        assert result.result().status == GoalStatus.STATUS_ABORTED
        outcome = result.result().result
        assert outcome.stalled and not outcome.reached_goal
        assert outcome.position == pytest.approx(stall, abs=1e-6)
        assert world.held_tube() == "pink"
        # As the GripperActionController: ABORTED only after stall_timeout on the tube, not at once.
        # A tick publishes only its last state and makes up at most max_lag of wall time, so the
        # first state seen on the tube can come that much later than the fingers' arrival.
        seen_late_by = world.config.node.max_lag
        assert on_the_tube and ended_at - on_the_tube[0] >= world.config.gripper.stall_timeout - seen_late_by
        gripper.destroy()
    finally:
        peer.close()
        sim_executor.shutdown()
        world_sim.destroy_node()
        context.try_shutdown()


def test_world_sim_reports_the_cliff_sensors_over_a_drop_and_will_not_drive_on():
    """The cliff fault over DDS: the drop stood in front of the robot in this process,
    a plain rclpy peer drives at it and hears CLIFF hazards named as the Create 3 names
    its sensors (create3_docs api/hazards.md)."""
    domain = next_domain()
    context = Context()
    rclpy.init(context=context, domain_id=domain, args=["world_sim", "--ros-args", "-p", "seed:=0",
                                                        "-p", "faults:=cliff", "-p", f"robot_namespace:={NAMESPACE}"])
    world_sim = WorldSimNode(context=context)
    sim_executor = SingleThreadedExecutor(context=context)
    sim_executor.add_node(world_sim)
    peer = Peer(domain)
    hazards, odom = f"/{NAMESPACE}/hazard_detection", f"/{NAMESPACE}/odom"

    def spin_until(condition, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > deadline:
                return False
            sim_executor.spin_once(timeout_sec=0.005)
            peer.executor.spin_once(timeout_sec=0.005)
        return True

    def cliff_frames() -> set[str]:
        vector = peer.latest.get(hazards)
        return set() if vector is None else {d.header.frame_id for d in vector.detections
                                             if d.type == HazardDetection.CLIFF}

    try:
        world = world_sim.world
        assert world.cliff is not None
        x, y, yaw = world.robot_pose()
        # The drop's near edge 0.4 m ahead of the robot.
        world.cliff = CliffDrop(x + math.cos(yaw) * 0.6, y + math.sin(yaw) * 0.6, 0.2)
        peer.listen(HazardDetectionVector, hazards, qos_profile_sensor_data)
        peer.listen(OdometryMsg, odom, RELIABLE)
        drive = peer.node.create_publisher(TwistStamped, f"/{NAMESPACE}/cmd_vel", RELIABLE)
        assert spin_until(lambda: hazards in peer.latest and odom in peer.latest
                          and drive.get_subscription_count() > 0, 15)
        assert cliff_frames() == set()
        command = TwistStamped()
        command.twist.linear.x = 0.15
        deadline = time.monotonic() + 6.0
        while time.monotonic() < deadline and not (cliff_frames() and world.latest_odometry().linear == 0.0):
            drive.publish(command)
            spin_until(lambda: False, 0.05)
        # The front sensors meet the edge first (which of them depends on the start's heading).
        assert cliff_frames() and cliff_frames() <= {"cliff_front_left", "cliff_front_right"}
        # Still commanded forward, the base stays at the edge, its centre on the floor.
        for _ in range(10):
            drive.publish(command)
            spin_until(lambda: False, 0.05)
        assert peer.latest[odom].twist.twist.linear.x == pytest.approx(0.0, abs=1e-6)
        assert not world.cliff.contains(*world.robot_pose()[:2])
        assert "cliff_fall" not in [event.kind for event in world.events]
    finally:
        peer.close()
        sim_executor.shutdown()
        world_sim.destroy_node()
        context.try_shutdown()
