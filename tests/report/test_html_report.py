"""The mission report opens in a browser without a server and shows all its parts: a
summary without raw JSON, tables of the tubes and the recoveries, the path with the
tubes' start and end, the timeline, the tree's overview and the key frames."""
import json
import re

import numpy as np
import pytest
import py_trees

from bt_executor.report.html_report import KeyFrame, TreePicture, plain, read_report, write_report
from bt_executor.report.path_plot import Board, PathScene, TubeTrack
from bt_executor.report.timeline import Span, TimelineRecorder, running_chain

from chromium_page import CHROMIUM, INSTALL, REPORT_PARTS, dump_dom, summary_text

TREE_SVG = b'<svg xmlns="http://www.w3.org/2000/svg" width="40" height="20"><rect width="40" height="20"/></svg>'
SUMMARY = {"success": True, "final_state": [3, 1, 2], "sim_seconds": 30.0, "actions": [["pink", 3], ["green", 1]],
           "failure_reason": None, "clock_skews_s": {"scan": 1.5},
           "recoveries": [{"time": 8.5, "kind": "re-search", "step": "Fetch the pink tube", "cause": "lost pink"}],
           "tubes": {"pink": {"x": 1.2, "y": 0.6, "standing": True, "held": False, "placed_tag": 3}}}


def sample_report(tmp_path, tree=TreePicture(dot="digraph tree {}", svg=TREE_SVG)):
    scene = PathScene(half_x=1.5, half_y=1.0, path=[(0.0, 0.0), (1.0, 0.5)], robot=(1.0, 0.5, 0.3),
                      boards=[Board(3, ((1.3, 0.8), (1.45, 0.8), (1.45, 0.82), (1.3, 0.82)))],
                      tubes=[TubeTrack("pink", start=(0.3, -0.5), end=(1.2, 0.6), placed_tag=3),
                             TubeTrack("green", start=(-0.5, 0.5), end=(-0.4, 0.45), standing=False)])
    frame = np.zeros((250, 250, 3), np.uint8)
    spans = [Span(0.0, 12.0, "pink->3", 1), Span(12.0, 30.0, "green->1", 1), Span(0.0, 4.0, "search pink", 2)]
    frames = [KeyFrame(3.0, "pink found", frame), KeyFrame(11.0, "placed at tag 3", frame)]
    return write_report(tmp_path / "report", SUMMARY, scene, spans, SUMMARY["recoveries"], frames, tree)


def test_the_report_folder_holds_page_json_and_pictures(tmp_path):
    index = sample_report(tmp_path)
    folder = index.parent
    assert json.loads((folder / "mission.json").read_text())["final_state"] == [3, 1, 2]
    assert (folder / "topdown.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"<svg" in (folder / "timeline.svg").read_bytes()[:400]
    assert (folder / "tree.svg").read_bytes() == TREE_SVG and (folder / "tree.dot").read_text() == "digraph tree {}"
    assert sorted(p.name for p in (folder / "frames").iterdir()) == ["00_pink_found.png", "01_placed_at_tag_3.png"]
    page = index.read_text()
    assert page.count('class="span"') == 3 and page.count('class="recovery"') == 1
    assert not re.search(r"(src|href)=\"(/|https?:)", page)  # relative links only: no server needed


def test_the_tubes_table_gives_each_tubes_start_and_end(tmp_path):
    page = sample_report(tmp_path).read_text()

    rows = re.findall(r'<tr class="tube">(.*?)</tr>', page)
    cells = [re.findall(r"<td>(.*?)</td>", row) for row in rows]
    assert cells == [["pink", "0.30, -0.50", "1.20, 0.60", "yes", "no", "3"],
                     ["green", "-0.50, 0.50", "-0.40, 0.45", "no", "no", "none"]]


def test_a_report_reads_back_as_the_parts_it_was_written_from(tmp_path):
    folder = sample_report(tmp_path).parent

    parts = read_report(folder)

    assert parts.summary == SUMMARY and parts.recoveries == SUMMARY["recoveries"]
    assert parts.scene.path == [(0.0, 0.0), (1.0, 0.5)] and parts.scene.robot == (1.0, 0.5, 0.3)
    assert parts.scene.tubes[1] == TubeTrack("green", start=(-0.5, 0.5), end=(-0.4, 0.45), standing=False)
    assert parts.scene.boards[0].tag_id == 3 and len(parts.scene.boards[0].corners) == 4
    assert [span.name for span in parts.spans] == ["pink->3", "green->1", "search pink"]
    assert [(frame.time_s, frame.label, frame.image.shape) for frame in parts.frames] == [
        (3.0, "pink found", (250, 250, 3)), (11.0, "placed at tag 3", (250, 250, 3))]
    assert parts.tree == TreePicture(dot="digraph tree {}", svg=TREE_SVG)
    # Written again from its parts, the page is the same.
    again = write_report(tmp_path / "again", parts.summary, parts.scene, parts.spans, parts.recoveries, parts.frames,
                         parts.tree)
    assert again.read_text() == (folder / "index.html").read_text()


def test_a_belief_scene_says_so_over_the_tubes_and_under_the_path(tmp_path):
    scene = PathScene(half_x=1.0, half_y=1.0, path=[(5.0, 4.0), (5.5, 4.0)], belief=True, caption="odometry frame",
                      boards=[], tubes=[TubeTrack("pink", start=(0.3, 0.1), end=None)], centre=(5.2, 4.0))
    page = write_report(tmp_path / "belief", {"success": False}, scene, [], [], []).read_text()

    assert read_report(tmp_path / "belief").scene == scene

    assert 'id="tubes-belief"' in page and "<th>first seen (x, y) m</th>" in page
    assert '<p id="path-caption">odometry frame</p>' in page
    assert re.findall(r"<td>(.*?)</td>", re.search(r'<tr class="tube">(.*?)</tr>', page).group(1))[1:3] == [
        "0.30, 0.10", "unknown"]
    assert 'id="tubes-belief"' not in sample_report(tmp_path).read_text()


def test_the_world_table_gives_each_drawn_value_and_a_nominal_world_its_kind(tmp_path):
    scene = PathScene(half_x=1.5, half_y=1.0, path=[(0.0, 0.0)], robot=(0.0, 0.0, 0.0), boards=[], tubes=[])
    drawn = {**SUMMARY, "world": {"kind": "randomized", "arena_x": 3.2, "tube_diameter": 0.0431}}
    page = write_report(tmp_path / "drawn", drawn, scene, [], [], []).read_text()
    nominal = write_report(tmp_path / "nominal", SUMMARY, scene, [], [], []).read_text()

    row = r'<tr class="draw"><th>(.*?)</th><td>(.*?)</td></tr>'
    assert re.findall(row, page) == [("kind", "randomized"), ("arena_x", "3.2"), ("tube_diameter", "0.0431")]
    assert re.findall(row, nominal) == [("kind", "nominal")]
    assert "arena_x" not in re.search(r'<section id="summary">(.*?)</section>', page, re.S).group(1)


def test_each_operator_request_is_a_row_with_its_answer(tmp_path):
    scene = PathScene(half_x=1.5, half_y=1.0, path=[(0.0, 0.0)], robot=(0.0, 0.0, 0.0), boards=[], tubes=[])
    asked = {"id": 1, "kind": "fallen", "colour": "pink", "action": "pink to tag 3", "step": "Ask", "time": 41.3,
             "what": "stand the pink tube upright where it lies", "where": "last seen at x 1.20, y -0.40 m (odom)",
             "answers": ["done", "skip", "abort"]}
    summary = {**SUMMARY, "operator_requests": [
        {**asked, "answer": {"id": 1, "answer": "done", "time": 46.3, "by": "scripted"}},
        {**asked, "id": 2, "time": 80.0, "answer": None}]}

    page = write_report(tmp_path / "asked", summary, scene, [], [], []).read_text()
    none = write_report(tmp_path / "none", SUMMARY, scene, [], [], []).read_text()

    rows = [re.findall(r"<td[^>]*>(.*?)</td>", row) for row in re.findall(r'<tr class="operator-request">(.*?)</tr>', page)]
    assert rows == [["1", "41.3", "fallen", "pink to tag 3", "stand the pink tube upright where it lies",
                     "last seen at x 1.20, y -0.40 m (odom)", "done", "46.3 s, by scripted"],
                    ["2", "80.0", "fallen", "pink to tag 3", "stand the pink tube upright where it lies",
                     "last seen at x 1.20, y -0.40 m (odom)", "not answered", ""]]
    assert "operator_requests" not in re.search(r'<section id="summary">(.*?)</section>', page, re.S).group(1)
    assert '<p id="operator-requests">none</p>' in none


def test_summary_values_read_as_words_and_numbers_not_json():
    assert plain([3, 1, 2]) == "3, 1, 2"
    assert plain([["pink", 3], ["green", 1]]) == "(pink, 3), (green, 1)"
    assert plain({"scan": 1.5}) == "scan: 1.5"
    assert plain(None) == "none" and plain(True) == "yes" and plain([]) == "none"


def test_without_graphviz_the_page_says_what_to_install_for_the_tree(tmp_path):
    page = sample_report(tmp_path, tree=TreePicture(dot="digraph tree {}")).read_text()

    assert "needs Graphviz (apt install graphviz)" in page and 'href="tree.dot"' in page
    assert not (tmp_path / "report" / "tree.svg").exists()


@pytest.mark.skipif(CHROMIUM is None, reason=INSTALL)
def test_headless_chromium_renders_every_part(tmp_path):
    dom = dump_dom(sample_report(tmp_path), tmp_path / "profile")

    for part in REPORT_PARTS:
        assert part in dom, part
    assert 'data-images-total="5"' in dom  # path, timeline, tree, two frames
    assert 'data-images-loaded="5"' in dom  # every picture decoded from its relative path
    assert "succeeded" in dom and "re-search" in dom and "lost pink" in dom
    text = summary_text(dom)
    assert "3, 1, 2" in text and "(pink, 3)" in text
    assert not re.search(r'[\[\]{}"]', text), text  # no raw JSON
    assert "re-search" not in text  # recoveries and tubes have tables of their own


def test_timeline_folds_ticks_into_spans():
    now = [0.0]
    root = py_trees.composites.Sequence(name="mission", memory=True, children=[
        py_trees.behaviours.Running(name="pink->3")])
    recorder = TimelineRecorder(clock=lambda: now[0])
    for t in (0.0, 1.0, 2.0):
        now[0] = t
        root.tick_once()
        recorder.record(root)
    assert running_chain(root) == ("mission", "pink->3")
    assert recorder.intervals(1) == [Span(0.0, 2.0, "pink->3", 1)]


def test_each_collision_is_a_row_with_the_step_that_ran(tmp_path):
    scene = PathScene(half_x=1.5, half_y=1.0, path=[(0.0, 0.0)], robot=(0.0, 0.0, 0.0), boards=[], tubes=[])
    summary = {**SUMMARY, "collisions": 1, "collision_events": [
        {"sim_s": 52.04, "kind": "tube_pushed", "detail": "blue pushed by the robot body",
         "running": "Approach tag 1 within 45 s"}]}

    page = write_report(tmp_path / "hit", summary, scene, [], [], []).read_text()
    none = write_report(tmp_path / "none", SUMMARY, scene, [], [], []).read_text()

    rows = [re.findall(r"<td[^>]*>(.*?)</td>", row) for row in re.findall(r'<tr class="collision">(.*?)</tr>', page)]
    assert rows == [["52.0", "tube_pushed", "blue pushed by the robot body", "Approach tag 1 within 45 s"]]
    assert "collision_events" not in re.search(r'<section id="summary">(.*?)</section>', page, re.S).group(1)
    assert '<p id="collisions">none</p>' in none
