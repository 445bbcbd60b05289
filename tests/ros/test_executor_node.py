"""The executor node's own rules: where its robot namespace comes from, which values
it exposes as parameters, that bad input stops it before it starts (exit 2, naming
the file or parameter), that silent sensors end the mission with the robot stopped,
and that the running tree is rendered on request."""
from __future__ import annotations

import json
import shutil
import threading
import time
import urllib.request

import numpy as np
import pytest
import rclpy
from geometry_msgs.msg import TwistStamped
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from builtin_interfaces.msg import Time
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String

from bt_executor.common.paths import matrices_dir
from bt_executor.harness.mission_over_dds import reserved_domain
from bt_executor.mains.executor_main import main
from bt_executor.mission.parameters import load_parameters
from bt_executor.qtable import world_model as wm
from bt_executor.qtable.q_matrix_io import save_q_matrix
from bt_executor.ros.executor_node import ExecutorNode, apply_overrides, lost_sensors, robot_namespace
from bt_executor.ros.ros_robot import RosRobot
from bt_executor.trees.rendering import graphviz_available
from dds_test_peer import RELIABLE

# Real DDS traffic between nodes or processes: `make test-fast` leaves these out.
pytestmark = pytest.mark.dds


@pytest.fixture
def domain(monkeypatch):
    with reserved_domain() as reserved:
        monkeypatch.setenv("ROS_DOMAIN_ID", str(reserved))
        yield reserved


class InProcessExecutor:
    """An ``ExecutorNode`` and a listener node in one context, spun together."""

    def __init__(self, domain: int, *parameters: str) -> None:
        self.context = Context()
        arguments = [argument for parameter in parameters for argument in ("-p", parameter)]
        rclpy.init(context=self.context, domain_id=domain, args=["bt_executor", "--ros-args", *arguments])
        self.node = ExecutorNode(context=self.context)
        self.listener = rclpy.create_node("listener", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.executor.add_node(self.listener)

    def spin_until(self, condition, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while not condition() and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.02)
        return condition()

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self.listener.destroy_node()
        self.context.try_shutdown()


def test_the_robot_namespace_is_the_parameter_else_the_node_namespace_else_tbNN_from_the_domain():
    assert robot_namespace("/tb04/", "/tb01", {"ROS_DOMAIN_ID": "9"}) == "tb04"
    assert robot_namespace("", "/tb01", {"ROS_DOMAIN_ID": "9"}) == "tb01"
    assert robot_namespace("", "/", {"ROS_DOMAIN_ID": "9"}) == "tb09"
    assert robot_namespace("", "/", {}) == "tb10"


def test_a_topic_silent_too_long_or_never_heard_from_is_lost():
    arrivals = {"/tb01/scan": 100.0, "/tb01/odom": 103.5, "/tb01/camera": None}
    assert lost_sensors(arrivals, now=104.0, started=90.0, silent_after_s=5.0, first_within_s=30.0) == []
    assert lost_sensors(arrivals, now=106.0, started=90.0, silent_after_s=5.0, first_within_s=30.0) == [
        "/tb01/scan silent for 6.0 s"]
    assert lost_sensors(arrivals, now=121.0, started=90.0, silent_after_s=5.0, first_within_s=30.0) == [
        "/tb01/scan silent for 21.0 s", "/tb01/odom silent for 17.5 s", "/tb01/camera never heard from in 30 s"]


def test_the_exposed_parameters_land_in_their_own_files_records():
    files = load_parameters()
    changed = apply_overrides(files, {"tick_rate_hz": 10, "mission_timeout_s": 600.0, "sensor_lost_after_s": 4.0,
                                      "tag_size_m": 0.1, "max_linear_speed": 0.2, "max_angular_speed": 1.0})
    assert changed.mission.tick_rate_hz == 10.0 and changed.mission.timeouts.mission_s == 600.0
    assert changed.mission.sensors.lost_after_s == 4.0 and changed.perception.tags.side_m == 0.1
    assert (changed.base.max_linear, changed.base.max_angular) == (0.2, 1.0)
    assert changed.mission.timeouts.approach_s == files.mission.timeouts.approach_s
    assert changed.arm == files.arm


def test_a_missing_q_matrix_exits_2_naming_the_file(tmp_path, domain, capsys):
    missing = tmp_path / "nowhere" / "q_matrix.txt"
    assert main(["--ros-args", "-p", f"q_matrix_path:={missing}"]) == 2
    error = capsys.readouterr().err.strip()
    assert error.startswith("bt_executor: error:") and str(missing) in error and len(error.splitlines()) == 1


@pytest.mark.parametrize("parameter, named", [
    ("tick_rate_hz:=0.0", "bt_executor.tick_rate_hz must be in [2, 100] Hz, got 0.0"),
    ("cmd_vel_stamped:=3", "bt_executor.cmd_vel_stamped must be bool"),
    ("clock_skew_warning_s:=0.0", "bt_executor.clock_skew_warning_s must be in (0, 3600] s, got 0.0"),
    ("clock_skew_messages:=0", "bt_executor.clock_skew_messages must be in [1, 10000] messages, got 0"),
    ("robot_namespace:=9lives", "parameter bt_executor.robot_namespace: robot namespace '9lives' is not"),
    ("scan_topic:=scan-front", "parameter bt_executor.scan_topic: topic name 'scan-front' is not a valid ROS 2 name"),
])
def test_a_bad_parameter_exits_2_naming_it(domain, q_matrix_file, capsys, parameter, named):
    assert main(["--ros-args", "-p", f"q_matrix_path:={q_matrix_file}", "-p", parameter]) == 2
    assert named in capsys.readouterr().err


def test_unparsable_ros_arguments_exit_2(domain, capsys):
    assert main(["--ros-args", "-p", "no_value_here"]) == 2
    assert "the ROS arguments are not valid" in capsys.readouterr().err


def test_the_plan_follows_a_course_matrices_folder_and_a_broken_one_exits_2_naming_its_file(
        tmp_path, domain, q_matrix_file, capsys):
    course = tmp_path / "matrices"
    shutil.copytree(matrices_dir(), course)
    table = np.loadtxt(course / "action_matrix.txt", dtype=int)
    pink_to_3 = next(a for a in range(wm.NUM_ACTIONS) if wm.action_of(a) == (0, 3))
    table[0][table[0] == pink_to_3] = -1  # this course forbids pink->3 as the first move
    np.savetxt(course / "action_matrix.txt", table, fmt="%d")
    executor = InProcessExecutor(domain, f"q_matrix_path:={q_matrix_file}", f"matrices_dir:={course}")
    try:
        first = executor.node.steps[0]
    finally:
        executor.close()
    assert (first.colour, first.tag) != ("pink", 3)

    (course / "states.txt").unlink()
    assert main(["--ros-args", "-p", f"q_matrix_path:={q_matrix_file}", "-p", f"matrices_dir:={course}"]) == 2
    assert f"{course / 'states.txt'}: file not found" in capsys.readouterr().err


def test_without_sensors_the_watchdog_ends_the_mission_stops_the_robot_and_reports_why(tmp_path, domain,
                                                                                         q_matrix_file):
    report = tmp_path / "report.json"
    run = InProcessExecutor(domain, f"q_matrix_path:={q_matrix_file}", "robot_namespace:=tbquiet",
                            "sensor_wait_s:=1.0", f"report_path:={report}")
    heard = []
    run.listener.create_subscription(TwistStamped, "/tbquiet/cmd_vel", heard.append, RELIABLE)
    try:
        assert run.spin_until(lambda: run.node.finished, 10)
        assert run.spin_until(lambda: bool(heard), 2), "no stop command published"
    finally:
        run.close()
    assert run.node.exit_code == 1
    assert run.node.reason == ("sensors lost: /tbquiet/oakd/rgb/preview/image_raw/compressed never heard from in 1 s; "
                               "/tbquiet/scan never heard from in 1 s; /tbquiet/odom never heard from in 1 s; "
                               "/joint_states never heard from in 1 s")
    assert all(msg.twist.linear.x == 0.0 and msg.twist.angular.z == 0.0 for msg in heard)
    written = json.loads(report.read_text())
    assert written["exit_code"] == 1 and written["failure_reason"] == run.node.reason
    assert written["plan"] == "pink->3, green->1, blue->2"
    assert (written["ticks"], written["actions"]) == (0, []), "the mission must not start without sensors"


def test_setting_render_tree_dir_at_run_time_renders_the_running_tree_and_other_parameters_are_refused(
        tmp_path, domain, q_matrix_file, monkeypatch):
    # No robot answers, so the mission would end after sensor_lost_after_s: a minute
    # lets a busy machine's Graphviz finish first.
    run = InProcessExecutor(domain, f"q_matrix_path:={q_matrix_file}", "sensor_lost_after_s:=60.0")
    # Graphviz takes about a second for the whole tree on a quiet machine: the node must
    # render on a thread of its own, so that its executor keeps ticking meanwhile.
    rendered_on = []
    original_render = ExecutorNode.render
    monkeypatch.setattr(ExecutorNode, "render", lambda node, folder: rendered_on.append(threading.current_thread())
                        or original_render(node, folder))
    try:
        run.spin_until(lambda: False, 0.2)
        [rendered] = run.node.set_parameters([Parameter("render_tree_dir", value=str(tmp_path / "tree"))])
        [refused] = run.node.set_parameters([Parameter("tick_rate_hz", value=5.0)])
        last = tmp_path / "tree" / f"bt_executor_tree.{'png' if graphviz_available() else 'dot'}"
        assert run.spin_until(last.exists, 55), "the tree was not rendered"
    finally:
        run.close()
    assert rendered.successful
    assert rendered_on and threading.main_thread() not in rendered_on, "rendering held up the node's executor"
    dot = (tmp_path / "tree" / "bt_executor_tree.dot").read_text()
    leaves = [b.name for b in run.node.host.root.iterate() if not b.children]
    assert dot.startswith("digraph") and run.node.host.root.name in dot and all(name in dot for name in leaves)
    assert (tmp_path / "tree" / "bt_executor_tree.svg").exists() == graphviz_available()
    assert not refused.successful and "take effect only at start" in refused.reason
    assert run.node.parameters.mission.tick_rate_hz == 20.0


def test_an_exception_in_a_tick_stops_the_robot_and_exits_1_naming_it(tmp_path, domain, q_matrix_file, monkeypatch,
                                                                      capsys):
    ticked, commands = [], []
    original_tick = ExecutorNode.tick

    def failing_tick(node: ExecutorNode) -> None:
        ticked.append(node.now_seconds())
        if len(ticked) == 3:
            raise RuntimeError("a behaviour broke")
        original_tick(node)

    original_send = RosRobot.send_velocity

    def recorded_send(robot: RosRobot, linear: float, angular: float) -> None:
        commands.append((len(ticked), linear, angular))
        original_send(robot, linear, angular)

    monkeypatch.setattr(ExecutorNode, "tick", failing_tick)
    monkeypatch.setattr(RosRobot, "send_velocity", recorded_send)
    report = tmp_path / "report.json"
    assert main(["--ros-args", "-p", f"q_matrix_path:={q_matrix_file}", "-p", f"report_path:={report}"]) == 1
    assert capsys.readouterr().err.strip().endswith("mission failed: RuntimeError: a behaviour broke")
    assert commands[-1] == (3, 0.0, 0.0), "the robot was not stopped after the exception"
    assert json.loads(report.read_text())["failure_reason"] == "RuntimeError: a behaviour broke"


def test_a_host_that_falls_behind_skips_ticks_says_so_in_the_tick_log_and_counts_them(tmp_path, domain, q_matrix_file,
                                                                                     monkeypatch):
    # As if every sensor had been heard from, so that the tree ticks on the clock alone.
    monkeypatch.setattr(ExecutorNode, "_waiting_for", lambda node: [])
    report = tmp_path / "report.json"
    run = InProcessExecutor(domain, f"q_matrix_path:={q_matrix_file}", "robot_namespace:=tbbusy",
                            "use_sim_time:=true", "sensor_wait_s:=120.0", f"report_path:={report}")
    ticks = []
    run.listener.create_subscription(String, "/bt_executor/tick_log", lambda msg: ticks.append(msg.data),
                                     RELIABLE)
    clock = run.listener.create_publisher(Clock, "/clock", RELIABLE)
    try:
        assert run.spin_until(lambda: clock.get_subscription_count() > 0
                              and run.listener.count_publishers("/bt_executor/tick_log") > 0, 20)
        run.spin_until(lambda: False, 0.5)  # for the tick log's publisher to match the listener too
        # 20 Hz of sim time, then the clock runs 0.3 s ahead of a tick that is late.
        for stamp_ns in (1_000_000_000, 1_050_000_000, 1_100_000_000, 1_400_000_000, 1_450_000_000):
            clock.publish(Clock(clock=Time(sec=stamp_ns // 10**9, nanosec=stamp_ns % 10**9)))
            assert run.spin_until(lambda: any(f" t={stamp_ns / 1e9:.2f} " in line for line in ticks), 20), ticks
        run.node.finish(1, "the test is over")
    finally:
        run.close()
    assert [line.endswith("[fell behind: skipped 5 ticks]") for line in ticks] == [False, False, False, True, False]
    assert [int(line.split()[0]) for line in ticks] == [1, 2, 3, 4, 5]
    written = json.loads(report.read_text())
    assert (written["ticks"], written["ticks_skipped"], written["tick_rate_hz"]) == (5, 5, 20.0)


@pytest.fixture
def untrained_file(tmp_path):
    return save_q_matrix(tmp_path / "zeros.txt", np.zeros((64, 9)))


def test_an_untrained_q_matrix_exits_2_naming_the_file_training_and_the_opt_in(domain, untrained_file, capsys):
    before = untrained_file.read_bytes()

    assert main(["--ros-args", "-p", f"q_matrix_path:={untrained_file}"]) == 2

    error = capsys.readouterr().err.strip()
    assert error.startswith("bt_executor: error:") and len(error.splitlines()) == 1
    assert str(untrained_file) in error and "looks untrained" in error and "q_learning --offline" in error
    assert "allow_untrained_q_matrix:=true" in error
    assert untrained_file.read_bytes() == before


def test_an_untrained_q_matrix_starts_when_the_parameter_allows_it(domain, untrained_file):
    run = InProcessExecutor(domain, f"q_matrix_path:={untrained_file}", "allow_untrained_q_matrix:=true")
    try:
        assert [(step.colour, step.tag) for step in run.node.steps] == [("pink", 1), ("green", 2), ("blue", 3)]
    finally:
        run.close()


def test_with_serve_set_the_node_serves_its_state_until_it_is_destroyed(domain, q_matrix_file):
    executor = InProcessExecutor(domain, f"q_matrix_path:={q_matrix_file}", "serve:=127.0.0.1:0")
    try:
        url = executor.node.live_view_url
        assert url.startswith("http://127.0.0.1:")
        with urllib.request.urlopen(url + "state.json", timeout=10) as response:
            state = json.load(response)
        # Before the sensors arrive, the tree waits: the host's first snapshot, of tick 0.
        assert state["tick"] == 0 and state["tree"][0]["parent"] == -1 and len(state["tree"]) > 100
        assert [step["state"] for step in state["plan"]] == ["pending"] * 3
    finally:
        executor.close()
    with pytest.raises(OSError):
        urllib.request.urlopen(url + "state.json", timeout=5)
