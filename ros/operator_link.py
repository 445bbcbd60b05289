"""The executor's operator requests over ROS 2: a latched topic and an answer service.

``~/operator_request`` (``bt_executor_interfaces/msg/OperatorRequest``, reliable,
transient local, depth 1, as ``~/tree``) carries the open request, and a message
with ``pending`` false once it is answered, so a person's tool that starts late
still sees what the robot waits for. ``~/answer_operator``
(``bt_executor_interfaces/srv/AnswerOperator``) takes ``done``, ``skip`` or
``abort`` for it (``bt_operator answer`` calls it). The service's callback runs on
the node's one thread, between ticks, and only records the answer on the mission
host's desk: the tree acts on it at its next tick.
"""
from __future__ import annotations

import math
from typing import Callable, Optional

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from bt_executor_interfaces.msg import OperatorRequest
from bt_executor_interfaces.srv import AnswerOperator

from bt_executor.mission.operator_requests import ANSWERS, OperatorAnswerError, OperatorDesk
from bt_executor.mission.operator_requests import OperatorRequest as Request

REQUEST_TOPIC = "~/operator_request"
ANSWER_SERVICE = "~/answer_operator"
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def request_message(request: Optional[Request], last_id: int) -> OperatorRequest:
    """The topic's message for the open ``request``; with none, ``pending`` false and ``last_id``."""
    if request is None:
        return OperatorRequest(id=last_id, pending=False, x=math.nan, y=math.nan, answers=list(ANSWERS))
    return OperatorRequest(id=request.request_id, pending=True, kind=request.kind, what=request.what,
                           where=request.where_text, x=float(request.where[0]), y=float(request.where[1]),
                           action=request.action, step=request.step, answers=list(ANSWERS))


class OperatorLink:
    """Publishes the open request of the running mission's desk and serves answers to it.

    Args:
        node: the executor node.
        desk: returns the running mission's desk (``None`` without a mission or with
            ``operator: none``).
        on_answer: called with each answer taken, for the node's log.
    """

    def __init__(self, node: Node, desk: Callable[[], Optional[OperatorDesk]],
                 on_answer: Callable[[str], None]) -> None:
        self._desk = desk
        self._on_answer = on_answer
        self._publisher = node.create_publisher(OperatorRequest, REQUEST_TOPIC, LATCHED)
        self._service = node.create_service(AnswerOperator, ANSWER_SERVICE, self._answer)
        # (the desk, the request's id, open?) last published: a new mission's desk counts from 1 again.
        self._published: Optional[tuple[OperatorDesk, int, bool]] = None

    def after_tick(self) -> None:
        """Publishes the open request, or its end, when either changed since the last tick."""
        desk = self._desk()
        if desk is None:
            return
        request = desk.open_request
        history = desk.history()
        last_id = history[-1]["id"] if history else 0
        key = (desk, request.request_id if request is not None else last_id, request is not None)
        if key != self._published and (request is not None or last_id):
            self._published = key
            self._publisher.publish(request_message(request, last_id))

    def _answer(self, call: AnswerOperator.Request, response: AnswerOperator.Response) -> AnswerOperator.Response:
        desk = self._desk()
        if desk is None:
            response.accepted, response.message = False, "no mission asks: the executor runs with operator: none, or none runs"
            return response
        try:
            record = desk.answer(call.answer, int(call.request_id), by="service")
        except OperatorAnswerError as error:
            response.accepted, response.message = False, str(error)
            return response
        response.accepted, response.message = True, f"request #{record.request_id} answered {record.answer}"
        self._on_answer(response.message)
        self.after_tick()
        return response
