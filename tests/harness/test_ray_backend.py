"""mission_sim --backend ray: a campaign's missions as Ray tasks, on a Ray head started
by the test (``ray start --head`` on loopback) and on a local instance mission_sim
starts itself. Each seed's report equals the in-process one; a worker killed in the
middle of a mission costs a retry, not the campaign; no Ray process outlives a test."""
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
import uuid
from contextlib import contextmanager
from pathlib import Path

import pytest

from bt_executor.harness.campaign import in_process_mission
from bt_executor.qtable.q_matrix_io import save_q_matrix
from bt_executor.qtable.training import train_offline
from polling import wait_for

# A Ray instance and whole missions: minutes of wall time.
pytestmark = pytest.mark.slow

BIN = Path(sys.executable).parent
# Two missions show what four did (each seed's report is the in-process one; a worker
# killed mid-mission costs a retry while the other goes on) in half the time: seeds 3
# and 4, whose nominal missions end sooner than those of seeds 0..2 (95 and 106 sim s,
# 13 and 19 wall s in-process on a busy 2-core machine, against 109 to 119 sim s).
FIRST_SEED, MISSIONS = 3, 2
SEEDS = list(range(FIRST_SEED, FIRST_SEED + MISSIONS))
# Everything a report says about the mission (its wall time is the host's, not the mission's).
COMPARED = ("seed", "success", "sim_seconds", "recoveries", "failure_reason", "actions", "final_state", "ticks",
            "collisions", "plan", "faults", "tree_status")
# A local Ray instance's start-up and four missions took 145 s on a quiet 2-core
# machine, 533 s at a load of 22 and over 600 s beside two CPU-bound processes; with
# two missions 49 s at a load of 17.
PATIENCE_S = 1500.0




def marked(mark):
    """Returns {pid: process title} of the living processes whose environment holds ``mark``
    (Ray's processes inherit it from the process that started them)."""
    found = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            if mark.encode() not in (entry / "environ").read_bytes():
                continue
            state = (entry / "stat").read_text().rsplit(")", 1)[1].split()[0]
            title = (entry / "cmdline").read_bytes().split(b"\0")[0].decode(errors="replace")
        except OSError:
            continue
        if state != "Z":
            found[int(entry.name)] = title
    return found


def free_port():
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def accepts(port):
    with socket.socket() as probe:
        return probe.connect_ex(("127.0.0.1", port)) == 0


def stop_group(process, mark):
    """Stops the process group the test started, and everything carrying its mark."""
    for sig, grace in ((signal.SIGTERM, 20.0), (signal.SIGKILL, 20.0)):
        for pid in [process.pid, *marked(mark)]:
            try:
                os.killpg(pid, sig) if pid == process.pid else os.kill(pid, sig)
            except ProcessLookupError:
                pass
        deadline = time.monotonic() + grace
        while marked(mark) and time.monotonic() < deadline:
            time.sleep(0.2)
        if not marked(mark):
            break
    process.wait(timeout=20.0)


@pytest.fixture(scope="module")
def q_path(tmp_path_factory):
    return save_q_matrix(tmp_path_factory.mktemp("q") / "q_matrix.txt", train_offline().q)


@pytest.fixture(scope="module")
def in_process(q_path):
    from bt_executor.qtable.q_matrix_io import load_q_matrix

    mission = in_process_mission(load_q_matrix(q_path), "none")
    return {seed: mission(seed) for seed in SEEDS}


@contextmanager
def marked_environment():
    mark = f"BT_EXECUTOR_RAY_TEST={uuid.uuid4().hex}"
    # Ray's unix sockets live under the temp folder: a short path keeps them within limits.
    temp = tempfile.mkdtemp(prefix="rt", dir="/tmp")
    # Token authentication (Ray's default for a local cluster) with a token of the test's
    # own, given to the head and to mission_sim alike.
    env = {**os.environ, mark.split("=")[0]: mark.split("=")[1], "RAY_TMPDIR": temp,
           "RAY_USAGE_STATS_ENABLED": "0", "RAY_AUTH_MODE": "token", "RAY_AUTH_TOKEN": uuid.uuid4().hex}
    try:
        yield env, mark
    finally:
        assert marked(mark) == {}, "no Ray process outlives the test"
        subprocess.run(["rm", "-rf", temp], check=False)


@pytest.fixture(scope="module")
def ray_head():
    """A Ray head on loopback with 2 CPUs, as a process (group) of the test."""
    with marked_environment() as (env, mark):
        port = free_port()
        process = subprocess.Popen(
            [str(BIN / "ray"), "start", "--head", "--block", f"--port={port}", "--node-ip-address=127.0.0.1",
             "--num-cpus=2", "--include-dashboard=false", "--disable-usage-stats", f"--temp-dir={env['RAY_TMPDIR']}"],
            env=env, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            wait_for(lambda: accepts(port) or process.poll() is not None, "the Ray head's port", 120.0)
            assert process.poll() is None, "ray start --head exited"
            yield f"127.0.0.1:{port}", env, mark
        finally:
            stop_group(process, mark)


def mission_sim(env, *args, **kwargs):
    return subprocess.Popen([str(BIN / "mission_sim"), *args], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kwargs)


def campaign_args(q_path, out):
    return ["--campaign", str(MISSIONS), "--first-seed", str(FIRST_SEED), "--q-matrix", str(q_path),
            "--out", str(out), "--json", "--backend", "ray"]


def finished(process):
    out, err = process.communicate(timeout=PATIENCE_S)
    assert process.returncode in (0, 1), err
    assert "Traceback" not in err, err
    return out, err


def assert_same_missions(out, in_process):
    campaign = json.loads((out / "campaign.json").read_text())
    by_seed = {report["seed"]: report for report in campaign["reports"]}
    assert sorted(by_seed) == SEEDS
    for seed in SEEDS:
        assert {key: by_seed[seed][key] for key in COMPARED} == {key: in_process[seed][key] for key in COMPARED}
    assert campaign["missions"] == MISSIONS and campaign["backend"] == "ray"
    assert {"mission.yaml", "sim.yaml", "arm.yaml"} <= campaign["config_sha256"].keys()
    return campaign


def test_a_campaign_on_a_ray_cluster_gives_each_seed_its_in_process_report(ray_head, in_process, q_path, tmp_path):
    address, env, _mark = ray_head
    out, err = finished(mission_sim(env, *campaign_args(q_path, tmp_path / "out"), "--ray-address", address))
    assert_same_missions(tmp_path / "out", in_process)
    summary = json.loads(out.splitlines()[-1])
    assert summary["missions"] == MISSIONS
    assert err.count("progress: ") == MISSIONS and f"progress: {MISSIONS}/{MISSIONS} done" in err


def test_a_local_ray_instance_gives_the_same_reports_and_leaves_no_process(in_process, q_path, tmp_path):
    with marked_environment() as (env, mark):
        process = mission_sim(env, *campaign_args(q_path, tmp_path / "out"))
        try:
            finished(process)
        finally:
            if process.poll() is None:
                process.kill()
        assert_same_missions(tmp_path / "out", in_process)
        # Ray's own processes end with the campaign (ray.shutdown), a little after it.
        wait_for(lambda: not marked(mark), "the local Ray instance to stop", 60.0)


def test_a_cluster_that_cannot_be_joined_is_refused_naming_the_address(ray_head, q_path, tmp_path):
    address, env, _mark = ray_head
    process = mission_sim({**env, "RAY_AUTH_TOKEN": "not-the-token"}, *campaign_args(q_path, tmp_path / "out"),
                          "--ray-address", address)
    _out, err = process.communicate(timeout=PATIENCE_S)
    assert process.returncode == 2 and "Traceback" not in err
    assert err.splitlines()[-1].startswith(f"mission_sim: bad input: --ray-address {address}: ")


def test_a_worker_killed_in_a_mission_costs_a_retry_not_the_campaign(ray_head, in_process, q_path, tmp_path):
    address, env, mark = ray_head
    process = mission_sim(env, *campaign_args(q_path, tmp_path / "out"), "--ray-address", address)
    try:
        # A worker shows the task it runs in its title.
        busy = wait_for(lambda: [pid for pid, title in marked(mark).items() if "_mission_task" in title],
                        "a worker running a mission", PATIENCE_S)
        os.kill(busy[0], signal.SIGKILL)
        finished(process)
    finally:
        if process.poll() is None:
            process.kill()
    assert_same_missions(tmp_path / "out", in_process)
