"""Start-up steps the ROS 2 executables share: rclpy initialised from the command line,
with a one-line error for bad ROS arguments, and SIGINT and SIGTERM routed to the
program's own loop while it runs."""
from __future__ import annotations

import contextlib
import signal
import sys
from collections.abc import Callable, Iterator
from types import FrameType
from typing import Optional

import rclpy
from rclpy.context import Context
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import remove_ros_args

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def init_ros(program: str, argv: list[str], context: Optional[Context] = None,
             signal_handler_options: Optional[SignalHandlerOptions] = None) -> bool:
    """Initialises rclpy with the program's arguments, or prints why the ROS arguments are not valid.

    Args:
        program: the executable's name, passed to rclpy as ``argv[0]`` and starting the error line.
        argv: the arguments after the program name.
        context: the context to initialise (default: rclpy's default context).
        signal_handler_options: which of rclpy's signal handlers to install (default: rclpy's
            choice for ``context``).

    Returns:
        True when rclpy is initialised, False when the error line went to stderr instead.
    """
    try:
        rclpy.init(args=[program, *argv], context=context, signal_handler_options=signal_handler_options)
    except RuntimeError as error:
        print(f"{program}: error: {_ros_arguments_problem(error)}", file=sys.stderr)
        return False
    return True


def non_ros_arguments(program: str, argv: list[str]) -> list[str]:
    """The program's own arguments: ``argv`` without its ``--ros-args ... --`` parts.

    Raises:
        ValueError: the ROS arguments do not parse; the message says why.
    """
    try:
        return remove_ros_args([program, *argv])[1:]
    except RuntimeError as error:
        raise ValueError(_ros_arguments_problem(error)) from None


def _ros_arguments_problem(error: RuntimeError) -> str:
    """rcl's complaint about the ROS arguments, without the source location it appends after ", at "."""
    reason = str(error).split(", at ")[0].removeprefix("Failed to parse ROS arguments: ")
    return f"the ROS arguments are not valid: {reason}"


@contextlib.contextmanager
def stop_signals_to(handler: Callable[[int, Optional[FrameType]], None]) -> Iterator[None]:
    """Routes SIGINT and SIGTERM to ``handler`` inside the ``with`` block, then restores the handlers before it.

    Args:
        handler: called with the signal number and the interrupted frame.

    Yields:
        Nothing; the block runs with ``handler`` installed.
    """
    previous = {signum: signal.signal(signum, handler) for signum in STOP_SIGNALS}
    try:
        yield
    finally:
        for signum, earlier in previous.items():
            signal.signal(signum, earlier)


@contextlib.contextmanager
def destroyed_if_refused(node: Node) -> Iterator[None]:
    """Destroys ``node`` when its own set-up raises (a refused parameter, say): a node
    left half built until its context shuts down once hung ``Context.try_shutdown``
    in a busy loop."""
    try:
        yield
    except BaseException:
        node.destroy_node()
        raise
