"""ApproachTarget: visual servoing on the bearing, stopping at the lidar range with the
target centred; fails with the reason when the target stays out of view."""
import math
from dataclasses import replace

import pytest

from bt_executor.behaviours.approach_target import ApproachTarget
from bt_executor.mission.detections import TagTarget, TubeTarget
from scripted_robot import TUBE_RADIUS, Scene, SceneTag, SceneTube
from tick_harness import Harness, Status


def _tube_approach(parameters, scene):
    return Harness(ApproachTarget(name="Approach pink", parameters=parameters, target=TubeTarget("pink"),
                                  approach=parameters.mission.approach_tube), parameters, scene)


def test_stops_at_the_stop_range_with_the_tube_centred(parameters):
    scene = Scene(tubes=[SceneTube("pink", 1.2, 0.25)])
    harness = _tube_approach(parameters, scene)

    harness.tick_until(lambda: False)

    assert harness.subject.status == Status.SUCCESS
    x, y = harness.robot.robot_frame(1.2, 0.25)
    approach = parameters.mission.approach_tube
    assert math.hypot(x, y) - TUBE_RADIUS == pytest.approx(approach.stop_range, abs=approach.range_tolerance + 0.002)
    assert abs(math.atan2(y, x)) <= approach.bearing_tolerance + 0.005
    assert harness.robot.last_velocity() == (0.0, 0.0)


def test_never_drives_faster_than_the_cruise_speed_and_slows_near_the_stop(parameters):
    scene = Scene(tubes=[SceneTube("pink", 1.5, 0.0)])
    harness = _tube_approach(parameters, scene)

    harness.tick_until(lambda: False)

    approach = parameters.mission.approach_tube
    speeds = [linear for _t, linear, _a in harness.robot.velocity_commands]
    assert max(speeds) <= approach.cruise_speed + 1e-9
    last_moving = [speed for speed in speeds if speed != 0.0][-1]
    assert 0.0 < last_moving <= approach.final_speed + 0.02


def test_backs_up_when_too_close(parameters):
    approach = parameters.mission.approach_tube
    scene = Scene(tubes=[SceneTube("pink", approach.stop_range + TUBE_RADIUS - 0.04, 0.0)])
    harness = _tube_approach(parameters, scene)

    harness.tick()
    harness.tick()

    assert harness.robot.last_velocity()[0] < 0.0


def test_fails_when_the_tube_is_not_in_view(parameters):
    harness = _tube_approach(parameters, Scene(tubes=[SceneTube("pink", -1.0, 0.0)]))

    harness.tick_until(lambda: False)

    assert harness.subject.status == Status.FAILURE
    assert harness.last_failure == "Approach pink: the pink tube is not in view"
    assert harness.robot.last_velocity() == (0.0, 0.0)


def test_fails_when_sight_is_lost_for_too_long(parameters):
    harness = _tube_approach(parameters, Scene(tubes=[SceneTube("pink", 1.5, 0.0)]))
    harness.tick(5)
    harness.eyes.blind = True

    ticks = harness.tick_until(lambda: False)

    assert harness.subject.status == Status.FAILURE
    assert harness.last_failure.startswith("Approach pink: lost sight of the pink tube for 2.")
    assert ticks == pytest.approx(parameters.mission.approach_tube.lost_after_s / 0.05, abs=2)


def test_marks_its_commands_as_a_deliberate_close_approach(parameters):
    harness = Harness(ApproachTarget(name="Approach tag 2", parameters=parameters, target=TagTarget(2),
                                     approach=parameters.mission.approach_tag), parameters,
                      Scene(tags=[SceneTag(2, 1.0, 0.1)]))

    harness.tick_until(lambda: False)

    assert harness.subject.status == Status.SUCCESS
    assert harness.blackboard.get("/command/base").close_approach
    x, y = harness.robot.robot_frame(1.0, 0.1)
    assert math.hypot(x, y) == pytest.approx(parameters.mission.approach_tag.stop_range, abs=0.015)


def _tag_approach_past_a_tube(parameters):
    scene = Scene(tubes=[SceneTube("green", 0.9, 0.02)], tags=[SceneTag(2, 2.0, 0.0)])
    return Harness(ApproachTarget(name="Approach tag 2", parameters=parameters, target=TagTarget(2),
                                  approach=parameters.mission.approach_tag), parameters, scene)


def _run(harness, each_tick, max_ticks=4000):
    for _ in range(max_ticks):
        harness.tick()
        each_tick()
        if harness.subject.status != Status.RUNNING:
            return


def test_a_detour_that_turns_the_target_out_of_view_steers_by_where_it_was_seen(parameters):
    harness = _tag_approach_past_a_tube(parameters)
    blind = []

    def camera_misses_the_tag_while_passing():
        harness.eyes.blind = "passing an obstacle" in harness.subject.feedback_message
        if harness.eyes.blind:
            blind.append(harness.clock())

    _run(harness, camera_misses_the_tag_while_passing)

    assert harness.subject.status == Status.SUCCESS
    assert blind[-1] - blind[0] > parameters.mission.approach_tag.lost_after_s
    x, y = harness.robot.robot_frame(2.0, 0.0)
    assert math.hypot(x, y) == pytest.approx(parameters.mission.approach_tag.stop_range, abs=0.015)


def test_steering_by_memory_gives_up_after_lost_while_passing_s(parameters):
    harness = _tag_approach_past_a_tube(parameters)

    def camera_fails_once_passing():
        harness.eyes.blind = harness.eyes.blind or "passing an obstacle" in harness.subject.feedback_message

    _run(harness, camera_fails_once_passing)

    assert harness.subject.status == Status.FAILURE
    assert harness.last_failure == (f"Approach tag 2: lost sight of tag 2 for "
                                    f"{parameters.mission.avoidance.lost_while_passing_s:.1f} s")
    assert harness.robot.pose.x > 0.9 + 0.2
    assert harness.robot.last_velocity() == (0.0, 0.0)


def test_a_single_scan_reading_the_stop_range_does_not_end_the_approach(parameters):
    harness = Harness(ApproachTarget(name="Approach tag 2", parameters=parameters, target=TagTarget(2),
                                     approach=parameters.mission.approach_tag), parameters,
                      Scene(tags=[SceneTag(2, 2.0, 0.0)]))
    harness.tick(3)
    stop_range = parameters.mission.approach_tag.stop_range

    harness.robot.range_overrides[0.0] = stop_range  # spurious echoes in the window, until the base rests
    harness.tick_until(lambda: harness.subject.feedback_message == "at tag 2? confirming on the next scan")
    assert harness.subject.status == Status.RUNNING
    del harness.robot.range_overrides[0.0]
    assert harness.tick() == Status.RUNNING
    harness.tick_until(lambda: False)

    assert harness.subject.status == Status.SUCCESS
    x, y = harness.robot.robot_frame(2.0, 0.0)
    assert math.hypot(x, y) == pytest.approx(stop_range, abs=0.015)



@pytest.mark.parametrize("backup_room, backs_away", [(math.inf, True), (0.0, False)])
def test_too_close_to_pass_it_backs_away_first_unless_the_backup_limit_is_reached(parameters, backup_room,
                                                                                  backs_away):
    # The green tube stands 0.3 m ahead, nearer than min_pass_distance. With no backup
    # room left (a back-away just spent it) the base refuses to reverse: the approach
    # turns onto the detour and creeps past instead of stalling.
    scene = Scene(tubes=[SceneTube("green", 0.3, 0.1)], tags=[SceneTag(2, 1.6, 0.0)])
    harness = Harness(ApproachTarget(name="Approach tag 2", parameters=parameters, target=TagTarget(2),
                                     approach=parameters.mission.approach_tag), parameters, scene)
    harness.robot.backup_room = backup_room

    harness.tick_until(lambda: False, max_ticks=4000)

    assert harness.subject.status == Status.SUCCESS
    reversed_ = any(linear < 0.0 for _time, linear, _angular in harness.robot.velocity_commands)
    assert reversed_ == backs_away


def test_does_not_end_while_odometry_shows_the_base_still_turning(parameters):
    # Over a slow link the base goes on turning with the commands in flight after the
    # stop: the approach waits until odometry shows it at rest, then confirms.
    approach = parameters.mission.approach_tube
    scene = Scene(tubes=[SceneTube("pink", approach.stop_range + TUBE_RADIUS, 0.0)])
    harness = _tube_approach(parameters, scene)
    odometry = harness.robot.latest_odometry
    still_turning = replace(odometry(), angular=-0.27)
    harness.robot.latest_odometry = lambda: replace(odometry(), angular=still_turning.angular)

    harness.tick(20)

    assert harness.subject.status == Status.RUNNING
    assert harness.subject.feedback_message == "at the pink tube? waiting for the base to come to rest"
    assert harness.robot.last_velocity() == (0.0, 0.0)
    harness.robot.latest_odometry = odometry
    harness.tick_until(lambda: False)
    assert harness.subject.status == Status.SUCCESS
