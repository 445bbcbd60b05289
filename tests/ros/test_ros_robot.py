"""``RosRobot`` is the robot interface over the TurtleBot 4 topics: sensor messages
become plain records once, garbled ones are logged once per topic and skipped, and
commands go out as the Create 3, the arm controller and the gripper action expect."""
from __future__ import annotations

import dataclasses
import time

import cv2
import rclpy
import numpy as np
import pytest
from control_msgs.action import GripperCommand
from geometry_msgs.msg import Twist, TwistStamped
from irobot_create_msgs.msg import HazardDetection, HazardDetectionVector
from nav_msgs.msg import Odometry
from q_learning_interfaces.msg import RobotMoveObjectToTag
from rclpy.action import ActionServer, GoalResponse
from rclpy.qos import QoSProfile, qos_profile_sensor_data
from sensor_msgs.msg import CameraInfo, CompressedImage, Image, JointState, LaserScan
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg

from bt_executor.harness.mission_over_dds import reserved_domain
from bt_executor.robot.types import ARM_JOINTS, WHEEL_JOINTS, JointTrajectory, TrajectoryPoint
from bt_executor.ros.namespace import shipped_topics
from bt_executor.ros.ros_robot import RosRobot
from dds_test_peer import ACTION_HISTORY, RELIABLE, Peer

# Real DDS traffic between nodes or processes: `make test-fast` leaves these out.
pytestmark = pytest.mark.dds

NS = "tbrobot"
# The arm's names under the robot namespace, as for two robots in one domain: tests
# sharing a domain must not meet on the root namespace's arm names.
ARM_UNDER_NS = dataclasses.replace(shipped_topics(), joint_states="joint_states",
                                   arm_trajectory="arm_controller/joint_trajectory",
                                   gripper_action="gripper_controller/gripper_cmd")
K = [180.0, 0.0, 125.0, 0.0, 180.0, 125.0, 0.0, 0.0, 1.0]


@pytest.fixture
def peer():
    with reserved_domain() as domain:
        peer = Peer(domain, "robot_driver")
        yield peer
        peer.close()


def camera_info() -> CameraInfo:
    return CameraInfo(k=K, width=250, height=250)


def jpeg_image(stamp_s: int) -> CompressedImage:
    image = np.zeros((250, 250, 3), np.uint8)
    image[:, 125:] = (200, 90, 30)
    _, data = cv2.imencode(".jpg", image)
    msg = CompressedImage(format="jpeg", data=data.tobytes())
    msg.header.stamp.sec = stamp_s
    return msg


def scan(stamp_s: int, ranges: list[float]) -> LaserScan:
    msg = LaserScan(angle_min=-3.124, angle_increment=0.0175, range_min=0.15, range_max=12.0, ranges=ranges)
    msg.header.stamp.sec = stamp_s
    return msg


def odometry(stamp_s: int) -> Odometry:
    msg = Odometry()
    msg.header.stamp.sec = stamp_s
    msg.pose.pose.position.x = 0.5
    msg.pose.pose.orientation.z, msg.pose.pose.orientation.w = np.sin(0.3), np.cos(0.3)
    return msg


def joints(stamp_s: int, names: list[str], positions: list[float]) -> JointState:
    msg = JointState(name=names, position=positions)
    msg.header.stamp.sec = stamp_s
    return msg


class Sensors:
    """Publishers on the robot's sensor topics, as the TurtleBot 4 would have them."""

    def __init__(self, peer: Peer) -> None:
        node = peer.node
        self.info = node.create_publisher(CameraInfo, f"/{NS}/oakd/rgb/preview/camera_info", RELIABLE)
        self.camera = node.create_publisher(CompressedImage, f"/{NS}/oakd/rgb/preview/image_raw/compressed",
                                            qos_profile_sensor_data)
        self.scan = node.create_publisher(LaserScan, f"/{NS}/scan", qos_profile_sensor_data)
        self.odom = node.create_publisher(Odometry, f"/{NS}/odom", RELIABLE)
        self.joints = node.create_publisher(JointState, f"/{NS}/joint_states", RELIABLE)

    def publish_good(self, stamp_s: int) -> None:
        self.info.publish(camera_info())
        self.camera.publish(jpeg_image(stamp_s))
        self.scan.publish(scan(stamp_s, [1.0, float("inf"), 0.5]))
        self.odom.publish(odometry(stamp_s))
        self.joints.publish(joints(stamp_s, ["joint1", "gripper_left_joint"], [0.25, 0.004]))


def feed_until(peer: Peer, publish, condition, timeout: float = 10.0) -> bool:
    """Publishes again and again (publishers and subscriptions take a moment to match)."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            return False
        publish()
        peer.spin_until(condition, 0.1)
    return True


def test_sensor_messages_become_plain_records_and_mark_their_topics_alive(peer):
    robot = RosRobot(peer.add_node("robot"), NS, topics=ARM_UNDER_NS)
    sensors = Sensors(peer)
    everything = lambda: None not in (robot.latest_camera(), robot.latest_scan(), robot.latest_odometry(),
                                      robot.latest_joint_states())
    assert feed_until(peer, lambda: sensors.publish_good(7), everything)
    frame = robot.latest_camera()
    # Stamped in 1970 by the sender's clock: the record's stamp is on the node's clock.
    now = peer.node.get_clock().now().nanoseconds * 1e-9
    assert now - 10.0 < frame.stamp <= now and frame.image.shape == (250, 250, 3)
    assert np.abs(frame.image[125, 200].astype(int) - (200, 90, 30)).max() < 12
    assert frame.camera_matrix[0, 0] == 180.0 and frame.camera_matrix[1, 2] == 125.0
    assert list(robot.latest_scan().ranges[[0, 2]]) == [1.0, 0.5]
    assert robot.latest_odometry().yaw == pytest.approx(0.6) and robot.latest_odometry().x == 0.5
    assert robot.latest_joint_states().positions == {"joint1": 0.25, "gripper_left_joint": 0.004}
    assert set(robot.arrivals) == {f"/{NS}/oakd/rgb/preview/image_raw/compressed", f"/{NS}/scan", f"/{NS}/odom",
                                   f"/{NS}/joint_states"}
    assert all(arrival is not None for arrival in robot.arrivals.values())
    assert robot.problems == {}


def test_the_turtlebots_wheel_joint_states_on_a_shared_topic_are_not_taken_for_the_arms(peer):
    # The arm's names namespaced: the arm's joint states share /<ns>/joint_states with the
    # TurtleBot's joint_state_publisher, whose messages carry the wheel joints only.
    robot = RosRobot(peer.add_node("robot"), NS, topics=ARM_UNDER_NS)
    sensors = Sensors(peer)
    assert feed_until(peer, lambda: sensors.publish_good(7), lambda: robot.latest_joint_states() is not None)
    topic = f"/{NS}/joint_states"
    arm_arrival = robot.arrivals[topic]
    heard = peer.record(JointState, topic)
    wheels = joints(8, list(WHEEL_JOINTS), [0.0, 12.5, 0.0, 12.7])
    assert feed_until(peer, lambda: sensors.joints.publish(wheels), lambda: len(heard) >= 5)
    peer.spin_until(lambda: False, 0.2)
    assert robot.latest_joint_states().positions == {"joint1": 0.25, "gripper_left_joint": 0.004}
    assert robot.arrivals[topic] == arm_arrival, "wheel states kept the arm's joint states looking alive"
    assert robot.problems == {}


def test_hazards_of_the_base_become_a_record_stamped_on_arrival_and_are_no_watched_sensor(peer):
    robot = RosRobot(peer.add_node("robot"), NS, topics=ARM_UNDER_NS)
    publisher = peer.node.create_publisher(HazardDetectionVector, f"/{NS}/hazard_detection", qos_profile_sensor_data)
    bump = HazardDetection(type=HazardDetection.BUMP)
    bump.header.frame_id = "bump_front_left"
    msg = HazardDetectionVector(detections=[bump])
    msg.header.stamp.sec = 7  # the robot's clock is way off: the arrival counts

    assert feed_until(peer, lambda: publisher.publish(msg), lambda: robot.latest_hazards() is not None)
    hazards = robot.latest_hazards()
    now = peer.node.get_clock().now().nanoseconds * 1e-9
    assert now - 5.0 < hazards.stamp <= now
    assert [(h.kind, h.frame_id) for h in hazards.detections] == [("bump", "bump_front_left")]
    assert f"/{NS}/hazard_detection" not in robot.arrivals


def test_stamps_that_stay_seconds_behind_the_nodes_clock_are_reported_once_as_clock_skew(peer, capfd):
    node = peer.add_node("robot")
    robot = RosRobot(node, NS, topics=ARM_UNDER_NS, clock_skew_warning_s=1.0, clock_skew_messages=5)
    scan_pub = peer.node.create_publisher(LaserScan, f"/{NS}/scan", qos_profile_sensor_data)
    odom_pub = peer.node.create_publisher(Odometry, f"/{NS}/odom", RELIABLE)

    def publish_scan_5_s_behind_and_odometry_on_time():
        now = node.get_clock().now().nanoseconds * 1e-9
        for publisher, message, stamp in ((scan_pub, scan(0, [1.0]), now - 5.0), (odom_pub, odometry(0), now)):
            message.header.stamp.sec, message.header.stamp.nanosec = int(stamp), int(stamp % 1.0 * 1e9)
            publisher.publish(message)

    scan_topic = f"/{NS}/scan"
    assert feed_until(peer, publish_scan_5_s_behind_and_odometry_on_time, lambda: scan_topic in robot.clock_skews)
    for _ in range(10):
        publish_scan_5_s_behind_and_odometry_on_time()
        peer.spin_until(lambda: False, 0.02)
    assert robot.clock_skews[scan_topic] == pytest.approx(5.0, abs=0.5)
    assert set(robot.clock_skews) == {scan_topic}
    log = capfd.readouterr().err
    assert log.count(f"{scan_topic}: stamps are") == 1
    assert "s behind this computer's clock (5 messages in a row)" in log and "chrony" in log


def test_a_garbled_message_is_logged_once_naming_its_topic_and_skipped(peer, capfd):
    robot = RosRobot(peer.add_node("robot"), NS, topics=ARM_UNDER_NS)
    sensors = Sensors(peer)
    assert feed_until(peer, lambda: sensors.publish_good(7), lambda: robot.latest_joint_states() is not None
                      and robot.latest_camera() is not None and robot.latest_scan() is not None)
    camera, scan_topic, joint_topic = (f"/{NS}/oakd/rgb/preview/image_raw/compressed", f"/{NS}/scan",
                                       f"/{NS}/joint_states")

    def publish_garbled() -> None:
        depth = jpeg_image(8)
        depth.format = "16UC1; compressedDepth"
        sensors.camera.publish(depth)
        sensors.camera.publish(CompressedImage(format="jpeg", data=b"\xff\xd8\xffnot really a jpeg"))
        sensors.scan.publish(scan(8, []))
        sensors.joints.publish(joints(8, ["joint1", "joint2"], [0.1]))

    assert feed_until(peer, publish_garbled, lambda: len(robot.problems) == 3)
    for _ in range(5):
        publish_garbled()
        peer.spin_until(lambda: False, 0.05)
    assert robot.problems[camera] == f"{camera}: image format '16UC1; compressedDepth' is not a colour JPEG or PNG"
    assert robot.problems[scan_topic] == f"{scan_topic}: empty scan (no ranges)"
    assert robot.problems[joint_topic] == f"{joint_topic}: 2 joint names but 1 positions"
    # The newest records are still good ones.
    assert robot.latest_camera().image.shape == (250, 250, 3)
    assert list(robot.latest_scan().ranges) == [1.0, float("inf"), 0.5]
    assert robot.latest_joint_states().positions == {"joint1": 0.25, "gripper_left_joint": 0.004}
    log = capfd.readouterr().err
    for topic in (camera, scan_topic, joint_topic):
        assert log.count(f"(further problems on {topic} are not logged)") == 1


def test_cmd_vel_is_repeated_while_moving_then_zero_for_a_while_then_quiet(peer):
    robot = RosRobot(peer.add_node("robot"), NS, topics=ARM_UNDER_NS, cmd_vel_rate_hz=20.0, command_hold_s=0.3, zero_after_stop_s=0.5)
    heard = peer.record(TwistStamped, f"/{NS}/cmd_vel")
    assert peer.spin_until(lambda: peer.node.count_publishers(f"/{NS}/cmd_vel") == 1, 5)
    peer.spin_until(lambda: False, 0.5)  # matched both ways
    sent = time.monotonic()
    robot.send_velocity(0.1, -0.2)
    peer.spin_until(lambda: False, 1.5)
    moving = [arrival - sent for arrival, msg in heard if msg.twist.linear.x != 0.0]
    stopped = [arrival - sent for arrival, msg in heard if msg.twist.linear.x == 0.0 and msg.twist.angular.z == 0.0]
    assert all((msg.twist.linear.x, msg.twist.angular.z) in ((0.1, -0.2), (0.0, 0.0)) for _, msg in heard)
    assert all(msg.header.frame_id == "base_link" for _, msg in heard)
    assert len(moving) >= 5 and max(moving) < 0.3 + 0.1, "repeated at 20 Hz while the command holds"
    assert min(stopped) > 0.3 - 0.06 and max(stopped) < 0.8 + 0.1, "then zero for zero_after_stop_s"
    assert len(stopped) >= 7


@pytest.mark.parametrize("server, goal, stopped, outcome", [
    ("rejects", -0.01, 0.005, "the gripper goal was rejected"),
    ("aborts", 0.019, 0.005, "the gripper goal ended aborted at 0.0050 m"),
    ("stalls", -0.01, 0.005, "closed on an object at 0.0050 m"),
    ("stallsempty", -0.03, -0.011, "closed empty at -0.0110 m"),
])
def test_a_gripper_goal_refused_or_aborted_is_reported_but_a_stall_closing_is_a_grasp_or_empty(
        peer, capfd, server, goal, stopped, outcome):
    # A namespace of its own: the next test may get the same domain, and this server
    # can linger in its graph for a moment after this test's context is shut down.
    namespace = f"tbgripper{server}"
    robot = RosRobot(peer.add_node("robot"), namespace, topics=ARM_UNDER_NS)
    gripper = f"/{namespace}/gripper_controller/gripper_cmd"
    ended = []

    def execute(handle):
        # As GripperActionController with allow_stalling false: a stall aborts where the fingers stopped.
        handle.abort()
        ended.append(handle.request.command.position)
        return GripperCommand.Result(position=stopped, stalled=True)

    ActionServer(peer.node, GripperCommand, gripper, execute,
                 goal_callback=lambda _goal: GoalResponse.REJECT if server == "rejects" else GoalResponse.ACCEPT)
    robot.send_gripper(goal, 1.0)
    if outcome.startswith("closed"):
        log = []
        assert peer.spin_until(lambda: log.append(capfd.readouterr().err) or outcome in "".join(log), 10)
        assert f"{gripper}: {outcome}" in "".join(log)
        assert ended == [goal] and robot.gripper_failures == []
        return
    assert peer.spin_until(lambda: bool(robot.gripper_failures), 10)
    assert robot.gripper_failures == [f"{gripper}: {outcome}"]
    assert f"{gripper}: {outcome}" in capfd.readouterr().err


def test_cmd_vel_can_be_a_plain_twist(peer):
    robot = RosRobot(peer.add_node("robot"), NS, topics=ARM_UNDER_NS, cmd_vel_stamped=False)
    heard = peer.record(Twist, f"/{NS}/cmd_vel")
    assert feed_until(peer, lambda: robot.send_velocity(0.05, 0.5), lambda: bool(heard))
    assert (heard[-1][1].linear.x, heard[-1][1].angular.z) == (0.05, 0.5)


def test_arm_trajectories_actions_and_gripper_goals_reach_their_topics(peer):
    robot = RosRobot(peer.add_node("robot"), NS, topics=ARM_UNDER_NS)
    trajectories = peer.record(JointTrajectoryMsg, f"/{NS}/arm_controller/joint_trajectory",
                               QoSProfile(depth=10))
    actions = peer.record(RobotMoveObjectToTag, f"/{NS}/q_learning/robot_action", ACTION_HISTORY)
    gripper = f"/{NS}/gripper_controller/gripper_cmd"
    robot.send_gripper(-0.01, 1.0)
    assert robot.problems[gripper].startswith(f"{gripper}: gripper action server is not available; the goal waits "
                                              "for it: check that `ros2 control list_controllers` shows "
                                              "gripper_controller active")
    goals = []

    def execute(handle):
        goals.append((handle.request.command.position, handle.request.command.max_effort))
        handle.succeed()
        return GripperCommand.Result(position=handle.request.command.position, reached_goal=True)

    ActionServer(peer.node, GripperCommand, gripper, execute)
    # Sent once, before the server was there: it goes out when the server appears.
    assert peer.spin_until(lambda: bool(goals), 10)
    assert goals == [(-0.01, 1.0)] and robot.gripper_failures == []
    point = TrajectoryPoint(1.5, (0.0, -0.7, -0.35, 0.0), (0.0,) * 4, (0.0,) * 4)
    assert feed_until(peer, lambda: robot.send_arm_trajectory(JointTrajectory(ARM_JOINTS, (point,))),
                      lambda: bool(trajectories))
    msg = trajectories[0][1]
    assert list(msg.joint_names) == list(ARM_JOINTS) and list(msg.points[0].positions) == [0.0, -0.7, -0.35, 0.0]
    robot.announce_action("green", 1)
    # Announced before anyone listened: the transient-local history still delivers it.
    late = peer.add_node("late_listener")
    heard_late = []
    late.create_subscription(RobotMoveObjectToTag, f"/{NS}/q_learning/robot_action",
                             lambda m: heard_late.append((m.robot_object, m.tag_id)), ACTION_HISTORY)
    assert peer.spin_until(lambda: heard_late and actions, 5)
    assert heard_late == [("green", 1)] and robot.announced == [("green", 1)]


def _hold_far_from(positions: tuple[float, ...]) -> JointTrajectory:
    return JointTrajectory(ARM_JOINTS, (TrajectoryPoint(2.0, positions, (0.0,) * 4, (0.0,) * 4),))


def test_a_trajectory_without_a_subscriber_is_reported_at_once_with_what_to_do(peer):
    robot = RosRobot(peer.add_node("robot"), "tbarmnobody", topics=ARM_UNDER_NS)
    robot.send_arm_trajectory(_hold_far_from((0.0, -0.7, -0.35, 0.0)))
    (problem,) = robot.arm_problems
    assert problem.startswith("/tbarmnobody/arm_controller/joint_trajectory: no subscriber, the trajectory is lost")
    assert "ros2 control list_controllers" in problem


def test_the_controllers_rejection_on_rosout_is_reported_with_its_reason(peer):
    namespace = "tbarmrejects"
    robot = RosRobot(peer.add_node("robot"), namespace, topics=ARM_UNDER_NS)
    # A node where ros2_control puts the controller: its errors reach /rosout under its logger name.
    controller = rclpy.create_node("arm_controller", namespace=f"/{namespace}", context=peer.context)
    peer.executor.add_node(controller)
    peer.nodes.append(controller)
    controller.create_subscription(JointTrajectoryMsg, f"/{namespace}/arm_controller/joint_trajectory",
                                   lambda _msg: controller.get_logger().error("Empty trajectory received."),
                                   QoSProfile(depth=10))
    assert feed_until(peer, lambda: robot.send_arm_trajectory(_hold_far_from((0.0, -0.7, -0.35, 0.0))),
                      lambda: bool(robot.arm_problems), 20)
    assert robot.arm_problems == [f"/{namespace}/arm_controller/joint_trajectory: {namespace}.arm_controller "
                                  "rejected a trajectory: Empty trajectory received."]


def test_an_arm_that_does_not_start_moving_is_reported_as_a_controller_not_active(peer):
    namespace = "tbarminactive"
    robot = RosRobot(peer.add_node("robot"), namespace, topics=ARM_UNDER_NS)
    # Subscribed, as an inactive controller is, and the arm stays where it is.
    peer.record(JointTrajectoryMsg, f"/{namespace}/arm_controller/joint_trajectory", QoSProfile(depth=10))
    states = peer.node.create_publisher(JointState, f"/{namespace}/joint_states", RELIABLE)
    still = joints(1, list(ARM_JOINTS), [0.0, -0.7, -0.35, 0.0])
    assert feed_until(peer, lambda: states.publish(still), lambda: robot.latest_joint_states() is not None)
    assert peer.spin_until(lambda: robot._arm.get_subscription_count() > 0, 10)
    robot.send_arm_trajectory(_hold_far_from((0.0, 0.6, -0.35, 0.05)))
    assert feed_until(peer, lambda: states.publish(still), lambda: bool(robot.arm_problems), 20)
    (problem,) = robot.arm_problems
    assert problem.startswith(f"/{namespace}/arm_controller/joint_trajectory: the arm did not start moving")
    assert "set_controller_state arm_controller active" in problem


@pytest.mark.parametrize("skew_s", [5.0, -5.0])
def test_records_of_a_robot_whose_clock_is_seconds_off_are_stamped_on_the_nodes_clock(peer, skew_s):
    node = peer.add_node("robot")
    robot = RosRobot(node, NS, topics=ARM_UNDER_NS)
    scan_pub = peer.node.create_publisher(LaserScan, f"/{NS}/scan", qos_profile_sensor_data)
    stamps: list[float] = []

    def publish_scan_off_by_skew(late_s: float = 0.0):
        stamp = node.get_clock().now().nanoseconds * 1e-9 - skew_s - late_s
        message = scan(0, [1.0])
        message.header.stamp.sec, message.header.stamp.nanosec = int(stamp), int(stamp % 1.0 * 1e9)
        scan_pub.publish(message)

    def seen_twenty() -> bool:
        record = robot.latest_scan()
        if record is not None and (not stamps or stamps[-1] != record.stamp):
            stamps.append(record.stamp)
        return len(stamps) >= 20

    assert feed_until(peer, publish_scan_off_by_skew, seen_twenty)
    now = node.get_clock().now().nanoseconds * 1e-9
    # Fresh scans look fresh (younger than the guard's 0.6 s), not 5 s old nor 5 s ahead.
    # The offset is learned from arrivals, so a corrected stamp may lead the clock by
    # the spread of the transport delay (65 us in one run).
    assert -0.05 <= now - robot.latest_scan().stamp < 0.6
    # A scan that comes 2 s late still looks 2 s old, whichever way the robot's clock is off.
    count = len(stamps)
    assert feed_until(peer, lambda: publish_scan_off_by_skew(late_s=2.0), lambda: seen_twenty() and len(stamps) > count)
    assert node.get_clock().now().nanoseconds * 1e-9 - robot.latest_scan().stamp > 1.5


def raw_image(stamp_s: int) -> Image:
    msg = Image(height=250, width=250, encoding="rgb8", step=750)
    pixels = np.zeros((250, 250, 3), np.uint8)
    pixels[:, 125:] = (30, 90, 200)  # rgb of the jpeg_image's bgr (200, 90, 30)
    msg.data = pixels.tobytes()
    msg.header.stamp.sec = stamp_s
    return msg


def test_without_a_compressed_camera_the_raw_preview_is_taken_with_camera_infos_intrinsics(peer, capfd):
    robot = RosRobot(peer.add_node("robot"), NS, topics=ARM_UNDER_NS)
    info = peer.node.create_publisher(CameraInfo, f"/{NS}/oakd/rgb/preview/camera_info", RELIABLE)
    raw = peer.node.create_publisher(Image, f"/{NS}/oakd/rgb/preview/image_raw", qos_profile_sensor_data)

    def publish():
        info.publish(camera_info())
        raw.publish(raw_image(3))

    assert feed_until(peer, publish, lambda: robot.latest_camera() is not None, timeout=20.0)
    frame = robot.latest_camera()
    assert np.array_equal(frame.image[125, 200], (200, 90, 30))
    assert frame.camera_matrix[0, 0] == 180.0
    raw_topic = f"/{NS}/oakd/rgb/preview/image_raw"
    assert robot.camera_topic == raw_topic and robot.arrivals[raw_topic] is not None
    assert f"/{NS}/oakd/rgb/preview/image_raw/compressed" not in robot.arrivals
    assert f"taking the raw preview on {raw_topic}" in capfd.readouterr().err


def test_frames_carry_the_distortion_of_the_oakd_previews_camera_info(peer):
    robot = RosRobot(peer.add_node("robot"), NS, topics=ARM_UNDER_NS)
    sensors = Sensors(peer)
    # The OAK-D preview publishes a rational_polynomial model with eight coefficients.
    d = [-4.09, 9.19, 0.0013, -0.001, -8.92, -4.19, 9.56, -9.30]
    distorted = CameraInfo(k=K, width=250, height=250, distortion_model="rational_polynomial", d=d)

    def publish():
        sensors.info.publish(distorted)
        sensors.camera.publish(jpeg_image(4))

    assert feed_until(peer, publish, lambda: robot.latest_camera() is not None and robot.latest_camera().distortion)
    assert robot.latest_camera().distortion == pytest.approx(tuple(d))
    assert robot.latest_camera().camera_matrix[0, 0] == 180.0


def test_with_a_compressed_camera_the_raw_preview_is_left_alone(peer):
    robot = RosRobot(peer.add_node("robot"), NS, topics=ARM_UNDER_NS)
    sensors = Sensors(peer)
    raw = peer.node.create_publisher(Image, f"/{NS}/oakd/rgb/preview/image_raw", qos_profile_sensor_data)
    started = time.monotonic()

    def publish_both():
        sensors.publish_good(7)
        raw.publish(raw_image(3))

    # Well past the fallback's wait, the frames are still the compressed ones.
    assert not feed_until(peer, publish_both, lambda: False, timeout=5.0)
    assert time.monotonic() - started > 4.0
    assert robot.camera_topic == f"/{NS}/oakd/rgb/preview/image_raw/compressed"
    assert set(robot.arrivals) == {f"/{NS}/oakd/rgb/preview/image_raw/compressed", f"/{NS}/scan", f"/{NS}/odom",
                                   f"/{NS}/joint_states"}
