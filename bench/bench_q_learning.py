"""How fast Q-learning converges: in-process, and over DDS against the reward simulator.

Figures, one run:
- offline: time and episodes to convergence, median over seeds, random and directed modes
  (target: median under 20 ms);
- over DDS on loopback (``q_learning`` and ``reward_simulator`` as separate processes):
  actions per second and time to convergence (target: at least 500 actions/s);
- a baseline that waits 0.5 s after each action for its reward, as earlier solutions
  did, run for a bounded number of actions and extrapolated to the actions the DDS
  runs needed, and the ratio of the two.

Run: .venv/bin/python bench/bench_q_learning.py [--seeds 50] [--dds-runs 5] [--baseline-actions 20]
The last line printed is a JSON object with every figure.
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.task import Future

from q_learning_interfaces.msg import QLearningReward, RobotMoveObjectToTag

from bt_executor.qtable.q_learning import EXPLORATION_MODES, QLearner
from bt_executor.qtable.training import train_offline
from bt_executor.qtable.world_model import COLOURS, TaskModel, action_of
from bt_executor.ros.namespace import topic
from bt_executor.ros.q_learning_node import ACTION_TOPIC_NAME, COURSE_QOS, REWARD_TOPIC_NAME

BIN = Path(sys.executable).parent
OFFLINE_TARGET_S = 0.020
DDS_TARGET_ACTIONS_PER_S = 500.0
BASELINE_WAIT_S = 0.5


def bench_offline(seeds: int) -> dict[str, dict[str, float]]:
    """Returns the median seconds, episodes and actions to convergence per exploration mode."""
    figures = {}
    for mode in EXPLORATION_MODES:
        results = [train_offline(mode=mode, seed=seed) for seed in range(seeds)]
        figures[mode] = {
            "median_s": statistics.median(r.seconds for r in results),
            "max_s": max(r.seconds for r in results),
            "median_episodes": statistics.median(r.episodes for r in results),
            "median_actions": statistics.median(r.actions for r in results),
        }
    return figures


def run_q_learning(domain: int, namespace: str, mode: str, seed: int, q_file: Path) -> dict[str, float]:
    """Runs the ``q_learning`` executable once; returns its summary plus the process's wall time."""
    started = time.monotonic()
    result = subprocess.run(
        [str(BIN / "q_learning"), "--ros-args", "-p", f"robot_namespace:={namespace}", "-p", f"exploration:={mode}",
         "-p", f"seed:={seed}", "-p", f"q_matrix_path:={q_file}"],
        env=dict(os.environ, ROS_DOMAIN_ID=str(domain)), capture_output=True, text=True, timeout=120)
    if result.returncode != 0:
        raise RuntimeError(f"q_learning exited {result.returncode}: {result.stderr.strip().splitlines()[-1:]}")
    summary = json.loads(result.stdout.strip().splitlines()[-1])
    summary["wall_s"] = time.monotonic() - started
    return summary


def bench_dds(domain: int, namespace: str, runs: int, folder: Path) -> dict[str, dict[str, float]]:
    """Returns median actions/s and times to convergence over DDS per exploration mode."""
    figures = {}
    for mode in EXPLORATION_MODES:
        summaries = [run_q_learning(domain, namespace, mode, seed, folder / f"q_{mode}_{seed}.txt")
                     for seed in range(runs)]
        figures[mode] = {
            "median_actions_per_s": statistics.median((s["actions"] + s["sync_actions"]) / s["seconds"]
                                                      for s in summaries),
            "median_s": statistics.median(s["seconds"] for s in summaries),
            "median_wall_s": statistics.median(s["wall_s"] for s in summaries),
            "median_discovery_s": statistics.median(s["discovery_seconds"] for s in summaries),
            "median_episodes": statistics.median(s["episodes"] for s in summaries),
            "median_actions": statistics.median(s["actions"] for s in summaries),
        }
    return figures


def bench_waiting_baseline(domain: int, namespace: str, actions: int) -> float:
    """Trains the earlier way for ``actions`` actions, waiting 0.5 s after each; returns seconds per action."""
    context = Context()
    rclpy.init(context=context, domain_id=domain)
    node = rclpy.create_node("waiting_baseline", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        rewards: list[int] = []
        publisher = node.create_publisher(RobotMoveObjectToTag, topic(namespace, ACTION_TOPIC_NAME), COURSE_QOS)
        node.create_subscription(QLearningReward, topic(namespace, REWARD_TOPIC_NAME),
                                 lambda message: rewards.append(message.reward), COURSE_QOS)
        deadline = time.monotonic() + 20
        while (publisher.get_subscription_count() == 0
               or node.count_publishers(topic(namespace, REWARD_TOPIC_NAME)) == 0):
            if time.monotonic() > deadline:
                raise RuntimeError("the baseline found no reward simulator")
            executor.spin_once(timeout_sec=0.05)
        learner = QLearner(TaskModel(), exploration="random")
        started = time.monotonic()
        for _ in range(actions):
            action = learner.choose_action()
            colour, tag = action_of(action)
            publisher.publish(RobotMoveObjectToTag(robot_object=COLOURS[colour], tag_id=tag))
            # The fixed wait, spent serving callbacks: a future that never completes times out.
            executor.spin_until_future_complete(Future(), timeout_sec=BASELINE_WAIT_S)
            learner.observe(action, rewards[-1] if rewards else 0)
        return (time.monotonic() - started) / actions
    finally:
        executor.shutdown()
        node.destroy_node()
        context.try_shutdown()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=50, help="seeds for the offline medians")
    parser.add_argument("--dds-runs", type=int, default=5, help="q_learning runs per mode over DDS")
    parser.add_argument("--baseline-actions", type=int, default=20, help="actions the waiting baseline runs")
    options = parser.parse_args(argv)

    offline = bench_offline(options.seeds)
    for mode, f in offline.items():
        verdict = "met" if f["median_s"] < OFFLINE_TARGET_S else "MISSED"
        print(f"offline {mode:8s}: median {f['median_s'] * 1000:.2f} ms (max {f['max_s'] * 1000:.2f} ms), "
              f"{f['median_episodes']:g} episodes, {f['median_actions']:g} actions over {options.seeds} seeds; "
              f"target < {OFFLINE_TARGET_S * 1000:g} ms {verdict}")

    domain = 100 + os.getpid() % 100
    namespace = f"tbbench{domain}"
    with tempfile.TemporaryDirectory(prefix="bench_q_learning_") as folder:
        simulator = subprocess.Popen(
            [str(BIN / "reward_simulator"), "--ros-args", "-p", f"robot_namespace:={namespace}"],
            env=dict(os.environ, ROS_DOMAIN_ID=str(domain)), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            dds = bench_dds(domain, namespace, options.dds_runs, Path(folder))
            per_action = bench_waiting_baseline(domain, namespace, options.baseline_actions)
        finally:
            simulator.send_signal(signal.SIGINT)
            simulator.wait(timeout=10)

    for mode, f in dds.items():
        verdict = "met" if f["median_actions_per_s"] >= DDS_TARGET_ACTIONS_PER_S else "MISSED"
        print(f"dds {mode:8s}: median {f['median_actions_per_s']:.0f} actions/s, {f['median_s']:.3f} s from the "
              f"first action to convergence ({f['median_episodes']:g} episodes, {f['median_actions']:g} actions), "
              f"{f['median_wall_s']:.2f} s per process run incl. start-up and {f['median_discovery_s']:.2f} s "
              f"discovery, {options.dds_runs} runs; target >= {DDS_TARGET_ACTIONS_PER_S:g} actions/s {verdict}")
    print(f"baseline (waits {BASELINE_WAIT_S} s per action): measured {options.baseline_actions} actions over DDS, "
          f"{per_action:.3f} s per action")
    ratios = {}
    for mode, f in dds.items():
        extrapolated = per_action * f["median_actions"]
        ratios[mode] = {"baseline_extrapolated_s": extrapolated, "ratio": extrapolated / f["median_s"]}
        print(f"baseline {mode:8s}: extrapolated (not run) to the {f['median_actions']:g} actions the DDS runs "
              f"needed: {extrapolated:.1f} s, {ratios[mode]['ratio']:.0f}x the measured {f['median_s']:.3f} s")
    print(json.dumps({"offline": offline, "dds": dds, "baseline_s_per_action": per_action,
                      "baseline": ratios, "seeds": options.seeds, "dds_runs": options.dds_runs,
                      "baseline_actions": options.baseline_actions}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
