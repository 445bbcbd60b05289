"""``mission_sim --ros`` as a function: a whole mission with ``world_sim`` and
``bt_executor`` as processes over DDS, judged from the simulator's ground truth and
reported with the same fields as an in-process mission; runs reserve their own ROS
domain, and discovery can go through a local Fast DDS discovery server."""
from __future__ import annotations

import json
import signal
import subprocess
import time
from pathlib import Path

import pytest

from bt_executor.harness.mission_over_dds import (
    DOMAIN_RANGE, ProcessGroup, discovery_server_command, executor_command, free_udp_port, judge, reserved_domain,
    ros_environment, run_mission_over_dds, save_dds_run, world_sim_command,
)
from bt_executor.qtable.q_matrix_io import save_q_matrix
from bt_executor.qtable.training import train_offline
from bt_executor.sim.faults import FaultSet
from dds_test_peer import Peer

# Real DDS traffic between nodes or processes: `make test-fast` leaves these out.
pytestmark = pytest.mark.dds

GOAL = {"pink": 3, "green": 1, "blue": 2}


@pytest.fixture(scope="module")
def q_matrix_file(tmp_path_factory):
    return save_q_matrix(tmp_path_factory.mktemp("q") / "q_matrix.txt", train_offline().q)


def truth(**tubes: dict) -> dict:
    placed = {"pink": {"x": 1.0, "y": 0.0, "standing": True, "held": False, "placed_tag": 3},
              "green": {"x": 0.0, "y": 1.0, "standing": True, "held": False, "placed_tag": 1},
              "blue": {"x": 0.0, "y": -1.0, "standing": True, "held": False, "placed_tag": 2}}
    placed.update(tubes)
    return {"tubes": placed, "goal": GOAL, "placement": [placed[c]["placed_tag"] for c in ("pink", "green", "blue")],
            "collisions": 1, "sim_time": 120.0}


EXECUTOR = {"plan": "pink->3, green->1, blue->2", "exit_code": 0, "tree_status": "SUCCESS", "failure_reason": None,
            "ticks": 2000, "ticks_skipped": 12, "clock_seconds": 100.0, "wall_seconds": 33.3, "actions": [["pink", 3], ["green", 1]],
            "recoveries": [{"kind": "re-plan", "step": "x", "time": 5.0, "cause": "y"}]}


def test_the_world_judges_the_mission_and_the_executor_tells_the_rest():
    report = judge(truth(), EXECUTOR, 0, seed=4, faults=FaultSet.parse("grasp_slip")).as_dict()
    assert report["success"] and report["failure_reason"] is None and report["final_state"] == [3, 1, 2]
    assert (report["sim_seconds"], report["wall_seconds"], report["real_time_factor"]) == (100.0, 33.3, 3.0)
    assert report["faults"] == ["grasp_slip"] and report["collisions"] == 1
    assert (report["ticks"], report["ticks_skipped"]) == (2000, 12)
    assert report["actions"] == [["pink", 3], ["green", 1]] and report["recoveries"] == EXECUTOR["recoveries"]


def test_the_report_carries_world_sims_draws_and_a_truth_without_them_is_a_nominal_world():
    drawn = {"kind": "randomized", "arena_x": 3.2, "clutter": []}
    assert judge({**truth(), "world": drawn}, EXECUTOR, 0, seed=4, faults=FaultSet()).as_dict()["world"] == drawn
    assert judge(truth(), EXECUTOR, 0, seed=4, faults=FaultSet()).as_dict()["world"] == {"kind": "nominal"}
    command = world_sim_command("tb01", 4, FaultSet(), 1.0, Path("truth.json"), world="randomized")
    assert command[command.index("world:=randomized") - 1] == "-p"


def test_a_tree_that_claims_success_against_the_world_is_a_failure_saying_where_the_tubes_are():
    fallen = {"x": 0.2, "y": 0.2, "standing": False, "held": False, "placed_tag": 0}
    report = judge(truth(blue=fallen), EXECUTOR, 0, seed=4, faults=FaultSet())
    assert not report.success
    assert report.failure_reason == "the tree finished but the world disagrees: blue lies at no tag (goal tag 2)"


def test_without_an_executor_report_the_reason_quotes_its_last_words():
    report = judge(truth(pink={"x": 0, "y": 0, "standing": True, "held": True, "placed_tag": 0}), None, -9, 4,
                   FaultSet(), "starting\nTraceback (most recent call last):\nKeyError: 'x'\n")
    assert not report.success and report.tree_status == "UNKNOWN"
    assert report.failure_reason == ("bt_executor exited with code -9 without a report: "
                                     "starting | Traceback (most recent call last): | KeyError: 'x'")


def test_runs_at_the_same_time_get_different_domains_and_a_released_one_is_free_again():
    with reserved_domain() as first:
        with reserved_domain() as second:
            assert first != second and {first, second} <= set(DOMAIN_RANGE)
    with reserved_domain() as again:
        assert again == first


def test_processes_discover_over_loopback_or_only_through_the_discovery_server():
    assert ros_environment(7, base={"ROS_DISCOVERY_SERVER": "10.0.0.1:11811"}) == {
        "ROS_DOMAIN_ID": "7", "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    assert ros_environment(7, "127.0.0.1:4000", base={"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"}) == {
        "ROS_DOMAIN_ID": "7", "ROS_DISCOVERY_SERVER": "127.0.0.1:4000"}


def test_with_ros_discovery_server_set_the_robot_is_found_only_through_the_server(tmp_path, q_matrix_file):
    port = free_udp_port()
    processes = ProcessGroup(tmp_path)
    with reserved_domain() as domain:
        namespace = f"tb{domain:02d}"
        env = ros_environment(domain, f"127.0.0.1:{port}")
        # The peer here discovers by multicast (a participant in this process must not
        # become a discovery client: Fast DDS keeps that for the rest of the process).
        multicast = Peer(domain, "multicast_peer")
        try:
            processes.start("world_sim", world_sim_command(namespace, 0, FaultSet(), 1.0, tmp_path / "truth.json"), env)
            processes.start("bt_executor", executor_command(namespace, q_matrix_file, tmp_path / "report.json",
                                                            ("-p", "sensor_wait_s:=120.0")), env)
            started = f"[{namespace}.bt_executor]: every sensor heard from: the mission starts"
            waiting = "waiting for the first message on"
            # The executor says it is waiting a second after it started listening (on a
            # busy host its start-up alone can take several), then goes on waiting.
            assert multicast.spin_until(lambda: waiting in processes.log("bt_executor"), 90), processes.logs()
            assert not multicast.spin_until(lambda: started in processes.log("bt_executor"), 3), \
                "the executor found the simulator with no discovery server running"
            command, server_env = discovery_server_command(port)
            processes.start("fast-discovery-server", command, server_env)
            assert multicast.spin_until(lambda: started in processes.log("bt_executor"), 30), processes.logs()
            assert multicast.node.count_publishers(f"/{namespace}/scan") == 0, \
                "a multicast participant found the server's clients"
        finally:
            processes.stop_all()
            multicast.close()


def test_a_mission_through_a_local_discovery_server_is_judged_and_reported_as_in_process(tmp_path, q_matrix_file):
    # At the robot's own speed, as the DDS missions of test_executor_dds run.
    run = run_mission_over_dds(2, q_matrix_file, real_time_factor=1.0, discovery_server=True,
                               work_dir=tmp_path / "run", render_tree_dir=tmp_path / "tree")
    report = run.report.as_dict()
    assert run.executor_exit_code == 0, run.logs["bt_executor"]
    assert report["success"] and report["failure_reason"] is None, report
    assert report["final_state"] == [3, 1, 2] and report["tree_status"] == "SUCCESS"
    assert report["plan"] == "pink->3, green->1, blue->2" and report["seed"] == 2 and report["faults"] == []
    assert report["actions"] == [["pink", 3], ["green", 1], ["blue", 2]]
    assert report["tubes"] == run.truth["tubes"] and report["collisions"] == run.truth["collisions"]
    # Ticks made and ticks a busy host skipped fill the mission at the configured 20 Hz of sim time.
    executor = run.executor
    assert (executor["ticks"] + executor["ticks_skipped"]) / executor["clock_seconds"] == pytest.approx(20.0, rel=0.05)
    assert "Server Addresses:   UDPv4:[127.0.0.1]" in run.logs["fast-discovery-server"]
    assert f"robot /tb{run.domain_id:02d}: plan pink->3, green->1, blue->2" in run.logs["bt_executor"]
    assert (tmp_path / "tree" / "bt_executor_tree.dot").exists()
    written = save_dds_run(run, tmp_path / "out")
    assert json.loads((tmp_path / "out" / "mission.json").read_text()) == report
    assert {path.name for path in written} == {"mission.json", "world_truth.json", "bt_executor.log", "world_sim.log",
                                               "fast-discovery-server.log"}


def test_world_sim_stops_on_sigint_even_if_started_with_it_ignored_and_leaves_its_last_truth(tmp_path):
    truth_path = tmp_path / "truth.json"
    with reserved_domain() as domain:
        # A shell starts background jobs with SIGINT ignored, and children inherit that.
        process = subprocess.Popen(
            world_sim_command("tbsigint", 5, FaultSet(), 2.0, truth_path, ("-p", "truth_period_s:=600.0")),
            env=ros_environment(domain), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN))
        try:
            deadline = time.monotonic() + 20
            while not truth_path.exists() and time.monotonic() < deadline:
                time.sleep(0.05)
            assert json.loads(truth_path.read_text())["sim_time"] == 0.0, "the first truth is written at start"
            time.sleep(1.5)
            process.send_signal(signal.SIGINT)
            assert process.wait(timeout=5) == 0
        finally:
            process.kill()
            process.wait()
    last = json.loads(truth_path.read_text())
    assert last["sim_time"] > 2.0 and last["seed"] == 5 and last["robot_namespace"] == "tbsigint"
    assert set(last["tubes"]) == {"pink", "green", "blue"} and last["placement"] == [0, 0, 0]
