"""The executor node alone, against world_sim over DDS, with ``report_dir`` set: when
its mission ends (here by SIGINT after the first grasp) it writes the report a person
reads, from what the tree knew: the path from the odometry it received, the tubes and
tags where its camera saw them (labelled belief), key camera frames, the timeline and
the tree's overview; checked in headless Chromium like the in-process report."""
from __future__ import annotations

import json
import re
import signal

import pytest

from bt_executor.harness.mission_over_dds import (
    ProcessGroup, executor_command, reserved_domain, ros_environment, world_sim_command,
)
from bt_executor.mission.parameters import load_parameters
from bt_executor.qtable.policy import Policy
from bt_executor.qtable.q_matrix_io import save_q_matrix
from bt_executor.qtable.training import train_offline
from bt_executor.ros.belief_report import BeliefCapture
from bt_executor.sim.faults import FaultSet
from bt_executor.sim.robot_adapter import SimRobot
from bt_executor.sim.world import SimWorld
from bt_executor.trees.mission_host import MissionHost
from bt_executor.trees.rendering import graphviz_available

from chromium_page import CHROMIUM, INSTALL, REPORT_PARTS, dump_dom, summary_text
from polling import wait_for



def test_the_capture_follows_the_tree_alone_and_keeps_a_frame_at_each_moment(tmp_path):
    # In-process, the capture sees the same blackboard the node's tree writes: no DDS needed.
    parameters = load_parameters()
    world = SimWorld(seed=2)
    policy = Policy(train_offline().q)
    host = MissionHost(name="capture test", parameters=parameters, policy=policy, steps=policy.plan(),
                       robot=SimRobot(world), clock=lambda: world.time)
    capture = BeliefCapture(name="capture test report", root=host.root)
    while not any("grasped" in frame.label for frame in capture.frames) and host.ticks < 4000:
        world.step(parameters.mission.tick_period)
        host.tick()
        capture.after_tick(1000.0 + world.time)  # a clock far from 0, as the robot's epoch clock is
    host.stop_tree()

    labels = [frame.label for frame in capture.frames]
    assert labels[:2] == ["start pink to tag 3", "grasped the pink tube"], labels
    assert capture.frames[0].time_s < 1.0 and capture.frames[0].image.shape == (250, 250, 3)
    scene = capture.scene()
    assert scene.belief and len(scene.path) > 5 and scene.robot is not None
    assert "pink" in [tube.name for tube in scene.tubes] and next(t for t in scene.tubes if t.name == "pink").held
    index = capture.write(tmp_path / "report", {"success": False, "failure_reason": "stopped by the test"})
    assert "end: stopped by the test" in index.read_text() and 'id="tubes-belief"' in index.read_text()


@pytest.fixture(scope="module")
def interrupted(tmp_path_factory):
    """One mission on seed 2 at the robot's own speed, interrupted once the first tube is carried."""
    folder = tmp_path_factory.mktemp("belief")
    q_path = save_q_matrix(folder / "q_matrix.txt", train_offline().q)
    out = folder / "report"
    processes = ProcessGroup(folder)
    with reserved_domain() as domain:
        namespace = f"tb{domain:02d}"
        env = ros_environment(domain)
        try:
            processes.start("world_sim", world_sim_command(namespace, 2, FaultSet(), 1.0, folder / "truth.json"), env)
            executor = processes.start("bt_executor", executor_command(
                namespace, q_path, folder / "executor.json", ("-p", f"report_dir:={out}")), env)
            wait_for(lambda: "now: Arm to carry" in processes.log("bt_executor") or executor.poll() is not None,
                     "the executor to carry its first tube", 300)
            executor.send_signal(signal.SIGINT)
            code = executor.wait(timeout=60)
        finally:
            processes.stop_all()
    return out, code, processes.log("bt_executor")


@pytest.mark.dds
def test_on_sigint_the_node_writes_its_report_saying_how_the_mission_ended(interrupted):
    out, code, log = interrupted
    assert code == 1, log
    summary = json.loads((out / "mission.json").read_text())
    assert summary["failure_reason"] == "interrupted by SIGINT" and summary["success"] is False
    assert summary["actions"] == [["pink", 3]] and summary["plan"] == "pink->3, green->1, blue->2"
    assert f"mission report: {out / 'index.html'}" in log


@pytest.mark.dds
def test_the_path_is_the_odometry_and_the_tubes_are_belief_saying_so(interrupted):
    out, *_ = interrupted
    page = (out / "index.html").read_text()
    scene = json.loads((out / "report.json").read_text())["scene"]
    assert scene["belief"] and len(scene["path"]) > 10
    assert scene["path"][0] == pytest.approx([0.0, 0.0], abs=0.02)  # odometry starts where the robot did
    assert 'id="tubes-belief"' in page and "Belief: the path is the odometry the executor received" in page
    rows = {cells[0]: cells for cells in (re.findall(r"<td>(.*?)</td>", row)
                                          for row in re.findall(r'<tr class="tube">(.*?)</tr>', page))}
    assert "pink" in rows and rows["pink"][4] == "yes"  # first seen, last seen, standing, held: being carried
    assert {board["tag_id"] for board in scene["boards"]} <= {1, 2, 3}


@pytest.mark.dds
def test_key_frames_show_the_start_the_grasp_and_the_end(interrupted):
    out, *_ = interrupted
    page = (out / "index.html").read_text()
    found = re.findall(r"<figcaption>([\d.]+) s: (.*?)</figcaption>", page)
    captions = [label for _time, label in found]
    text = " | ".join(captions)
    assert "start pink to tag 3" in text and "grasped the pink tube" in text
    # Seconds since the first tick, as in-process (the node's clock on the robot is the epoch's).
    summary = json.loads((out / "mission.json").read_text())
    assert float(found[0][0]) < 1.0 and float(found[-1][0]) == pytest.approx(summary["clock_seconds"], abs=0.2)
    assert captions[-1].endswith("end: interrupted by SIGINT")
    assert len(list((out / "frames").iterdir())) == len(captions)
    spans = [re.findall(r"<td>(.*?)</td>", row)[0] for row in re.findall(r'<tr class="span">(.*?)</tr>', page)]
    assert "pink to tag 3" in spans and "Fetch the pink tube" in spans


@pytest.mark.dds
@pytest.mark.skipif(CHROMIUM is None, reason=INSTALL)
def test_headless_chromium_finds_every_part_and_no_raw_json_in_the_summary(interrupted, tmp_path):
    out, *_ = interrupted
    pictures = len(list((out / "frames").iterdir())) + 2 + graphviz_available()
    dom = dump_dom(out / "index.html", tmp_path / "profile")
    for part in REPORT_PARTS:
        assert part in dom, part
    assert f'data-images-total="{pictures}"' in dom and f'data-images-loaded="{pictures}"' in dom
    text = summary_text(dom)
    assert "interrupted by SIGINT" in text and not re.search(r'[\[\]{}"]', text), text
