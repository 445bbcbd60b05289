"""mission_sim: whole missions in the in-process simulator, judged from the simulated
world; a handful of seeds succeed without faults (bench/bench_campaign.py measures
the success rate over 200); with faults the recoveries used are
reported; bad input gets exit code 2; an interrupted mission stops the robot."""
import json
import multiprocessing
import os
import re
from concurrent.futures import ProcessPoolExecutor

import py_trees
import pytest

from bt_executor.common.paths import config_file, config_folder
from bt_executor.harness import mission_runner

from bt_executor.mains import mission_sim_main
from bt_executor.qtable.q_matrix_io import save_q_matrix
from bt_executor.qtable.training import train_offline
from bt_executor.report.html_report import plain
from bt_executor.sim.config import load_randomized_ranges
from bt_executor.sim.faults import FaultSet
from bt_executor.sim.robot_adapter import SimRobot
from bt_executor.sim.world import SimWorld

REPORT_KEYS = {"success", "final_state", "sim_seconds", "wall_seconds", "actions", "recoveries", "failure_reason"}


@pytest.fixture(autouse=True)
def fresh_blackboard():
    py_trees.blackboard.Blackboard.clear()


def _mission(seed):
    return mission_runner.run_mission(seed, train_offline().q).report.as_dict()


@pytest.mark.slow
def test_seeds_0_to_3_succeed_without_faults():
    # Forked workers would inherit the DDS threads and rclpy handles of earlier tests
    # in this process and can crash when those are collected; campaigns use
    # forkserver for the same reason.
    with ProcessPoolExecutor(max_workers=min(2, os.cpu_count() or 1),
                             mp_context=multiprocessing.get_context("forkserver")) as pool:
        reports = list(pool.map(_mission, range(4)))

    failed = {report["seed"]: report["failure_reason"] for report in reports if not report["success"]}
    assert failed == {}
    for report in reports:
        assert report["final_state"] == [3, 1, 2]
        assert {tuple(action) for action in report["actions"]} == {("pink", 3), ("green", 1), ("blue", 2)}
        assert report["failure_reason"] is None and report["tree_status"] == "SUCCESS"
        assert all(tube["standing"] and not tube["held"] for tube in report["tubes"].values())


@pytest.mark.slow
def test_over_a_link_that_delivers_sensors_and_commands_late_the_mission_still_succeeds():
    # 0.3 s each way: the tree sees every sensor record, and the base takes every
    # command, 0.3 s late. Without the latency limits the gripper ran into the tube.
    run = mission_runner.run_mission(3, train_offline().q, FaultSet.parse("link_latency"))

    assert run.report.failure_reason is None and run.report.success
    assert run.report.collisions == 0
    assert not [event for event in run.world.events if event.kind == "tube_knocked"]


@pytest.mark.slow
def test_the_json_report_is_the_last_line_and_the_files_are_written(tmp_path, capsys):
    q_path = save_q_matrix(tmp_path / "q.txt", train_offline().q)

    code = mission_sim_main.main(["--seed", "3", "--q-matrix", str(q_path), "--out", str(tmp_path), "--json"])

    report = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert code == 0 and report["success"] is True
    assert REPORT_KEYS <= report.keys()
    # Both clocks are reported; which is ahead depends on the machine's load.
    assert report["sim_seconds"] > 0 and report["wall_seconds"] > 0
    assert json.loads((tmp_path / "mission.json").read_text()) == report
    assert (tmp_path / "topdown.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
def test_a_randomized_mission_reports_every_value_its_world_drew(tmp_path, capsys):
    q_path = save_q_matrix(tmp_path / "q.txt", train_offline().q)
    # The world is drawn before the mission starts: 20 s of it are as good as the whole
    # (a minute of wall time), and a mission that times out is reported all the same.
    text = config_file("mission.yaml").read_text()
    assert "  mission_s: 1500.0\n" in text
    mission = tmp_path / "mission.yaml"
    mission.write_text(text.replace("  mission_s: 1500.0\n", "  mission_s: 20.0\n"))

    code = mission_sim_main.main(["--seed", "2", "--world", "randomized", "--q-matrix", str(q_path),
                                  "--mission-config", str(mission), "--out", str(tmp_path / "out"), "--json"])

    report = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert code == (0 if report["success"] else 1)
    drawn = SimWorld(seed=2, randomized=load_randomized_ranges()).world_record()
    assert report["world"] == drawn and drawn["kind"] == "randomized"
    assert json.loads((tmp_path / "out" / "mission.json").read_text())["world"] == drawn
    rows = re.findall(r'<tr class="draw"><th>(.*?)</th><td>(.*?)</td></tr>',
                      (tmp_path / "out" / "index.html").read_text())
    assert dict(rows) == {name: plain(value) for name, value in drawn.items()}


@pytest.mark.slow
def test_with_faults_the_recoveries_used_are_reported(capsys):
    code = mission_sim_main.main(["--seed", "1", "--faults", "all", "--json"])

    report = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert code == (0 if report["success"] else 1)
    assert report["faults"] == sorted(["grasp_slip", "tube_nudge", "camera_drop", "camera_delay", "lidar_spikes",
                                       "tag_occlusion", "lighting_change", "link_latency"])
    assert report["recoveries"]
    assert all({"kind", "step", "time", "cause"} <= record.keys() for record in report["recoveries"])
    assert [record["time"] for record in report["recoveries"]] == sorted(r["time"] for r in report["recoveries"])
    assert report["success"] or report["failure_reason"]


@pytest.mark.parametrize("argv, message", [
    (["--seed", "0", "--faults", "gremlins"], "gremlins"),
    (["--seed", "0", "--q-matrix", "/nonexistent/q.txt"], "/nonexistent/q.txt"),
    (["--seed", "0", "--serve", "localhost"], "--serve must be HOST:PORT or PORT"),
    (["--campaign", "2", "--serve", "8080"], "--serve applies to a single mission, not to --campaign"),
    (["--seed", "0", "--real-time-factor", "0"], "--real-time-factor must be in (0, 20], got 0.0"),
    (["--seed", "0", "--world", "moon"], "--world: invalid choice: 'moon'"),
    (["--seed", "0", "--operator", "someone"], "--operator: invalid choice: 'someone'"),
    (["--seed", "0", "--ros", "--operator", "scripted"],
     "--operator scripted reaches into the in-process simulator; leave it out with --ros"),
])
def test_bad_input_is_refused_with_one_line_and_exit_code_2(argv, message, capsys):
    assert mission_sim_main.main(argv) == 2

    error = capsys.readouterr().err
    assert message in error and error.count("\n") == 1 and "Traceback" not in error


def test_a_bad_randomized_range_is_refused_before_the_mission_naming_the_file_and_key(tmp_path, capsys):
    for shipped in config_file("sim.yaml").parent.glob("*.yaml"):
        (tmp_path / shipped.name).write_bytes(shipped.read_bytes())
    sim = tmp_path / "sim.yaml"
    sim.write_text(sim.read_text().replace("  tag_side: [0.18, 0.22]", "  tag_side: [0.18, 0.35]"))
    with config_folder(tmp_path):
        assert mission_sim_main.main(["--seed", "0", "--world", "randomized"]) == 2

    error = capsys.readouterr().err
    assert f"{sim}: randomized.tag_side: must lie strictly between 0 and 0.3" in error
    assert error.count("\n") == 1 and "Traceback" not in error


class RecordingRobot(SimRobot):
    last = None

    def __init__(self, world):
        super().__init__(world)
        self.velocities = []
        self.trajectories = []
        RecordingRobot.last = self

    def send_velocity(self, linear, angular):
        self.velocities.append((linear, angular))
        super().send_velocity(linear, angular)

    def send_arm_trajectory(self, trajectory):
        self.trajectories.append(trajectory)
        super().send_arm_trajectory(trajectory)


def test_an_interrupted_mission_stops_the_base_and_stows_the_arm(monkeypatch, capsys):
    step = SimWorld.step

    def interrupted_mid_mission(world, dt):
        if world.time > 12.0:
            raise KeyboardInterrupt
        step(world, dt)

    monkeypatch.setattr(SimWorld, "step", interrupted_mid_mission)
    monkeypatch.setattr(mission_runner, "SimRobot", RecordingRobot)

    assert mission_sim_main.main(["--seed", "2"]) == 130

    robot = RecordingRobot.last
    assert robot.velocities[-1] == (0.0, 0.0)
    assert robot.trajectories[-1].points[-1].positions == pytest.approx(mission_runner.load_parameters().arm.pose("stow"))
    assert "the robot was stopped" in capsys.readouterr().err
