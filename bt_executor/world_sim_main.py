"""The ``world_sim`` executable: the embedded simulator as a ROS 2 node.

``world_sim --ros-args -p seed:=3 -p faults:=grasp_slip,lidar_spikes -p real_time_factor:=2.0``
runs until interrupted (exit 0); a bad parameter or configuration exits 2 with a one-line error.
"""
from __future__ import annotations

import sys
from typing import Optional

import rclpy
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

from bt_executor.sim.layout import LayoutError
from bt_executor.world_sim_node import WorldSimNode

PROGRAM = "world_sim"


def main(argv: Optional[list[str]] = None) -> int:
    """Runs the node.

    Args:
        argv: the arguments after the program name, ``--ros-args ...`` (default: ``sys.argv[1:]``).

    Returns:
        The exit code.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    context = Context()
    try:
        rclpy.init(args=[PROGRAM, *argv], context=context)
    except RuntimeError as error:
        print(f"{PROGRAM}: error: the ROS arguments are not valid: {str(error).split(', at ')[0]}", file=sys.stderr)
        return 2
    try:
        node = WorldSimNode(context=context)
    except (ValueError, LayoutError) as error:
        context.try_shutdown()
        print(f"{PROGRAM}: error: {error}", file=sys.stderr)
        return 2
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown()
        node.destroy_node()
        context.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
