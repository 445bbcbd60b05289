"""SIGTERM does what SIGINT does to mission_sim: the robot is stopped, the children
(world_sim and bt_executor with --ros, the pool's workers with --jobs) are stopped, what
ran so far is kept as a valid partial report or campaign, and the exit code is 143. No
child outlives it. Every wait is on a condition, with a generous timeout."""
import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from bt_executor.harness import mission_runner

from bt_executor.mains import mission_sim_main
from bt_executor.sim.world import SimWorld
from polling import wait_for

MISSION_SIM = Path(sys.executable).parent / "mission_sim"
# Wall seconds: start-up of DDS processes on a loaded machine can take long.
PATIENCE_S = 240.0




def descendants(pid):
    """Returns {pid: command name} of every living process below ``pid`` (read from /proc)."""
    parents = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        name, rest = stat[stat.index("(") + 1:stat.rindex(")")], stat[stat.rindex(")") + 2:].split()
        if rest[0] != "Z":
            parents[int(entry.name)] = (int(rest[1]), name)
    found, frontier = {}, [pid]
    while frontier:
        parent = frontier.pop()
        for child, (ppid, name) in parents.items():
            if ppid == parent and child not in found:
                found[child] = name
                frontier.append(child)
    return found


def alive(pid):
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def catches_sigterm(pid):
    """True once the process has its own SIGTERM handler (SigCgt in /proc/<pid>/status)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("SigCgt:"):
            return bool(int(line.split()[1], 16) & (1 << (signal.SIGTERM - 1)))
    return False


@pytest.fixture
def started():
    """Starts mission_sim with the given arguments; kills whatever is left at the end."""
    processes = []

    def start(*argv):
        process = subprocess.Popen([str(MISSION_SIM), *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                   text=True)
        processes.append(process)
        return process

    yield start
    for process in processes:
        left = descendants(process.pid) if process.poll() is None else {}
        process.kill()
        process.communicate()
        for pid in left:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass


def test_sigterm_mid_mission_stops_the_robot_keeps_a_partial_report_and_exits_143(tmp_path, q_path, robots,
                                                                                  monkeypatch, capsys):
    step = SimWorld.step

    def terminated_mid_mission(world, dt):
        if world.time > 12.0:
            os.kill(os.getpid(), signal.SIGTERM)
        step(world, dt)

    monkeypatch.setattr(SimWorld, "step", terminated_mid_mission)
    out = tmp_path / "out"

    assert mission_sim_main.main(["--seed", "2", "--q-matrix", str(q_path), "--out", str(out)]) == 143

    (robot,) = robots
    assert robot.velocities[-1] == (0.0, 0.0)
    stow = mission_runner.load_parameters().arm.pose("stow")
    assert robot.trajectories[-1].points[-1].positions == pytest.approx(stow)
    captured = capsys.readouterr()
    assert captured.err == ("mission_sim: interrupted by SIGTERM; the robot was stopped and its arm sent to "
                            "stow\n")
    report = json.loads((out / "mission.json").read_text())
    assert report["interrupted"] == "SIGTERM" and report["success"] is False and report["seed"] == 2
    assert 12.0 < report["sim_seconds"] < 13.0
    assert f"wrote {out / 'index.html'}" in captured.out and (out / "topdown.png").is_file()
    assert signal.getsignal(signal.SIGTERM) == signal.SIG_DFL, "the handler is put back"


@pytest.mark.slow
def test_sigterm_during_a_campaign_with_two_jobs_stops_the_workers_and_keeps_the_missions_done(tmp_path, q_path,
                                                                                             started):
    out = tmp_path / "out"
    process = started("--campaign", "40", "--jobs", "2", "--q-matrix", str(q_path), "--out", str(out))
    # A mission line means the pool runs and the first mission is done.
    first = wait_for(lambda: process.stdout.readline(), "the first mission line", PATIENCE_S)
    assert first.startswith(("seed 0: ", "seed 1: "))
    workers = wait_for(lambda: len(descendants(process.pid)) >= 2 and descendants(process.pid),
                       "the worker processes", PATIENCE_S)

    process.send_signal(signal.SIGTERM)

    assert process.wait(timeout=PATIENCE_S) == 143
    _out, err = process.communicate()
    assert "mission_sim: interrupted by SIGTERM" in err and "Traceback" not in err, err
    wait_for(lambda: not any(alive(pid) for pid in workers), f"the workers {workers} to exit", 60.0)
    campaign = json.loads((out / "campaign.json").read_text())
    assert campaign["interrupted"] == "SIGTERM" and campaign["missions_planned"] == 40
    assert 1 <= campaign["missions"] < 40


@pytest.mark.dds
def test_sigterm_during_a_mission_over_dds_stops_world_sim_and_bt_executor_and_exits_143(tmp_path, q_path,
                                                                                        started):
    out = tmp_path / "out"
    process = started("--ros", "--seed", "3", "--q-matrix", str(q_path), "--out", str(out))

    def children_up():
        found = descendants(process.pid)
        named = {pid for pid, name in found.items() if name in ("world_sim", "bt_executor")}
        return found if len(named) == 2 and all(catches_sigterm(pid) for pid in named) else None

    children = wait_for(children_up, "world_sim and bt_executor", PATIENCE_S)

    process.send_signal(signal.SIGTERM)

    assert process.wait(timeout=PATIENCE_S) == 143
    _out, err = process.communicate()
    assert "mission_sim: interrupted by SIGTERM" in err and "Traceback" not in err, err
    assert not any(alive(pid) for pid in children), {pid: name for pid, name in children.items() if alive(pid)}
    report = json.loads((out / "mission.json").read_text())
    assert {name: report[name] for name in ("seed", "faults", "success", "interrupted", "failure_reason")} == {
        "seed": 3, "faults": [], "success": False, "interrupted": "SIGTERM", "failure_reason": "interrupted by SIGTERM"}
    # The executor, once started, writes its report when stopped: the page of the mission so far.
    if (out / "index.html").exists():
        assert f"wrote {out / 'index.html'}" in _out and "interrupted by SIGTERM" in (out / "index.html").read_text()
        assert report["final_state"] == [0, 0, 0] and "tubes" in report
