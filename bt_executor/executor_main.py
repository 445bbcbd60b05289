"""``bt_executor``: run the mission tree on a robot over ROS 2.

Usage: bt_executor [--ros-args -p q_matrix_path:=q_matrix.txt -p robot_namespace:=tb09 ...]

Exit codes: 0 the mission succeeded, 1 it failed or was interrupted (the reason is
logged and printed), 2 it could not start (bad ROS arguments, Q-matrix or parameter
file). On every way out the robot is stopped first: zero velocity published, arm
sent to stow.
"""
from __future__ import annotations

import signal
import sys
import time
from typing import Optional

from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions

from bt_executor.executor_node import EXIT_BAD_INPUT, EXIT_MISSION_FAILED, ExecutorNode, ExecutorStartError
from bt_executor.ros_startup import init_ros, stop_signals_to

PROGRAM = "bt_executor"
# Wall seconds spent spinning after a failure or an interruption so the zero
# velocity and the stow trajectory leave the process before it exits.
_FLUSH_S = 0.3
# Wall seconds between checks for a signal while spinning.
_SPIN_SLICE_S = 0.05


def main(argv: Optional[list[str]] = None) -> int:
    """Runs one mission.

    Args:
        argv: the arguments after the program name (default: ``sys.argv[1:]``).

    Returns:
        The exit code.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    context = Context()
    if not init_ros(PROGRAM, argv, context, SignalHandlerOptions.NO):
        return EXIT_BAD_INPUT
    try:
        node = ExecutorNode(context=context)
    except ExecutorStartError as error:
        print(f"{PROGRAM}: error: {error}", file=sys.stderr)
        context.try_shutdown()
        return EXIT_BAD_INPUT

    # The handler only records the request: the tree is stopped from the loop below,
    # never from inside whatever callback the signal interrupted.
    def on_signal(signum: int, _frame) -> None:
        node.request_stop(f"interrupted by {signal.Signals(signum).name}")

    with stop_signals_to(on_signal):
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        try:
            while not node.finished:
                executor.spin_once(timeout_sec=_SPIN_SLICE_S)
                if node.stop_request is not None:
                    node.finish(EXIT_MISSION_FAILED, node.stop_request)
            _settle(executor, node.stow_settle_s if node.exit_code == 0 else _FLUSH_S)
        except Exception as error:  # the robot must stop whatever went wrong
            node.finish(EXIT_MISSION_FAILED, f"{type(error).__name__}: {error}")
            _settle(executor, _FLUSH_S)
        finally:
            code, reason = node.exit_code, node.reason
            executor.shutdown()
            node.destroy_node()
            context.try_shutdown()
    if reason:
        print(f"{PROGRAM}: mission failed: {reason}", file=sys.stderr)
    return code


def _settle(executor: SingleThreadedExecutor, seconds: float) -> None:
    """Spins for ``seconds`` of wall time so outgoing messages are delivered."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        executor.spin_once(timeout_sec=_SPIN_SLICE_S)


if __name__ == "__main__":
    sys.exit(main())
