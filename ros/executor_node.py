"""The ``bt_executor`` node: loads the Q-matrix, plans, builds the tree, ticks it.

Sensors arrive through ``RosRobot`` (converted once, at the edge); the mission tree
is the same one ``mission_sim`` runs in-process, ticked on a timer of the node's
clock (sim time with ``use_sim_time``, so sensor stamps and the tree's clock agree).

Observability: the tree as unicode text on the latched ``~/tree`` topic whenever it
changes, each tick's running chain and status on ``~/tick_log`` (``12 t=3.45 RUNNING:
a > b``, ending ``[fell behind: skipped 2 ticks]`` when the host could not keep the
tick rate; see ``tick_pacing``), a log line for each
new step, recovery and safety stop, the running tree rendered (dot, svg, png)
into ``render_tree_dir`` at start and whenever that parameter is set, and with
``serve`` set the live view in a browser (``live.server``).

Whatever ends the mission (success, failure, lost sensors, a signal, an exception),
``finish`` stops the tree and the robot (zero velocity, arm to stow) and, with
``report_path`` set, writes what the executor saw as JSON; with ``report_dir`` set,
the mission report a person reads (``belief_report``: path from odometry, key camera
frames, timeline, the tubes where the tree last saw them).
"""
from __future__ import annotations

import dataclasses
import functools
import json
import os
import signal
import sys
import threading
import time
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, Optional

import py_trees
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.context import Context
from rclpy.exceptions import InvalidParameterTypeException
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import String

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.parameters import Parameters, load_parameters
from bt_executor.common.atomic_files import atomic_write_text
from bt_executor.common.config_fields import Bounds, bounds_of
from bt_executor.common.latest_value import LatestValue
from bt_executor.common.output_paths import check_writable_file, check_writable_folder
from bt_executor.live.address import parse_address
from bt_executor.qtable.course_files import load_task_model
from bt_executor.qtable.planner import PlanError, check_trained
from bt_executor.qtable.policy import Policy
from bt_executor.qtable.q_matrix_io import load_q_matrix
from bt_executor.report.timeline import running_chain
from bt_executor.ros.namespace import RobotTopics, default_robot_namespace, topic
from bt_executor.ros.parameter_file import declare_defaults, parameter_defaults, rclpy_type_problem
from bt_executor.ros.ros_robot import RosRobot
from bt_executor.ros.ros_startup import destroyed_if_refused, init_ros, stop_signals_to
from bt_executor.ros.tick_pacing import TickPacer
from bt_executor.trees.live_snapshot import LiveSnapshot
from bt_executor.trees.mission_host import MissionHost
from bt_executor.trees.rendering import GraphvizMissing, render_tree

if TYPE_CHECKING:
    from bt_executor.live.server import LiveServer
    from bt_executor.ros.belief_report import BeliefCapture

PARAMETER_FILE = "bt_executor.yaml"
EXIT_SUCCESS, EXIT_MISSION_FAILED, EXIT_BAD_INPUT = 0, 1, 2
# Wall seconds between checks that the sensors still arrive.
# Wall seconds spent spinning after a failure or an interruption so the zero
# velocity and the stow trajectory leave the process before it exits.
_FLUSH_S = 0.3
# Wall seconds between checks for a signal while spinning.
_SPIN_SLICE_S = 0.05
_WATCHDOG_PERIOD_S = 0.25
# Wall seconds after the start before a mission still waiting for its sensors says so.
_WAIT_NOTICE_S = 1.0
# Each topic parameter and the RobotTopics field it sets.
TOPIC_PARAMETERS = {"camera_topic": "camera", "camera_raw_topic": "camera_raw", "camera_info_topic": "camera_info", "scan_topic": "scan",
                    "odom_topic": "odom", "hazard_topic": "hazard_detection", "joint_states_topic": "joint_states",
                    "cmd_vel_topic": "cmd_vel",
                    "arm_trajectory_topic": "arm_trajectory", "gripper_action": "gripper_action",
                    "robot_action_topic": "robot_action"}


# The values of the tree's files the node exposes as parameters: parameter name -> the
# field of ``Parameters`` it sets. The field gives its default, its range (declared
# beside it) and where an override lands, so mission.yaml and `-p` get one check.
EXPOSED_FIELDS: dict[str, tuple[str, ...]] = {
    "tick_rate_hz": ("mission", "tick_rate_hz"),
    "mission_timeout_s": ("mission", "timeouts", "mission_s"),
    "sensor_lost_after_s": ("mission", "sensors", "lost_after_s"),
    "tag_size_m": ("perception", "tags", "side_m"),
    "max_linear_speed": ("base", "max_linear"),
    "max_angular_speed": ("base", "max_angular"),
}
# The ranges of the node's own numbers (config/bt_executor.yaml).
NODE_BOUNDS: dict[str, Bounds] = {
    # The Create 3 stops 0.5 s after its last command, so at least 2 Hz keeps it moving.
    "cmd_vel_rate_hz": Bounds(low=2.0, high=100.0, unit="Hz"),
    # Repeating a command longer than the Create 3's own 0.5 s would keep the base
    # driving on a command the tree, stalled, no longer gives.
    "command_hold_s": Bounds(low=0.0, high=0.5, low_open=True, unit="s"),
    "zero_after_stop_s": Bounds(low=0.0, high=10.0, unit="s"),
    "stow_settle_s": Bounds(low=0.0, high=60.0, unit="s"),
    # The watchdog backs up the tree's sensor_lost_after_s, which stops at a minute.
    "sensor_watchdog_s": Bounds(low=0.0, high=60.0, low_open=True, unit="s"),
    "sensor_wait_s": Bounds(low=0.0, high=600.0, low_open=True, unit="s"),
    "clock_skew_warning_s": Bounds(low=0.0, high=3600.0, low_open=True, unit="s"),
    "clock_skew_messages": Bounds(low=1, high=10000, whole=True, unit="messages"),
}


# Parameters naming a file the node reads at start (empty: the shipped one, or none).
_FILE_PARAMETERS = ("mission_config", "arm_config", "base_config", "perception_config", "geometry_config",
                    "q_matrix_path")


class ExecutorStartError(RuntimeError):
    """The node cannot start its mission (bad Q-matrix or parameter file); exit code 2."""


def _optional_path(value: str) -> Optional[str]:
    return value or None


def apply_overrides(parameters: Parameters, values: Mapping[str, object]) -> Parameters:
    """Returns ``parameters`` with the node's exposed values written into the right file's record."""
    for name, path in EXPOSED_FIELDS.items():
        parameters = _replaced(parameters, path, values[name])
    return parameters


def _replaced(record: Any, path: tuple[str, ...], value: object) -> Any:
    """Returns ``record`` with the field at ``path`` (inside nested records) set to ``value``."""
    name, *inner = path
    if inner:
        value = _replaced(getattr(record, name), tuple(inner), value)
    return dataclasses.replace(record, **{name: value})


def robot_namespace(parameter: str, node_namespace: str, environ: Mapping[str, str]) -> str:
    """Returns the robot namespace: the parameter, else the node's own namespace
    (``--ros-args -r __ns:=/tb01``), else ``tbNN`` from ``ROS_DOMAIN_ID``."""
    return parameter.strip("/") or node_namespace.strip("/") or default_robot_namespace(environ)


def lost_sensors(arrivals: Mapping[str, Optional[float]], now: float, started: float,
                 silent_after_s: float, first_within_s: float) -> list[str]:
    """Returns a description of each sensor topic that went quiet, in wall time.

    Args:
        arrivals: topic to the steady-clock time of its newest usable message (``None``: none yet).
        now: the steady clock now.
        started: when the node started listening.
        silent_after_s: a topic heard from and then silent this long is lost.
        first_within_s: a topic never heard from this long after the start is lost.

    Returns:
        e.g. ``["/tb01/scan silent for 5.2 s", "/tb01/odom never heard from in 30 s"]``.
    """
    lost = []
    for name, arrival in arrivals.items():
        if arrival is None:
            if now - started > first_within_s:
                lost.append(f"{name} never heard from in {first_within_s:g} s")
        elif now - arrival > silent_after_s:
            lost.append(f"{name} silent for {now - arrival:.1f} s")
    return lost


class ExecutorNode(Node):
    """Runs one mission on the robot named by ``robot_namespace``.

    Args:
        context: the rclpy context to create the node in.
        environ: the environment the default namespace is read from.

    Raises:
        ExecutorStartError: for a missing or malformed Q-matrix or parameter file, naming it.
    """

    def __init__(self, *, context: Optional[Context] = None, environ: Optional[Mapping[str, str]] = None) -> None:
        self._live_server: Optional[LiveServer] = None
        try:
            super().__init__("bt_executor", context=context)
        except InvalidParameterTypeException as error:
            raise ExecutorStartError(rclpy_type_problem("bt_executor", error)) from None
        with destroyed_if_refused(self):
            values = self._declare_parameters()
            self.namespace = robot_namespace(values["robot_namespace"], self.get_namespace(),
                                             os.environ if environ is None else environ)
            self._check_topic_names(values)
            self.robot = RosRobot(self, self.namespace, RobotTopics(
                **{field: str(values[parameter]) for parameter, field in TOPIC_PARAMETERS.items()}),
                cmd_vel_stamped=bool(values["cmd_vel_stamped"]), cmd_vel_rate_hz=float(values["cmd_vel_rate_hz"]),
                command_hold_s=float(values["command_hold_s"]), zero_after_stop_s=float(values["zero_after_stop_s"]),
                clock_skew_warning_s=float(values["clock_skew_warning_s"]),
                clock_skew_messages=int(values["clock_skew_messages"]),
                gripper_closed_limit=self.parameters.arm.gripper.position_min)
            self.stow_settle_s = float(values["stow_settle_s"])
            self._report_path = Path(values["report_path"]) if values["report_path"] else None
            self._silent_after_s = float(values["sensor_watchdog_s"])
            self._first_within_s = float(values["sensor_wait_s"])
            live: Optional[LatestValue[LiveSnapshot]] = LatestValue() if self._serve_at is not None else None
            self.host = MissionHost(name="bt_executor node", parameters=self.parameters, policy=self.policy,
                                    steps=self.steps, robot=self.robot, clock=self.now_seconds, live=live)
            self._report_dir = Path(values["report_dir"]) if values["report_dir"] else None
            self._capture: Optional[BeliefCapture] = None
            if self._report_dir is not None:
                from bt_executor.ros.belief_report import BeliefCapture

                self._capture = BeliefCapture(name="bt_executor report", root=self.host.root)
            self.live_view_url: Optional[str] = None
            latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                                 durability=DurabilityPolicy.TRANSIENT_LOCAL)
            self._tree_pub = self.create_publisher(String, "~/tree", latched)
            self._tick_pub = self.create_publisher(String, "~/tick_log", 10)
            self._last_tree_text = ""
            self._last_step = ""
            self._logged = {keys.RECOVERIES: 0, keys.SAFETY_TRIPS: 0}
            self._pacer = TickPacer(period_s=self.parameters.mission.tick_period)
            self.finished = False
            self.exit_code = EXIT_SUCCESS
            self.reason: Optional[str] = None
            self.stop_request: Optional[str] = None
            self._first_tick: Optional[tuple[float, float]] = None
            self._waiting_logged = False
            self._end: Optional[tuple[float, float]] = None
            self._started_wall = time.monotonic()
            if values["render_tree_dir"]:
                self.render(Path(values["render_tree_dir"]))
            self.add_post_set_parameters_callback(self._on_parameters_set)
            self.add_on_set_parameters_callback(self._accept_only_render_requests)
            self.get_logger().info(f"robot /{self.namespace}: plan {self.host.plan_text}; ticking at "
                                   f"{self.parameters.mission.tick_rate_hz:g} Hz on the "
                                   f"{'sim' if self._uses_sim_time() else 'system'} clock")
            self._timer = self.create_timer(self.parameters.mission.tick_period, self.tick)
            self._watchdog = self.create_timer(_WATCHDOG_PERIOD_S, self.check_sensors,
                                               clock=Clock(clock_type=ClockType.STEADY_TIME))
            # Last: nothing after it can refuse the start and leave the server running.
            if live is not None:
                self._live_server = self._start_live_view(live)

    def _declare_parameters(self) -> dict[str, object]:
        """Declares the parameters, loads the tree's files and the Q-matrix, and plans.

        Raises:
            ExecutorStartError: naming the file or parameter at fault.
        """
        try:
            values = declare_defaults(self, parameter_defaults("bt_executor", PARAMETER_FILE), NODE_BOUNDS)
            self._serve_at = (parse_address(str(values["serve"]), f"parameter {self.get_name()}.serve")
                              if values["serve"] else None)
            if values["report_path"]:
                # Found now, not when the mission ends and its report would be lost.
                check_writable_file(values["report_path"], f"parameter {self.get_name()}.report_path")
            if values["report_dir"]:
                # Imported only for a report: a robot's laptop without Jinja2 and matplotlib runs the rest.
                from bt_executor.report.html_report import foreign_frames

                option = f"parameter {self.get_name()}.report_dir"
                check_writable_folder(values["report_dir"], option)
                foreign = foreign_frames(values["report_dir"])
                if foreign:
                    raise ValueError(f"{option} {values['report_dir']}: {foreign[0]} was not written by a "
                                     f"mission report and a new report could replace it; choose another folder")
            for name in _FILE_PARAMETERS:
                if values[name] and not Path(str(values[name])).is_file():
                    raise ValueError(f"parameter {self.get_name()}.{name}: {values[name]}: no such file")
            files = load_parameters(_optional_path(values["mission_config"]), _optional_path(values["arm_config"]),
                                    _optional_path(values["base_config"]), _optional_path(values["perception_config"]),
                                    _optional_path(values["geometry_config"]))
            values.update(declare_defaults(
                self, {name: functools.reduce(getattr, path, files) for name, path in EXPOSED_FIELDS.items()},
                {name: bounds_of(Parameters, *path) for name, path in EXPOSED_FIELDS.items()}))
            self.parameters = apply_overrides(files, values)
            task = load_task_model(Path(values["matrices_dir"])) if values["matrices_dir"] else None
            self.policy = Policy(load_q_matrix(values["q_matrix_path"]), task)
            self.steps = self.policy.plan()
            if not values["allow_untrained_q_matrix"]:
                check_trained(self.steps, opt_in="-p allow_untrained_q_matrix:=true")
        except PlanError as error:
            raise ExecutorStartError(f"{values['q_matrix_path']}: {error}") from None
        except (ValueError, OSError) as error:
            raise ExecutorStartError(str(error)) from None
        return values

    def _start_live_view(self, live: LatestValue[LiveSnapshot]) -> LiveServer:
        """Starts serving the live view at ``serve``.

        Raises:
            ExecutorStartError: the address cannot be listened on.
        """
        # Imported only when serving: a robot's laptop without the web server library runs the rest.
        from bt_executor.live.server import LiveServer

        host, port = self._serve_at
        server = LiveServer(slot=live, host=host, port=port)
        try:
            self.live_view_url = server.start()
        except OSError as error:
            raise ExecutorStartError(f"parameter {self.get_name()}.serve: {error}") from None
        self.get_logger().info(f"live view at {self.live_view_url}")
        return server

    def destroy_node(self) -> None:
        """Stops the live view's server, if one runs, and destroys the node."""
        if self._live_server is not None:
            self._live_server.stop()
            self._live_server = None
        super().destroy_node()

    def _check_topic_names(self, values: Mapping[str, object]) -> None:
        """Raises ``ExecutorStartError`` naming a namespace or topic parameter that is not a ROS name."""
        for name in ("robot_namespace", *TOPIC_PARAMETERS):
            try:
                topic(self.namespace, "cmd_vel" if name == "robot_namespace" else str(values[name]))
            except ValueError as error:
                raise ExecutorStartError(f"parameter {self.get_name()}.{name}: {error}") from None

    def now_seconds(self) -> float:
        """The node's clock (sim time with ``use_sim_time``) in seconds."""
        return self.get_clock().now().nanoseconds * 1e-9

    def tick(self) -> None:
        """Ticks the tree once and reports what changed; the first tick waits until
        every sensor topic has delivered a message, so the mission does not start
        blind (the watchdog ends the wait after ``sensor_wait_s``)."""
        if self.finished:
            return
        if self._first_tick is None:
            if self._waiting_for():
                return
            self._first_tick = (self.now_seconds(), time.monotonic())
            self.get_logger().info("every sensor heard from: the mission starts")
        now = self.now_seconds()
        skipped = self._pacer.tick(now)
        status = self.host.tick()
        if self._capture is not None:
            self._capture.after_tick(now)
        chain = running_chain(self.host.root)
        behind = f" [fell behind: skipped {skipped} tick{'s' if skipped > 1 else ''}]" if skipped else ""
        self._tick_pub.publish(String(data=f"{self.host.ticks} t={now:.2f} {status.name}: {' > '.join(chain)}"
                                           f"{behind}"))
        if skipped:
            self.get_logger().warning(
                f"the host fell behind the {self.parameters.mission.tick_rate_hz:g} Hz tick rate: skipped "
                f"{self._pacer.skipped} ticks so far (each tick acts on the newest sensor messages)",
                throttle_duration_sec=10.0)
        self._publish_tree()
        self._log_progress(chain)
        if status == py_trees.common.Status.SUCCESS:
            self.finish(EXIT_SUCCESS, None)
        elif status == py_trees.common.Status.FAILURE:
            self.finish(EXIT_MISSION_FAILED, self.host.failure())

    def check_sensors(self) -> None:
        """Ends the mission when a sensor topic went quiet, measured in wall time: with
        sim time, a dead simulator stops the clock and so the tree's own check."""
        if self.finished:
            return
        now = time.monotonic()
        if self._first_tick is None and not self._waiting_logged and now - self._started_wall > _WAIT_NOTICE_S:
            self._waiting_logged = True
            waiting = self._waiting_for()
            if waiting:
                self.get_logger().info(f"waiting for the first message on {', '.join(waiting)}")
            else:
                # Sensors arrive but the tick timer never fired: the clock stands still.
                self.get_logger().warning("the sensors are heard but the clock does not advance: with "
                                          "use_sim_time, is /clock published?")
        lost = lost_sensors(self.robot.arrivals, now, self._started_wall, self._silent_after_s,
                            self._first_within_s)
        if lost:
            self.finish(EXIT_MISSION_FAILED, "sensors lost: " + "; ".join(lost))

    def _waiting_for(self) -> list[str]:
        """The sensor topics not heard from yet."""
        return [name for name, arrival in self.robot.arrivals.items() if arrival is None]

    def request_stop(self, reason: str) -> None:
        """Asks for the mission to end with ``reason`` (safe to call from a signal handler;
        ``run`` calls ``finish`` from its loop)."""
        if self.stop_request is None:
            self.stop_request = reason

    def finish(self, exit_code: int, reason: Optional[str]) -> None:
        """Ends the mission: stops the tree and the robot, records why and writes the report."""
        if self.finished:
            return
        self.finished = True
        self.exit_code = exit_code
        self.reason = reason
        self._end = (self.now_seconds(), time.monotonic())
        self.robot.send_velocity(0.0, 0.0)
        try:
            self.host.stop_tree()
        except Exception as error:  # a broken behaviour must not keep the robot from stopping
            self.get_logger().error(f"stopping the tree failed: {type(error).__name__}: {error}")
        self.stop_robot()
        if reason:
            self.get_logger().error(f"mission failed: {reason}")
        else:
            self.get_logger().info("mission complete: every tube is at its tag")
        if self._report_path is not None:
            try:
                atomic_write_text(self._report_path, json.dumps(self.report(), indent=2) + "\n")
            except OSError as error:
                self.get_logger().error(f"report not written to {self._report_path}: {error}")
        if self._capture is not None:
            try:
                written = self._capture.write(self._report_dir, {**self.report(), "success": exit_code == EXIT_SUCCESS})
                self.get_logger().info(f"mission report: {written}")
            except (OSError, ValueError) as error:
                self.get_logger().error(f"mission report not written to {self._report_dir}: {error}")

    def stop_robot(self) -> None:
        """Zero velocity now, arm stopped and sent to stow when its joint states allow."""
        try:
            self.host.stop_robot()
        except ValueError as error:
            self.get_logger().warning(f"arm left where it stopped: {error}")

    def report(self) -> dict:
        """Returns what the executor saw of the mission, as JSON-ready values.

        Times are of the node's clock (sim time with ``use_sim_time``) and the host's
        wall clock, from the first tick to the end.
        """
        start_clock, start_wall = self._first_tick or self._end or (self.now_seconds(), time.monotonic())
        end_clock, end_wall = self._end or (self.now_seconds(), time.monotonic())
        recoveries = self.host.records.as_report()
        return {
            "robot_namespace": self.namespace,
            "plan": self.host.plan_text,
            "exit_code": self.exit_code,
            "tree_status": self.host.root.status.name,
            "failure_reason": self.reason,
            "ticks": self.host.ticks,
            "ticks_skipped": self._pacer.skipped,
            "tick_rate_hz": self.parameters.mission.tick_rate_hz,
            "clock_start": round(start_clock, 3),
            "clock_seconds": round(end_clock - start_clock, 3),
            "wall_seconds": round(end_wall - start_wall, 3),
            "actions": [[colour, tag] for colour, tag in self.robot.announced],
            "recoveries": recoveries,
            "message_problems": dict(self.robot.problems),
            "gripper_failures": list(self.robot.gripper_failures),
            "arm_problems": list(self.robot.arm_problems),
            "clock_skews_s": {topic: round(skew, 3) for topic, skew in self.robot.clock_skews.items()},
        }

    def render(self, folder: Path) -> list[Path]:
        """Renders the running tree into ``folder`` (dot always, svg and png with Graphviz)."""
        try:
            written = render_tree(self.host.root, folder, name="bt_executor_tree")
        except GraphvizMissing as missing:
            self.get_logger().warning(str(missing))
            written = missing.written
        except OSError as error:
            self.get_logger().error(f"tree not rendered into {folder}: {error}")
            return []
        self.get_logger().info(f"tree rendered: {', '.join(str(path) for path in written)}")
        return written

    def _uses_sim_time(self) -> bool:
        return bool(self.get_parameter("use_sim_time").value)

    def _accept_only_render_requests(self, parameters: list[Parameter]) -> SetParametersResult:
        """At run time only ``render_tree_dir`` (and ``use_sim_time``) may change: the
        others were read once at start, and a silent no-op would mislead."""
        fixed = [p.name for p in parameters if p.name not in ("render_tree_dir", "use_sim_time")]
        if fixed:
            return SetParametersResult(successful=False,
                                       reason=f"{', '.join(fixed)} take effect only at start; restart the node")
        return SetParametersResult(successful=True)

    def _on_parameters_set(self, parameters: list[Parameter]) -> None:
        for parameter in parameters:
            if parameter.name == "render_tree_dir" and parameter.value:
                # Graphviz takes about a second for the whole tree: off the executor's
                # thread, so ticks and cmd_vel keep their rate meanwhile.
                threading.Thread(target=self.render, args=(Path(str(parameter.value)),), daemon=True).start()

    def _publish_tree(self) -> None:
        text = py_trees.display.unicode_tree(self.host.root, show_status=True)
        if text != self._last_tree_text:
            self._last_tree_text = text
            self._tree_pub.publish(String(data=text))

    def _log_progress(self, chain: tuple[str, ...]) -> None:
        step = chain[-1] if chain else "idle"
        if step != self._last_step:
            self._last_step = step
            self.get_logger().info(f"now: {step}")
        for key, records, describe_record in (
                (keys.RECOVERIES, self.host.records.recoveries(), lambda r: f"recovery ({r.kind}) for {r.step}: {r.cause}"),
                (keys.SAFETY_TRIPS, self.host.records.safety_trips(), lambda t: f"safety stop: {t.reason}")):
            for record in records[self._logged[key]:]:
                self.get_logger().warning(describe_record(record))
            self._logged[key] = len(records)


def run(program: str, argv: list[str]) -> int:
    """Runs one mission on the robot as the ``bt_executor`` process; stops the robot on every way out.

    Args:
        program: the executable's name, for rclpy and the error lines.
        argv: the arguments after the program name.

    Returns:
        The exit code: 0 success, 1 failed or interrupted, 2 could not start.
    """
    context = Context()
    if not init_ros(program, argv, context, SignalHandlerOptions.NO):
        return EXIT_BAD_INPUT
    try:
        node = ExecutorNode(context=context)
    except ExecutorStartError as error:
        print(f"{program}: error: {error}", file=sys.stderr)
        context.try_shutdown()
        return EXIT_BAD_INPUT

    # The handler only records the request: the tree is stopped from the loop below,
    # never from inside whatever callback the signal interrupted.
    def on_signal(signum: int, _frame) -> None:
        node.request_stop(f"interrupted by {signal.Signals(signum).name}")

    with stop_signals_to(on_signal):
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        try:
            while not node.finished:
                executor.spin_once(timeout_sec=_SPIN_SLICE_S)
                if node.stop_request is not None:
                    node.finish(EXIT_MISSION_FAILED, node.stop_request)
            _settle(executor, node.stow_settle_s if node.exit_code == 0 else _FLUSH_S)
        except Exception as error:  # the robot must stop whatever went wrong
            node.finish(EXIT_MISSION_FAILED, f"{type(error).__name__}: {error}")
            _settle(executor, _FLUSH_S)
        finally:
            code, reason = node.exit_code, node.reason
            executor.shutdown()
            node.destroy_node()
            context.try_shutdown()
    if reason:
        print(f"{program}: mission failed: {reason}", file=sys.stderr)
    return code



def _settle(executor: SingleThreadedExecutor, seconds: float) -> None:
    """Spins for ``seconds`` of wall time so outgoing messages are delivered."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        executor.spin_once(timeout_sec=_SPIN_SLICE_S)
