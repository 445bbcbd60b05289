"""Requests to a person, and their answers, as plain data.

Where the tree would give up on something a person fixes in seconds (a tube lying
fallen, a tube not found after the search, a grasp that keeps slipping), a mission
run with ``operator: ask`` (``mission.yaml``) posts a request on its ``OperatorDesk``
and waits. An answer comes from anywhere (the ROS service, the CLI, a scripted
operator in the harness): ``done`` retries the step, ``skip`` gives up the action,
``abort`` fails the mission. The desk keeps every request and answer for the report,
and takes answers from another thread than the one that ticks the tree.
"""
from __future__ import annotations

import math
import threading
from dataclasses import dataclass
from typing import Callable, Optional

# What mission.yaml's ``operator`` may say: none keeps today's give-ups.
OPERATOR_MODES = ("none", "ask")
ANSWERS = ("done", "skip", "abort")
# What a request is about, each with what the person is asked to do.
KINDS = {
    "fallen": "stand the {colour} tube upright where it lies",
    "not_found": "put the {colour} tube where the robot can see it",
    "slipping": "put the {colour} tube upright in front of the open gripper",
}


class OperatorAnswerError(ValueError):
    """An answer the desk cannot take (nothing open, another request's id, an unknown word)."""


@dataclass(frozen=True)
class OperatorRequest:
    """One request to a person.

    Args:
        request_id: its number, from 1 up within a mission host.
        kind: one of ``KINDS``.
        colour: the tube concerned.
        action: the planned action, e.g. ``"pink to tag 3"``.
        step: the tree's node that asked.
        time: the tree's clock when it asked.
        where: the tube's last sighting, odometry frame (NaN: never seen).
        robot: the robot's pose when it asked (x, y), odometry frame.
    """

    request_id: int
    kind: str
    colour: str
    action: str
    step: str
    time: float
    where: tuple[float, float] = (math.nan, math.nan)
    robot: tuple[float, float] = (math.nan, math.nan)

    @property
    def what(self) -> str:
        """What the person is asked to do, in words."""
        return KINDS[self.kind].format(colour=self.colour)

    @property
    def where_text(self) -> str:
        """Where the tube was last seen, in words."""
        if math.isnan(self.where[0]):
            return f"the {self.colour} tube not seen yet"
        text = f"last seen at x {self.where[0]:.2f}, y {self.where[1]:.2f} m (odom)"
        if not math.isnan(self.robot[0]):
            text += f", {math.dist(self.where, self.robot):.1f} m from the robot"
        return text

    def describe(self) -> str:
        """E.g. ``#1 fallen: stand the pink tube upright where it lies (last seen at ...)``."""
        return f"#{self.request_id} {self.kind}: {self.what} ({self.where_text})"

    def as_dict(self) -> dict:
        """Returns the request as plain JSON-ready values."""
        return {"id": self.request_id, "kind": self.kind, "colour": self.colour, "action": self.action,
                "step": self.step, "time": round(self.time, 3), "what": self.what, "where": self.where_text,
                "answers": list(ANSWERS)}


@dataclass(frozen=True)
class OperatorAnswer:
    """The answer to one request: the word, when (the tree's clock), and who gave it."""

    request_id: int
    answer: str
    time: float
    by: str

    def as_dict(self) -> dict:
        """Returns the answer as plain JSON-ready values."""
        return {"id": self.request_id, "answer": self.answer, "time": round(self.time, 3), "by": self.by}


def check_answer(answer: str) -> str:
    """Returns ``answer`` if it is one of ``ANSWERS``.

    Raises:
        OperatorAnswerError: naming the answers taken.
    """
    if answer not in ANSWERS:
        raise OperatorAnswerError(f"answer must be one of {', '.join(ANSWERS)}, got {answer!r}")
    return answer


class OperatorDesk:
    """The open request (at most one: the robot waits on it) and the history.

    Args:
        clock: the tree's clock, for the time of each answer.
    """

    def __init__(self, clock: Callable[[], float]) -> None:
        self._clock = clock
        self._lock = threading.Lock()
        self._open: Optional[OperatorRequest] = None
        self._answers: dict[int, OperatorAnswer] = {}
        self._requests: list[OperatorRequest] = []

    def post(self, *, kind: str, colour: str, action: str, step: str, where: tuple[float, float],
             robot: tuple[float, float]) -> OperatorRequest:
        """Opens a request and returns it. One already open from the same step is kept (the
        robot waits on it); one from another step is withdrawn first (nobody waits on it)."""
        if kind not in KINDS:
            raise ValueError(f"operator request kind must be one of {', '.join(KINDS)}, got {kind!r}")
        with self._lock:
            if self._open is not None and (self._open.step, self._open.colour) != (step, colour):
                self._withdraw_open()
            if self._open is None:
                self._open = OperatorRequest(request_id=len(self._requests) + 1, kind=kind, colour=colour,
                                             action=action, step=step, time=self._clock(), where=where,
                                             robot=robot)
                self._requests.append(self._open)
            return self._open

    def answer(self, answer: str, request_id: int = 0, by: str = "operator") -> OperatorAnswer:
        """Answers the open request.

        Args:
            answer: ``done``, ``skip`` or ``abort``.
            request_id: the request answered; 0 for the open one.
            by: who answered (``service``, ``scripted``), for the report.

        Raises:
            OperatorAnswerError: a bad word, nothing open, or ``request_id`` not the open one.
        """
        check_answer(answer)
        with self._lock:
            if self._open is None:
                raise OperatorAnswerError("no operator request is open")
            if request_id not in (0, self._open.request_id):
                raise OperatorAnswerError(f"request {request_id} is not the open one "
                                          f"(#{self._open.request_id})")
            record = OperatorAnswer(request_id=self._open.request_id, answer=answer, time=self._clock(), by=by)
            self._answers[record.request_id] = record
            self._open = None
            return record

    def withdraw_unless_for(self, action: Optional[str]) -> None:
        """Closes the open request unanswered unless it belongs to ``action`` (the tree
        moved on: the action gave up, timed out or ended, or the mission did); recorded
        as ``withdrawn`` by the tree."""
        with self._lock:
            if self._open is not None and self._open.action != action:
                self._withdraw_open()

    def _withdraw_open(self) -> None:
        self._answers[self._open.request_id] = OperatorAnswer(request_id=self._open.request_id, answer="withdrawn",
                                                              time=self._clock(), by="tree")
        self._open = None

    @property
    def open_request(self) -> Optional[OperatorRequest]:
        """The request waiting for an answer, if any."""
        with self._lock:
            return self._open

    def answer_to(self, request_id: int) -> Optional[str]:
        """The answer given to ``request_id``, or ``None`` while it is open."""
        with self._lock:
            record = self._answers.get(request_id)
        return None if record is None else record.answer

    def history(self) -> list[dict]:
        """Every request so far with its answer (``None`` while open), oldest first."""
        with self._lock:
            return [{**request.as_dict(),
                     "answer": None if request.request_id not in self._answers
                     else self._answers[request.request_id].as_dict()}
                    for request in self._requests]
