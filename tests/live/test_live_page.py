"""The live view during a whole in-process mission (``mission_sim --serve``), looked at
in headless Chromium: the tree, the camera image and the belief picture are rendered
and change between two looks a second apart; ``/state.json`` is valid and its running
node changes; killing the browser leaves the mission to succeed."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

from chromium_page import CHROMIUM, INSTALL, HeadlessPage
from live_support import running_tips, state
from polling import wait_for

BIN = Path(sys.executable).parent
SEED = 1
# What the page shows while the mission runs, and which of it changes.
MOVING = ("tick", "camera", "robot")
LOOK = """(() => {
  if (!document.getElementById("tree")) return null;  // the page is still loading
  const camera = document.getElementById("camera");
  const robot = document.querySelector("#belief .robot");
  return {
    tick: document.getElementById("tree").dataset.tick || "",
    total: Number(document.getElementById("tree").dataset.nodes || 0),
    nodes: document.querySelectorAll("#tree [data-node]").length,
    open: document.querySelectorAll("#tree details[open]").length,
    running: Array.from(document.querySelectorAll("#tree .status.RUNNING")).length,
    camera: camera.complete && camera.naturalWidth > 0 ? camera.dataset.stamp : "",
    cameraWidth: camera.naturalWidth,
    robot: robot ? robot.getAttribute("transform") : "",
    sightings: document.querySelectorAll("#belief rect, #belief circle").length,
    plan: document.querySelectorAll("#plan tbody tr").length,
    status: document.getElementById("status").textContent,
  };
})()"""


OPEN_A_CLOSED_NODE = """(() => {
  const closed = document.querySelector("#tree details:not([open]) > summary");
  const before = document.querySelectorAll("#tree [data-node]").length;
  const name = closed.textContent;
  closed.click();
  const after = document.querySelector("#tree details[open] > summary [data-node='" +
    closed.querySelector("[data-node]").dataset.node + "']");
  return { name, before, after: document.querySelectorAll("#tree [data-node]").length, open: after !== null };
})()"""


@pytest.fixture
def mission(tmp_path):
    """``mission_sim --serve`` on a free port, and the page's address."""
    process = subprocess.Popen([str(BIN / "mission_sim"), "--seed", str(SEED), "--serve", "127.0.0.1:0",
                                "--real-time-factor", "4", "--json"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        url = None
        for line in process.stdout:
            if line.startswith("live view at "):
                url = line.split()[-1]
                break
        assert url, process.stderr.read()
        yield process, url
    finally:
        if process.poll() is None:
            process.kill()
        process.wait()


@pytest.mark.slow
@pytest.mark.skipif(CHROMIUM is None, reason=INSTALL)
def test_the_live_page_shows_the_mission_as_it_runs_and_a_killed_browser_does_not_matter(mission, tmp_path):
    process, url = mission
    first = wait_for(lambda: state(url), "the first snapshot", 120.0)
    assert first["tree"][0]["parent"] == -1 and {"belief", "plan", "recoveries", "running"} <= first.keys()
    page = HeadlessPage(url, tmp_path / "profile")
    try:
        before = wait_for(lambda: (look := page.evaluate(LOOK)) and look["nodes"] and look["camera"]
                           and look["robot"] and look, "the page to show the tree, the camera and the belief", 120.0)
        # The robot can stand still for seconds (grasping, placing): wait for each part to change.
        wait_for(lambda: (look := page.evaluate(LOOK)) and all(look[part] != before[part] for part in MOVING)
                 and look, "the tick, the camera and the robot to change on the page", 120.0)
        # A closed node opens on a click and shows its children.
        opened = page.evaluate(OPEN_A_CLOSED_NODE)
    finally:
        page.kill()

    assert before["total"] == len(first["tree"]) > 100
    assert 0 < before["open"] < before["nodes"] < before["total"]  # collapsed to the running branch
    assert before["running"] > 0 and before["cameraWidth"] == 250 and before["plan"] == 3
    assert opened["open"] and opened["after"] > opened["before"], opened

    running = running_tips(url, process)
    assert len(running) > 1, running
    out, err = process.communicate(timeout=60)
    assert process.returncode == 0, out + err
    report = json.loads(out.splitlines()[-1])
    assert report["success"] and report["real_time_factor"] <= 4.0  # paced for a person watching
