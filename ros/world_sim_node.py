"""The ``world_sim`` node: the embedded simulator on TurtleBot 4 + OpenMANIPULATOR-X topics.

Under the robot namespace it publishes the OAK-D preview (compressed JPEG, or the raw
``image_raw`` with ``camera_raw``, and camera_info), ``scan``, ``odom``,
``hazard_detection`` (bump, backup limit, cliff), ``joint_states`` (the wheel joints only, as
the TurtleBot 4's joint_state_publisher has them) and ``q_learning/reward`` (when the
tubes' placement changes), and ``/clock`` with the world's sim time; it takes ``cmd_vel``. As ROBOTIS'
bringup has them, the arm's names are in the root namespace by default: the arm's joint
states on ``/joint_states``, trajectories on ``/arm_controller/joint_trajectory`` and the
``/gripper_controller/gripper_cmd`` action (parameters ``joint_states_topic``,
``arm_trajectory_topic``, ``gripper_action``; relative names resolve under the robot
namespace). The arm and the gripper answer as ros2_controllers' controllers do: a
trajectory the JointTrajectoryController would reject is logged with its reason (on
``/rosout``, under the controller's logger name) and changes nothing, a new one replaces
the old, and a gripper goal that stalls on a tube ends ABORTED at the stall position
once it has stalled for the GripperActionController's ``stall_timeout`` (sim.yaml).
The world is plain Python (:class:`bt_executor.sim.world.SimWorld`); this node only steps
it on a wall-clock timer, scaled by ``real_time_factor``, and converts at the edge.

``stamp_offset_s`` puts the sensors' stamps that many seconds ahead of ``/clock``
(behind when negative), as a robot whose clock is not synchronised stamps them.

With ``truth_path`` set, the world's ground truth (placement, tube states, collisions,
sim time, commands received, the robot's path) is written there as JSON, atomically, every
``truth_period_s`` sim seconds and by ``write_truth`` when the node stops: that is how
a mission run over DDS is judged, while the executor only ever sees the sensors.
"""
from __future__ import annotations

import dataclasses
import json
import sys
import time
from pathlib import Path
from typing import Optional

from control_msgs.action import GripperCommand
from geometry_msgs.msg import Twist, TwistStamped
from irobot_create_msgs.msg import HazardDetectionVector
from nav_msgs.msg import Odometry as OdometryMsg
from q_learning_interfaces.msg import QLearningReward
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.action.server import ServerGoalHandle
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.clock import Clock, ClockType
from rclpy.context import Context
from rclpy.exceptions import InvalidParameterTypeException
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, qos_profile_sensor_data
from rclpy.task import Future
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import CameraInfo, CompressedImage, Image, JointState
from sensor_msgs.msg import LaserScan as LaserScanMsg
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg

from bt_executor.common.atomic_files import atomic_write_text
from bt_executor.common.config_fields import Bounds
from bt_executor.ros.namespace import controller_logger, default_robot_namespace, shipped_topics, topic
from bt_executor.ros.parameter_file import declare_defaults, rclpy_type_problem
from bt_executor.ros.ros_conversions import (
    camera_info_msg, clock_msg, compressed_image_msg, hazards_msg, image_msg, joint_state_msg, laser_scan_msg,
    odometry_msg, reward_msg, trajectory_from_msg, velocity_from_msg,
)
from bt_executor.ros.ros_startup import destroyed_if_refused, init_ros, stop_signals_to
from bt_executor.sim.config import REAL_TIME_FACTOR, SEED, SimConfig, check_safety_override, check_world, \
    load_randomized_ranges
from bt_executor.sim.faults import FaultSet
from bt_executor.sim.gripper import ABORTED, GripperGoal
from bt_executor.sim.layout import LayoutError
from bt_executor.sim.reward import PlacementRewards
from bt_executor.sim.world import SimWorld

NODE_NAME = "world_sim"
# Wall seconds between checks for a stop request while spinning.
_SPIN_SLICE_S = 0.1
RELIABLE = QoSProfile(depth=10)
# The TurtleBot 4's own joint states (its joint_state_publisher's, under the robot
# namespace): the Create 3's wheel joints only, never the arm's.
WHEEL_STATES_TOPIC = "joint_states"
# Sim seconds between ground-truth snapshots (when truth_path is set): often enough
# that a run whose simulator was killed still has a recent truth to be judged by.
TRUTH_PERIOD_S = 2.0
# Beyond 10 minutes the last truth of a killed simulator is too old to judge by.
TRUTH_PERIOD = Bounds(low=0.0, high=600.0, low_open=True, unit="s")
# A Raspberry Pi without network time is seconds off, not hours.
STAMP_OFFSET = Bounds(low=-600.0, high=600.0, unit="s")


class WorldSimNode(Node):
    """Runs a :class:`SimWorld` and serves it as a TurtleBot 4.

    Parameters: ``robot_namespace`` (default ``tbNN`` from ``ROS_DOMAIN_ID``, else ``tb10``),
    ``seed``, ``faults`` (``none``, ``all`` or a comma list), ``real_time_factor``,
    ``cmd_vel_stamped``, ``safety_override`` (the Create 3's: ``none``, ``backup_only`` or
    ``full``), ``world`` (``nominal``, or ``randomized``: drawn from the seed as in
    ``mission_sim --world randomized``), ``sim_config`` (a sim YAML file; empty for the shipped one),
    ``geometry_config`` (the robot's geometry, the file the executor reads; empty for the shipped one),
    ``truth_path`` (a JSON file for the ground truth; empty for none), ``truth_period_s``,
    ``stamp_offset_s`` (the sensors' stamps ahead of ``/clock``), ``camera_raw`` (publish
    the raw preview instead of the compressed one), ``knocked_over`` (a comma list of
    tubes that start lying where they stand; empty for none),
    and the arm's names ``joint_states_topic``, ``arm_trajectory_topic`` and ``gripper_action``.

    Args:
        context: the rclpy context to create the node in.

    Raises:
        ValueError: for a bad parameter or configuration file (the message names it).
    """

    def __init__(self, *, context: Optional[Context] = None) -> None:
        try:
            super().__init__(NODE_NAME, context=context)
        except InvalidParameterTypeException as error:
            raise ValueError(rclpy_type_problem(NODE_NAME, error)) from None
        with destroyed_if_refused(self):
            files = declare_defaults(self, {"sim_config": "", "geometry_config": ""})
            for name, path in files.items():
                if path and not Path(path).is_file():
                    raise ValueError(f"parameter {NODE_NAME}.{name}: {path}: no such file")
            config = SimConfig.load(files["sim_config"] or None, geometry_path=files["geometry_config"] or None)
            defaults, names = config.node, shipped_topics()
            values = declare_defaults(self, {
                "robot_namespace": "", "seed": defaults.seed, "faults": defaults.faults,
                "real_time_factor": defaults.real_time_factor, "cmd_vel_stamped": defaults.cmd_vel_stamped,
                "safety_override": defaults.safety_override, "world": defaults.world,
                "truth_path": "", "truth_period_s": TRUTH_PERIOD_S, "joint_states_topic": names.joint_states,
                "arm_trajectory_topic": names.arm_trajectory, "gripper_action": names.gripper_action,
                "stamp_offset_s": 0.0, "camera_raw": False, "knocked_over": "",
            }, {"seed": SEED, "real_time_factor": REAL_TIME_FACTOR, "truth_period_s": TRUTH_PERIOD,
                "stamp_offset_s": STAMP_OFFSET})
            namespace = values["robot_namespace"] or default_robot_namespace()
            try:
                topic(namespace, "scan")
            except ValueError as error:
                raise ValueError(f"parameter {NODE_NAME}.robot_namespace: {error}") from None
            seed = values["seed"]
            self._rate = values["real_time_factor"]
            stamped = values["cmd_vel_stamped"]
            truth_path = values["truth_path"]
            self._truth_period = values["truth_period_s"]
            self._stamp_offset = values["stamp_offset_s"]
            self._camera_raw = values["camera_raw"]
            arm_names = {name: values[name]
                         for name in ("joint_states_topic", "arm_trajectory_topic", "gripper_action")}
            try:
                faults = FaultSet.parse(values["faults"])
            except ValueError as error:
                raise ValueError(f"parameter {NODE_NAME}.faults: {error}") from None
            try:
                safety_override = check_safety_override(values["safety_override"])
            except ValueError as error:
                raise ValueError(f"parameter {NODE_NAME}.safety_override: {error}") from None
            try:
                world_kind = check_world(values["world"])
            except ValueError as error:
                raise ValueError(f"parameter {NODE_NAME}.world: {error}") from None
            # Drawn from the same file and seed as an in-process mission's, so both see one world.
            randomized = (load_randomized_ranges(files["sim_config"] or None,
                                                 geometry_path=files["geometry_config"] or None)
                          if world_kind == "randomized" else None)
            self.world = SimWorld(config, seed=seed, faults=faults, safety_override=safety_override,
                                  randomized=randomized)
            self._knock_over(values["knocked_over"])
            self.namespace = namespace.strip("/")
            self._faults = faults
            self._truth_path = Path(truth_path) if truth_path else None
            self._truth_written_at = -float("inf")
            self.commands = {"cmd_vel": 0, "arm_trajectory": 0, "arm_trajectory_rejected": 0, "gripper_goal": 0}
            self._config = config
            self._rewards = PlacementRewards(config.tubes.names, config.reward)
            self._rewards.update(self.world.placement())
            self.topics = {name: topic(namespace, name) for name in (
                names.camera, names.camera_raw, names.camera_info, names.scan, names.odom, names.hazard_detection,
                names.cmd_vel, WHEEL_STATES_TOPIC,
                "q_learning/reward")}
            for parameter, name in arm_names.items():
                try:
                    self.topics[parameter] = topic(namespace, name)
                except ValueError as error:
                    raise ValueError(f"parameter {parameter}: {error}") from None
            t = self.topics
            # Rejections are logged as the controller logs them, so that a listener on
            # /rosout finds them where the real controller's are.
            self._arm_logger = self.get_logger().get_child(controller_logger(t["arm_trajectory_topic"]))
            self._image_pub = (self.create_publisher(Image, t[names.camera_raw], qos_profile_sensor_data)
                               if self._camera_raw else
                               self.create_publisher(CompressedImage, t[names.camera], qos_profile_sensor_data))
            self._info_pub = self.create_publisher(CameraInfo, t[names.camera_info], RELIABLE)
            self._scan_pub = self.create_publisher(LaserScanMsg, t[names.scan], qos_profile_sensor_data)
            self._odom_pub = self.create_publisher(OdometryMsg, t[names.odom], RELIABLE)
            # As the Create 3's hazards_vector_publisher: sensor-data (best effort) QoS.
            self._hazard_pub = self.create_publisher(HazardDetectionVector, t[names.hazard_detection],
                                                     qos_profile_sensor_data)
            self._joint_pub = self.create_publisher(JointState, t["joint_states_topic"], RELIABLE)
            # RELIABLE as joint_state_publisher's: depth 10, reliable.
            self._wheel_pub = self.create_publisher(JointState, t[WHEEL_STATES_TOPIC], RELIABLE)
            self._reward_pub = self.create_publisher(QLearningReward, t["q_learning/reward"], RELIABLE)
            self._clock_pub = self.create_publisher(ClockMsg, "/clock", RELIABLE)
            self._cmd_vel_topic = t[names.cmd_vel]
            self.create_subscription(TwistStamped if stamped else Twist, self._cmd_vel_topic, self._on_cmd_vel, RELIABLE)
            self.create_subscription(JointTrajectoryMsg, t["arm_trajectory_topic"], self._on_trajectory, RELIABLE)
            self._gripper_waits: list[tuple[GripperGoal, ServerGoalHandle, Future]] = []
            self._gripper_server = ActionServer(
                self, GripperCommand, t["gripper_action"], self._execute_gripper,
                goal_callback=lambda _request: GoalResponse.ACCEPT,
                cancel_callback=lambda _goal: CancelResponse.ACCEPT, callback_group=ReentrantCallbackGroup())
            self._sent: dict[str, float] = {}
            self._last_wall = time.monotonic()
            self._max_lag = defaults.max_lag
            # A steady wall clock paces the world: this node is the source of /clock itself.
            self._timer = self.create_timer(defaults.step_period, self._on_tick,
                                            clock=Clock(clock_type=ClockType.STEADY_TIME))
            try:
                self.write_truth()
            except OSError as error:
                raise ValueError(f"parameter truth_path: cannot write {truth_path} ({error.strerror})") from None
            self.get_logger().info(
                f"world_sim: seed {seed}, world {world_kind}, faults {faults}, safety_override {safety_override}, "
                f"real-time factor {self._rate:g}, "
                f"robot /{namespace.strip('/')}")

    def _knock_over(self, names: str) -> None:
        """Lays the tubes named in ``names`` (a comma list; empty for none) where they
        start, as if knocked over before the mission: what a person asked to stand one
        up (``operator: ask``) is there for."""
        for name in (part.strip() for part in names.split(",") if part.strip()):
            tube = self.world.tube_states().get(name)
            if tube is None:
                raise ValueError(f"parameter {NODE_NAME}.knocked_over: no tube named {name!r}; tubes: "
                                 f"{', '.join(self.world.tube_states())}")
            self.world.set_tube(name, tube.x, tube.y, standing=False)

    def truth(self) -> dict:
        """Returns the world's ground truth as JSON-ready values."""
        world = self.world
        x, y, yaw = world.robot_pose()
        return {
            "robot_namespace": self.namespace,
            "seed": world.seed,
            "faults": sorted(self._faults.enabled),
            "world": world.world_record(),
            "sim_time": round(world.time, 3),
            "placement": list(world.placement()),
            "goal": dict(self._config.reward.goal),
            "tubes": world.tube_records(),
            "collisions": world.collisions,
            "robot_pose": [round(x, 3), round(y, 3), round(yaw, 3)],
            "commands_received": dict(self.commands),
            "path": [[round(px, 3), round(py, 3)] for px, py in world.path],
            # For the report's picture: the arena, the boards, where the tubes started,
            # and where the odometry frame lies, to draw the executor's odometry in.
            "arena": [world.layout.half_x, world.layout.half_y],
            "boards": [{"tag_id": board.tag_id, "corners": [[round(x, 3), round(y, 3)] for x, y in board.corners()]}
                       for board in world.layout.boards],
            "tube_starts": {name: [round(x, 3), round(y, 3)] for name, (x, y) in world.layout.tube_starts.items()},
            "odometry_origin": [round(value, 6) for value in world.odometry_origin],
        }

    def write_truth(self) -> Optional[Path]:
        """Writes the ground truth to ``truth_path`` atomically; returns the path (``None`` when unset)."""
        if self._truth_path is None:
            return None
        self._truth_written_at = self.world.time
        return atomic_write_text(self._truth_path, json.dumps(self.truth()) + "\n")

    def _on_cmd_vel(self, msg: Twist | TwistStamped) -> None:
        self.commands["cmd_vel"] += 1
        try:
            self.world.command_velocity(*velocity_from_msg(msg, self._cmd_vel_topic))
        except ValueError as error:
            self.get_logger().warning(str(error))

    def _on_trajectory(self, msg: JointTrajectoryMsg) -> None:
        self.commands["arm_trajectory"] += 1
        try:
            self.world.command_arm(trajectory_from_msg(msg))
        except ValueError as error:
            self.commands["arm_trajectory_rejected"] += 1
            self._arm_logger.error(str(error))

    async def _execute_gripper(self, goal_handle: ServerGoalHandle) -> GripperCommand.Result:
        command = goal_handle.request.command
        self.commands["gripper_goal"] += 1
        goal = self.world.command_gripper(command.position, command.max_effort)
        done = Future()
        self._gripper_waits.append((goal, goal_handle, done))
        await done
        outcome = goal.result
        result = GripperCommand.Result(position=outcome.position, effort=outcome.effort, stalled=outcome.stalled,
                                       reached_goal=outcome.reached_goal)
        if goal_handle.is_cancel_requested:
            goal_handle.canceled()
        elif goal.status == ABORTED:
            goal_handle.abort()
        else:
            goal_handle.succeed()
        return result

    def _on_tick(self) -> None:
        now = time.monotonic()
        elapsed, self._last_wall = now - self._last_wall, now
        world = self.world
        # After a stall of the host the world slows down rather than jumping ahead.
        world.step(min(elapsed, self._max_lag) * self._rate)
        self._clock_pub.publish(clock_msg(world.time))
        self._publish_sensors()
        self._serve_gripper_goals()
        change = self._rewards.update(world.placement())
        if change is not None:
            reward, iteration = change
            self._reward_pub.publish(reward_msg(world.time, reward, iteration))
            self.get_logger().info(f"placement {world.placement()}: published reward {reward}")
        if self._truth_path is not None and world.time - self._truth_written_at >= self._truth_period:
            self.write_truth()

    def _fresh(self, name: str, stamp: float) -> bool:
        if self._sent.get(name) == stamp:
            return False
        self._sent[name] = stamp
        return True

    def _publish_sensors(self) -> None:
        world, config, offset = self.world, self._config, self._stamp_offset
        frame = world.latest_camera_jpeg()
        if frame is not None and self._fresh("camera", frame[0]):
            stamp, jpeg = frame[0] + offset, frame[1]
            frame_id = config.camera.frame_id
            self._image_pub.publish(image_msg(stamp, world.latest_camera().image, frame_id) if self._camera_raw
                                    else compressed_image_msg(stamp, jpeg, frame_id))
            self._info_pub.publish(camera_info_msg(stamp, world.camera_matrix, config.camera.width,
                                                   config.camera.height, frame_id, world.camera_distortion))
        scan = world.latest_scan()
        if scan is not None and self._fresh("scan", scan.stamp):
            self._scan_pub.publish(laser_scan_msg(dataclasses.replace(scan, stamp=scan.stamp + offset),
                                                  config.lidar.frame_id, 1.0 / config.lidar.rate_hz))
        odometry = world.latest_odometry()
        if odometry is not None and self._fresh("odom", odometry.stamp):
            self._odom_pub.publish(odometry_msg(dataclasses.replace(odometry, stamp=odometry.stamp + offset),
                                                config.odometry.frame_id, config.odometry.child_frame_id))
        hazards = world.latest_hazards()
        if hazards is not None and self._fresh("hazards", hazards.stamp):
            self._hazard_pub.publish(hazards_msg(dataclasses.replace(hazards, stamp=hazards.stamp + offset)))
        joints = world.latest_joint_states()
        if joints is not None and self._fresh("joints", joints.stamp):
            self._joint_pub.publish(joint_state_msg(dataclasses.replace(joints, stamp=joints.stamp + offset)))
        wheels = world.latest_wheel_states()
        if wheels is not None and self._fresh("wheels", wheels.stamp):
            self._wheel_pub.publish(joint_state_msg(dataclasses.replace(wheels, stamp=wheels.stamp + offset)))

    def _serve_gripper_goals(self) -> None:
        waiting = []
        for goal, handle, done in self._gripper_waits:
            if not goal.done and handle.is_cancel_requested:
                self.world.stop_gripper()
            if goal.done:
                done.set_result(True)
            else:
                waiting.append((goal, handle, done))
        self._gripper_waits = waiting


def run(program: str, argv: list[str]) -> int:
    """Runs the node as the ``world_sim`` process until SIGINT or SIGTERM, writing the ground truth a last time.

    Args:
        program: the executable's name, for rclpy and the error lines.
        argv: the arguments after the program name.

    Returns:
        The exit code: 0 when stopped, 2 for a bad parameter or configuration.
    """
    context = Context()
    if not init_ros(program, argv, context):
        return 2
    try:
        node = WorldSimNode(context=context)
    except (ValueError, LayoutError) as error:
        context.try_shutdown()
        print(f"{program}: error: {error}", file=sys.stderr)
        return 2
    # rclpy installs no signal handlers for a non-default context, and a process
    # started in the background by a shell inherits SIGINT as ignored: both signals
    # get an explicit handler that asks the loop below to stop.
    stop_requested: list[int] = []
    with stop_signals_to(lambda number, _frame: stop_requested.append(number)):
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        try:
            while not stop_requested and context.ok():
                executor.spin_once(timeout_sec=_SPIN_SLICE_S)
        finally:
            try:
                node.write_truth()
            except OSError as error:
                print(f"{program}: error: the last ground truth was not written: {error}", file=sys.stderr)
            executor.shutdown()
            node.destroy_node()
            context.try_shutdown()
    return 0

