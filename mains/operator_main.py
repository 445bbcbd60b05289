"""``bt_operator``: answer the executor's operator request from a terminal.

Usage: bt_operator answer <done|skip|abort> [--request ID] [--namespace NS] [--wait S] [--ros-args ...]

``done``: the person fixed it and the robot tries the step again; ``skip``: the robot
gives the action up and goes on with the rest; ``abort``: the mission fails
(``OPERATOR_ABORTED``). ``--request`` names the request answered (the ``id`` of
``/<ns>/bt_executor/operator_request``), so an answer meant for an earlier request is
refused rather than taken for a newer one; without it the open one is answered.
``--namespace`` is the robot's (default ``tbNN`` from ``ROS_DOMAIN_ID``, else tb10).

Exit codes: 0 the answer was taken, 1 the executor refused it (nothing open, another
request's id) or did not answer within ``--wait`` seconds, 2 bad input.
"""
from __future__ import annotations

import argparse
import sys
from typing import NoReturn, Optional

from bt_executor.mains.exit_status import EXIT_FAILED, exit_with
from bt_executor.mission.operator_requests import ANSWERS
from bt_executor.ros.namespace import default_robot_namespace
from bt_executor.ros.operator_client import OperatorServiceMissing, answer_service_name, call_answer
from bt_executor.ros.ros_startup import non_ros_arguments

PROGRAM = "bt_operator"


class BadInput(Exception):
    """A bad command line; the message says what."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise BadInput(message)


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog=PROGRAM, description="Answer the bt_executor's operator request.")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    answer = commands.add_parser("answer", help="answer the open request")
    answer.add_argument("answer", choices=ANSWERS, help="done: retry the step; skip: skip the action; abort: fail "
                                                         "the mission")
    answer.add_argument("--request", type=int, default=0, metavar="ID",
                        help="the request answered (default: the open one)")
    answer.add_argument("--namespace", default=None, help="the robot namespace (default tbNN from ROS_DOMAIN_ID)")
    answer.add_argument("--wait", type=float, default=10.0, metavar="S",
                        help="seconds to wait for the executor (default 10)")
    return parser


def main(argv: Optional[list[str]] = None) -> int:
    """Sends one answer.

    Args:
        argv: the arguments after the program name (default: ``sys.argv[1:]``).

    Returns:
        The exit code.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = _parser().parse_args(non_ros_arguments(PROGRAM, argv))
        if args.request < 0:
            raise BadInput(f"--request must be a request's id (1 up) or 0 for the open one, got {args.request}")
        if not args.wait > 0:
            raise BadInput(f"--wait must be more than 0 s, got {args.wait:g}")
        service = answer_service_name(args.namespace if args.namespace is not None else default_robot_namespace())
    except (BadInput, ValueError) as error:
        return exit_with(f"{PROGRAM}: error: {error}")
    try:
        accepted, message = call_answer(PROGRAM, argv, service, args.answer, args.request, args.wait)
    except ValueError:
        return 2  # rclpy's refusal of the ROS arguments is printed already
    except OperatorServiceMissing as error:
        return exit_with(f"{PROGRAM}: {error}", EXIT_FAILED)
    if not accepted:
        return exit_with(f"{PROGRAM}: refused: {message}", EXIT_FAILED)
    print(f"{PROGRAM}: {message}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
