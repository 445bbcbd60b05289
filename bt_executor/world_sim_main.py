"""The ``world_sim`` executable: the embedded simulator as a ROS 2 node.

``world_sim --ros-args -p seed:=3 -p faults:=grasp_slip,lidar_spikes -p real_time_factor:=2.0``
runs until SIGINT or SIGTERM (exit 0), writing the ground truth a last time when
``truth_path`` is set; a bad parameter or configuration exits 2 with a one-line error.
"""
from __future__ import annotations

import sys
from typing import Optional

from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor

from bt_executor.ros_startup import init_ros, stop_signals_to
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
    if not init_ros(PROGRAM, argv, context):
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
    with stop_signals_to(lambda number, _frame: stop_requested.append(number)):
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
    return 0


if __name__ == "__main__":
    sys.exit(main())
