"""``mission_sim --ros --serve``: the ``bt_executor`` process serves the live view of
a mission over DDS, and its running node changes as the mission goes on."""
import subprocess
import sys
from pathlib import Path

import pytest

from live_support import running_tips, state
from polling import wait_for

BIN = Path(sys.executable).parent

pytestmark = pytest.mark.dds


def test_the_executor_process_serves_the_live_view_of_a_mission_over_dds():
    # At the robot's own speed: at 3x a loaded host's executor acted on stale frames and
    # knocked a tube over (one fresh-clone run).
    process = subprocess.Popen([str(BIN / "mission_sim"), "--ros", "--seed", "2", "--serve", "127.0.0.1:0",
                                "--real-time-factor", "1"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = process.stdout.readline()
        while line and not line.startswith("live view at "):
            line = process.stdout.readline()
        url = line.split()[3]
        first = wait_for(lambda: _state_or_none(url), "bt_executor to serve its state", timeout_s=120.0)
        assert len(first["tree"]) > 100 and [step["action"] for step in first["plan"]]
        tips = running_tips(url, process)
        out, err = process.communicate(timeout=600)
    finally:
        if process.poll() is None:
            process.kill()
        process.wait()
    assert len(tips) > 1, tips
    assert process.returncode == 0, out + err


def _state_or_none(url):
    try:
        return state(url)
    except OSError:
        return None  # bt_executor is not listening yet
