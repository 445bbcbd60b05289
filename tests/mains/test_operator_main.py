"""bt_operator: a bad command line exits 2 with one line, no traceback; with no
executor to answer it exits 1 saying which service it waited for."""
from __future__ import annotations

import pytest

from bt_executor.harness.mission_over_dds import reserved_domain
from bt_executor.mains import operator_main


@pytest.mark.parametrize("argv, message", [
    ([], "the following arguments are required: command"),
    (["answer"], "the following arguments are required: answer"),
    (["answer", "later"], "argument answer: invalid choice: 'later' (choose from 'done', 'skip', 'abort')"),
    (["answer", "done", "--request", "-1"], "--request must be a request's id (1 up) or 0 for the open one, got -1"),
    (["answer", "done", "--request", "two"], "argument --request: invalid int value: 'two'"),
    (["answer", "done", "--wait", "0"], "--wait must be more than 0 s, got 0"),
    (["answer", "done", "--namespace", "tb 01"], "tb 01"),
    (["answer", "done", "--ros-args", "-p"], "the ROS arguments are not valid"),
])
def test_bad_input_exits_2_with_one_line(argv, message, capsys):
    assert operator_main.main(argv) == 2

    error = capsys.readouterr().err
    assert error.startswith("bt_operator: error: ") and message in error
    assert error.count("\n") == 1 and "Traceback" not in error


@pytest.mark.dds
def test_without_an_executor_it_exits_1_naming_the_service(capsys, monkeypatch):
    with reserved_domain() as domain:
        monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
        assert operator_main.main(["answer", "done", "--wait", "1"]) == 1

    error = capsys.readouterr().err
    assert error == (f"bt_operator: no executor serves /tb{domain:02d}/bt_executor/answer_operator (waited 1 s): is "
                     f"bt_executor running in this ROS_DOMAIN_ID, under this --namespace?\n")
