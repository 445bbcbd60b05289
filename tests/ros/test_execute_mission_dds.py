"""Missions through the ExecuteMission action: ``bt_executor -p autostart:=false``,
brought up through its lifecycle services, serves goals to an rclpy action client in
the test process, over real DDS, against ``world_sim`` where a robot is needed.

Whole missions run at the robot's own speed (real-time factor 1), as in
``test_executor_dds``; the tests assert what happened, never how fast.
"""
from __future__ import annotations

import json
import signal
import time
import subprocess
from pathlib import Path
from typing import Optional

import pytest
from action_msgs.msg import GoalStatus
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import TwistStamped
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState, GetState
from rclpy.action import ActionClient
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg

from bt_executor.harness.mission_over_dds import (
    ProcessGroup, executor_command, ros_environment, world_sim_command,
)
from bt_executor.sim.faults import FaultSet
from bt_executor_interfaces.action import ExecuteMission
from dds_test_peer import Peer

pytestmark = pytest.mark.dds

Result = ExecuteMission.Result
MISSION_RATE = 1.0


def is_moving(msg: TwistStamped) -> bool:
    return msg.twist.linear.x != 0.0 or msg.twist.angular.z != 0.0


def is_zero(msg: TwistStamped) -> bool:
    return not is_moving(msg)


class MissionClient:
    """An action client of one executor's ``~/execute_mission``, on the test's peer.

    Args:
        peer: the test's rclpy peer, spun by the test.
        namespace: the robot namespace the executor runs under.
    """

    def __init__(self, peer: Peer, namespace: str) -> None:
        self.peer = peer
        self.client = ActionClient(peer.node, ExecuteMission, f"/{namespace}/bt_executor/execute_mission")
        self.change_state = peer.node.create_client(ChangeState, f"/{namespace}/bt_executor/change_state")
        self.get_state = peer.node.create_client(GetState, f"/{namespace}/bt_executor/get_state")
        self.feedback: list[ExecuteMission.Feedback] = []

    def wait_for_server(self, timeout_s: float, log: str = "", activate: bool = True) -> None:
        """Waits for the action server and, unless told not to, configures and activates the node."""
        # A request sent before its service is matched is lost (nothing is there to take
        # it): each client the tests call must have found its server first.
        assert self.peer.spin_until(lambda: self.client.server_is_ready() and self.change_state.service_is_ready()
                                    and self.get_state.service_is_ready(), timeout_s), \
            f"no execute_mission server\n{log}"
        if activate:
            assert self.transition(Transition.TRANSITION_CONFIGURE) and self.transition(Transition.TRANSITION_ACTIVATE)

    def transition(self, transition_id: int = 0, label: str = "") -> bool:
        """Asks the node's lifecycle for a transition; returns whether it succeeded."""
        future = self.change_state.call_async(ChangeState.Request(transition=Transition(id=transition_id,
                                                                                        label=label)))
        assert self.peer.spin_until(future.done, 30), "change_state was never answered"
        return future.result().success

    def state(self) -> str:
        future = self.get_state.call_async(GetState.Request())
        assert self.peer.spin_until(future.done, 30), "get_state was never answered"
        return future.result().current_state.label

    def send(self, goal: ExecuteMission.Goal, feedback: Optional[list] = None):
        """Sends ``goal``; returns its goal handle once the server answered."""
        sink = self.feedback if feedback is None else feedback
        future = self.client.send_goal_async(goal, feedback_callback=lambda msg: sink.append(msg.feedback))
        assert self.peer.spin_until(future.done, 30), "the goal was never answered"
        return future.result()

    def result(self, handle, timeout_s: float, log: str = ""):
        """Waits for the goal's result; returns ``(status, result)``."""
        future = handle.get_result_async()
        assert self.peer.spin_until(future.done, timeout_s), f"no result in {timeout_s} s\n{log}"
        return future.result().status, future.result().result

    def cancel(self, handle) -> None:
        future = handle.cancel_goal_async()
        assert self.peer.spin_until(future.done, 30), "the cancel was never answered"
        assert len(future.result().goals_canceling) == 1, "the cancel was refused"


def start_executor(processes: ProcessGroup, env: dict, namespace: str, q_matrix: Path, folder: Path,
                   *arguments: str) -> subprocess.Popen:
    return processes.start(f"bt_executor {namespace}", executor_command(
        namespace, q_matrix, folder / f"report_{namespace}.json", ("-p", "autostart:=false", *arguments)), env)


def start_world(processes: ProcessGroup, env: dict, namespace: str, folder: Path, seed: int = 1) -> subprocess.Popen:
    return processes.start(f"world_sim {namespace}", world_sim_command(
        namespace, seed, FaultSet(), MISSION_RATE, folder / f"truth_{namespace}.json"), env)


def test_a_mission_started_through_the_action_succeeds_with_feedback_and_the_node_waits_for_the_next(
        tmp_path, domain, q_matrix_file):
    processes, peer = ProcessGroup(tmp_path), Peer(domain)
    namespace = f"tb{domain:02d}"
    cmd_vel = peer.record(TwistStamped, f"/{namespace}/cmd_vel")
    diagnostics = peer.record(DiagnosticArray, "/diagnostics")
    client = MissionClient(peer, namespace)
    env = ros_environment(domain)
    try:
        world = start_world(processes, env, namespace, tmp_path)
        executor = start_executor(processes, env, namespace, q_matrix_file, tmp_path)
        client.wait_for_server(60, processes.log(f"bt_executor {namespace}"))
        handle = client.send(ExecuteMission.Goal(q_matrix_path=str(q_matrix_file)))
        assert handle.accepted
        status, result = client.result(handle, 480, processes.log(f"bt_executor {namespace}"))
        peer.drain()
        # Still serving: a mission's end is not the node's.
        assert executor.poll() is None, processes.log(f"bt_executor {namespace}")
        executor.send_signal(signal.SIGINT)
        assert peer.spin_until(lambda: executor.poll() is not None, 20)
        world.send_signal(signal.SIGINT)
        assert peer.spin_until(lambda: world.poll() is not None, 20)
    finally:
        processes.stop_all()
        peer.close()
    assert status == GoalStatus.STATUS_SUCCEEDED, result
    assert (result.success, result.error_code, result.error_msg) == (True, Result.NONE, "")
    assert result.report_path == str(tmp_path / f"report_{namespace}.json")
    # Idle when interrupted: a clean exit.
    assert executor.returncode == 0, processes.log(f"bt_executor {namespace}")
    truth = json.loads((tmp_path / f"truth_{namespace}.json").read_text())
    assert truth["placement"] == [3, 1, 2] and all(tube["standing"] for tube in truth["tubes"].values())
    report = json.loads(Path(result.report_path).read_text())
    assert report["exit_code"] == 0 and report["actions"] == [["pink", 3], ["green", 1], ["blue", 2]]
    feedback = client.feedback
    assert len(feedback) > 10, "hardly any feedback"
    assert all(list(f.plan)[:3] == ["pink to tag 3", "green to tag 1", "blue to tag 2"] for f in feedback)
    # Each action goes pending, running, done, in plan order, and the feedback says so as it goes.
    done = [list(f.action_states).count(ExecuteMission.Feedback.ACTION_DONE) for f in feedback]
    assert done == sorted(done) and done[0] == 0 and done[-1] >= 2
    assert any(ExecuteMission.Feedback.ACTION_RUNNING in f.action_states for f in feedback)
    # The running chain from the root down; empty only on the tick the tree ended.
    paths = [f.running_path for f in feedback if f.running_path]
    assert len(paths) >= len(feedback) - 1 and all(path.startswith("Mission (at most ") for path in paths)
    assert any(" > " in path for path in paths)
    elapsed = [f.elapsed.sec + f.elapsed.nanosec * 1e-9 for f in feedback]
    assert elapsed == sorted(elapsed) and elapsed[-1] > 30
    assert all(f.number_of_recoveries == len(f.recoveries) for f in feedback)
    # Once an action is done the estimate comes from the time the done ones took.
    after_first = [f for f, count in zip(feedback, done) if count == 1]
    assert after_first and all(f.estimated_time_remaining.sec > 0 for f in after_first)
    assert cmd_vel and is_zero(cmd_vel[-1][1]), "the last velocity command must be a stop"
    # While it ran, /diagnostics said so; after, the node is idle again.
    missions = [s.message for _, array in diagnostics for s in array.status if s.name == "bt_executor: mission"]
    assert "running pink->3, green->1, blue->2" in missions and missions[-1] == "idle: the last mission succeeded"


def test_a_cancelled_mission_stops_the_base_and_holds_the_arm_where_it_is(tmp_path, domain, q_matrix_file):
    processes, peer = ProcessGroup(tmp_path), Peer(domain)
    namespace = f"tb{domain:02d}"
    cmd_vel = peer.record(TwistStamped, f"/{namespace}/cmd_vel")
    trajectories = peer.record(JointTrajectoryMsg, "/arm_controller/joint_trajectory")
    client = MissionClient(peer, namespace)
    env = ros_environment(domain)
    try:
        start_world(processes, env, namespace, tmp_path)
        executor = start_executor(processes, env, namespace, q_matrix_file, tmp_path)
        client.wait_for_server(60, processes.log(f"bt_executor {namespace}"))
        handle = client.send(ExecuteMission.Goal())  # the node's own q_matrix_path
        assert handle.accepted
        assert peer.spin_until(lambda: sum(is_moving(msg) for _, msg in cmd_vel) > 20 and is_moving(cmd_vel[-1][1]),
                               120), processes.log(f"bt_executor {namespace}")
        trajectories_before = len(trajectories)
        client.cancel(handle)
        status, result = client.result(handle, 30, processes.log(f"bt_executor {namespace}"))
        peer.drain()
        assert executor.poll() is None, "a cancel ends the mission, not the node"
    finally:
        processes.stop_all()
        peer.close()
    assert status == GoalStatus.STATUS_CANCELED
    assert (result.success, result.error_code, result.error_msg) == (False, Result.CANCELED, "cancelled")
    assert is_zero(cmd_vel[-1][1]), "the last velocity command after a cancel must be a stop"
    # Held, not stowed: what came after the cancel is one point, at rest.
    after = [msg for _, msg in trajectories[trajectories_before:]]
    assert after, "the arm was not held"
    assert all(len(msg.points) == 1 and not any(msg.points[0].velocities) for msg in after)


@pytest.mark.parametrize("policy", ["reject", "preempt"])
def test_a_second_goal_while_one_runs_gets_the_declared_policy(tmp_path, domain, q_matrix_file, policy):
    # No robot answers: the first mission waits for its sensors, which is running enough.
    processes, peer = ProcessGroup(tmp_path), Peer(domain)
    namespace = f"tb{domain:02d}"
    client = MissionClient(peer, namespace)
    try:
        executor = start_executor(processes, ros_environment(domain), namespace, q_matrix_file, tmp_path,
                                  "-p", "sensor_wait_s:=300.0", "-p", f"second_goal:={policy}")
        log = lambda: processes.log(f"bt_executor {namespace}")  # noqa: E731
        client.wait_for_server(60, log())
        first = client.send(ExecuteMission.Goal())
        assert first.accepted
        second = client.send(ExecuteMission.Goal(plan_colours=["blue", "pink", "green"], plan_tags=[1, 2, 3]))
        if policy == "reject":
            assert not second.accepted
            client.cancel(first)
            first_status, first_result = client.result(first, 30, log())
            assert (first_status, first_result.error_code) == (GoalStatus.STATUS_CANCELED, Result.CANCELED)
        else:
            assert second.accepted
            first_status, first_result = client.result(first, 30, log())
            assert first_status == GoalStatus.STATUS_ABORTED
            assert (first_result.error_code, first_result.error_msg) == (Result.PREEMPTED, "preempted by a newer goal")
            client.cancel(second)
            second_status, second_result = client.result(second, 30, log())
            assert (second_status, second_result.error_code) == (GoalStatus.STATUS_CANCELED, Result.CANCELED)
        executor.send_signal(signal.SIGINT)
        assert peer.spin_until(lambda: executor.poll() is not None, 20)
    finally:
        processes.stop_all()
        peer.close()
    assert executor.returncode == 0, processes.log(f"bt_executor {namespace}")
    if policy == "preempt":
        assert "goal accepted: plan blue->1, pink->2, green->3" in processes.log(f"bt_executor {namespace}")


def test_a_goal_that_cannot_run_ends_bad_goal_and_ctrl_c_interrupts_a_running_one(tmp_path, domain, q_matrix_file):
    processes, peer = ProcessGroup(tmp_path), Peer(domain)
    namespace = f"tb{domain:02d}"
    client = MissionClient(peer, namespace)
    try:
        executor = start_executor(processes, ros_environment(domain), namespace, q_matrix_file, tmp_path,
                                  "-p", "sensor_wait_s:=300.0")
        log = lambda: processes.log(f"bt_executor {namespace}")  # noqa: E731
        client.wait_for_server(60, log())
        bad = [client.send(ExecuteMission.Goal(q_matrix_path=str(tmp_path / "missing.txt"))),
               client.send(ExecuteMission.Goal(plan_colours=["pink", "pink"], plan_tags=[1, 2])),
               client.send(ExecuteMission.Goal(mission_timeout_s=-5.0))]
        ends = [client.result(handle, 30, log()) for handle in bad]
        running = client.send(ExecuteMission.Goal())
        assert running.accepted
        executor.send_signal(signal.SIGINT)
        status, result = client.result(running, 30, log())
        assert peer.spin_until(lambda: executor.poll() is not None, 20)
    finally:
        processes.stop_all()
        peer.close()
    assert [(status, result.error_code) for status, result in ends] == [(GoalStatus.STATUS_ABORTED, Result.BAD_GOAL)] * 3
    messages = [result.error_msg for _, result in ends]
    assert str(tmp_path / "missing.txt") in messages[0]
    assert "plan action 2 (pink->2)" in messages[1]
    assert messages[2].startswith("goal mission_timeout_s must be in")
    assert (status, result.error_code, result.error_msg) == (GoalStatus.STATUS_ABORTED, Result.INTERRUPTED,
                                                             "interrupted by SIGINT")
    assert executor.returncode == 1 and "mission failed: interrupted by SIGINT" in processes.log(f"bt_executor {namespace}")


def test_lifecycle_transitions_in_the_wrong_order_are_refused_and_goals_wait_for_active(tmp_path, domain,
                                                                                         q_matrix_file):
    processes, peer = ProcessGroup(tmp_path), Peer(domain)
    namespace = f"tb{domain:02d}"
    client = MissionClient(peer, namespace)
    try:
        executor = start_executor(processes, ros_environment(domain), namespace, q_matrix_file, tmp_path,
                                  "-p", "sensor_wait_s:=300.0")
        log = lambda: processes.log(f"bt_executor {namespace}")  # noqa: E731
        client.wait_for_server(60, log(), activate=False)
        states = [client.state()]
        # From unconfigured neither activate (by id, as `ros2 lifecycle set` sends it) nor
        # deactivate (by label) is a transition: refused, and the node carries on.
        refused = [client.transition(Transition.TRANSITION_ACTIVATE), client.transition(label="deactivate")]
        early = client.send(ExecuteMission.Goal())
        configured = client.transition(Transition.TRANSITION_CONFIGURE)
        states.append(client.state())
        inactive_goal = client.send(ExecuteMission.Goal())
        refused.append(client.transition(Transition.TRANSITION_CONFIGURE))  # configured already
        activated = client.transition(Transition.TRANSITION_ACTIVATE)
        states.append(client.state())
        accepted = client.send(ExecuteMission.Goal())
        refused.append(client.transition(Transition.TRANSITION_CLEANUP))  # cleanup is from inactive only
        # Deactivate pauses the mission (the goal stays), cleanup ends it.
        deactivated = client.transition(Transition.TRANSITION_DEACTIVATE)
        states.append(client.state())
        cleaned = client.transition(Transition.TRANSITION_CLEANUP)
        status, result = client.result(accepted, 30, log())
        states.append(client.state())
        shut_down = client.transition(Transition.TRANSITION_UNCONFIGURED_SHUTDOWN)
        assert peer.spin_until(lambda: executor.poll() is not None, 20), "shutdown did not end the process"
    finally:
        processes.stop_all()
        peer.close()
    assert refused == [False] * 4 and executor.returncode == 0
    assert (configured, activated, deactivated, cleaned, shut_down) == (True,) * 5
    assert states == ["unconfigured", "inactive", "active", "inactive", "unconfigured"]
    assert not early.accepted and not inactive_goal.accepted and accepted.accepted
    assert (status, result.error_code, result.error_msg) == (GoalStatus.STATUS_ABORTED, Result.INTERRUPTED,
                                                             "ended by the lifecycle's cleanup")
    assert "transition 3 refused: not available in state unconfigured" in processes.log(f"bt_executor {namespace}")


def test_deactivating_mid_action_pauses_it_and_activating_again_finishes_it(tmp_path, domain, q_matrix_file):
    processes, peer = ProcessGroup(tmp_path), Peer(domain)
    namespace = f"tb{domain:02d}"
    cmd_vel = peer.record(TwistStamped, f"/{namespace}/cmd_vel")
    client = MissionClient(peer, namespace)
    env = ros_environment(domain)
    done, running = ExecuteMission.Feedback.ACTION_DONE, ExecuteMission.Feedback.ACTION_RUNNING
    try:
        start_world(processes, env, namespace, tmp_path, seed=2)
        start_executor(processes, env, namespace, q_matrix_file, tmp_path)
        log = lambda: processes.log(f"bt_executor {namespace}")  # noqa: E731
        client.wait_for_server(60, log())
        handle = client.send(ExecuteMission.Goal())
        assert handle.accepted
        assert peer.spin_until(lambda: sum(is_moving(msg) for _, msg in cmd_vel) > 40 and is_moving(cmd_vel[-1][1]),
                               180), log()
        # Paused in the first action, which the feedback still shows running.
        assert client.transition(Transition.TRANSITION_DEACTIVATE)
        paused_at = time.monotonic()
        # Paused for a while: nothing but stops goes out (after what was in flight), and the goal is still on.
        peer.spin_until(lambda: False, 5.0)
        during_pause = [msg for at, msg in cmd_vel if at > paused_at + 0.5]
        feedback_before = len(client.feedback)
        paused_states = list(client.feedback[-1].action_states)
        assert client.transition(Transition.TRANSITION_ACTIVATE)
        # The paused action finishes and the next one starts: one action shows the resumption
        # as well as the whole mission did, in a third of its time; the cancel ends the rest.
        assert peer.spin_until(lambda: list(client.feedback[-1].action_states[:2]) == [done, running], 300), log()
        client.cancel(handle)
        status, result = client.result(handle, 30, log())
        peer.drain()
    finally:
        processes.stop_all()
        peer.close()
    assert all(is_zero(msg) for msg in during_pause), "the base moved while the node was inactive"
    assert paused_states[0] == running, paused_states
    assert status == GoalStatus.STATUS_CANCELED and result.error_code == Result.CANCELED, result
    truth = json.loads((tmp_path / f"truth_{namespace}.json").read_text())
    assert truth["placement"] == [3, 0, 0] and all(tube["standing"] for tube in truth["tubes"].values())
    assert len(client.feedback) > feedback_before
    report = json.loads(Path(result.report_path).read_text())
    assert report["actions"] == [["pink", 3], ["green", 1]], "the resumed mission redid an action"
    assert "deactivated: the mission is paused" in processes.log(f"bt_executor {namespace}")
