"""Prints how long arm and gripper planning and sampling take, and the planned durations.

Run: .venv/bin/python bench/bench_motion.py
"""
from __future__ import annotations

import statistics
import time
from collections.abc import Callable

from bt_executor.motion.arm_config import load_arm_config
from bt_executor.motion.arm_trajectory import JointKinematicState, plan_arm_motion, replan_arm_motion
from bt_executor.motion.base_velocity import BaseVelocityShaper, load_base_limits
from bt_executor.motion.gripper_motion import plan_gripper_motion

REPEATS = 200


def median_microseconds(job: Callable[[], object], repeats: int = REPEATS) -> float:
    """Returns the median wall time of ``job`` in microseconds."""
    times = []
    for _ in range(repeats):
        began = time.perf_counter()
        job()
        times.append(time.perf_counter() - began)
    return statistics.median(times) * 1e6


def main() -> int:
    config = load_arm_config()
    sequence = ("stow", "pre_grasp", "grasp", "lift", "carry", "place", "stow")
    print(f"{'motion':24} {'duration s':>10} {'points':>7} {'plan us':>9} {'sample us':>10}")
    for origin, target in zip(sequence, sequence[1:]):
        start = JointKinematicState.at_rest(config.pose(origin))
        motion = plan_arm_motion(config, start, config.pose(target))
        plan_us = median_microseconds(lambda: plan_arm_motion(config, start, config.pose(target)))
        sample_us = median_microseconds(motion.to_joint_trajectory)
        points = len(motion.to_joint_trajectory().points)
        print(f"{origin + ' -> ' + target:24} {motion.duration:10.3f} {points:7d} {plan_us:9.1f} {sample_us:10.1f}")

    interrupted = plan_arm_motion(config, JointKinematicState.at_rest(config.pose("stow")), config.pose("carry"))
    replan_us = median_microseconds(lambda: replan_arm_motion(config, interrupted, interrupted.duration / 2, config.pose("stow")))
    print(f"replan stow->carry at half-way to stow: {replan_us:.1f} us")

    gripper = config.gripper
    closing = plan_gripper_motion(config, gripper.open, gripper.close)
    gripper_us = median_microseconds(lambda: plan_gripper_motion(config, gripper.open, gripper.close))
    print(f"gripper open -> close: {closing.duration:.3f} s, plan {gripper_us:.1f} us")

    shaper = BaseVelocityShaper(load_base_limits())
    shape_us = median_microseconds(lambda: shaper.shape(0.2, 0.5, 0.05), repeats=2000)
    print(f"base shape call: {shape_us:.2f} us")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
