"""The executor's health as /diagnostics statuses: the levels an rqt_robot_monitor user
expects, from the figures alone and from a running executor over DDS."""
from __future__ import annotations

import dataclasses

import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

from bt_executor.harness.mission_over_dds import (
    ProcessGroup, executor_command, reserved_domain, ros_environment, world_sim_command,
)
from bt_executor.qtable.q_matrix_io import save_q_matrix
from bt_executor.qtable.training import train_offline
from bt_executor.ros.executor_diagnostics import ExecutorHealth, diagnostic_statuses
from bt_executor.sim.faults import FaultSet
from dds_test_peer import Peer

WELL = ExecutorHealth(mission="running pink->3, green->1, blue->2", ticking=True, configured_rate_hz=20.0,
                      achieved_rate_hz=19.8, overruns=0, overruns_in_period=0,
                      sensor_ages_s={"/tb01/scan": 0.1, "/joint_states": 0.02}, silent_after_s=5.0,
                      stale_after_s=2.0, controllers={"/arm_controller/joint_trajectory": True,
                                                      "/gripper_controller/gripper_cmd": True},
                      last_error="")


def levels(health: ExecutorHealth) -> dict[str, bytes]:
    return {status.name: status.level for status in diagnostic_statuses(health, "bt_executor", "/tb01")}


def status(health: ExecutorHealth, concern: str) -> DiagnosticStatus:
    [found] = [s for s in diagnostic_statuses(health, "bt_executor", "/tb01") if s.name == f"bt_executor: {concern}"]
    return found


def test_all_is_well_is_ok_everywhere_with_the_figures_as_values():
    assert set(levels(WELL).values()) == {DiagnosticStatus.OK}
    assert list(levels(WELL)) == ["bt_executor: tick rate", "bt_executor: sensors", "bt_executor: arm controllers",
                                  "bt_executor: mission"]
    values = {kv.key: kv.value for kv in status(WELL, "tick rate").values}
    assert (values["configured (Hz)"], values["achieved (Hz)"]) == ("20", "19.8")
    assert all(s.hardware_id == "/tb01" for s in diagnostic_statuses(WELL, "bt_executor", "/tb01"))


@pytest.mark.parametrize("ages, level, message", [
    ({"/tb01/scan": 6.0, "/joint_states": 0.02}, DiagnosticStatus.ERROR, "silent: /tb01/scan"),
    ({"/tb01/scan": None, "/joint_states": 0.02}, DiagnosticStatus.ERROR, "silent: /tb01/scan"),
    ({"/tb01/scan": 3.0, "/joint_states": 0.02}, DiagnosticStatus.WARN, "stale: /tb01/scan"),
])
def test_a_silent_sensor_is_an_error_and_a_stale_one_a_warning(ages, level, message):
    sensors = status(dataclasses.replace(WELL, sensor_ages_s=ages), "sensors")
    assert (sensors.level, sensors.message) == (level, message)
    assert {kv.key: kv.value for kv in sensors.values}["age of /tb01/scan (s)"] == (
        "never heard from" if ages["/tb01/scan"] is None else f"{ages['/tb01/scan']:.2f}")


def test_falling_behind_the_tick_rate_is_a_warning_and_not_ticking_is_fine():
    assert status(dataclasses.replace(WELL, overruns=3, overruns_in_period=3), "tick rate").level == \
        DiagnosticStatus.WARN
    assert status(dataclasses.replace(WELL, achieved_rate_hz=12.0), "tick rate").level == DiagnosticStatus.WARN
    idle = status(dataclasses.replace(WELL, ticking=False, achieved_rate_hz=0.0, mission="idle"), "tick rate")
    assert (idle.level, idle.message) == (DiagnosticStatus.OK, "not ticking: idle")


def test_an_arm_controller_not_seen_is_an_error_and_a_failed_mission_a_warning():
    controllers = status(dataclasses.replace(WELL, controllers={"/arm_controller/joint_trajectory": True,
                                                                "/gripper_controller/gripper_cmd": False}),
                         "arm controllers")
    assert (controllers.level, controllers.message) == (DiagnosticStatus.ERROR,
                                                        "not seen: /gripper_controller/gripper_cmd")
    mission = status(dataclasses.replace(WELL, last_error="sensors lost: /tb01/scan silent for 5.2 s"), "mission")
    assert mission.level == DiagnosticStatus.WARN and mission.message.endswith("silent for 5.2 s")


@pytest.mark.dds
def test_over_dds_all_is_ok_beside_world_sim_and_the_sensors_turn_error_when_it_dies(tmp_path):
    q_matrix = save_q_matrix(tmp_path / "q_matrix.txt", train_offline().q)
    with reserved_domain() as domain:
        processes, peer = ProcessGroup(tmp_path), Peer(domain)
        namespace = f"tb{domain:02d}"
        heard = peer.record(DiagnosticArray, "/diagnostics")

        def newest(concern: str) -> DiagnosticStatus | None:
            for _, array in reversed(heard):
                for found in array.status:
                    if found.name == f"bt_executor: {concern}":
                        return found
            return None

        def all_ok() -> bool:
            return bool(heard) and all(s.level == DiagnosticStatus.OK for s in heard[-1][1].status)

        env = ros_environment(domain)
        try:
            world = processes.start("world_sim", world_sim_command(namespace, 1, FaultSet(), 1.0,
                                                                  tmp_path / "truth.json"), env)
            processes.start("bt_executor", executor_command(namespace, q_matrix, tmp_path / "report.json",
                                                            ("-p", "autostart:=false")), env)
            assert peer.spin_until(all_ok, 90), [(s.name, s.level, s.message) for s in heard[-1][1].status] \
                if heard else processes.log("bt_executor")
            ok_array = heard[-1][1]
            world.kill()
            # Each sensor turns silent when its own last message ages past the limit: odom's may
            # come a few milliseconds before the scan's, so wait for the scan to be named.
            assert peer.spin_until(lambda: newest("sensors").level == DiagnosticStatus.ERROR
                                   and f"/{namespace}/scan" in newest("sensors").message, 30), newest("sensors")
            silent = newest("sensors")
        finally:
            processes.stop_all()
            peer.close()
    assert [s.name for s in ok_array.status] == ["bt_executor: tick rate", "bt_executor: sensors",
                                                   "bt_executor: arm controllers", "bt_executor: mission"]
    assert all(s.hardware_id == f"/{namespace}" for s in ok_array.status)
    assert silent.message.startswith("silent: ") and f"/{namespace}/scan" in silent.message
