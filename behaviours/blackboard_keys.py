"""The blackboard keys of the mission tree, in one place.

``/sensors/*`` and ``/perception/*`` are written only by the data gathering branch;
``/command/*`` by the behaviours that command the robot; ``/mission/*`` by the
mission bookkeeping; ``/safety/stop_requested`` by whoever runs the tree.
"""
from __future__ import annotations

CAMERA = "/sensors/camera"
SCAN = "/sensors/scan"
ODOMETRY = "/sensors/odometry"
ODOMETRY_HISTORY = "/sensors/odometry_history"
JOINT_STATES = "/sensors/joint_states"

DETECTIONS = "/perception/detections"
WORLD_SIGHTINGS = "/perception/world_sightings"

BASE_COMMAND = "/command/base"

MISSION_STATE = "/mission/state"
RECOVERIES = "/mission/recoveries"
LAST_FAILURE = "/mission/last_failure"

STOP_REQUESTED = "/safety/stop_requested"
SAFETY_TRIPS = "/safety/trips"
