"""``bt_operator``'s side of ROS 2: one call of an executor's ``~/answer_operator``."""
from __future__ import annotations

import time

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor

from bt_executor_interfaces.srv import AnswerOperator

from bt_executor.ros.namespace import topic
from bt_executor.ros.ros_startup import init_ros

# How often the wait for the service looks again, wall seconds.
_POLL_S = 0.1


class OperatorServiceMissing(RuntimeError):
    """No executor serves the answer service within the wait (the message names it)."""


def answer_service_name(namespace: str) -> str:
    """The executor's answer service under robot ``namespace``, e.g. ``/tb09/bt_executor/answer_operator``.

    Raises:
        ValueError: ``namespace`` is not a ROS name.
    """
    return topic(namespace, "bt_executor/answer_operator")


def call_answer(program: str, argv: list[str], service: str, answer: str, request_id: int,
                wait_s: float) -> tuple[bool, str]:
    """Sends one answer and returns the executor's ``(accepted, message)``.

    Args:
        program: the executable's name, for rclpy.
        argv: the command line after the program's name (its ``--ros-args`` part, checked
            by the caller, goes to rclpy).
        service: the answer service's full name.
        answer: ``done``, ``skip`` or ``abort``.
        request_id: the request answered; 0 for the open one.
        wait_s: wall seconds to wait for the service and its response.

    Raises:
        OperatorServiceMissing: the service did not answer within ``wait_s``.
        ValueError: rclpy refused the ROS arguments (its error line is printed).
    """
    context = Context()
    if not init_ros(program, argv, context=context):
        raise ValueError("the ROS arguments are not valid")
    node = rclpy.create_node("bt_operator", context=context, start_parameter_services=False)
    try:
        client = node.create_client(AnswerOperator, service)
        deadline = time.monotonic() + wait_s
        if not client.wait_for_service(timeout_sec=wait_s):
            raise OperatorServiceMissing(f"no executor serves {service} (waited {wait_s:g} s): is bt_executor "
                                         f"running in this ROS_DOMAIN_ID, under this --namespace?")
        future = client.call_async(AnswerOperator.Request(answer=answer, request_id=request_id))
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        while not future.done() and time.monotonic() < deadline + _POLL_S:
            executor.spin_once(timeout_sec=_POLL_S)
        if not future.done():
            raise OperatorServiceMissing(f"{service} did not respond within {wait_s:g} s")
        response = future.result()
        return bool(response.accepted), str(response.message)
    finally:
        node.destroy_node()
        context.try_shutdown()
