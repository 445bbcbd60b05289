"""The ``world_sim`` executable: the embedded simulator as a ROS 2 node.

``world_sim --ros-args -p seed:=3 -p faults:=grasp_slip,lidar_spikes -p real_time_factor:=2.0``
runs until SIGINT or SIGTERM (exit 0), writing the ground truth a last time when
``truth_path`` is set; a bad parameter or configuration exits 2 with a one-line error.
"""
from __future__ import annotations

import signal
import sys
from typing import Optional

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor

from bt_executor.sim.layout import LayoutError
from bt_executor.world_sim_node import WorldSimNode

PROGRAM = "world_sim"
# Wall seconds between checks for a stop request while spinning.
_SPIN_SLICE_S = 0.1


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
    # rclpy installs no signal handlers for a non-default context, and a process
    # started in the background by a shell inherits SIGINT as ignored: both signals
    # get an explicit handler that asks the loop below to stop.
    stop_requested: list[int] = []
    previous = {signum: signal.signal(signum, lambda number, _frame: stop_requested.append(number))
                for signum in (signal.SIGINT, signal.SIGTERM)}
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        while not stop_requested and context.ok():
            executor.spin_once(timeout_sec=_SPIN_SLICE_S)
    finally:
        try:
            node.write_truth()
        except OSError as error:
            print(f"{PROGRAM}: error: the last ground truth was not written: {error}", file=sys.stderr)
        executor.shutdown()
        node.destroy_node()
        context.try_shutdown()
        for signum, handler in previous.items():
            signal.signal(signum, handler)
    return 0


if __name__ == "__main__":
    sys.exit(main())
