"""The ``reward_simulator`` executable: the course-compatible reward simulator node.

Runs until interrupted (exit 0); a bad parameter exits 2 with a one-line error.
"""
from __future__ import annotations

import sys
from typing import Optional

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

from bt_executor.reward_simulator_node import RewardSimulatorNode
from bt_executor.ros_startup import init_ros

PROGRAM = "reward_simulator"


def main(argv: Optional[list[str]] = None) -> int:
    """Runs the node.

    Args:
        argv: the arguments after the program name, ``--ros-args ...`` (default: ``sys.argv[1:]``).

    Returns:
        The exit code.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    if not init_ros(PROGRAM, argv):
        return 2
    try:
        node = RewardSimulatorNode()
    except ValueError as error:
        rclpy.try_shutdown()
        print(f"{PROGRAM}: error: {error}", file=sys.stderr)
        return 2
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
