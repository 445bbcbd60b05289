"""The robot interface over ROS 2: TurtleBot 4 and OpenMANIPULATOR-X topics.

Sensor callbacks convert each message once into a plain record and keep the newest;
a malformed message is logged once per topic and skipped. Commands go out as the
robot expects them: ``cmd_vel`` repeated at a steady rate while a motion is
commanded (the Create 3 stops without fresh commands) and zero for a short while
after, arm trajectories on the reliable ``/arm_controller/joint_trajectory`` topic,
gripper goals on the ``/gripper_controller/gripper_cmd`` action (see ``RobotTopics``).

A topic gives no answer, so what goes wrong with the arm is found out and reported at
once (``arm_problems``, and a warning saying what to do): no subscriber on the arm's
topic, the controller's own error on ``/rosout`` when it rejects a trajectory, and an
arm that does not start moving (a controller that is loaded but not active). A gripper
goal that ends ABORTED after closing on a tube is a grasp, not a failure, and one that
stalls at the gripper's closed stop closed empty (the tree judges either from the
joint states).

The repetition of ``cmd_vel`` and the arrival times of sensor messages run on the
host's steady clock, not the node's: the Create 3 times out in wall seconds, and a
simulator's ``/clock`` stops when the simulator dies, which must not stop the
zero commands nor hide that the sensors went quiet.

The camera is the compressed preview; when that topic has had no publisher for
``_RAW_FALLBACK_S`` and the raw ``image_raw`` has one (a bringup without
image_transport's compressed plugin), the raw preview is taken instead, once and for
good. Raw images are not taken beside compressed ones: over the robot's WiFi they
cost ten times the bandwidth. The intrinsics always come from ``camera_info``.

The records' stamps are on the node's clock: each topic's stamps are moved by the
offset learned from its arrivals (``StampCorrector``), so a robot whose clock is
seconds off neither stops the tree for stale data nor hides data that is late.
"""
from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np
from action_msgs.msg import GoalStatus
from control_msgs.action import GripperCommand
from geometry_msgs.msg import Twist, TwistStamped
from irobot_create_msgs.msg import HazardDetectionVector
from nav_msgs.msg import Odometry as OdometryMsg
from q_learning_interfaces.msg import RobotMoveObjectToTag
from rclpy.action import ActionClient
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.subscription import Subscription
from rcl_interfaces.msg import Log
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from sensor_msgs.msg import CameraInfo, CompressedImage, Image, JointState
from sensor_msgs.msg import LaserScan as LaserScanMsg
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg

from bt_executor.motion.arm_config import load_arm_config
from bt_executor.motion.controller_rules import aborted_close
from bt_executor.robot.types import (
    ARM_JOINTS, GRIPPER_JOINT, CameraFrame, Hazards, JointStates, JointTrajectory, LaserScan, Odometry,
)
from bt_executor.ros import message_records as records
from bt_executor.ros.clock_skew import ClockSkewMonitor, StampCorrector, describe_skew
from bt_executor.ros.namespace import RobotTopics, controller_logger, shipped_topics, topic

# A joint_states message naming none of these is not the arm's.
_ARM_STATE_JOINTS = frozenset((*ARM_JOINTS, GRIPPER_JOINT))
# Camera frames tolerated before a camera_info (at 15 Hz, about two seconds).
_FRAMES_BEFORE_INFO_MISSING = 30
# Steady seconds the compressed camera topic may have no publisher before the raw one is taken.
_RAW_FALLBACK_S = 3.0
# Steady seconds between looks for the camera's publishers, until one is chosen.
_CAMERA_CHECK_S = 0.5
# Actions kept for late-joining listeners: a mission's three and its re-plans.
_ACTION_HISTORY = 20
# Steady seconds between tries to send a gripper goal that waits for its server.
_GRIPPER_RETRY_S = 0.1
_GOAL_ENDINGS = {GoalStatus.STATUS_ABORTED: "aborted", GoalStatus.STATUS_CANCELED: "cancelled"}
# Steady seconds an arm that should be moving gets to show it in its joint states.
_ARM_RESPONSE_S = 1.0
# A trajectory whose target is this far (rad) from where the arm was is expected to
# move some joint by at least _ARM_MOVED within _ARM_RESPONSE_S.
_ARM_FAR, _ARM_MOVED = 0.05, 0.005
_ARM_FIX = ("check that the arm's bringup runs and `ros2 control list_controllers` shows arm_controller "
            "active (`ros2 control set_controller_state arm_controller active`), and that "
            "arm_trajectory_topic names its topic")


@dataclass(frozen=True)
class _ArmCommand:
    """A trajectory sent, waiting to be seen moving the arm."""

    sent_at: float
    start: dict[str, float]
    target: dict[str, float]


class RosRobot:
    """Implements ``RobotInterface`` on a node, under the robot namespace.

    Args:
        node: the node that owns the subscriptions, publishers and timers.
        namespace: robot namespace such as ``tb09`` (relative names become ``/tb09/...``).
        topics: topic and action names, absolute or relative to the namespace; ``None``:
            the real robot's (``shipped_topics``).
        cmd_vel_stamped: publish ``TwistStamped`` (Jazzy) or ``Twist``.
        cmd_vel_rate_hz: wall-clock rate at which the latest velocity command is repeated.
        command_hold_s: wall seconds a command stays in force without a fresh one.
        zero_after_stop_s: wall seconds zero velocity keeps being published after a stop.
        clock_skew_warning_s: a sensor topic whose stamps stay further than this from
            the node's clock is reported once (``clock_skews``, and a warning).
        clock_skew_messages: how many messages in a row make it stay.
        gripper_closed_limit: the gripper joint's closed limit (m), where a stall means
            it closed empty; ``None``: the shipped arm.yaml's ``position_min``.
    """

    def __init__(self, node: Node, namespace: str, topics: Optional[RobotTopics] = None,
                 cmd_vel_stamped: bool = True, cmd_vel_rate_hz: float = 20.0,
                 command_hold_s: float = 0.3, zero_after_stop_s: float = 1.0,
                 clock_skew_warning_s: float = 1.0, clock_skew_messages: int = 10,
                 gripper_closed_limit: Optional[float] = None) -> None:
        topics = topics or shipped_topics()
        self._node = node
        self._gripper_closed_limit = (load_arm_config().gripper.position_min if gripper_closed_limit is None
                                      else gripper_closed_limit)
        self._namespace = namespace
        self._stamped = cmd_vel_stamped
        self._hold = command_hold_s
        self._zero_after_stop = zero_after_stop_s
        self._camera_matrix: Optional[np.ndarray] = None
        self._distortion: tuple[float, ...] = ()
        self._camera: Optional[CameraFrame] = None
        self._scan: Optional[LaserScan] = None
        self._odometry: Optional[Odometry] = None
        self._joint_states: Optional[JointStates] = None
        self._hazards: Optional[Hazards] = None
        self._velocity = (0.0, 0.0)
        self._velocity_time = -float("inf")
        self._moving = False
        self._frames_without_info = 0
        self.problems: dict[str, str] = {}
        self.arrivals: dict[str, Optional[float]] = {}
        self.clock_skews: dict[str, float] = {}
        self._skew_monitors: dict[str, ClockSkewMonitor] = {}
        self._stamp_correctors: dict[str, StampCorrector] = {}
        self._skew_settings = (clock_skew_warning_s, clock_skew_messages)
        self.announced: list[tuple[str, int]] = []

        self.camera_topic = self.topic(topics.camera)
        self._camera_raw_topic = self.topic(topics.camera_raw)
        self.camera_info_topic = self.topic(topics.camera_info)
        sensor_qos = qos_profile_sensor_data
        self._compressed = self._subscribe(CompressedImage, topics.camera, self._on_camera, sensor_qos, watched=True)
        self._subscribe(CameraInfo, topics.camera_info, self._on_camera_info, sensor_qos, watched=False)
        self._subscribe(LaserScanMsg, topics.scan, self._on_scan, sensor_qos, watched=True)
        self._subscribe(OdometryMsg, topics.odom, self._on_odometry, sensor_qos, watched=True)
        self._subscribe(JointState, topics.joint_states, self._on_joint_states, sensor_qos, watched=True)
        # Not watched: a base without hazard reports (an older bringup) is no lost sensor.
        self._subscribe(HazardDetectionVector, topics.hazard_detection, self._on_hazards, sensor_qos, watched=False)
        reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        self.cmd_vel_topic = self.topic(topics.cmd_vel)
        self._cmd_vel = node.create_publisher(TwistStamped if cmd_vel_stamped else Twist,
                                              self.cmd_vel_topic, reliable)
        self.arm_topic = self.topic(topics.arm_trajectory)
        self._arm = node.create_publisher(JointTrajectoryMsg, self.arm_topic, reliable)
        self.arm_problems: list[str] = []
        self._arm_command: Optional[_ArmCommand] = None
        self._arm_logger = controller_logger(self.arm_topic)
        node.create_subscription(Log, "/rosout", self._on_log, QoSProfile(depth=100))
        self.gripper_action = self.topic(topics.gripper_action)
        self._gripper = ActionClient(node, GripperCommand, self.gripper_action)
        self._gripper_goal = None
        self._gripper_goals_sent = 0
        self.gripper_failures: list[str] = []
        # The first action goes out on the first tick, often before a listener that
        # started with the executor has matched: a transient-local history lets such
        # a listener (subscribing transient-local) still get every action; volatile
        # subscribers such as the course's tools are compatible and see new ones.
        history = QoSProfile(depth=_ACTION_HISTORY, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self._robot_action = node.create_publisher(RobotMoveObjectToTag, self.topic(topics.robot_action), history)
        self._timer = node.create_timer(1.0 / cmd_vel_rate_hz, self._repeat_velocity,
                                        clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._gripper_timer = node.create_timer(_GRIPPER_RETRY_S, self._check_commands,
                                                clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._camera_started = time.monotonic()
        self._camera_timer = node.create_timer(_CAMERA_CHECK_S, self._choose_camera,
                                               clock=Clock(clock_type=ClockType.STEADY_TIME))

    def controllers_seen(self) -> dict[str, bool]:
        """Whether the arm's trajectory topic has a subscriber and the gripper's action server answers, by name."""
        return {self.arm_topic: self._arm.get_subscription_count() > 0,
                self.gripper_action: self._gripper.server_is_ready()}

    def topic(self, name: str) -> str:
        """Returns the absolute name of a topic: as given when absolute, else under the robot namespace."""
        return topic(self._namespace, name)

    def latest_camera(self) -> Optional[CameraFrame]:
        return self._camera

    def latest_scan(self) -> Optional[LaserScan]:
        return self._scan

    def latest_odometry(self) -> Optional[Odometry]:
        return self._odometry

    def latest_joint_states(self) -> Optional[JointStates]:
        return self._joint_states

    def latest_hazards(self) -> Optional[Hazards]:
        return self._hazards

    def send_velocity(self, linear: float, angular: float) -> None:
        self._velocity = (float(linear), float(angular))
        self._velocity_time = time.monotonic()
        self._moving = linear != 0.0 or angular != 0.0
        self._publish_velocity(*self._velocity)

    def send_arm_trajectory(self, trajectory: JointTrajectory) -> None:
        if self._arm.get_subscription_count() == 0:
            self._arm_problem(f"{self.arm_topic}: no subscriber, the trajectory is lost: {_ARM_FIX}")
        self._arm.publish(records.joint_trajectory_msg(trajectory))
        self._arm_command = None
        joints = self._joint_states
        if joints is not None and trajectory.points and all(j in joints.positions for j in trajectory.joint_names):
            self._arm_command = _ArmCommand(
                sent_at=time.monotonic(), start={j: joints.positions[j] for j in trajectory.joint_names},
                target=dict(zip(trajectory.joint_names, trajectory.points[-1].positions)))

    def _choose_camera(self) -> None:
        if self._node.count_publishers(self.camera_topic) > 0:
            self._node.destroy_timer(self._camera_timer)
            return
        if time.monotonic() - self._camera_started < _RAW_FALLBACK_S or \
                self._node.count_publishers(self._camera_raw_topic) == 0:
            return
        self._node.destroy_timer(self._camera_timer)
        self._node.get_logger().info(f"{self.camera_topic}: no publisher for {_RAW_FALLBACK_S:g} s; taking the raw "
                                     f"preview on {self._camera_raw_topic}")
        self._node.destroy_subscription(self._compressed)
        del self.arrivals[self.camera_topic]
        self.camera_topic = self._camera_raw_topic
        self._subscribe(Image, self._camera_raw_topic, self._on_raw_camera, qos_profile_sensor_data, watched=True)

    def _check_commands(self) -> None:
        self._send_gripper_goal()
        self._check_arm_moves()

    def _check_arm_moves(self) -> None:
        # A loaded but inactive controller takes trajectories without a word: only the
        # joint states show that nothing happens.
        command, joints = self._arm_command, self._joint_states
        if command is None or time.monotonic() - command.sent_at < _ARM_RESPONSE_S:
            return
        self._arm_command = None
        if joints is None or max(abs(command.target[j] - command.start[j]) for j in command.start) < _ARM_FAR:
            return
        if max(abs(joints.positions.get(j, command.start[j]) - command.start[j]) for j in command.start) < _ARM_MOVED:
            self._arm_problem(f"{self.arm_topic}: the arm did not start moving {_ARM_RESPONSE_S:g} s after a "
                              f"trajectory: {_ARM_FIX}")

    def _on_log(self, msg: Log) -> None:
        # The controller logs why it rejects a trajectory; a topic has no other answer.
        if msg.level >= Log.ERROR and (msg.name == self._arm_logger or msg.name.endswith("." + self._arm_logger)):
            self._arm_command = None
            self._arm_problem(f"{self.arm_topic}: {msg.name} rejected a trajectory: {msg.msg}")

    def _arm_problem(self, text: str) -> None:
        if text not in self.arm_problems:
            self.arm_problems.append(text)
            self._node.get_logger().warning(text)

    def send_gripper(self, position: float, max_effort: float) -> None:
        self._gripper_goal = records.gripper_goal(position, max_effort)
        self._send_gripper_goal()

    def _send_gripper_goal(self) -> None:
        # A goal waits for a server not discovered yet rather than being dropped: the
        # tree would take the gripper that never moved for one that closed on nothing.
        if self._gripper_goal is None:
            return
        if not self._gripper.server_is_ready():
            self._report_once(self.gripper_action, f"{self.gripper_action}: gripper action server is not "
                                                   "available; the goal waits for it: check that `ros2 control "
                                                   "list_controllers` shows gripper_controller active, and that "
                                                   "gripper_action names its action")
            return
        goal, self._gripper_goal = self._gripper_goal, None
        self._gripper_goals_sent += 1
        number = self._gripper_goals_sent
        self._gripper.send_goal_async(goal).add_done_callback(
            lambda future: self._on_gripper_response(future.result(), number, goal.command.position))

    def _on_gripper_response(self, handle, number: int, position: float) -> None:
        if not handle.accepted:
            self._gripper_failed(number, "the gripper goal was rejected")
            return
        handle.get_result_async().add_done_callback(
            lambda future: self._on_gripper_result(future.result(), number, position))

    def _on_gripper_result(self, response, number: int, position: float) -> None:
        result = response.result
        if response.status == GoalStatus.STATUS_SUCCEEDED:
            return
        meaning = (aborted_close(position, result.position, result.stalled, self._gripper_closed_limit)
                   if response.status == GoalStatus.STATUS_ABORTED else None)
        if meaning is not None:
            # allow_stalling is false: a closing goal that stalls ends ABORTED where the fingers stopped.
            self._node.get_logger().info(f"{self.gripper_action}: closed {meaning} at {result.position:.4f} m")
            return
        ending = _GOAL_ENDINGS.get(response.status, f"with status {response.status}")
        self._gripper_failed(number, f"the gripper goal ended {ending} at {result.position:.4f} m")

    def _gripper_failed(self, number: int, text: str) -> None:
        # An older goal ends aborted when a newer one preempts it: only the newest
        # goal's end says something about the gripper.
        if number != self._gripper_goals_sent:
            return
        failure = f"{self.gripper_action}: {text}"
        self.gripper_failures.append(failure)
        self._node.get_logger().warning(failure)

    def announce_action(self, robot_object: str, tag_id: int) -> None:
        self.announced.append((robot_object, int(tag_id)))
        self._robot_action.publish(records.robot_action_msg(robot_object, tag_id))

    def _publish_velocity(self, linear: float, angular: float) -> None:
        self._cmd_vel.publish(records.velocity_msg(linear, angular, self._stamped,
                                                   self._node.get_clock().now().to_msg()))

    def _repeat_velocity(self) -> None:
        age = time.monotonic() - self._velocity_time
        if self._moving and age <= self._hold:
            self._publish_velocity(*self._velocity)
        elif age <= self._hold + self._zero_after_stop:
            self._publish_velocity(0.0, 0.0)

    def _subscribe(self, msg_type, name: str, convert: Callable, qos, watched: bool) -> Subscription:
        topic = self.topic(name)
        if watched:
            self.arrivals[topic] = None
            self._skew_monitors[topic] = ClockSkewMonitor(*self._skew_settings)
            self._stamp_correctors[topic] = StampCorrector()

        def callback(msg) -> None:
            try:
                stamp = self._judged_stamp(topic, records.seconds(msg.header.stamp)) if watched else None
                if convert(msg, topic, stamp) and watched:
                    self.arrivals[topic] = time.monotonic()
            except records.MessageError as error:
                self._report_once(topic, str(error))

        return self._node.create_subscription(msg_type, topic, callback, qos)

    def _judged_stamp(self, topic: str, stamp: float) -> float:
        """Returns a sensor message's stamp on the node's clock, and warns once of a lasting skew."""
        now = self._node.get_clock().now().nanoseconds * 1e-9
        if now == 0.0:
            return stamp  # use_sim_time before the first /clock: no time to compare with yet
        monitor = self._skew_monitors[topic]
        skew = monitor.observe(stamp, now)
        if skew is not None:
            self.clock_skews[topic] = skew
            self._node.get_logger().warning(describe_skew(topic, skew, monitor.messages))
        return self._stamp_correctors[topic].correct(stamp, now)

    def _report_once(self, topic: str, text: str) -> None:
        if topic not in self.problems:
            self.problems[topic] = text
            self._node.get_logger().warning(f"{text} (further problems on {topic} are not logged)")

    # Each converter returns whether the message gave a usable record; a sensor's
    # record takes the stamp on the node's clock.
    def _on_camera_info(self, msg: CameraInfo, topic: str, _stamp: None) -> bool:
        # Both checked before either is kept: frames never pair one calibration's K
        # with another's distortion.
        matrix, distortion = records.camera_matrix_from_info(msg, topic), records.distortion_from_info(msg, topic)
        self._camera_matrix, self._distortion = matrix, distortion
        return True

    def _on_camera(self, msg: CompressedImage, topic: str, stamp: float) -> bool:
        return self._take_frame(records.camera_frame_from_msg, msg, topic, stamp)

    def _on_raw_camera(self, msg: Image, topic: str, stamp: float) -> bool:
        return self._take_frame(records.camera_frame_from_image, msg, topic, stamp)

    def _take_frame(self, convert: Callable, msg, topic: str, stamp: float) -> bool:
        if self._camera_matrix is None:
            # The first frames often come just before their camera_info; only a
            # lasting absence is worth a warning.
            self._frames_without_info += 1
            if self._frames_without_info > _FRAMES_BEFORE_INFO_MISSING:
                self._report_once(self.camera_info_topic, f"{topic}: {self._frames_without_info} frames skipped: "
                                                          f"no camera_info on {self.camera_info_topic}")
            return False
        self._camera = dataclasses.replace(convert(msg, self._camera_matrix, topic), stamp=stamp,
                                           distortion=self._distortion)
        return True

    def _on_scan(self, msg: LaserScanMsg, topic: str, stamp: float) -> bool:
        self._scan = dataclasses.replace(records.scan_from_msg(msg, topic), stamp=stamp)
        return True

    def _on_odometry(self, msg: OdometryMsg, topic: str, stamp: float) -> bool:
        self._odometry = dataclasses.replace(records.odometry_from_msg(msg, topic), stamp=stamp)
        return True

    def _on_hazards(self, msg: HazardDetectionVector, topic: str, _stamp: None) -> bool:
        # The Create 3 publishes its hazards periodically, so a vector describes the
        # moment it arrives: stamped with the arrival on the node's clock, a skewed
        # robot clock cannot make a bump look old or new.
        arrival = self._node.get_clock().now().nanoseconds * 1e-9
        self._hazards = dataclasses.replace(records.hazards_from_msg(msg, topic), stamp=arrival)
        return True

    def _on_joint_states(self, msg: JointState, topic: str, stamp: float) -> bool:
        # With the arm's names namespaced, the arm's joint states share <ns>/joint_states
        # with the TurtleBot's own (its wheel joints): those are not the arm's state, and
        # do not keep an arm that went quiet looking alive.
        if not any(name in _ARM_STATE_JOINTS for name in msg.name):
            return False
        self._joint_states = dataclasses.replace(records.joint_states_from_msg(msg, topic), stamp=stamp)
        return True
