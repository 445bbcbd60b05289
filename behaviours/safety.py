"""The safety guard's leaves: spot a hazard, stop safely, and give up on lost sensors.

A hazard is a stop request, moving on stale sensor data (or with stale joint
states at any time), driving forward while the base reports a bump or a cliff (its
bumper and cliff sensors are in front, so backing or turning away stays allowed),
or something too close in the direction of travel, except during a deliberate
approach, which stops at its own short range.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import py_trees

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.arm_motion import hold_arm, plan_to_pose
from bt_executor.behaviours.base_motion import BaseCommand
from bt_executor.behaviours.mission_behaviour import MissionBehaviour
from bt_executor.mission.hazards import recent_hazard
from bt_executor.mission.parameters import Parameters
from bt_executor.perception.lidar_range import range_at_bearing

_SENSORS = ((keys.CAMERA, "camera"), (keys.SCAN, "scan"), (keys.ODOMETRY, "odometry"),
            (keys.JOINT_STATES, "joint states"))


@dataclass(frozen=True)
class SafetyTrip:
    """One time the safety guard stopped the robot, and why."""

    time: float
    reason: str


class SafetyHazard(MissionBehaviour):
    """Condition: succeeds while there is a hazard (and for a hold time after one),
    fails while all is well, so a selector runs the safe stop only when needed.

    Each new hazard is appended to ``/safety/trips``.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
    """

    def __init__(self, name: str, parameters: Parameters) -> None:
        super().__init__(name=name, reads=(keys.STOP_REQUESTED, keys.CAMERA, keys.SCAN, keys.ODOMETRY,
                                           keys.JOINT_STATES, keys.HAZARDS, keys.BASE_COMMAND),
                         writes=(keys.SAFETY_TRIPS,))
        self.parameters = parameters
        self._last_hazard = -math.inf
        self._reason = ""
        self._obstacle_scans: list[float] = []

    def setup(self, **kwargs) -> None:
        super().setup(**kwargs)
        self.write(keys.SAFETY_TRIPS, ())

    def update(self) -> py_trees.common.Status:
        now = self.now()
        reason = self.hazard(now)
        if reason is not None:
            if now - self._last_hazard > self.parameters.mission.safety.hold_s:
                trips = self.read(keys.SAFETY_TRIPS) or ()
                self.write(keys.SAFETY_TRIPS, (*trips, SafetyTrip(now, reason)))
            self._last_hazard = now
            self._reason = reason
        if now - self._last_hazard <= self.parameters.mission.safety.hold_s:
            self.feedback_message = self._reason
            return py_trees.common.Status.SUCCESS
        self.feedback_message = "all clear"
        return py_trees.common.Status.FAILURE

    def hazard(self, now: float) -> str | None:
        """Returns the reason to stop now, or ``None``."""
        if self.read(keys.STOP_REQUESTED):
            return "stop requested"
        sensors = self.parameters.mission.sensors
        joint_states = self.read(keys.JOINT_STATES)
        if joint_states is not None and now - joint_states.stamp > sensors.joint_states_stale_s:
            return f"joint states stale for {now - joint_states.stamp:.1f} s"
        command: BaseCommand | None = self.read(keys.BASE_COMMAND)
        safety = self.parameters.mission.safety
        moving = (command is not None and now - command.stamp <= 2.0 * self.parameters.mission.tick_period
                  and (abs(command.linear) > safety.moving_speed or abs(command.angular) > safety.turning_speed))
        if not moving:
            return None
        for key, limit, what in ((keys.SCAN, sensors.scan_stale_s, "scan"),
                                 (keys.ODOMETRY, sensors.odometry_stale_s, "odometry"),
                                 (keys.CAMERA, sensors.camera_stale_s, "camera")):
            record = self.read(key)
            if record is None:
                return f"moving without {what} data"
            if now - record.stamp > limit:
                return f"moving on {what} data {now - record.stamp:.1f} s old"
        if command.linear > safety.moving_speed:
            hazard = recent_hazard(self.read(keys.HAZARDS), ("bump", "cliff"), now, safety.hazard_age_s)
            if hazard is not None:
                return f"{hazard.kind} reported by the base ({hazard.frame_id})"
        if command.close_approach or abs(command.linear) <= safety.moving_speed:
            return None
        scan = self.read(keys.SCAN)
        direction = 0.0 if command.linear > 0 else math.pi
        nearest = range_at_bearing(scan, direction, safety.obstacle_window,
                                   self.parameters.geometry.scan_front_angle)
        # An obstacle must show in two scans in a row: lidar spikes come and go.
        if nearest >= safety.obstacle_range:
            self._obstacle_scans.clear()
            return None
        if scan.stamp not in self._obstacle_scans:
            self._obstacle_scans = [*self._obstacle_scans[-1:], scan.stamp]
        if len(self._obstacle_scans) < 2:
            return None
        way = "ahead" if command.linear > 0 else "behind"
        return f"obstacle {nearest:.2f} m {way}"


class SafeStop(MissionBehaviour):
    """Stops the base at once and on every tick, stops the arm and sends it to stow,
    unless the gripper holds a tube: then the arm stays where it stopped, since
    stowing lifts the tube, and a grasp that slips from high up drops it fallen where
    one held low lands it standing.

    Keeps running for as long as the guard above it holds the tree.

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
    """

    def __init__(self, name: str, parameters: Parameters) -> None:
        super().__init__(name=name, reads=(keys.JOINT_STATES, keys.MISSION_STATE), writes=(keys.BASE_COMMAND,),
                         needs_robot=True)
        self.parameters = parameters

    def initialise(self) -> None:
        self._stop_base()
        joint_states = self.read(keys.JOINT_STATES)
        hold_arm(self.robot, self.parameters, joint_states)
        state = self.read(keys.MISSION_STATE)
        holding = state is not None and (state.gripped or state.carrying)
        if holding:
            self.feedback_message = f"arm held where it stopped: it holds the {holding} tube"
        elif joint_states is not None:
            try:
                self.robot.send_arm_trajectory(plan_to_pose(self.parameters, joint_states, "stow").to_joint_trajectory())
            except ValueError as error:
                self.feedback_message = f"arm left where it stopped: {error}"

    def update(self) -> py_trees.common.Status:
        self._stop_base()
        return py_trees.common.Status.RUNNING

    def _stop_base(self) -> None:
        self.robot.send_velocity(0.0, 0.0)
        self.write(keys.BASE_COMMAND, BaseCommand(0.0, 0.0, self.now()))


class SensorsAlive(MissionBehaviour):
    """Fails the mission, with the reason, when a sensor stays silent too long
    (or was never heard from within that time of the first tick).

    Args:
        name: the behaviour's name.
        parameters: the mission's parameters.
    """

    def __init__(self, name: str, parameters: Parameters) -> None:
        super().__init__(name=name, reads=tuple(key for key, _ in _SENSORS))
        self.limit = parameters.mission.sensors.lost_after_s
        self._first_tick: float | None = None

    def update(self) -> py_trees.common.Status:
        now = self.now()
        if self._first_tick is None:
            self._first_tick = now
        for key, what in _SENSORS:
            record = self.read(key)
            if record is None and now - self._first_tick > self.limit:
                return self.fail(f"no {what} received in {self.limit:.0f} s")
            if record is not None and now - record.stamp > self.limit:
                return self.fail(f"{what} silent for {now - record.stamp:.1f} s")
        return py_trees.common.Status.SUCCESS
