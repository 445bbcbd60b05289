"""mission_sim --out writes a report a person can read: a summary without raw JSON,
tables of the tubes (start and end) and the recoveries, the top-down path, a timeline
of the action subtrees and their steps with each recovery, the tree's overview, camera
frames at key moments with perception drawn on them, and the JSON, tied together by an
index.html that opens in a browser without a server (checked in headless Chromium)."""
import contextlib
import html
import io
import json
import re

import cv2
import numpy as np
import py_trees
import pytest

from bt_executor.mains import mission_sim_main
from bt_executor.qtable.q_matrix_io import save_q_matrix
from bt_executor.qtable.training import train_offline
from bt_executor.report.html_report import KeyFrame, write_report
from bt_executor.report.path_plot import PathScene
from bt_executor.trees.rendering import graphviz_available

from chromium_page import CHROMIUM, INSTALL, REPORT_PARTS, dump_dom, summary_text

# Its module fixture runs a whole mission with faults and writes its report.
pytestmark = pytest.mark.slow

# BGR colours perception.annotation draws tube boxes and tag outlines in.
DRAWN_COLOURS = [(180, 105, 255), (60, 220, 60), (255, 150, 40), (0, 230, 255)]


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """One real mission with a slipping grasp (so a recovery is used), its report written
    over the remains of an earlier one."""
    folder = tmp_path_factory.mktemp("report")
    q_path = save_q_matrix(folder / "q.txt", train_offline().q)
    out = folder / "out"
    image = np.zeros((8, 8, 3), np.uint8)
    write_report(out, {"success": False}, PathScene(half_x=1.0, half_y=1.0), [], [],
                 [KeyFrame(99.0, "from an earlier run", image)] * 40)
    (out / "notes.txt").write_text("the user's own\n")
    py_trees.blackboard.Blackboard.clear()
    stdout = io.StringIO()
    with contextlib.redirect_stdout(stdout):
        code = mission_sim_main.main(["--seed", "2", "--faults", "grasp_slip", "--q-matrix", str(q_path),
                                      "--out", str(out), "--json"])
    lines = stdout.getvalue().strip().splitlines()
    return out, code, json.loads(lines[-1]), lines


def test_the_folder_holds_the_page_the_json_the_path_and_the_frames(written):
    out, code, report, lines = written
    assert code == (0 if report["success"] else 1)
    assert f"wrote {out / 'index.html'}" in lines
    assert json.loads((out / "mission.json").read_text()) == report
    topdown = cv2.imread(str(out / "topdown.png"))
    assert topdown is not None and topdown.shape[0] > 100 and topdown.shape[1] > 100
    frames = sorted((out / "frames").iterdir())
    assert frames and all(cv2.imread(str(path)).shape[0] > 8 for path in frames)  # the earlier run's are gone
    assert (out / "notes.txt").read_text() == "the user's own\n"
    page = (out / "index.html").read_text()
    assert not re.search(r"(src|href)=\"(/|https?:)", page)


def test_the_timeline_shows_each_action_subtree_and_every_recovery(written):
    out, _code, report, _lines = written
    page = (out / "index.html").read_text()
    assert report["recoveries"], "grasp_slip on seed 2 should cost at least one recovery"
    assert page.count('class="recovery"') == len(report["recoveries"])
    spans = [re.findall(r"<td>(.*?)</td>", row)[0] for row in re.findall(r'<tr class="span">(.*?)</tr>', page)]
    action_spans = [name for name in spans if re.fullmatch(r"(pink|green|blue) to tag \d", name)]
    assert list(dict.fromkeys(action_spans)) == [f"{colour} to tag {tag}" for colour, tag in report["actions"]]
    for step in ("Fetch the pink tube", "Find the pink tube", "Find tag 3"):
        assert step in spans, step
    for record in report["recoveries"]:
        assert f"<td>{html.escape(record['kind'])}</td><td>{html.escape(record['step'])}</td>" in page


def test_the_tubes_table_shows_where_each_tube_started_and_ended(written):
    out, _code, report, _lines = written
    page = (out / "index.html").read_text()
    rows = {cells[0]: cells for cells in (re.findall(r"<td>(.*?)</td>", row)
                                          for row in re.findall(r'<tr class="tube">(.*?)</tr>', page))}
    assert sorted(rows) == sorted(report["tubes"])
    for name, tube in report["tubes"].items():
        start, end = ([float(v) for v in cell.split(", ")] for cell in rows[name][1:3])
        assert end == pytest.approx([tube["x"], tube["y"]], abs=0.006)
        assert rows[name][5] == (str(tube["placed_tag"]) if tube["placed_tag"] else "none")
        if tube["placed_tag"]:
            assert start != pytest.approx(end, abs=0.05)  # a placed tube was carried there


def test_key_frames_mark_each_action_grasp_placement_recovery_and_the_end(written):
    out, _code, report, _lines = written
    page = (out / "index.html").read_text()
    captions = re.findall(r"<figcaption>([\d.]+) s: (.*?)</figcaption>", page)
    times = [float(t) for t, _ in captions]
    text = " | ".join(label for _, label in captions)
    assert times == sorted(times)
    for colour, tag in report["actions"]:
        assert f"start {colour} to tag {tag}" in text
        assert f"{colour} grasped" in text
    assert "slipped out of the gripper" in text and "recovery: " in text
    assert captions[-1][1].endswith("end: success" if report["success"] else "end: failed")


def test_perception_is_drawn_on_the_key_frames(written):
    out, *_ = written
    drawn = 0
    for path in sorted((out / "frames").iterdir()):
        image = cv2.imread(str(path))
        drawn += any(np.count_nonzero(np.all(image == colour, axis=2)) > 30 for colour in DRAWN_COLOURS)
    assert drawn >= 3  # at least the frames of each action's start show a detected tube


@pytest.mark.skipif(CHROMIUM is None, reason=INSTALL)
def test_headless_chromium_renders_every_part_and_every_picture(written, tmp_path):
    out, _code, report, _lines = written
    frames = len(list((out / "frames").iterdir()))
    pictures = frames + 2 + graphviz_available()  # the frames, path, timeline, and the tree with Graphviz
    dom = dump_dom(out / "index.html", tmp_path / "profile")
    for part in REPORT_PARTS:
        assert part in dom, part
    assert f'data-images-total="{pictures}"' in dom
    assert f'data-images-loaded="{pictures}"' in dom
    assert ("succeeded" if report["success"] else "failed") in dom
    summary = summary_text(dom)
    assert "final_state" in summary and not re.search(r'[\[\]{}"]', summary), summary  # no raw JSON
