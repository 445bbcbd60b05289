"""The safety guard's leaves: hazards (stop request, stale sensors while moving, a bump
or cliff the base reports while driving forward, an obstacle in the direction of
travel), the safe stop, and lost sensors."""
import math

import pytest

from bt_executor.behaviours import blackboard_keys as keys
from bt_executor.behaviours.base_motion import BaseCommand
from bt_executor.behaviours.safety import SafeStop, SafetyHazard, SensorsAlive
from bt_executor.mission.mission_state import MissionState
from bt_executor.robot.types import Hazard
from tick_harness import Harness, Status


def _guard(parameters):
    return Harness(SafetyHazard(name="Hazard?", parameters=parameters), parameters)


def _moving(harness, linear=0.2, angular=0.0, close_approach=False):
    harness.blackboard.set(keys.BASE_COMMAND, BaseCommand(linear, angular, harness.clock(), close_approach))


def test_all_clear_when_still_and_sensors_are_fresh(parameters):
    harness = _guard(parameters)

    assert harness.tick() == Status.FAILURE
    assert harness.last_failure is None
    assert harness.subject.feedback_message == "all clear"


def test_a_stop_request_is_a_hazard_until_withdrawn_and_held_a_moment_after(parameters):
    harness = _guard(parameters)
    harness.blackboard.set(keys.STOP_REQUESTED, True)

    assert harness.tick() == Status.SUCCESS
    assert harness.subject.feedback_message == "stop requested"
    harness.blackboard.set(keys.STOP_REQUESTED, False)
    hold_ticks = round(parameters.mission.safety.hold_s / 0.05)
    assert [harness.tick() for _ in range(hold_ticks)] == [Status.SUCCESS] * hold_ticks
    assert harness.tick() == Status.FAILURE
    assert [trip.reason for trip in harness.blackboard.get(keys.SAFETY_TRIPS)] == ["stop requested"]


def test_moving_on_a_stale_scan_is_a_hazard_but_standing_still_on_it_is_not(parameters):
    harness = _guard(parameters)
    harness.robot.frozen.add("scan")
    harness.tick(round(parameters.mission.sensors.scan_stale_s / 0.05) + 2)
    assert harness.subject.status == Status.FAILURE

    _moving(harness, linear=0.0, angular=0.5)

    assert harness.tick() == Status.SUCCESS
    assert harness.subject.feedback_message.startswith("moving on scan data")


def test_an_obstacle_ahead_in_two_scans_in_a_row_while_driving_forward_is_a_hazard(parameters):
    harness = _guard(parameters)
    harness.robot.range_overrides[0.0] = 0.20
    _moving(harness, linear=0.2)
    assert harness.tick() == Status.FAILURE

    _moving(harness, linear=0.2)

    assert harness.tick() == Status.SUCCESS
    assert harness.subject.feedback_message == "obstacle 0.20 m ahead"


def test_a_lidar_spike_in_one_scan_is_not_a_hazard(parameters):
    harness = _guard(parameters)
    statuses = []
    for spike in (True, False, True, False):
        harness.robot.range_overrides[0.0] = 0.20 if spike else 2.0
        _moving(harness, linear=0.2)
        statuses.append(harness.tick())

    assert statuses == [Status.FAILURE] * 4


def test_an_obstacle_behind_does_not_stop_a_forward_drive_but_stops_a_reverse_one(parameters):
    harness = _guard(parameters)
    harness.robot.range_overrides[math.pi] = 0.20
    _moving(harness, linear=0.2)
    assert harness.tick() == Status.FAILURE

    _moving(harness, linear=-0.1)
    harness.tick()
    _moving(harness, linear=-0.1)

    assert harness.tick() == Status.SUCCESS
    assert harness.subject.feedback_message == "obstacle 0.20 m behind"


def test_a_deliberate_close_approach_is_left_alone(parameters):
    harness = _guard(parameters)
    harness.robot.range_overrides[0.0] = 0.20
    for _ in range(3):
        _moving(harness, linear=0.05, close_approach=True)
        assert harness.tick() == Status.FAILURE


def test_the_safe_stop_zeroes_the_base_at_once_stops_the_arm_and_stows_it(parameters):
    harness = Harness(SafeStop(name="Stop safely", parameters=parameters), parameters)
    harness.robot.joints.update(dict(zip(("joint1", "joint2", "joint3", "joint4"), parameters.arm.pose("grasp"))))
    harness.robot.send_velocity(0.2, 0.3)

    assert harness.tick() == Status.RUNNING
    assert harness.robot.last_velocity() == (0.0, 0.0)
    (_t1, stop), (_t2, stow) = harness.robot.arm_trajectories
    (hold,) = stop.points
    assert hold.positions == pytest.approx(parameters.arm.pose("grasp")) and hold.velocities == (0.0,) * 4
    assert stow.points[-1].positions == pytest.approx(parameters.arm.pose("stow"))
    harness.tick(3)
    assert [linear for _t, linear, _a in harness.robot.velocity_commands[-3:]] == [0.0, 0.0, 0.0]
    assert len(harness.robot.arm_trajectories) == 2


@pytest.mark.parametrize("state", [MissionState(next_action=("pink", 3), gripped="pink"),
                                   MissionState(next_action=("pink", 3), carrying="pink")])
def test_the_safe_stop_holds_the_arm_where_it_stopped_while_the_gripper_holds_a_tube(parameters, state):
    # Stowing would lift the tube: a grasp slipping up there drops it fallen over.
    harness = Harness(SafeStop(name="Stop safely", parameters=parameters), parameters, state=state)
    harness.robot.joints.update(dict(zip(("joint1", "joint2", "joint3", "joint4"), parameters.arm.pose("low_lift"))))

    assert harness.tick() == Status.RUNNING
    harness.tick(3)
    (_t, hold), = harness.robot.arm_trajectories
    assert [point.positions for point in hold.points] == [pytest.approx(parameters.arm.pose("low_lift"))]
    assert harness.node("Stop safely").feedback_message == "arm held where it stopped: it holds the pink tube"


def test_a_sensor_silent_too_long_fails_the_mission_with_its_name(parameters):
    harness = Harness(SensorsAlive(name="Sensors alive?", parameters=parameters), parameters)
    assert harness.tick() == Status.SUCCESS
    harness.robot.sensors_live = False
    silent_since = harness.clock()

    while harness.tick() == Status.SUCCESS:
        assert harness.clock() - silent_since <= parameters.mission.sensors.lost_after_s + 0.1

    assert harness.clock() - silent_since == pytest.approx(parameters.mission.sensors.lost_after_s, abs=0.1)
    assert harness.last_failure.startswith("Sensors alive?: camera silent for 10.")


@pytest.mark.parametrize("kind, frame_id", [("bump", "bump_front_center"), ("cliff", "cliff_front_left")])
def test_a_bump_or_cliff_while_driving_forward_stops_the_base(parameters, kind, frame_id):
    harness = _guard(parameters)
    harness.robot.hazards.append(Hazard(kind, frame_id))
    _moving(harness, linear=0.2)

    assert harness.tick() == Status.SUCCESS
    assert harness.subject.feedback_message == f"{kind} reported by the base ({frame_id})"


@pytest.mark.parametrize("linear, angular", [(-0.1, 0.0), (0.0, 0.5)])
def test_a_bump_leaves_backing_and_turning_away_alone(parameters, linear, angular):
    harness = _guard(parameters)
    harness.robot.hazards.append(Hazard("bump", "bump_front_center"))
    _moving(harness, linear=linear, angular=angular)

    assert harness.tick() == Status.FAILURE


def test_a_bump_in_a_hazard_vector_older_than_the_hazard_age_is_ignored(parameters):
    harness = _guard(parameters)
    harness.robot.hazards.append(Hazard("bump", "bump_front_center"))
    harness.robot.frozen.add("hazards")
    harness.tick(round(parameters.mission.safety.hazard_age_s / 0.05) + 2)
    _moving(harness, linear=0.2)

    assert harness.tick() == Status.FAILURE


def test_the_backup_limit_hazard_does_not_stop_the_base(parameters):
    harness = _guard(parameters)
    harness.robot.hazards.append(Hazard("backup_limit", "base_link"))
    _moving(harness, linear=0.2)

    assert harness.tick() == Status.FAILURE
