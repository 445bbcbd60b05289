"""``mission_sim --ros --out`` writes the same report as an in-process run: the
executor's own report (its odometry, key frames, timeline, tree), redrawn with
world_sim's truth (the arena, the boards, where the tubes started and ended) and the
mission judged from it; checked in headless Chromium like the in-process report. With
``--serve`` the ``bt_executor`` process serves the live view of the same mission, and
its running node changes as the mission goes on."""
from __future__ import annotations

import _thread
import json
import math
import re
import signal
import subprocess
import sys
import threading
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pytest

from bt_executor.harness.mission_over_dds import run_mission_over_dds
from bt_executor.harness.mission_report_writer import write_over_dds
from bt_executor.qtable.q_matrix_io import save_q_matrix
from bt_executor.qtable.training import train_offline
from bt_executor.report.html_report import KeyFrame, read_report, write_report
from bt_executor.report.path_plot import Board, PathScene, TubeTrack
from bt_executor.report.timeline import Span
from bt_executor.trees.rendering import graphviz_available

from chromium_page import CHROMIUM, INSTALL, REPORT_PARTS, dump_dom, summary_text
from live_support import running_tips, state
from polling import wait_for

BIN = Path(sys.executable).parent

TRUTH = {"odometry_origin": [1.0, -0.5, math.pi / 2], "arena": [2.0, 1.5],
         "boards": [{"tag_id": 3, "corners": [[1.8, 1.0], [1.9, 1.0], [1.9, 1.2], [1.8, 1.2]]}],
         "tube_starts": {"pink": [0.4, 0.2]},
         "tubes": {"pink": {"x": 1.85, "y": 0.9, "standing": True, "held": False, "placed_tag": 3}}}


def test_the_executors_odometry_is_placed_at_the_simulators_start_and_the_tubes_are_truth(tmp_path):
    belief = PathScene(half_x=1.0, half_y=1.0, path=[(0.0, 0.0), (1.0, 0.0)], robot=(1.0, 0.0, 0.0), belief=True,
                       caption="belief", tubes=[TubeTrack("pink", start=(0.1, 0.1), end=(0.2, 0.2))])
    frame = np.zeros((250, 250, 3), np.uint8)
    write_report(tmp_path / "executor", {"success": True, "plan": "pink->3"}, belief, [Span(0.0, 5.0, "pink to tag 3", 1)],
                 [], [KeyFrame(2.0, "grasped the pink tube", frame)])

    index = write_over_dds(tmp_path / "executor", TRUTH, {"success": True, "seed": 2}, tmp_path / "out")

    parts = read_report(index.parent)
    assert parts.summary == {"success": True, "seed": 2}
    assert not parts.scene.belief and "simulator's truth" in parts.scene.caption
    assert parts.scene.path == [pytest.approx((1.0, -0.5)), pytest.approx((1.0, 0.5))]  # x of odometry is y here
    assert parts.scene.robot == pytest.approx((1.0, 0.5, math.pi / 2))
    assert (parts.scene.half_x, parts.scene.half_y) == (2.0, 1.5) and parts.scene.boards[0] == Board(
        3, ((1.8, 1.0), (1.9, 1.0), (1.9, 1.2), (1.8, 1.2)))
    assert parts.scene.tubes == [TubeTrack("pink", start=(0.4, 0.2), end=(1.85, 0.9), placed_tag=3)]
    assert [frame.label for frame in parts.frames] == ["grasped the pink tube"]
    assert [span.name for span in parts.spans] == ["pink to tag 3"]


class OverDds(NamedTuple):
    """What ``mission_sim --ros --serve --out`` left and said.

    Args:
        out: the report's folder.
        code: mission_sim's exit code.
        report: the mission's report, the last line it printed.
        lines: every line it printed.
        first_state: the first state the live view served.
        tips: the running node's name in each state it served, read until the end.
        stderr: what it wrote on stderr.
    """

    out: Path
    code: int
    report: dict
    lines: list[str]
    first_state: dict
    tips: set[str]
    stderr: str


@pytest.fixture(scope="module")
def over_dds(tmp_path_factory):
    """mission_sim --ros on seed 2 at the robot's own speed, its live view watched while it
    runs and its report written over an earlier one's: one mission for every test of it
    (the module's tests share a worker, tests/conftest.py)."""
    folder = tmp_path_factory.mktemp("ros_report")
    q_path = save_q_matrix(folder / "q.txt", train_offline().q)
    out = folder / "out"
    write_report(out, {"success": False}, PathScene(half_x=1.0, half_y=1.0), [], [],
                 [KeyFrame(99.0, "from an earlier run", np.zeros((8, 8, 3), np.uint8))] * 30)
    (out / "notes.txt").write_text("the user's own\n")
    # At the robot's own speed: at 3x a loaded host's executor acted on stale frames and
    # knocked a tube over (one fresh-clone run).
    process = subprocess.Popen([str(BIN / "mission_sim"), "--ros", "--seed", "2", "--q-matrix", str(q_path),
                                "--real-time-factor", "1", "--out", str(out), "--serve", "127.0.0.1:0", "--json"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        printed = [process.stdout.readline()]
        while printed[-1] and not printed[-1].startswith("live view at "):
            printed.append(process.stdout.readline())
        # Its output ended without the line: mission_sim has exited, and says why on stderr.
        assert printed[-1], "".join(printed) + process.stderr.read()
        url = printed[-1].split()[3]
        first = wait_for(lambda: _state_or_none(url), "bt_executor to serve its state", timeout_s=120.0)
        tips = running_tips(url, process)
        rest, err = process.communicate(timeout=600)
    finally:
        if process.poll() is None:
            process.kill()
        process.wait()
    lines = "".join(printed + [rest]).strip().splitlines()
    return OverDds(out, process.returncode, json.loads(lines[-1]), lines, first, tips, err)


def _state_or_none(url):
    try:
        return state(url)
    except OSError:
        return None  # bt_executor is not listening yet


@pytest.mark.dds
def test_the_executor_process_serves_the_live_view_of_a_mission_over_dds(over_dds):
    first = over_dds.first_state
    assert len(first["tree"]) > 100 and [step["action"] for step in first["plan"]]
    assert len(over_dds.tips) > 1, over_dds.tips
    assert over_dds.code == 0, "\n".join(over_dds.lines) + over_dds.stderr


@pytest.mark.dds
def test_mission_sim_ros_writes_the_report_with_the_truths_tubes_and_the_executors_frames(over_dds):
    out, code, report, lines = over_dds[:4]
    assert code == 0 and report["success"], report
    assert f"wrote {out / 'index.html'}" in lines
    assert json.loads((out / "mission.json").read_text()) == report
    assert (out / "notes.txt").read_text() == "the user's own\n"
    truth = json.loads((out / "world_truth.json").read_text())
    page = (out / "index.html").read_text()
    rows = {cells[0]: cells for cells in (re.findall(r"<td>(.*?)</td>", row)
                                          for row in re.findall(r'<tr class="tube">(.*?)</tr>', page))}
    for name, tube in truth["tubes"].items():
        assert rows[name][1] == "{:.2f}, {:.2f}".format(*truth["tube_starts"][name])
        assert rows[name][2] == f"{tube['x']:.2f}, {tube['y']:.2f}" and rows[name][5] == str(tube["placed_tag"])
    captions = [label for _t, label in re.findall(r"<figcaption>([\d.]+) s: (.*?)</figcaption>", page)]
    text = " | ".join(captions)
    for colour, tag in report["actions"]:
        assert f"grasped the {colour} tube" in text and f"the {colour} tube at tag {tag}" in text
    assert captions[-1].endswith("end: success") and len(list((out / "frames").iterdir())) == len(captions)
    # The executor's odometry, placed at the start, ends where the simulator's robot ended.
    scene = json.loads((out / "report.json").read_text())["scene"]
    assert scene["robot"][:2] == pytest.approx(truth["robot_pose"][:2], abs=0.15)


@pytest.mark.dds
@pytest.mark.skipif(CHROMIUM is None, reason=INSTALL)
def test_headless_chromium_finds_every_part_of_the_ros_report_and_no_raw_json(over_dds, tmp_path):
    out = over_dds.out
    pictures = len(list((out / "frames").iterdir())) + 2 + graphviz_available()
    dom = dump_dom(out / "index.html", tmp_path / "profile")
    for part in REPORT_PARTS:
        assert part in dom, part
    assert f'data-images-total="{pictures}"' in dom and f'data-images-loaded="{pictures}"' in dom
    assert "succeeded" in dom
    text = summary_text(dom)
    assert "final_state" in text and not re.search(r'[\[\]{}"]', text), text


@pytest.mark.dds
def test_a_mission_over_dds_interrupted_leaves_the_report_of_the_mission_so_far(tmp_path):
    q_path = save_q_matrix(tmp_path / "q.txt", train_offline().q)
    work, out = tmp_path / "run", tmp_path / "out"
    log = work / "bt_executor.log"

    def interrupt_once_started() -> None:
        wait_for(lambda: log.is_file() and "now: " in log.read_text(), "the executor's first step", 300)
        _thread.interrupt_main()  # as Ctrl-C in mission_sim would

    # interrupt_main calls this process's SIGINT handler: Python's own, as in mission_sim,
    # not one an earlier test's rclpy.init left installed in this pytest worker.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        threading.Thread(target=interrupt_once_started, daemon=True).start()
        with pytest.raises(KeyboardInterrupt) as raised:
            run_mission_over_dds(2, q_path, real_time_factor=1.0, work_dir=work, report_dir=out)
    finally:
        signal.signal(signal.SIGINT, previous)

    assert raised.value.report_index == out / "index.html"
    summary = json.loads((out / "mission.json").read_text())
    assert summary["interrupted"] == "SIGINT" and summary["failure_reason"] == "interrupted by SIGINT"
    assert summary["success"] is False and summary["seed"] == 2 and set(summary["tubes"]) == {"pink", "green", "blue"}
    captions = re.findall(r"<figcaption>[\d.]+ s: (.*?)</figcaption>", raised.value.report_index.read_text())
    assert captions and captions[-1].endswith("end: interrupted by SIGINT")
