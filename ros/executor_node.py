"""The ``bt_executor`` node: loads the Q-matrix, plans, builds the tree, ticks it.

Sensors arrive through ``RosRobot`` (converted once, at the edge); the mission tree
is the same one ``mission_sim`` runs in-process, ticked on a timer of the node's
clock (sim time with ``use_sim_time``, so sensor stamps and the tree's clock agree).

Observability: the tree as unicode text on the latched ``~/tree`` topic whenever it
changes, each tick's running chain and status on ``~/tick_log`` (``12 t=3.45 RUNNING:
a > b``, then ``[start pink to tag 3 (Q 81.00; runner-up ...)]`` on the tick an action
starts, ``[recovery Re-search for ..., because ...]`` on the tick a recovery does, one
for each operator request and answer, and
``[fell behind: skipped 2 ticks]`` when the host could not keep the
tick rate; see ``tick_pacing``), the open operator request on the latched
``~/operator_request`` with answers taken on ``~/answer_operator`` (``operator_link``),
a log line for each
new step, recovery and safety stop, the running tree rendered (dot, svg, png)
into ``render_tree_dir`` at start and whenever that parameter is set, and with
``serve`` set the live view in a browser (``live.server``).

Whatever ends the mission (success, failure, lost sensors, a signal, an exception),
``finish`` stops the tree and the robot (zero velocity, arm to stow) and, with
``report_path`` set, writes what the executor saw as JSON; with ``report_dir`` set,
the mission report a person reads (``belief_report``: path from odometry, key camera
frames, timeline, the tubes where the tree last saw them).

Missions come from one of two places. With ``autostart`` (the default) the node runs
the mission of ``q_matrix_path`` at once and the process exits when it ends. Without,
it serves the ``ExecuteMission`` action on ``~/execute_mission`` (``mission_goals``):
each accepted goal gets a fresh ``MissionHost`` on the same robot, feedback twice a
second, and a result with an error code; a cancel, a preemption (``second_goal``) or
Ctrl-C stops the base and holds the arm where it is.
"""
from __future__ import annotations

import dataclasses
import functools
import json
import math
import os
import signal
import sys
import threading
import time
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, Optional

import py_trees
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.context import Context
from rclpy.exceptions import InvalidParameterTypeException
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.action.server import ServerGoalHandle
from rclpy.executors import SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import String

from bt_executor_interfaces.action import ExecuteMission

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.common.atomic_files import atomic_write_text
from bt_executor.common.config_fields import Bounds, bounds_of, check_choice
from bt_executor.common.latest_value import LatestValue
from bt_executor.common.output_paths import check_writable_file, check_writable_folder
from bt_executor.live.address import parse_address
from bt_executor.mission.parameters import Parameters, load_parameters
from bt_executor.qtable.course_files import load_task_model
from bt_executor.qtable.plan_policy import policy_following
from bt_executor.qtable.planner import PlanError, PlannedAction, check_trained
from bt_executor.qtable.policy import Policy
from bt_executor.qtable.q_matrix_io import load_q_matrix
from bt_executor.report.timeline import running_chain
from bt_executor.ros.executor_diagnostics import ExecutorHealth, diagnostic_statuses
from bt_executor.ros.mission_goals import (
    SECOND_GOAL_POLICIES, GoalError, GoalRun, MissionEnd, feedback_of, goal_actions, result_of,
)
from bt_executor.ros.namespace import (
    EXECUTOR_PARAMETER_FILE, TOPIC_PARAMETERS, RobotTopics, default_robot_namespace, topic,
)
from bt_executor.ros.operator_link import OperatorLink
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
# Seconds of the node's clock between two feedback messages of the running goal.
_FEEDBACK_PERIOD_S = 0.5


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
    "diagnostics_period_s": Bounds(low=0.1, high=60.0, unit="s"),
}


# Parameters naming a file the node reads at start (empty: the shipped one, or none);
# q_matrix_path only with autostart: otherwise each goal's is read when it comes.
_FILE_PARAMETERS = ("mission_config", "arm_config", "base_config", "perception_config", "geometry_config")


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


class ExecutorNode(LifecycleNode):
    """Runs missions on the robot named by ``robot_namespace``: its own at once
    (``autostart``), or one per ``ExecuteMission`` goal.

    A managed node (rclpy.lifecycle): its parameters, files and topics are read and
    checked when it is created (bad input: ``ExecutorStartError``, exit 2, before any
    transition); it ticks, watches its sensors and accepts goals only while active.
    Deactivating pauses a running mission (base stopped, arm held, tree stopped; the
    mission state stays, so activating resumes at the action it was on); cleanup ends
    a paused mission; shutdown ends any mission and the process. With ``autostart``
    the node configures and activates itself, as Nav2's lifecycle manager does with its
    own ``autostart``.

    Args:
        context: the rclpy context to create the node in.
        environ: the environment the default namespace is read from.

    Raises:
        ExecutorStartError: for a missing or malformed Q-matrix or parameter file, naming it.
    """

    def __init__(self, *, context: Optional[Context] = None, environ: Optional[Mapping[str, str]] = None) -> None:
        self._live_server: Optional[LiveServer] = None
        self._goal_runs: dict[bytes, GoalRun] = {}
        try:
            super().__init__("bt_executor", context=context)
        except InvalidParameterTypeException as error:
            raise ExecutorStartError(rclpy_type_problem("bt_executor", error)) from None
        with destroyed_if_refused(self):
            values = self._declare_parameters()
            self.namespace = robot_namespace(values["robot_namespace"], self.get_namespace(),
                                             os.environ if environ is None else environ)
            self._check_topic_names(values)
            self.robot = RosRobot(self, self.namespace, RobotTopics.from_parameters(values),
                cmd_vel_stamped=bool(values["cmd_vel_stamped"]), cmd_vel_rate_hz=float(values["cmd_vel_rate_hz"]),
                command_hold_s=float(values["command_hold_s"]), zero_after_stop_s=float(values["zero_after_stop_s"]),
                clock_skew_warning_s=float(values["clock_skew_warning_s"]),
                clock_skew_messages=int(values["clock_skew_messages"]),
                gripper_closed_limit=self.parameters.arm.gripper.position_min)
            self.stow_settle_s = float(values["stow_settle_s"])
            self._report_path = Path(values["report_path"]) if values["report_path"] else None
            self._silent_after_s = float(values["sensor_watchdog_s"])
            self._first_within_s = float(values["sensor_wait_s"])
            self._live: Optional[LatestValue[LiveSnapshot]] = LatestValue() if self._serve_at is not None else None
            self._report_dir = Path(values["report_dir"]) if values["report_dir"] else None
            self._capture: Optional[BeliefCapture] = None
            self.live_view_url: Optional[str] = None
            latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                                 durability=DurabilityPolicy.TRANSIENT_LOCAL)
            self._tree_pub = self.create_publisher(String, "~/tree", latched)
            self._tick_pub = self.create_publisher(String, "~/tick_log", 10)
            self._operator = OperatorLink(self, lambda: None if self.host is None else self.host.operator,
                                          on_answer=self.get_logger().info)
            # No mission yet: ``finished`` until the first one starts.
            self.host: Optional[MissionHost] = None
            self.finished = True
            self.exit_code = EXIT_SUCCESS
            self.reason: Optional[str] = None
            self.stop_request: Optional[str] = None
            self.stopped = False
            self.interrupted_mission = False
            self._goal: Optional[GoalRun] = None
            self._last_error = ""
            self._period_start: Optional[tuple[Optional[MissionHost], int, float, int]] = None
            # An absolute name, as diagnostic_updater's: rqt_robot_monitor and the
            # aggregator listen there whatever the node's namespace.
            self._diagnostics_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
            self._mission_parameters = self.parameters
            self.add_post_set_parameters_callback(self._on_parameters_set)
            self.add_on_set_parameters_callback(self._accept_only_render_requests)
            if self.autostart:
                self._begin_mission(self.policy, self.steps, self.parameters)
            self.get_logger().info(
                (f"robot /{self.namespace}: plan {self.host.plan_text}" if self.host is not None
                 else f"robot /{self.namespace}: waiting for ExecuteMission goals on "
                      f"{self.resolve_topic_name('~/execute_mission')} (second goal: {self.second_goal})")
                + f"; ticking at {self.parameters.mission.tick_rate_hz:g} Hz on the "
                  f"{'sim' if self._uses_sim_time() else 'system'} clock")
            # As Nav2's SimpleActionServer (nav2_util/simple_action_server.hpp), which serves
            # bt_navigator's NavigateToPose: goals are rejected while the node is not active,
            # and a preempted goal is aborted; Nav2 always preempts, second_goal may reject.
            self._action_server = ActionServer(
                self, ExecuteMission, "~/execute_mission", execute_callback=self._execute_goal,
                goal_callback=self._on_goal, handle_accepted_callback=self._on_goal_accepted,
                cancel_callback=self._on_cancel)
            self._timer = self.create_timer(self.parameters.mission.tick_period, self.tick)
            self._watchdog = self.create_timer(_WATCHDOG_PERIOD_S, self.check_sensors,
                                               clock=Clock(clock_type=ClockType.STEADY_TIME))
            # On the steady clock, so silent sensors are reported even when /clock stops.
            self._diagnostics_timer = self.create_timer(float(values["diagnostics_period_s"]),
                                                        self.publish_diagnostics,
                                                        clock=Clock(clock_type=ClockType.STEADY_TIME))
            self._refuse_invalid_transitions()
            # Last: nothing after it can refuse the start and leave the server running.
            if self._live is not None:
                self._live_server = self._start_live_view(self._live)
        if self.autostart:
            self.trigger_configure()
            self.trigger_activate()

    def _declare_parameters(self) -> dict[str, object]:
        """Declares the parameters, loads the tree's files and, with ``autostart``, the Q-matrix and its plan.

        Raises:
            ExecutorStartError: naming the file or parameter at fault.
        """
        try:
            values = declare_defaults(self, parameter_defaults("bt_executor", EXECUTOR_PARAMETER_FILE), NODE_BOUNDS)
            self.autostart = bool(values["autostart"])
            try:
                self.second_goal = check_choice(str(values["second_goal"]), SECOND_GOAL_POLICIES)
            except ValueError as error:
                raise ValueError(f"parameter {self.get_name()}.second_goal {error}") from None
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
            for name in _FILE_PARAMETERS + (("q_matrix_path",) if self.autostart else ()):
                if values[name] and not Path(str(values[name])).is_file():
                    raise ValueError(f"parameter {self.get_name()}.{name}: {values[name]}: no such file")
            files = load_parameters(_optional_path(values["mission_config"]), _optional_path(values["arm_config"]),
                                    _optional_path(values["base_config"]), _optional_path(values["perception_config"]),
                                    _optional_path(values["geometry_config"]))
            values.update(declare_defaults(
                self, {name: functools.reduce(getattr, path, files) for name, path in EXPOSED_FIELDS.items()},
                {name: bounds_of(Parameters, *path) for name, path in EXPOSED_FIELDS.items()}))
            self.parameters = apply_overrides(files, values)
            self._task = load_task_model(Path(values["matrices_dir"])) if values["matrices_dir"] else None
            self._default_q_matrix = str(values["q_matrix_path"])
            self._allow_untrained = bool(values["allow_untrained_q_matrix"])
            self.policy: Optional[Policy] = None
            self.steps: list[PlannedAction] = []
            if self.autostart:
                self.policy = Policy(load_q_matrix(values["q_matrix_path"]), self._task)
                self.steps = self.policy.plan()
                if not self._allow_untrained:
                    check_trained(self.steps, opt_in="-p allow_untrained_q_matrix:=true")
        except PlanError as error:
            raise ExecutorStartError(f"{values['q_matrix_path']}: {error}") from None
        except (ValueError, OSError) as error:
            raise ExecutorStartError(str(error)) from None
        return values

    def _goal_mission(self, goal: ExecuteMission.Goal) -> tuple[Policy, list[PlannedAction], Parameters]:
        """The policy, plan and parameters a goal asks for.

        Raises:
            GoalError: naming the file, plan action or option at fault.
        """
        actions = goal_actions(goal)
        path = goal.q_matrix_path or self._default_q_matrix
        try:
            policy = (policy_following(actions, self._task) if actions is not None
                      else Policy(load_q_matrix(path), self._task))
            steps = policy.plan()
            if actions is None and not (goal.allow_untrained or self._allow_untrained):
                check_trained(steps, opt_in="the goal's allow_untrained")
        except PlanError as error:
            raise GoalError(str(error) if actions is not None else f"{path}: {error}") from None
        except (ValueError, OSError) as error:
            raise GoalError(str(error)) from None
        parameters = self.parameters
        if goal.mission_timeout_s:
            timeout_path = EXPOSED_FIELDS["mission_timeout_s"]
            problem = bounds_of(Parameters, *timeout_path).problem(goal.mission_timeout_s)
            if problem:
                raise GoalError(f"goal mission_timeout_s {problem}")
            parameters = _replaced(parameters, timeout_path, goal.mission_timeout_s)
        return policy, steps, parameters

    def _begin_mission(self, policy: Policy, steps: list[PlannedAction], parameters: Parameters) -> None:
        """Builds a fresh tree for ``steps`` on the robot and starts ticking it once the sensors are heard."""
        self.policy, self.steps, self._mission_parameters = policy, steps, parameters
        self.host = MissionHost(name="bt_executor node", parameters=parameters, policy=policy, steps=steps,
                                robot=self.robot, clock=self.now_seconds, live=self._live)
        if self._report_dir is not None:
            # Imported only for a report, as above.
            from bt_executor.ros.belief_report import BeliefCapture

            self._capture = BeliefCapture(name="bt_executor report", root=self.host.root)
        self.finished = False
        self.exit_code = EXIT_SUCCESS
        self.reason = None
        self._error_code = ExecuteMission.Result.NONE
        self._last_tree_text = ""
        self._last_step = ""
        self._logged = {keys.RECOVERIES: 0, keys.SAFETY_TRIPS: 0}
        self._pacer = TickPacer(period_s=parameters.mission.tick_period)
        self._first_tick: Optional[tuple[float, float]] = None
        self._waiting_logged = False
        self._end: Optional[tuple[float, float]] = None
        self._started_wall = time.monotonic()
        self._started_clock = self.now_seconds()
        self._next_feedback = -math.inf
        self._announced_before = len(self.robot.announced)
        render_dir = str(self.get_parameter("render_tree_dir").value)
        if render_dir:
            self.render(Path(render_dir))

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
        """Ends any goal still waiting, stops the live view's server, if one runs, and destroys the node."""
        for run in list(self._goal_runs.values()):
            run.end(MissionEnd(ExecuteMission.Result.INTERRUPTED, "the executor node shut down"))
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
        if self.finished or self._cancelled() or not self.active:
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
        notes = "".join(f" [{note}]" for note in self.host.tick_notes())
        self._tick_pub.publish(String(data=f"{self.host.ticks} t={now:.2f} {status.name}: {' > '.join(chain)}"
                                           f"{notes}{behind}"))
        if skipped:
            self.get_logger().warning(
                f"the host fell behind the {self._mission_parameters.mission.tick_rate_hz:g} Hz tick rate: skipped "
                f"{self._pacer.skipped} ticks so far (each tick acts on the newest sensor messages)",
                throttle_duration_sec=10.0)
        self._publish_tree()
        self._operator.after_tick()
        self._log_progress(chain)
        self._publish_feedback(now, chain)
        if status == py_trees.common.Status.SUCCESS:
            self.finish(EXIT_SUCCESS, None)
        elif status == py_trees.common.Status.FAILURE:
            self.finish(EXIT_MISSION_FAILED, self.host.failure(),
                        error_code=ExecuteMission.Result.OPERATOR_ABORTED if self.host.operator_aborted() else None)

    def check_sensors(self) -> None:
        """Ends the mission when a sensor topic went quiet, measured in wall time: with
        sim time, a dead simulator stops the clock and so the tree's own check."""
        if self.finished or self._cancelled() or not self.active:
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
            self.finish(EXIT_MISSION_FAILED, "sensors lost: " + "; ".join(lost),
                        error_code=ExecuteMission.Result.SENSORS_LOST)

    def _waiting_for(self) -> list[str]:
        """The sensor topics not heard from yet."""
        return [name for name, arrival in self.robot.arrivals.items() if arrival is None]

    def request_stop(self, reason: str) -> None:
        """Asks for the mission to end with ``reason`` (safe to call from a signal handler;
        ``run`` calls ``finish`` from its loop)."""
        if self.stop_request is None:
            self.stop_request = reason

    def finish(self, exit_code: int, reason: Optional[str], error_code: Optional[int] = None,
               stow: bool = True) -> None:
        """Ends the mission: stops the tree and the robot, records why and writes the report.

        Args:
            exit_code: the process's exit code for this end.
            reason: why the mission failed; ``None`` for a success.
            error_code: the goal's error code (default: ``NONE`` for exit code 0, else ``MISSION_FAILED``).
            stow: after stopping, send the arm to stow; else only hold it where it is
                (a cancel or preemption: a carried tube is not swung about).
        """
        if self.finished:
            return
        self.finished = True
        self.exit_code = exit_code
        self.reason = reason
        if error_code is None:
            error_code = ExecuteMission.Result.NONE if exit_code == EXIT_SUCCESS else ExecuteMission.Result.MISSION_FAILED
        failing_node = self.host.failing_node() if error_code == ExecuteMission.Result.MISSION_FAILED else ""
        self._end = (self.now_seconds(), time.monotonic())
        self.robot.send_velocity(0.0, 0.0)
        try:
            self.host.stop_tree()
        except Exception as error:  # a broken behaviour must not keep the robot from stopping
            self.get_logger().error(f"stopping the tree failed: {type(error).__name__}: {error}")
        if stow:
            self.stop_robot()
        else:
            self.host.hold_robot()
        # A request the stopped tree withdrew is closed on the topic too.
        self._operator.after_tick()
        if reason:
            self.get_logger().error(f"mission failed: {reason}")
        else:
            self.get_logger().info("mission complete: every tube is at its tag")
        written = ""
        if self._report_path is not None:
            try:
                atomic_write_text(self._report_path, json.dumps(self.report(), indent=2) + "\n")
                written = str(self._report_path)
            except OSError as error:
                self.get_logger().error(f"report not written to {self._report_path}: {error}")
        if self._capture is not None:
            try:
                index = self._capture.write(self._report_dir, {**self.report(), "success": exit_code == EXIT_SUCCESS})
                self.get_logger().info(f"mission report: {index}")
                written = written or str(index)
            except (OSError, ValueError) as error:
                self.get_logger().error(f"mission report not written to {self._report_dir}: {error}")
        if error_code in (ExecuteMission.Result.MISSION_FAILED, ExecuteMission.Result.SENSORS_LOST,
                          ExecuteMission.Result.OPERATOR_ABORTED, ExecuteMission.Result.INTERNAL_ERROR):
            self._last_error = reason or ""
        elif error_code == ExecuteMission.Result.NONE:
            self._last_error = ""
        if self._goal is not None:
            self._goal.end(MissionEnd(error_code, reason or "", failing_node, written))
            self._goal = None

    def health(self) -> ExecutorHealth:
        """What the node measured since the last call: tick rate, overruns, sensor ages, controllers, last error."""
        clock, wall = self.now_seconds(), time.monotonic()
        ticks = self.host.ticks if self.host is not None else 0
        skipped = self._pacer.skipped if self.host is not None else 0
        previous = self._period_start
        if previous is None or previous[0] is not self.host:
            previous = (self.host, 0, self._started_clock if self.host is not None else clock, 0)
        self._period_start = (self.host, ticks, clock, skipped)
        made = ticks - previous[1]
        elapsed = clock - previous[2]
        if not self.active:
            mission = f"{self.lifecycle_state}: {'mission paused' if self.host is not None and not self.finished else 'idle'}"
        elif self.host is None:
            mission = "idle: waiting for ExecuteMission goals"
        elif self.finished:
            mission = f"idle: the last mission {'succeeded' if self.exit_code == EXIT_SUCCESS else 'ended'}"
        elif self._first_tick is None:
            mission = "waiting for the first message of every sensor"
        else:
            mission = f"running {self.host.plan_text}"
        return ExecutorHealth(
            mission=mission, ticking=not self.finished and self._first_tick is not None and made > 0,
            configured_rate_hz=self._mission_parameters.mission.tick_rate_hz,
            achieved_rate_hz=made / elapsed if elapsed > 0 else 0.0,
            overruns=skipped, overruns_in_period=skipped - previous[3],
            sensor_ages_s={name: None if arrival is None else wall - arrival
                           for name, arrival in self.robot.arrivals.items()},
            silent_after_s=self._silent_after_s, stale_after_s=self._mission_parameters.mission.sensors.lost_after_s,
            controllers=self.robot.controllers_seen(), last_error=self._last_error)

    def publish_diagnostics(self) -> None:
        """Publishes the node's health on ``/diagnostics`` (``executor_diagnostics``)."""
        message = DiagnosticArray(status=diagnostic_statuses(self.health(), self.get_name(), f"/{self.namespace}"))
        message.header.stamp = self.get_clock().now().to_msg()
        self._diagnostics_pub.publish(message)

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
            "plan_why": [step.why_record() for step in self.host.steps],
            "exit_code": self.exit_code,
            "tree_status": self.host.root.status.name,
            "failure_reason": self.reason,
            "ticks": self.host.ticks,
            "ticks_skipped": self._pacer.skipped,
            "tick_rate_hz": self._mission_parameters.mission.tick_rate_hz,
            "clock_start": round(start_clock, 3),
            "clock_seconds": round(end_clock - start_clock, 3),
            "wall_seconds": round(end_wall - start_wall, 3),
            "actions": [[colour, tag] for colour, tag in self.robot.announced[self._announced_before:]],
            "recoveries": recoveries,
            "operator_requests": self.host.operator_requests(),
            "message_problems": dict(self.robot.problems),
            "gripper_failures": list(self.robot.gripper_failures),
            "arm_problems": list(self.robot.arm_problems),
            "clock_skews_s": {topic: round(skew, 3) for topic, skew in self.robot.clock_skews.items()},
        }

    def render(self, folder: Path) -> list[Path]:
        """Renders the running tree into ``folder`` (dot always, svg and png with Graphviz)."""
        if self.host is None:
            self.get_logger().warning(f"no mission tree to render into {folder} yet: it is rendered when a goal starts")
            return []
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

    # The ExecuteMission action. Its callbacks run on the node's one thread, between
    # ticks; the execute callback is a coroutine that awaits its mission's end (rclpy's
    # ActionServer runs it as a task of the node's executor: rclpy/action/server.py).

    def _publish_feedback(self, now: float, chain: tuple[str, ...]) -> None:
        """Sends the running goal its feedback, twice a second of the node's clock."""
        if self._goal is None or now < self._next_feedback:
            return
        self._next_feedback = now + _FEEDBACK_PERIOD_S
        started = self._first_tick[0] if self._first_tick is not None else self._started_clock
        request = None if self.host.operator is None else self.host.operator.open_request
        self._goal.handle.publish_feedback(feedback_of(
            self.host.plan_progress(), chain, self.host.records.as_report(), now - started,
            self._mission_parameters.mission.timeouts.mission_s, "" if request is None else request.describe()))

    def _on_goal(self, goal: ExecuteMission.Goal) -> GoalResponse:
        """Accepts a goal unless the node runs its own mission or ``second_goal`` is ``reject`` and one runs."""
        if self.autostart:
            self.get_logger().warning("goal rejected: this node runs its own mission (autostart is true)")
            return GoalResponse.REJECT
        if not self.active:
            self.get_logger().warning(f"goal rejected: the node is {self.lifecycle_state}, not active")
            return GoalResponse.REJECT
        if not self.finished and self.second_goal == "reject":
            self.get_logger().warning("goal rejected: a mission is running (second_goal is reject)")
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def _on_goal_accepted(self, handle: ServerGoalHandle) -> None:
        """Starts the goal's mission, preempting a running one; a goal that cannot run ends BAD_GOAL at once."""
        run = GoalRun(handle)
        self._goal_runs[bytes(handle.goal_id.uuid)] = run
        try:
            mission = self._goal_mission(handle.request)
        except GoalError as error:
            self.get_logger().error(f"goal refused: {error}")
            run.end(MissionEnd(ExecuteMission.Result.BAD_GOAL, str(error)))
            handle.execute()
            return
        if not self.finished:
            self.finish(EXIT_MISSION_FAILED, "preempted by a newer goal", error_code=ExecuteMission.Result.PREEMPTED,
                        stow=False)
        self._goal = run
        self._begin_mission(*mission)
        self.get_logger().info(f"goal accepted: plan {self.host.plan_text}")
        handle.execute()

    def _on_cancel(self, handle: ServerGoalHandle) -> CancelResponse:
        """Accepts cancelling the running goal; the next tick or watchdog check stops its mission."""
        run = self._goal
        if run is None or bytes(run.handle.goal_id.uuid) != bytes(handle.goal_id.uuid):
            return CancelResponse.REJECT
        run.cancel_requested = True
        return CancelResponse.ACCEPT

    def _cancelled(self) -> bool:
        """Ends the running goal's mission if a cancel was accepted for it; returns whether it did."""
        if self._goal is None or not self._goal.cancel_requested:
            return False
        self.finish(EXIT_MISSION_FAILED, "cancelled", error_code=ExecuteMission.Result.CANCELED, stow=False)
        return True

    async def _execute_goal(self, handle: ServerGoalHandle) -> ExecuteMission.Result:
        """Waits for the goal's mission to end, then ends the goal as it did."""
        run = self._goal_runs[bytes(handle.goal_id.uuid)]
        end = await run.wait()
        del self._goal_runs[bytes(handle.goal_id.uuid)]
        if end.error_code == ExecuteMission.Result.NONE:
            handle.succeed()
        elif end.error_code == ExecuteMission.Result.CANCELED and handle.is_cancel_requested:
            handle.canceled()
        else:
            handle.abort()
        return result_of(end)

    # Lifecycle. The transitions run in the node's callback group, as the ticks do.

    @property
    def lifecycle_state(self) -> str:
        """The lifecycle state's label: ``unconfigured``, ``inactive``, ``active``, ``finalized``, ..."""
        return self._state_machine.current_state[1]

    @property
    def active(self) -> bool:
        """Whether the node is active: ticking, watching its sensors, taking goals."""
        return self.lifecycle_state == "active"

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Everything was read and checked at creation: nothing is left to load."""
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Ticks again, resuming a paused mission where its state says it is."""
        if self.host is not None and not self.finished:
            # The pause is not the host falling behind, and the sensors are judged from now on.
            self._pacer = TickPacer(period_s=self._mission_parameters.mission.tick_period)
            self._started_wall = time.monotonic()
            self.get_logger().info(f"activated: the mission resumes ({self.host.plan_text})")
        return super().on_activate(state)

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Pauses a running mission: base stopped, tree stopped, arm held where it is."""
        if self.host is not None and not self.finished:
            self.robot.send_velocity(0.0, 0.0)
            self.host.stop_tree()
            self.host.hold_robot()
            self.get_logger().info("deactivated: the mission is paused (base stopped, arm held)")
        return super().on_deactivate(state)

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Ends a paused mission (its goal ends INTERRUPTED) and lets go of its tree."""
        self.finish(EXIT_MISSION_FAILED, "ended by the lifecycle's cleanup", error_code=ExecuteMission.Result.INTERRUPTED,
                    stow=False)
        self.host = None
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Ends any mission (its goal ends INTERRUPTED) and has ``run`` end the process."""
        if not self.finished:
            self.interrupted_mission = True
        self.finish(EXIT_MISSION_FAILED, "shut down through the lifecycle", error_code=ExecuteMission.Result.INTERRUPTED,
                    stow=False)
        self.stopped = True
        return TransitionCallbackReturn.SUCCESS

    def _refuse_invalid_transitions(self) -> None:
        """Answers a ``change_state`` request for a transition the current state lacks
        with ``success: false`` and an error line, as rclcpp's lifecycle node does
        (rclpy's, given a transition id, raises inside the executor instead)."""
        service = self._service_change_state
        serve = service.callback

        def refusing(request, response):
            try:
                return serve(request, response)
            except _rclpy.RCLError:
                self.get_logger().error(f"transition {request.transition.label or request.transition.id} refused: "
                                        f"not available in state {self.lifecycle_state}")
                response.success = False
                return response

        service.callback = refusing

    def on_stop_request(self) -> None:
        """Acts on a signal: the running goal's mission ends INTERRUPTED, base stopped and arm held."""
        if not self.finished:
            self.interrupted_mission = True
            self.finish(EXIT_MISSION_FAILED, self.stop_request, error_code=ExecuteMission.Result.INTERRUPTED,
                        stow=False)
        self.stopped = True


def run(program: str, argv: list[str]) -> int:
    """Runs the ``bt_executor`` process: one mission (``autostart``), or goals until a
    signal; stops the robot on every way out.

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
        if node.autostart:
            return _run_own_mission(program, context, node)
        return _serve_goals(program, context, node)


def _run_own_mission(program: str, context: Context, node: ExecutorNode) -> int:
    """Runs the mission of ``q_matrix_path`` to its end; returns the exit code."""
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


def _serve_goals(program: str, context: Context, node: ExecutorNode) -> int:
    """Serves ExecuteMission goals until a signal or the lifecycle's shutdown; returns 1
    if it interrupted a mission, else 0."""
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    code = EXIT_SUCCESS
    try:
        while not node.stopped:
            executor.spin_once(timeout_sec=_SPIN_SLICE_S)
            if node.stop_request is not None:
                node.on_stop_request()
        # The interrupted goal's result still has to reach its client.
        _settle(executor, _FLUSH_S)
        code = EXIT_MISSION_FAILED if node.interrupted_mission else EXIT_SUCCESS
    except Exception as error:  # the robot must stop whatever went wrong
        if node.host is not None:
            node.finish(EXIT_MISSION_FAILED, f"{type(error).__name__}: {error}",
                        error_code=ExecuteMission.Result.INTERNAL_ERROR)
        print(f"{program}: error: {type(error).__name__}: {error}", file=sys.stderr)
        _settle(executor, _FLUSH_S)
        code = EXIT_MISSION_FAILED
    finally:
        node.destroy_node()
        executor.shutdown()
        context.try_shutdown()
    if node.reason and node.interrupted_mission:
        print(f"{program}: mission failed: {node.reason}", file=sys.stderr)
    return code


def _settle(executor, seconds: float) -> None:
    """Spins for ``seconds`` of wall time so outgoing messages are delivered."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        executor.spin_once(timeout_sec=_SPIN_SLICE_S)
