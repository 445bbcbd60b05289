"""Benchmarks of the mission tree (issue 7).

Prints, over whole missions in the in-process simulator:
- the cost of one tick of the full mission tree, median and 95th percentile in
  microseconds, with and without the perception it runs on new camera frames
  (target: under 1 ms per tick without perception);
- the sim-seconds per wall-second of the missions, as ``mission_sim`` runs them
  (world steps, perception and tree; target at least 20).

Usage: .venv/bin/python bench/bench_tree.py [--seeds N]
"""
from __future__ import annotations

import argparse
import statistics
import time

import cv2
import py_trees

from bt_executor.behaviours.data_gathering import DetectObjects
from bt_executor.harness.mission_runner import run_mission
from bt_executor.mission.parameters import load_parameters
from bt_executor.qtable.policy import Policy
from bt_executor.qtable.training import train_offline
from bt_executor.sim.robot_adapter import SimRobot
from bt_executor.sim.world import SimWorld
from bt_executor.trees.mission_host import MissionHost


def tick_costs(seed: int, q_matrix, parameters) -> tuple[list[float], list[float]]:
    """Ticks one mission to its end; returns per tick the tree's wall time and the
    part of it spent in perception, seconds."""
    world = SimWorld(seed=seed)
    policy = Policy(q_matrix)
    host = MissionHost(name="bench_tree", parameters=parameters, policy=policy, steps=policy.plan(),
                       robot=SimRobot(world), clock=lambda: world.time)
    root = host.root
    detect = next(node for node in root.iterate() if isinstance(node, DetectObjects))
    perception = [0.0]
    update = detect.update

    def timed_update():
        started = time.perf_counter()
        status = update()
        perception[0] += time.perf_counter() - started
        return status

    detect.update = timed_update
    ticks, perceiving = [], []
    while not host.done:
        world.step(parameters.mission.tick_period)
        perception[0] = 0.0
        started = time.perf_counter()
        host.tick()
        ticks.append(time.perf_counter() - started)
        perceiving.append(perception[0])
    host.stop_robot()
    return ticks, perceiving


def _percentile(values: list[float], fraction: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(fraction * len(ordered)))]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=3, help="missions per figure (seeds 0..N-1)")
    args = parser.parse_args()
    parameters = load_parameters()
    q_matrix = train_offline().q

    all_ticks, without_perception = [], []
    for seed in range(args.seeds):
        ticks, perceiving = tick_costs(seed, q_matrix, parameters)
        all_ticks += ticks
        without_perception += [tick - seen for tick, seen in zip(ticks, perceiving)]
    print(f"OpenCV {cv2.__version__}, py_trees {py_trees.version.__version__}")
    print(f"mission tree tick, {len(all_ticks)} ticks over {args.seeds} missions:")
    print(f"  without perception: median {statistics.median(without_perception) * 1e6:.0f} us, "
          f"p95 {_percentile(without_perception, 0.95) * 1e6:.0f} us (target < 1000 us)")
    print(f"  with perception:    median {statistics.median(all_ticks) * 1e6:.0f} us, "
          f"p95 {_percentile(all_ticks, 0.95) * 1e6:.0f} us")

    sim_seconds = wall_seconds = 0.0
    for seed in range(args.seeds):
        report = run_mission(seed, q_matrix).report
        sim_seconds += report.sim_seconds
        wall_seconds += report.wall_seconds
        print(f"  mission seed {seed}: {'success' if report.success else 'FAILED'}, {report.sim_seconds:.1f} sim s "
              f"in {report.wall_seconds:.2f} wall s ({report.sim_seconds / report.wall_seconds:.1f}x)")
    print(f"mission_sim: {sim_seconds / wall_seconds:.1f} sim-seconds per wall-second over {args.seeds} missions "
          f"(target >= 20)")


if __name__ == "__main__":
    main()
