"""Benchmark of the live view (issue 19): what serving a page costs the tree.

Ticks the same in-process mission (same seed, so the same ticks) with the live view
off (no snapshots; the server idle), and served with a page connected: headless
Chromium when it is installed, else (or with ``--client reader``) a reader process
that takes every server-sent event and the camera JPEG of each new frame, as the
page does. The kinds take turns, in a shuffled order each round, so a machine busy in one stretch
weighs on all. Prints the wall time per tick (``MissionHost.tick``: the tree and
the snapshot it publishes; and the whole loop step: the world's step too, which
the server thread's share of the interpreter would slow as well), side by side,
and their ratio (target: within 10 %); and the loop step's CPU time on the tree's
thread, which tells the tree's own work from the share of the cores the page and
the server take on a busy machine. To say where a page's cost comes from, it also
prints, for each kind of run, the CPU seconds per wall second the server's thread
and the page's processes (the browser and its helpers, or the reader) used.

With ``--before REV`` the live view (server and page) of a git revision is served as
well, with a page of its own, and its runs alternate with the others: the cost before
and after a change to the live view, side by side in one run.

Usage: .venv/bin/python bench/bench_live_view.py [--seed S] [--ticks N] [--rounds R] [--client chromium|reader]
       [--before REV]
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import os
import random
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request
from pathlib import Path

import py_trees

from bt_executor.common.latest_value import LatestValue
from bt_executor.live.server import LiveServer
from bt_executor.mission.parameters import load_parameters
from bt_executor.qtable.policy import Policy
from bt_executor.qtable.training import train_offline
from bt_executor.sim.robot_adapter import SimRobot
from bt_executor.sim.world import SimWorld
from bt_executor.trees.mission_host import MissionHost

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
ROOT = Path(__file__).resolve().parents[1]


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


def server_class_at(revision: str, folder: Path) -> type:
    """``LiveServer`` as it was at the git ``revision``: its module and page, copied into
    ``folder`` (the rest of the package is today's, so only the live view differs)."""
    for name in ("live/server.py", "live/static/index.html", "live/static/live.js"):
        shown = subprocess.run(["git", "-C", str(ROOT), "show", f"{revision}:{name}"], capture_output=True)
        if shown.returncode != 0:
            raise SystemExit(f"bench_live_view: --before {revision}: {shown.stderr.decode().strip()}")
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        (folder / name).write_bytes(shown.stdout)
    spec = importlib.util.spec_from_file_location("live_server_before", folder / "live" / "server.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.LiveServer


class Served:
    """A live view server with its own slot and its own page connected."""

    def __init__(self, server_class: type, profile: Path, client: str) -> None:
        self.slot = LatestValue()
        self.server = server_class(slot=self.slot, host="127.0.0.1", port=0)
        running = set(threading.enumerate())
        self.url = self.server.start()
        # The server's thread is the one its start added (a revision's server may name no other way to it).
        (thread,) = set(threading.enumerate()) - running
        self.clock = time.pthread_getcpuclockid(thread.ident)
        self.page = connect_page(self.url, profile, client)

    def cpu(self) -> tuple[float, float]:
        """CPU seconds so far of the server's thread and of the page's processes."""
        return time.clock_gettime(self.clock), session_cpu_s(self.page.pid)

    def close(self) -> None:
        os.killpg(self.page.pid, signal.SIGKILL)
        self.page.wait()
        self.server.stop()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seed", type=int, default=1, help="the mission's seed")
    parser.add_argument("--ticks", type=int, default=600, help="ticks per run")
    parser.add_argument("--rounds", type=int, default=3, help="runs of each kind, alternating")
    parser.add_argument("--client", choices=("chromium", "reader"), default="chromium" if CHROMIUM else "reader",
                        help="what connects: headless Chromium (the default when installed) or a reader process")
    parser.add_argument("--before", metavar="REV",
                        help="also run with the live view (server and page) of this git revision, with a page "
                             "of its own, alternating with the others: before and after side by side")
    parser.add_argument("--read", metavar="URL", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.read:
        read_page(args.read)
        return
    if args.client == "chromium" and not CHROMIUM:
        parser.error("--client chromium: Chromium is not installed (apt install chromium)")
    parameters = load_parameters()
    q_matrix = train_offline().q
    with tempfile.TemporaryDirectory(prefix="bench_live_view_") as folder:
        classes = {"page": LiveServer}
        if args.before:
            classes = {"before": server_class_at(args.before, Path(folder) / "before"), **classes}
        served: dict[str, Served] = {}
        try:
            for kind, server_class in classes.items():
                served[kind] = Served(server_class, Path(folder) / f"profile_{kind}", args.client)
            for kind, view in served.items():
                # A snapshot to load, then time for the page to connect to the events.
                tick_costs(args.seed, 20, q_matrix, parameters, view.slot)
                deadline = time.monotonic() + 60.0
                while view.server.open_streams == 0 and time.monotonic() < deadline:
                    time.sleep(0.1)
            kinds = ["off", *served]
            costs = {kind: ([], [], []) for kind in kinds}
            # Per kind: wall seconds, then each view's server thread and page CPU seconds.
            shares = {kind: [0.0] + [0.0] * 2 * len(served) for kind in kinds}
            per_round = {kind: [] for kind in kinds}
            watching = []
            for round_index in range(args.rounds):
                # A fresh order each round: a page's work that spills into the next run
                # (the browser finishing a redraw) then lands on every kind alike.
                order = list(kinds)
                random.Random(round_index).shuffle(order)
                for kind in order:
                    live = served[kind].slot if kind in served else None
                    started = (time.perf_counter(), *(value for view in served.values() for value in view.cpu()))
                    measured = tick_costs(args.seed, args.ticks, q_matrix, parameters, live)
                    ended = (time.perf_counter(), *(value for view in served.values() for value in view.cpu()))
                    for index, values in enumerate(measured):
                        costs[kind][index].extend(values)
                    per_round[kind].append(statistics.fmean(measured[1]))
                    for index, (start, end) in enumerate(zip(started, ended)):
                        shares[kind][index] += end - start
                    watching.append(tuple(view.server.open_streams for view in served.values()))
        finally:
            for view in served.values():
                view.close()
    client = "headless Chromium" if args.client == "chromium" else "an event reader process"
    names = {"off": "without the live view", "page": "with a page connected",
             "before": f"with a page connected to {args.before}'s live view"}
    print(f"seed {args.seed}, {args.rounds} rounds of {args.ticks} ticks each way, "
          f"{', '.join(kinds)} in a shuffled order each round; page: {client}; event streams open after each run: {watching}")
    for label, index in (("MissionHost.tick, wall", 0), ("loop step (world + tick), wall", 1),
                         ("loop step, CPU of the tree's thread", 2)):
        off = costs["off"][index]
        for kind in served:
            on = costs[kind][index]
            print(f"{label}: without the live view mean {_ms(off):.3f} ms (p95 {_ms(off, 0.95):.3f}), "
                  f"{names[kind]} mean {_ms(on):.3f} ms (p95 {_ms(on, 0.95):.3f}); ratio {_ms(on) / _ms(off):.3f}")
    for kind in served:
        # Each round against the same round's run without the live view: a busy stretch weighs on both.
        ratios = [on / off for on, off in zip(per_round[kind], per_round["off"])]
        print(f"loop step, wall, {names[kind]}: median of the {len(ratios)} rounds' ratios "
              f"{statistics.median(ratios):.3f} (each: {', '.join(f'{r:.3f}' for r in ratios)})")
    for kind in kinds:
        wall, *cpu = shares[kind]
        used = ", ".join(f"{view} server thread {cpu[2 * i] / wall:.4f}, {view} page {cpu[2 * i + 1] / wall:.4f}"
                         for i, view in enumerate(served))
        print(f"CPU per wall second, runs {names[kind]}: {used}")


if __name__ == "__main__":
    main()
