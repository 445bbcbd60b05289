"""Benchmark of the live view (issue 19): what serving a page costs the tree.

Ticks the same in-process mission (same seed, so the same ticks) with the live view
off (no snapshots; the server idle), and served with a page connected: headless
Chromium when it is installed, else (or with ``--client reader``) a reader process
that takes every server-sent event and the camera JPEG of each new frame, as the
page does. The rounds alternate, so a machine busy in one stretch
weighs on both. Prints the wall time per tick (``MissionHost.tick``: the tree and
the snapshot it publishes; and the whole loop step: the world's step too, which
the server thread's share of the interpreter would slow as well), side by side,
and their ratio (target: within 10 %); and the loop step's CPU time on the tree's
thread, which tells the tree's own work from the share of the cores the page and
the server take on a busy machine. To say where a page's cost comes from, it also
prints, for each kind of run, the CPU seconds per wall second the server's thread
and the page's processes (the browser and its helpers, or the reader) used.

Usage: .venv/bin/python bench/bench_live_view.py [--seed S] [--ticks N] [--rounds R] [--client chromium|reader]
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

import py_trees

from bt_executor.behaviours.parameters import load_parameters
from bt_executor.common.latest_value import LatestValue
from bt_executor.live.server import LiveServer
from bt_executor.qtable.policy import Policy
from bt_executor.qtable.training import train_offline
from bt_executor.sim.robot_adapter import SimRobot
from bt_executor.sim.world import SimWorld
from bt_executor.trees.mission_host import MissionHost

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def tick_costs(seed: int, ticks: int, q_matrix, parameters, live) -> tuple[list[float], list[float], list[float]]:
    """Ticks one mission ``ticks`` times (or to its end); returns per tick the wall
    seconds of ``MissionHost.tick``, of the whole loop step, and the loop step's CPU
    seconds on this thread (which neither the other threads nor processes add to)."""
    py_trees.blackboard.Blackboard.clear()
    world = SimWorld(seed=seed)
    policy = Policy(q_matrix)
    host = MissionHost(name="bench_live_view", parameters=parameters, policy=policy, steps=policy.plan(),
                       robot=SimRobot(world), clock=lambda: world.time, live=live)
    tree, loop, cpu = [], [], []
    while not host.done and len(tree) < ticks:
        started, started_cpu = time.perf_counter(), time.thread_time()
        world.step(parameters.mission.tick_period)
        ticking = time.perf_counter()
        host.tick()
        ended = time.perf_counter()
        tree.append(ended - ticking)
        loop.append(ended - started)
        cpu.append(time.thread_time() - started_cpu)
    host.stop_tree()
    return tree, loop, cpu


def session_cpu_s(session: int) -> float:
    """CPU seconds (user and system) used so far by the live processes of ``session``."""
    total = 0
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as stat:
                fields = stat.read().rsplit(")", 1)[1].split()
        except OSError:
            continue  # it ended meanwhile
        if int(fields[3]) == session:  # fields from the state on: ppid, pgrp, session, ... utime 11, stime 12
            total += int(fields[11]) + int(fields[12])
    return total / os.sysconf("SC_CLK_TCK")


def connect_page(url: str, profile: Path, client: str) -> subprocess.Popen:
    """Opens the page in headless Chromium, or starts a reader process."""
    if client == "chromium":
        command = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-sync",
                   "--disable-background-networking", "--disable-component-update", f"--user-data-dir={profile}",
                   "--remote-debugging-port=0", url]
    else:
        command = [sys.executable, __file__, "--read", url]
    # A session of its own, so that the browser's helper processes end with it.
    return subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)


def read_page(url: str) -> None:
    """The reader process: every event, and the camera JPEG of each new frame, until killed."""
    camera = None
    with urllib.request.urlopen(url + "events") as stream:
        for line in stream:
            if not line.startswith(b"data: "):
                continue
            stamp = json.loads(line[len(b"data: "):])["camera_stamp"]
            if stamp is not None and stamp != camera:
                camera = stamp
                urllib.request.urlopen(url + "camera.jpg").read()


def _ms(values: list[float], fraction: float | None = None) -> float:
    if fraction is None:
        return statistics.fmean(values) * 1e3
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(fraction * len(ordered)))] * 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seed", type=int, default=1, help="the mission's seed")
    parser.add_argument("--ticks", type=int, default=600, help="ticks per run")
    parser.add_argument("--rounds", type=int, default=3, help="runs of each kind, alternating")
    parser.add_argument("--client", choices=("chromium", "reader"), default="chromium" if CHROMIUM else "reader",
                        help="what connects: headless Chromium (the default when installed) or a reader process")
    parser.add_argument("--read", metavar="URL", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.read:
        read_page(args.read)
        return
    if args.client == "chromium" and not CHROMIUM:
        parser.error("--client chromium: Chromium is not installed (apt install chromium)")
    parameters = load_parameters()
    q_matrix = train_offline().q
    slot = LatestValue()
    server = LiveServer(slot=slot, host="127.0.0.1", port=0)
    url = server.start()
    costs = {"off": ([], [], []), "page": ([], [], [])}
    with tempfile.TemporaryDirectory(prefix="bench_live_view_") as profile:
        page = connect_page(url, Path(profile), args.client)
        try:
            # A snapshot to load, then time for the page to connect to the events.
            tick_costs(args.seed, 20, q_matrix, parameters, slot)
            deadline = time.monotonic() + 60.0
            while server.open_streams == 0 and time.monotonic() < deadline:
                time.sleep(0.1)
            watching = []
            server_clock = time.pthread_getcpuclockid(server.thread_id)
            shares = {kind: [0.0, 0.0, 0.0] for kind in costs}  # wall, server CPU, page CPU
            for _round in range(args.rounds):
                for kind, live in (("off", None), ("page", slot)):
                    started = (time.perf_counter(), time.clock_gettime(server_clock), session_cpu_s(page.pid))
                    for index, values in enumerate(tick_costs(args.seed, args.ticks, q_matrix, parameters, live)):
                        costs[kind][index].extend(values)
                    ended = (time.perf_counter(), time.clock_gettime(server_clock), session_cpu_s(page.pid))
                    for index in range(3):
                        shares[kind][index] += ended[index] - started[index]
                    watching.append(server.open_streams)
        finally:
            os.killpg(page.pid, signal.SIGKILL)
            page.wait()
            server.stop()
    client = "headless Chromium" if args.client == "chromium" else "an event reader process"
    print(f"seed {args.seed}, {args.rounds} rounds of {args.ticks} ticks each way; page: {client} at {url}; "
          f"event streams open after each run: {watching}")
    for label, index in (("MissionHost.tick, wall", 0), ("loop step (world + tick), wall", 1),
                         ("loop step, CPU of the tree's thread", 2)):
        off, on = costs["off"][index], costs["page"][index]
        print(f"{label}: without the live view mean {_ms(off):.3f} ms (p95 {_ms(off, 0.95):.3f}), "
              f"served with a page connected mean {_ms(on):.3f} ms (p95 {_ms(on, 0.95):.3f}); "
              f"ratio {_ms(on) / _ms(off):.3f}")
    for kind, (wall, server_cpu, page_cpu) in shares.items():
        print(f"CPU per wall second, runs {'without the live view' if kind == 'off' else 'with a page connected'}: "
              f"server thread {server_cpu / wall:.4f}, page processes {page_cpu / wall:.4f}")


if __name__ == "__main__":
    main()
