"""Operator requests over DDS: ``world_sim`` and ``bt_executor`` (``operator: ask``) as
processes, the test's rclpy peer as the person. Every tube starts knocked over
(``world_sim -p knocked_over:=pink,green,blue``), so each fetch asks for its tube to be
stood up: the request arrives on the latched topic, the robot waits stopped, and the
answers, one through the service and one through ``bt_operator``, move the mission on
and end it.
"""
from __future__ import annotations

import json
import subprocess

import pytest
from geometry_msgs.msg import TwistStamped

from bt_executor.common.paths import config_file
from bt_executor.mission.operator_requests import KINDS
from bt_executor.harness.mission_over_dds import BIN, ProcessGroup, executor_command, ros_environment, world_sim_command
from bt_executor.ros.operator_link import LATCHED
from bt_executor.sim.faults import FaultSet
from bt_executor_interfaces.msg import OperatorRequest
from bt_executor_interfaces.srv import AnswerOperator
from dds_test_peer import Peer

pytestmark = pytest.mark.dds

# At the robot's own speed: on a busy host a frame late by 0.2 wall s is late by
# 0.2 s of the tree's time, as on a real laptop, where at 3x a look-around turned
# past the lying tube before its frames came (failed twice with two busy processes).
MISSION_RATE = 1.0


def _asking_mission_yaml(folder):
    text = config_file("mission.yaml").read_text()
    text = text.replace("\noperator: none\n", "\noperator: ask\n")
    path = folder / "mission.yaml"
    path.write_text(text)
    return path


def test_a_request_over_dds_is_answered_through_the_service_and_the_cli_and_the_mission_goes_on(
        tmp_path, domain, q_matrix_file):
    processes, peer = ProcessGroup(tmp_path), Peer(domain)
    namespace = f"tb{domain:02d}"
    requests = peer.record(OperatorRequest, f"/{namespace}/bt_executor/operator_request", LATCHED)
    cmd_vel = peer.record(TwistStamped, f"/{namespace}/cmd_vel")
    answer = peer.node.create_client(AnswerOperator, f"/{namespace}/bt_executor/answer_operator")
    env = ros_environment(domain)
    report_path = tmp_path / "report.json"

    def pending(request_id: int):
        return next((msg for _, msg in requests if msg.pending and msg.id == request_id), None)

    def call(text: str, request_id: int) -> AnswerOperator.Response:
        future = answer.call_async(AnswerOperator.Request(answer=text, request_id=request_id))
        assert peer.spin_until(future.done, 30), "answer_operator never responded"
        return future.result()

    try:
        processes.start("world_sim", world_sim_command(namespace, 1, FaultSet(), MISSION_RATE, tmp_path / "truth.json",
                                                       ("-p", "knocked_over:=pink,green,blue")), env)
        executor = processes.start("bt_executor", executor_command(
            namespace, q_matrix_file, report_path, ("-p", f"mission_config:={_asking_mission_yaml(tmp_path)}")), env)
        assert peer.spin_until(lambda: pending(1) is not None, 400), processes.log("bt_executor")
        first = pending(1)
        # While it waits the robot stands: nothing but zero velocity after the request.
        asked_at = next(arrival for arrival, msg in requests if msg.pending)
        peer.spin_until(lambda: False, 2.0)
        assert all(not (m.twist.linear.x or m.twist.angular.z) for t, m in cmd_vel if t > asked_at + 1.0)
        refused = call("later", 0)
        wrong = call("skip", 9)
        taken = call("skip", 1)
        # Pink given up, the mission goes on with the next action, which asks in turn.
        assert peer.spin_until(lambda: pending(2) is not None, 400), processes.log("bt_executor")
        second = pending(2)
        cli = subprocess.run([str(BIN / "bt_operator"), "answer", "abort", "--request", "2",
                              "--namespace", namespace, "--wait", "30"],
                             env=env, capture_output=True, text=True, timeout=120)
        assert peer.spin_until(lambda: executor.poll() is not None, 120), processes.log("bt_executor")
        peer.drain()
    finally:
        processes.stop_all()
        peer.close()
    assert (first.kind, first.action, list(first.answers)) == ("fallen", "pink to tag 3", ["done", "skip", "abort"])
    assert first.what == KINDS["fallen"].format(colour="pink") and first.where.startswith("last seen at x ")
    assert (refused.accepted, refused.message) == (False, "answer must be one of done, skip, abort, got 'later'")
    assert (wrong.accepted, wrong.message) == (False, "request 9 is not the open one (#1)")
    assert (taken.accepted, taken.message) == (True, "request #1 answered skip")
    assert second.kind in KINDS and second.action != "pink to tag 3"
    assert (cli.returncode, cli.stdout.strip(), cli.stderr) == (0, "bt_operator: request #2 answered abort", "")
    assert executor.returncode == 1
    assert [msg.pending for _, msg in requests][-1] is False
    report = json.loads(report_path.read_text())
    assert [(entry["id"], entry["answer"]["answer"], entry["answer"]["by"]) for entry in report["operator_requests"]] \
        == [(1, "skip", "service"), (2, "abort", "service")]
    assert report["failure_reason"].endswith(f"the operator answered abort to request #2: #2 {second.kind}: "
                                             f"{second.what} ({second.where})")
    assert [step["action"] for step in report["plan_why"]] == ["pink to tag 3", "green to tag 1", "blue to tag 2"]
