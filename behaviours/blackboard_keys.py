"""The blackboard keys of the mission tree, in one place, and the one way to read a
key that may not be set yet.

``/sensors/*`` and ``/perception/*`` are written only by the data gathering branch;
``/command/*`` by the behaviours that command the robot; ``/mission/*`` by the
mission bookkeeping; ``/safety/stop_requested`` by whoever runs the tree.
"""
from __future__ import annotations

from typing import Any

import py_trees

CAMERA = "/sensors/camera"
SCAN = "/sensors/scan"
ODOMETRY = "/sensors/odometry"
ODOMETRY_HISTORY = "/sensors/odometry_history"
JOINT_STATES = "/sensors/joint_states"
HAZARDS = "/sensors/hazards"

DETECTIONS = "/perception/detections"
WORLD_SIGHTINGS = "/perception/world_sightings"
FLOOR_OBSTACLES = "/perception/floor_obstacles"

BASE_COMMAND = "/command/base"
# When the last close of the gripper ended (stalled on a tube, or closed).
GRIPPER_CLOSED_AT = "/command/gripper_closed_at"

MISSION_STATE = "/mission/state"
RECOVERIES = "/mission/recoveries"
LAST_FAILURE = "/mission/last_failure"
# The top row of the tube's blob in view as the gripper closed on it (before the lift).
GRASP_VIEW = "/mission/grasp_view"
# Where look-arounds turned (odometry x, y), oldest first: the arena search moves away.
LOOKED_FROM = "/mission/looked_from"
# Set, to why, when an operator answered abort: the mission fails on the next tick.
OPERATOR_ABORT = "/mission/operator_abort"

STOP_REQUESTED = "/safety/stop_requested"
SAFETY_TRIPS = "/safety/trips"


def read_or_none(client: py_trees.blackboard.Client, key: str) -> Any:
    """Returns the value of ``key`` through ``client``, or ``None`` when nothing wrote it yet."""
    try:
        return client.get(key)
    except KeyError:
        return None
