"""MissionRecords: the read-only view of what the mission tree recorded."""
import py_trees
import pytest

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.safety import SafetyTrip
from bt_executor.mission.mission_state import RecoveryRecord
from bt_executor.trees.mission_records import MissionRecords


@pytest.fixture
def tree_side() -> py_trees.blackboard.Client:
    """A client that writes the records as the mission tree's leaves do."""
    client = py_trees.blackboard.Client(name="mission tree")
    for key in MissionRecords.KEYS:
        client.register_key(key=key, access=py_trees.common.Access.WRITE)
    return client


def test_before_the_tree_has_written_anything_there_are_no_records():
    records = MissionRecords(name="reader")
    assert records.recoveries() == ()
    assert records.safety_trips() == ()
    assert records.last_failure() is None
    assert records.as_report() == []


def test_the_report_merges_recoveries_and_safety_trips_by_time(tree_side):
    records = MissionRecords(name="reader")
    tree_side.set(keys.RECOVERIES, (RecoveryRecord("re-grasp", "Grasp pink", 12.0, "tube slipped"),
                                    RecoveryRecord("re-plan", "Mission", 40.25, "green moved")))
    tree_side.set(keys.SAFETY_TRIPS, (SafetyTrip(30.1234, "obstacle at 0.12 m"),))
    assert records.as_report() == [
        {"kind": "re-grasp", "step": "Grasp pink", "time": 12.0, "cause": "tube slipped"},
        {"kind": "safety stop", "step": "Safety guard", "time": 30.123, "cause": "obstacle at 0.12 m"},
        {"kind": "re-plan", "step": "Mission", "time": 40.25, "cause": "green moved"},
    ]


def test_the_records_are_read_live_not_copied_when_the_view_is_made(tree_side):
    records = MissionRecords(name="reader")
    tree_side.set(keys.LAST_FAILURE, "Approach tag 2: lost sight of tag 2 for 3.0 s")
    assert records.last_failure() == "Approach tag 2: lost sight of tag 2 for 3.0 s"
    tree_side.set(keys.SAFETY_TRIPS, (SafetyTrip(1.0, "camera silent for 1.2 s"),))
    assert [trip.reason for trip in records.safety_trips()] == ["camera silent for 1.2 s"]


def test_the_view_cannot_write():
    records = MissionRecords(name="reader")
    with pytest.raises(AttributeError):
        records._client.set(keys.LAST_FAILURE, "forged")
