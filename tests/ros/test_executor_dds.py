"""``bt_executor`` drives ``world_sim`` end to end over real DDS, as separate processes.

Each test reserves its own ROS domain, starts the programs from the venv (or where
``ros2 run`` finds them), watches from a plain rclpy peer in the test process, and
stops every process in a ``finally``. The simulator runs faster than real time and
the executor follows its ``/clock`` (``use_sim_time``).
"""
from __future__ import annotations

import json
import os
import re
import signal
import subprocess
from pathlib import Path
from typing import Callable, NamedTuple

import pytest
from ament_index_python.packages import get_package_prefix
from geometry_msgs.msg import TwistStamped
from q_learning_interfaces.msg import RobotMoveObjectToTag
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg

from bt_executor.harness.mission_over_dds import (
    BIN, ProcessGroup, executor_command, ros_environment, stop_process, world_sim_command,
)
from bt_executor.motion.arm_config import load_arm_config
from bt_executor.motion.controller_rules import trajectory_problems
from bt_executor.ros.ros_conversions import trajectory_from_msg
from bt_executor.sim.faults import FaultSet
from dds_test_peer import ACTION_HISTORY, Peer

# Real DDS traffic between nodes or processes: `make test-fast` leaves these out.
pytestmark = pytest.mark.dds

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
RATE = 3.0  # sim seconds per wall second, for tests that disturb the robot early on
# Whole missions run at the robot's own speed: on a busy host a message late by
# 0.2 wall s is late by 0.2 s of the tree's time, as on a real laptop, where at 3x
# it would be 0.6 s and the tree would act on what a real robot never shows it.
MISSION_RATE = 1.0
# What a tick log line ends with when the host could not keep the tick rate.
FELL_BEHIND = re.compile(r"\[fell behind: skipped (\d+) ticks?\]$")
# The arm's names under the robot namespace, for world_sim and bt_executor alike: two
# robots in one domain cannot both have their arm in the root namespace.
ARM_UNDER_NAMESPACE = ("-p", "joint_states_topic:=joint_states",
                       "-p", "arm_trajectory_topic:=arm_controller/joint_trajectory",
                       "-p", "gripper_action:=gripper_controller/gripper_cmd")


def tick_stamp(line: String) -> tuple[int, float]:
    """A tick log line's tick number and clock stamp (``12 t=3.45 RUNNING: ...``)."""
    number, stamp = line.data.split()[:2]
    return int(number), float(stamp[2:])


def skipped_before(line: String) -> int:
    """How many ticks the executor says it skipped before this one."""
    behind = FELL_BEHIND.search(line.data)
    return int(behind.group(1)) if behind else 0


def is_moving(msg: TwistStamped) -> bool:
    return msg.twist.linear.x != 0.0 or msg.twist.angular.z != 0.0


def is_zero(msg: TwistStamped) -> bool:
    return msg.twist.linear.x == 0.0 and msg.twist.angular.z == 0.0


def start_robot(processes: ProcessGroup, env: dict, namespace: str, q_matrix: Path, folder: Path,
                world_arguments: tuple[str, ...] = (), executor_arguments: tuple[str, ...] = (),
                seed: int = 1, rate: float = RATE) -> tuple[subprocess.Popen, subprocess.Popen]:
    world = processes.start(f"world_sim {namespace}", world_sim_command(
        namespace, seed, FaultSet(), rate, folder / f"truth_{namespace}.json", world_arguments), env)
    executor = processes.start(f"bt_executor {namespace}", executor_command(
        namespace, q_matrix, folder / f"report_{namespace}.json", executor_arguments), env)
    return world, executor


def test_a_mission_over_dds_completes_and_can_be_watched_from_another_terminal(tmp_path, domain, q_matrix_file):
    processes, peer = ProcessGroup(tmp_path), Peer(domain)
    namespace = f"tb{domain:02d}"
    cmd_vel = peer.record(TwistStamped, f"/{namespace}/cmd_vel")
    actions = peer.record(RobotMoveObjectToTag, f"/{namespace}/q_learning/robot_action", ACTION_HISTORY)
    ticks = peer.record(String, f"/{namespace}/bt_executor/tick_log")
    # The arm's controller runs in the root namespace, as ROBOTIS' bringup starts it.
    trajectories = peer.record(JointTrajectoryMsg, "/arm_controller/joint_trajectory")
    try:
        world, executor = start_robot(processes, ros_environment(domain), namespace, q_matrix_file, tmp_path,
                                      rate=MISSION_RATE)
        assert peer.spin_until(lambda: ticks and "SUCCESS:" in ticks[-1][1].data, 420), \
            processes.log(f"bt_executor {namespace}")
        # The tree no longer ticks while the arm stows: only a latched topic still
        # gives a subscriber that joins now the final tree.
        tree = peer.record(String, f"/{namespace}/bt_executor/tree", LATCHED)
        peer.spin_until(lambda: bool(tree), 2.5)
        assert peer.spin_until(lambda: executor.poll() is not None, 10)
        assert executor.returncode == 0, processes.log(f"bt_executor {namespace}")
        peer.drain()
        stop_process(world)
    finally:
        processes.stop_all()
        peer.close()
    truth = json.loads((tmp_path / f"truth_{namespace}.json").read_text())
    assert truth["placement"] == [3, 1, 2] and all(tube["standing"] for tube in truth["tubes"].values())
    assert [(msg.robot_object, msg.tag_id) for _, msg in actions] == [("pink", 3), ("green", 1), ("blue", 2)]
    # The simulator got what the executor sent, but for some at either end: the first
    # ones before its subscription matched, the last ones still in flight when it
    # writes its final truth (2038 of 2056 in one quiet run, 1425 of 1509 at a load
    # of 20 on 2 cores; the listener joins first).
    assert truth["commands_received"]["cmd_vel"] >= 0.9 * len(cmd_vel) and len(cmd_vel) > 100
    assert is_zero(cmd_vel[-1][1]), "the last velocity command must be a stop"
    assert tree, "no latched tree"
    assert tree[-1][1].data.splitlines()[0].startswith("-^- Mission") and "[✓]" in tree[-1][1].data.splitlines()[0]
    first, last = ticks[0][1].data.split(), ticks[-1][1].data.split()
    assert int(last[0]) - int(first[0]) + 1 >= len(ticks) * 0.95, "tick log messages lost"
    assert last[2] == "SUCCESS:"
    report = json.loads((tmp_path / f"report_{namespace}.json").read_text())
    # A busy host may tick less often than 20 Hz of sim time; what it skips is said
    # in the tick log and counted, so ticks made and skipped fill the mission's time.
    for (_, before), (_, after) in zip(ticks, ticks[1:]):
        (number_before, stamp_before), (number_after, stamp_after) = (tick_stamp(before), tick_stamp(after))
        if number_after == number_before + 1:
            # Timer jitter gives steps from 0.01 s to 0.09 s; a step of three periods or
            # more has skipped a tick, and the executor must have said so.
            if stamp_after - stamp_before >= 3 * 0.05:
                assert skipped_before(after) >= 1, after.data
    assert (report["ticks"] + report["ticks_skipped"]) / report["clock_seconds"] == pytest.approx(20.0, rel=0.05)
    assert report["exit_code"] == 0 and report["tree_status"] == "SUCCESS"
    assert report["actions"] == [["pink", 3], ["green", 1], ["blue", 2]]
    # Over sim time the stamps and the executor's clock agree: nothing to warn about.
    assert report["clock_skews_s"] == {}
    # Every grasp stalled on its tube and ended ABORTED, as the real gripper controller's do: none is a failure.
    assert report["gripper_failures"] == [] and report["arm_problems"] == []
    # Every trajectory the executor sent passes the JointTrajectoryController's rules and the URDF's limits.
    arm = load_arm_config()
    assert len(trajectories) >= 10 and truth["commands_received"]["arm_trajectory_rejected"] == 0
    assert [problems for _, msg in trajectories if (problems := trajectory_problems(trajectory_from_msg(msg), arm))] \
        == []


def run_first_action(folder: Path, domain: int, q_matrix: Path, world_arguments: tuple[str, ...]) -> tuple[dict, dict]:
    """Runs a mission over DDS until its first action (pink to tag 3) is done, when the
    executor announces the second, then interrupts it: a third of a mission's time, for
    claims one fetch-and-deliver shows as well as three. Returns the world's truth and
    the executor's report (written on SIGINT too)."""
    processes, peer = ProcessGroup(folder), Peer(domain)
    namespace = f"tb{domain:02d}"
    actions = peer.record(RobotMoveObjectToTag, f"/{namespace}/q_learning/robot_action", ACTION_HISTORY)
    log = lambda: processes.log(f"bt_executor {namespace}")  # noqa: E731
    try:
        world, executor = start_robot(processes, ros_environment(domain), namespace, q_matrix, folder, world_arguments,
                                      rate=MISSION_RATE)
        assert peer.spin_until(lambda: len(actions) >= 2 or executor.poll() is not None, 420), log()
        executor.send_signal(signal.SIGINT)
        assert peer.spin_until(lambda: executor.poll() is not None, 20), "the executor ignored SIGINT"
        stop_process(world)
    finally:
        processes.stop_all()
        peer.close()
    assert [(msg.robot_object, msg.tag_id) for _, msg in actions][:2] == [("pink", 3), ("green", 1)], log()
    assert executor.returncode == 1 and "mission failed: interrupted by SIGINT" in log(), log()
    return (json.loads((folder / f"truth_{namespace}.json").read_text()),
            json.loads((folder / f"report_{namespace}.json").read_text()))


def first_tube_placed(truth: dict) -> bool:
    """Whether the world has the first action's tube standing at its tag, and only that one placed."""
    return truth["placement"] == [3, 0, 0] and truth["tubes"]["pink"]["standing"]


@pytest.mark.parametrize("offset_s", [5.0, -5.0], ids=["robot clock 5 s ahead", "robot clock 5 s behind"])
def test_an_action_succeeds_whichever_way_the_robots_clock_is_seconds_off_and_the_skew_is_reported(
        tmp_path, domain, q_matrix_file, offset_s):
    truth, report = run_first_action(tmp_path, domain, q_matrix_file, ("-p", f"stamp_offset_s:={offset_s}"))
    assert first_tube_placed(truth) and report["actions"] == [["pink", 3], ["green", 1]]
    # A busy host may make data a fraction of a second late; judged by the robot's clock
    # it would have looked 5 s old (or never old at all).
    ages = [float(age) for entry in report["recoveries"] if entry["kind"] == "safety stop"
            for age in re.findall(r"([0-9.]+) s(?: old)?$", entry["cause"])]
    assert all(age < 2.5 for age in ages), report["recoveries"]
    namespace = f"/tb{domain:02d}"
    skewed = {f"{namespace}/oakd/rgb/preview/image_raw/compressed", f"{namespace}/scan", f"{namespace}/odom",
              "/joint_states"}
    assert set(report["clock_skews_s"]) == skewed
    # Positive skews are stamps behind the executor's clock: a robot clock ahead gives
    # negative ones. A loaded host adds its queueing delay to each estimate (off by
    # more than 0.5 s at a load of 20 on 2 cores), but never seconds of it.
    assert all(skew == pytest.approx(-offset_s, abs=1.5) for skew in report["clock_skews_s"].values())


def test_an_action_succeeds_on_the_raw_camera_preview_alone(tmp_path, domain, q_matrix_file):
    truth, report = run_first_action(tmp_path, domain, q_matrix_file, ("-p", "camera_raw:=true"))
    assert first_tube_placed(truth) and report["actions"] == [["pink", 3], ["green", 1]]
    assert report["message_problems"] == {}


class Disturbed(NamedTuple):
    """What the peer heard from an executor disturbed mid-motion, and how the executor ended.

    Args:
        cmd_vel: every velocity command heard, ``(arrival, message)``.
        heard_before: how many of them were heard before the disturbance.
        exit_code: the executor's exit code.
        log: what the executor printed.
    """

    cmd_vel: list[tuple[float, TwistStamped]]
    heard_before: int
    exit_code: int
    log: str


def disturb_mid_motion(folder: Path, domain: int, namespace: str, q_matrix: Path,
                       driving: Callable[[list[tuple[float, TwistStamped]]], bool],
                       disturb: Callable[[subprocess.Popen, subprocess.Popen], None],
                       exit_within_s: float, still_running: str) -> Disturbed:
    """Starts a robot, disturbs it once it drives and waits for the executor to exit.

    Args:
        folder: where the processes' logs, truth and report go.
        domain: the test's ROS domain id.
        namespace: the robot's namespace.
        q_matrix: the Q-matrix file the executor runs.
        driving: given the velocity commands heard so far, whether to disturb now.
        disturb: called with the world_sim and the bt_executor process.
        exit_within_s: wall seconds the executor gets to exit after the disturbance.
        still_running: the failure message when it does not.

    Returns:
        What the peer heard and how the executor ended.
    """
    processes, peer = ProcessGroup(folder), Peer(domain)
    cmd_vel = peer.record(TwistStamped, f"/{namespace}/cmd_vel")
    try:
        world, executor = start_robot(processes, ros_environment(domain), namespace, q_matrix, folder)
        assert peer.spin_until(lambda: driving(cmd_vel), 40), processes.log(f"bt_executor {namespace}")
        disturb(world, executor)
        heard_before = len(cmd_vel)
        assert peer.spin_until(lambda: executor.poll() is not None, exit_within_s), still_running
        peer.drain()
    finally:
        processes.stop_all()
        peer.close()
    return Disturbed(cmd_vel, heard_before, executor.returncode, processes.log(f"bt_executor {namespace}"))


def test_killing_world_sim_mid_mission_stops_the_robot_and_exits_1_naming_the_lost_sensors(
        tmp_path, domain, q_matrix_file):
    namespace = f"tb{domain:02d}"
    run = disturb_mid_motion(tmp_path, domain, namespace, q_matrix_file,
                             lambda cmd_vel: sum(is_moving(msg) for _, msg in cmd_vel) > 20,
                             lambda world, _executor: world.kill(), 20, "the executor kept running")
    assert run.exit_code == 1, run.log
    # Whichever sensor crossed the watchdog's limit first is named (the lidar's 7.5 Hz often).
    sensors = "|".join((f"/{namespace}/oakd/rgb/preview/image_raw/compressed", f"/{namespace}/scan",
                        f"/{namespace}/odom", "/joint_states"))
    assert re.search(rf"mission failed: sensors lost: ({sensors}) silent for \d+\.\d s", run.log), run.log
    # The executor's messages arrive in the order sent: the last one, sent after
    # it found the sensors lost, must be a stop.
    assert len(run.cmd_vel) > run.heard_before and is_zero(run.cmd_vel[-1][1]), \
        "the robot was not stopped before the exit"
    report = json.loads((tmp_path / f"report_{namespace}.json").read_text())
    assert report["exit_code"] == 1 and report["failure_reason"].startswith("sensors lost:")


def test_sigint_mid_motion_publishes_a_zero_velocity_before_the_executor_exits(tmp_path, domain, q_matrix_file):
    run = disturb_mid_motion(
        tmp_path, domain, f"tb{domain:02d}", q_matrix_file,
        lambda cmd_vel: sum(is_moving(msg) for _, msg in cmd_vel) > 20 and is_moving(cmd_vel[-1][1]),
        lambda _world, executor: executor.send_signal(signal.SIGINT), 10, "the executor ignored SIGINT")
    assert run.exit_code == 1, run.log
    assert "mission failed: interrupted by SIGINT" in run.log
    # Moving when the signal came (the last command heard before it), stopped by the
    # last command sent before the process ended.
    assert is_moving(run.cmd_vel[run.heard_before - 1][1])
    assert len(run.cmd_vel) > run.heard_before and is_zero(run.cmd_vel[-1][1]), "no zero velocity after SIGINT"


def test_started_the_way_ros2_run_does_it_takes_ros_args_parameters(tmp_path, domain, q_matrix_file, monkeypatch):
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(BIN.parent))
    program = Path(get_package_prefix("bt_executor")) / "lib" / "bt_executor" / "bt_executor"
    assert program.is_file() and os.access(program, os.X_OK)
    processes, peer = ProcessGroup(tmp_path), Peer(domain)
    namespace = f"tbrun{domain}"
    ticks = peer.record(String, "/bt_executor/tick_log")
    cmd_vel = peer.record(TwistStamped, f"/{namespace}/cmd_vel")
    env = ros_environment(domain)
    try:
        world = processes.start("world_sim", world_sim_command(namespace, 2, FaultSet(), RATE,
                                                              tmp_path / "truth.json"), env)
        # No node namespace here: the robot's comes from the parameter alone.
        executor = processes.start("bt_executor", [
            str(program), "--ros-args", "-p", f"q_matrix_path:={q_matrix_file}", "-p", f"robot_namespace:={namespace}",
            "-p", "use_sim_time:=true", "-p", "tick_rate_hz:=10.0"], env)
        assert peer.spin_until(lambda: len(ticks) > 30 and cmd_vel, 40), processes.log("bt_executor")
        executor.send_signal(signal.SIGTERM)
        assert peer.spin_until(lambda: executor.poll() is not None, 10)
        stop_process(world)
    finally:
        processes.stop_all()
        peer.close()
    # The clock steps the executor's timer fires on are as coarse as world_sim's ticks
    # (coarser on a busy host), so one step between ticks can be 0.12 s or 0.06 s of a
    # 0.1 s grid; over the run the steps, shared among the ticks they stand for (the
    # host may skip some, and says so), average the configured period. The default
    # 0.05 s averages at most 0.07 s, even when every gap just misses being a skip.
    lines = [msg for _, msg in ticks]
    steps = [(tick_stamp(b)[1] - tick_stamp(a)[1], 1 + skipped_before(b))
             for a, b in zip(lines, lines[1:]) if tick_stamp(b)[0] == tick_stamp(a)[0] + 1]
    mean_period = sum(step for step, _ in steps) / sum(count for _, count in steps)
    assert 0.075 < mean_period < 0.15, f"tick_rate_hz:=10.0 did not take: ticks {mean_period:.3f} s apart"
    assert executor.returncode == 1 and "interrupted by SIGTERM" in processes.log("bt_executor")


def test_two_robots_in_one_domain_each_drive_only_their_own_world(tmp_path, domain, q_matrix_file):
    processes, peer = ProcessGroup(tmp_path), Peer(domain)
    robots = ("tb01", "tb02")
    ticks = {ns: peer.record(String, f"/{ns}/bt_executor/tick_log") for ns in robots}
    actions = {ns: peer.record(RobotMoveObjectToTag, f"/{ns}/q_learning/robot_action", ACTION_HISTORY) for ns in robots}
    env = ros_environment(domain)
    try:
        for seed, ns in enumerate(robots, start=3):
            # Each simulator's clock under its robot, so neither executor follows the other's,
            # and the arm's names (in the root namespace by default) namespaced by the user.
            names = ("-r", f"/clock:=/{ns}/clock", *ARM_UNDER_NAMESPACE)
            start_robot(processes, env, ns, q_matrix_file, tmp_path, names, names, seed=seed, rate=MISSION_RATE)

        def both_placed_a_tube() -> bool:
            truths = [tmp_path / f"truth_{ns}.json" for ns in robots]
            return all(path.exists() and any(json.loads(path.read_text())["placement"]) for path in truths)

        # Two worlds and two executors at the robot's speed: on a loaded host the worlds slow down (max_lag).
        assert peer.spin_until(both_placed_a_tube, 900), processes.logs()
        publishers = {ns: [(info.node_namespace, info.node_name)
                           for info in peer.node.get_publishers_info_by_topic(f"/{ns}/cmd_vel")] for ns in robots}
        arm_publishers = {ns: [(info.node_namespace, info.node_name) for info in
                               peer.node.get_publishers_info_by_topic(f"/{ns}/arm_controller/joint_trajectory")]
                          for ns in robots}
    finally:
        processes.stop_all()
        peer.close()
    assert publishers == {ns: [(f"/{ns}", "bt_executor")] for ns in robots}
    assert arm_publishers == {ns: [(f"/{ns}", "bt_executor")] for ns in robots}
    for seed, ns in enumerate(robots, start=3):
        truth = json.loads((tmp_path / f"truth_{ns}.json").read_text())
        assert truth["seed"] == seed and truth["commands_received"]["cmd_vel"] > 100
        assert truth["placement"][0] == 3, f"{ns} placed pink at its own world's tag 3"
        assert [(msg.robot_object, msg.tag_id) for _, msg in actions[ns]][:1] == [("pink", 3)]
        stamps = [float(msg.data.split()[1][2:]) for _, msg in ticks[ns]]
        assert stamps == sorted(stamps), f"{ns}'s executor saw its clock jump back: another world's clock"
