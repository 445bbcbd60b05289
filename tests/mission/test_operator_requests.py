"""The operator desk: one open request, answers checked, every request and answer kept."""
from __future__ import annotations

import math

import pytest

from bt_executor.mission.operator_requests import OperatorAnswerError, OperatorDesk


class _Clock:
    def __init__(self) -> None:
        self.now = 10.0

    def __call__(self) -> float:
        return self.now


def _desk() -> tuple[OperatorDesk, _Clock]:
    clock = _Clock()
    return OperatorDesk(clock), clock


def _post(desk: OperatorDesk, kind: str = "fallen"):
    return desk.post(kind=kind, colour="pink", action="pink to tag 3", step="Ask to stand the pink tube up",
                     where=(1.2, -0.4), robot=(0.4, 0.2))


def test_a_request_says_what_where_and_which_answers():
    desk, _ = _desk()

    request = _post(desk)

    assert request.request_id == 1 and desk.open_request == request
    assert request.describe() == ("#1 fallen: stand the pink tube upright where it lies "
                                  "(last seen at x 1.20, y -0.40 m (odom), 1.0 m from the robot)")
    assert request.as_dict()["answers"] == ["done", "skip", "abort"]


def test_a_tube_never_seen_says_so():
    desk, _ = _desk()

    request = desk.post(kind="not_found", colour="blue", action="blue to tag 1", step="Ask",
                        where=(math.nan, math.nan), robot=(0.0, 0.0))

    assert request.where_text == "the blue tube not seen yet"


def test_a_second_post_while_one_is_open_keeps_the_open_one():
    desk, _ = _desk()
    first = _post(desk)

    assert _post(desk, kind="slipping") is first
    assert len(desk.history()) == 1


def test_an_answer_closes_the_request_and_is_kept_with_its_time_and_source():
    desk, clock = _desk()
    request = _post(desk)
    clock.now = 17.5

    desk.answer("done", by="scripted")

    assert desk.open_request is None and desk.answer_to(request.request_id) == "done"
    assert desk.history() == [{**request.as_dict(),
                               "answer": {"id": 1, "answer": "done", "time": 17.5, "by": "scripted"}}]
    assert _post(desk).request_id == 2


@pytest.mark.parametrize(("answer", "request_id", "message"), [
    ("later", 0, "answer must be one of done, skip, abort, got 'later'"),
    ("done", 7, "request 7 is not the open one (#1)"),
])
def test_a_bad_answer_is_refused_and_leaves_the_request_open(answer, request_id, message):
    desk, _ = _desk()
    _post(desk)

    with pytest.raises(OperatorAnswerError, match=message.replace("(", r"\(").replace(")", r"\)")):
        desk.answer(answer, request_id)
    assert desk.open_request is not None


def test_an_answer_with_nothing_open_is_refused():
    desk, _ = _desk()

    with pytest.raises(OperatorAnswerError, match="no operator request is open"):
        desk.answer("done")


def test_an_unknown_kind_is_refused():
    desk, _ = _desk()

    with pytest.raises(ValueError, match="kind must be one of fallen, not_found, slipping"):
        _post(desk, kind="lost")


def test_a_request_is_withdrawn_once_its_action_is_no_longer_the_one_under_way():
    desk, clock = _desk()
    request = _post(desk)
    desk.withdraw_unless_for("pink to tag 3")
    assert desk.open_request is request
    clock.now = 12.0

    desk.withdraw_unless_for("green to tag 1")

    assert desk.open_request is None
    assert desk.history()[0]["answer"] == {"id": 1, "answer": "withdrawn", "time": 12.0, "by": "tree"}
    assert _post(desk).request_id == 2


def test_a_request_from_another_step_replaces_the_open_one():
    desk, _ = _desk()
    _post(desk)

    second = desk.post(kind="slipping", colour="pink", action="pink to tag 3", step="Ask again",
                       where=(0.0, 0.0), robot=(0.0, 0.0))

    assert second.request_id == 2 and desk.open_request is second
    assert desk.history()[0]["answer"]["answer"] == "withdrawn"
