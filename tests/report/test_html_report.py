"""The mission report opens in a browser without a server and shows all its parts."""
import json
import re
import shutil
import subprocess

import numpy as np
import pytest
import py_trees

from bt_executor.report.html_report import KeyFrame, write_report
from bt_executor.report.timeline import Span, TimelineRecorder, running_chain

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def sample_report(tmp_path):
    topdown = np.full((200, 200, 3), 255, np.uint8)
    frame = np.zeros((250, 250, 3), np.uint8)
    spans = [Span(0.0, 12.0, "pink->3", 1), Span(12.0, 30.0, "green->1", 1), Span(0.0, 4.0, "search pink", 2)]
    recoveries = [{"time": 8.5, "kind": "re-search", "detail": "lost pink"}]
    frames = [KeyFrame(3.0, "pink found", frame), KeyFrame(11.0, "placed at tag 3", frame)]
    summary = {"success": True, "final_state": [3, 1, 2], "sim_seconds": 30.0}
    return write_report(tmp_path / "report", summary, topdown, spans, recoveries, frames)


def test_the_report_folder_holds_page_json_and_pictures(tmp_path):
    index = sample_report(tmp_path)
    folder = index.parent
    assert json.loads((folder / "mission.json").read_text())["final_state"] == [3, 1, 2]
    assert (folder / "topdown.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in (folder / "frames").iterdir()) == ["00_pink_found.png", "01_placed_at_tag_3.png"]
    page = index.read_text()
    assert page.count('class="span"') == 3 and page.count('class="recovery"') == 1
    assert not re.search(r"(src|href)=\"(/|https?:)", page)  # relative links only: no server needed


@pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed (apt install chromium; CI installs it)")
def test_headless_chromium_renders_every_part(tmp_path):
    index = sample_report(tmp_path)
    result = subprocess.run(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         f"--user-data-dir={tmp_path / 'profile'}", "--virtual-time-budget=3000", "--dump-dom",
         index.as_uri()], capture_output=True, text=True, timeout=90)
    dom = result.stdout
    assert result.returncode == 0, result.stderr[-2000:]
    for part in ('id="verdict"', 'id="summary"', 'id="topdown"', 'id="timeline-svg"', 'id="recoveries"',
                 'class="keyframe"'):
        assert part in dom, part
    assert 'data-images-total="3"' in dom
    assert 'data-images-loaded="3"' in dom  # every picture decoded from its relative path
    assert "succeeded" in dom and "re-search" in dom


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
