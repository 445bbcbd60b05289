"""The ExecuteMission action as built into the venv: its error codes and their documented table."""
from __future__ import annotations

import re
from pathlib import Path

from bt_executor_interfaces.action import ExecuteMission

REPO = Path(__file__).resolve().parents[2]
ACTION = REPO / "interfaces" / "bt_executor_interfaces" / "action" / "ExecuteMission.action"


def declared_error_codes() -> dict[str, int]:
    """The result's ``uint16 NAME=value`` constants, as the .action file declares them."""
    _goal, result, _feedback = ACTION.read_text().split("\n---\n")
    return {name: int(value) for name, value in re.findall(r"^uint16 ([A-Z_]+)=(\d+)$", result, re.MULTILINE)}


def test_the_built_result_type_carries_every_declared_error_code():
    codes = declared_error_codes()
    assert codes["NONE"] == 0 and len(set(codes.values())) == len(codes) >= 8
    assert {name: getattr(ExecuteMission.Result, name) for name in codes} == codes


def test_the_readme_table_lists_the_same_error_codes():
    rows = re.findall(r"^\| (\d+) \| `([A-Z_]+)` \|", (REPO / "README.md").read_text(), re.MULTILINE)
    assert {name: int(value) for value, name in rows} == declared_error_codes()


def test_the_feedback_action_states_name_the_states_of_the_live_view():
    feedback = ExecuteMission.Feedback
    assert (feedback.ACTION_PENDING, feedback.ACTION_RUNNING, feedback.ACTION_DONE, feedback.ACTION_ABANDONED) \
        == (0, 1, 2, 3)
