"""What the mission tree recorded, read back by whoever runs the tree: the recoveries
it used, the safety guard's trips and why it last gave up.

The ROS node logs and reports these while the tree runs; mission_sim reports them
when the mission ends. Both read them through this one read-only view.
"""
from __future__ import annotations

import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.safety import SafetyTrip
from bt_executor.mission.mission_state import RecoveryRecord


class MissionRecords:
    """A read-only blackboard client over the mission's records.

    Args:
        name: the client's name, as py_trees' blackboard activity shows it.
    """

    KEYS = (keys.RECOVERIES, keys.SAFETY_TRIPS, keys.LAST_FAILURE, keys.OPERATOR_ABORT)

    def __init__(self, name: str) -> None:
        self._client = py_trees.blackboard.Client(name=name)
        for key in self.KEYS:
            self._client.register_key(key=key, access=py_trees.common.Access.READ)

    def recoveries(self) -> tuple[RecoveryRecord, ...]:
        """Returns the recoveries used so far, oldest first (none before the tree has run)."""
        return tuple(keys.read_or_none(self._client, keys.RECOVERIES) or ())

    def safety_trips(self) -> tuple[SafetyTrip, ...]:
        """Returns the safety guard's trips so far, oldest first."""
        return tuple(keys.read_or_none(self._client, keys.SAFETY_TRIPS) or ())

    def as_report(self) -> list[dict]:
        """Returns the recoveries and the safety trips (as kind "safety stop") as
        JSON-ready records, by time."""
        entries = [record.as_dict() for record in self.recoveries()]
        entries += [{"kind": "safety stop", "step": "Safety guard", "time": round(trip.time, 3), "cause": trip.reason}
                    for trip in self.safety_trips()]
        entries.sort(key=lambda entry: entry["time"])
        return entries

    def last_failure(self) -> str | None:
        """Returns why the tree last gave up, or None when it has not."""
        return keys.read_or_none(self._client, keys.LAST_FAILURE)

    def operator_abort(self) -> str | None:
        """Returns why an operator aborted the mission, or None when none did."""
        return keys.read_or_none(self._client, keys.OPERATOR_ABORT)
