"""Benchmarks of the embedded simulator (issue 4).

Prints camera frames rendered per second at 250x250 (render + JPEG; target >= 200),
lidar scans per second, and the real-time factor of whole world steps (camera, lidar,
odometry, joint states and physics at their rates; target >= 20).

Usage: .venv/bin/python bench/bench_sim.py [--frames N] [--sim-seconds S] [--seed K]
"""
from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np

from bt_executor.robot.types import ARM_JOINTS, JointTrajectory, TrajectoryPoint
from bt_executor.sim.camera import CameraRenderer
from bt_executor.sim.faults import FaultSet
from bt_executor.sim.lidar import LidarScanner
from bt_executor.sim.tubes import Tube
from bt_executor.sim.world import SimWorld


def _random_poses(world: SimWorld, count: int, rng: np.random.Generator) -> list[tuple[float, float, float]]:
    poses = []
    while len(poses) < count:
        pose = (float(rng.uniform(-1.2, 1.2)), float(rng.uniform(-1.2, 1.2)), float(rng.uniform(-math.pi, math.pi)))
        try:
            world.set_robot_pose(*pose)
        except ValueError:
            continue
        poses.append(pose)
    return poses


def _tubes(world: SimWorld) -> list[Tube]:
    return [Tube(name, x, y) for name, (x, y) in world.layout.tube_starts.items()]


def bench_camera(seed: int, frames: int) -> float:
    """Frames per second of render + JPEG encode from varied poses."""
    world = SimWorld(seed=seed)
    poses = _random_poses(world, frames, np.random.default_rng(seed))
    renderer = CameraRenderer(world.config, world.layout, np.random.default_rng(seed))
    tubes = _tubes(world)
    renderer.encode_jpeg(renderer.render(poses[0], tubes))
    start = time.perf_counter()
    for pose in poses:
        renderer.encode_jpeg(renderer.render(pose, tubes))
    return frames / (time.perf_counter() - start)


def bench_lidar(seed: int, scans: int) -> float:
    """Scans per second from varied poses."""
    world = SimWorld(seed=seed)
    poses = _random_poses(world, scans, np.random.default_rng(seed + 1))
    lidar = LidarScanner(world.config, world.layout, np.random.default_rng(seed))
    tubes = _tubes(world)
    start = time.perf_counter()
    for index, pose in enumerate(poses):
        lidar.scan(pose, tubes, float(index))
    return scans / (time.perf_counter() - start)


def bench_world(seed: int, sim_seconds: float, faults: str) -> tuple[float, int]:
    """Real-time factor of whole world steps while the robot drives about and the arm moves,
    stepped in 0.05 s ticks as a behaviour tree at 20 Hz would."""
    world = SimWorld(seed=seed, faults=FaultSet.parse(faults))
    poses = world.config.arm.limits.poses
    tick = 0.05
    ticks = int(round(sim_seconds / tick))
    start = time.perf_counter()
    for index in range(ticks):
        phase = (index // 40) % 4
        world.command_velocity(0.2 if phase != 3 else -0.1, 0.8 if phase in (1, 2) else 0.0)
        if index % 100 == 0:
            pose = poses["pre_grasp"] if (index // 100) % 2 else poses["stow"]
            world.command_arm(JointTrajectory(ARM_JOINTS, (TrajectoryPoint(2.0, tuple(pose), (), ()),)))
        world.step(tick)
    elapsed = time.perf_counter() - start
    return world.time / elapsed, world.frames_rendered


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=500)
    parser.add_argument("--sim-seconds", type=float, default=60.0)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    fps = bench_camera(args.seed, args.frames)
    print(f"camera: {fps:.0f} frames/s rendered + JPEG at 250x250 over {args.frames} frames (target >= 200)")
    scans = bench_lidar(args.seed, args.frames)
    print(f"lidar: {scans:.0f} scans/s over {args.frames} scans")
    for faults in ("none", "all"):
        factor, frames = bench_world(args.seed, args.sim_seconds, faults)
        print(f"world (faults {faults}): {factor:.1f}x real time over {args.sim_seconds:g} sim s "
              f"({frames} camera frames) (target >= 20)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
