"""ApproachController, step by step on plain observations: it waits for a sighting,
drives within its speeds, ends only at rest on a second scan, and gives up with the
reason when the target stays away or the base does not move."""
import math
from dataclasses import replace

import numpy as np
import pytest

from bt_executor.mission.approach_control import ApproachController
from bt_executor.mission.base_control import Outcome
from bt_executor.mission.detections import TubeTarget
from bt_executor.motion.loop_latency import LoopLatency
from bt_executor.robot.pose_history import Pose2D
from observations import observation
from scripted_robot import TUBE_RADIUS, FakeClock, Scene, ScriptedRobot, SceneTube


def _controller(parameters):
    control = parameters.mission.motion_control
    latency = LoopLatency(memory_s=control.latency_memory_s, max_gain_latency=control.max_gain_latency)
    return ApproachController(parameters=parameters, target=TubeTarget("pink"),
                              approach=parameters.mission.approach_tube, latency=latency)


def _robot(parameters, tube_x, tube_y=0.0):
    return ScriptedRobot(FakeClock(), parameters, Scene(tubes=[SceneTube("pink", tube_x, tube_y)]))


def _seen(parameters, robot, now, **kwargs):
    return observation(robot, now, front=parameters.geometry.scan_front_angle, **kwargs)


def test_before_any_sighting_it_holds_the_base_and_then_says_the_target_is_not_in_view(parameters):
    controller, robot = _controller(parameters), _robot(parameters, 1.2)
    controller.reset(0.0)
    lost_after = parameters.mission.approach_tube.lost_after_s

    waiting = controller.step(_seen(parameters, robot, 0.1, seeing=False))
    given_up = controller.step(_seen(parameters, robot, lost_after + 0.2, seeing=False))

    assert waiting.outcome is Outcome.RUNNING and waiting.stop and waiting.velocity is None
    assert given_up.outcome is Outcome.FAILED and given_up.message == "the pink tube is not in view"


def test_a_far_tube_ahead_is_driven_at_towards_no_faster_than_the_cruise_speed(parameters):
    controller, robot = _controller(parameters), _robot(parameters, 1.5)
    controller.reset(0.0)

    step = controller.step(_seen(parameters, robot, 0.1))

    linear, angular = step.velocity
    assert step.outcome is Outcome.RUNNING and not step.stop
    assert 0.0 < linear <= parameters.mission.approach_tube.cruise_speed and abs(angular) < 0.05
    assert step.message.startswith("the pink tube: +1.")


def test_at_the_stop_range_it_ends_only_at_rest_and_on_a_second_scan(parameters):
    approach = parameters.mission.approach_tube
    controller = _controller(parameters)
    robot = _robot(parameters, approach.stop_range + TUBE_RADIUS)
    controller.reset(0.0)

    still_moving = controller.step(_seen(parameters, robot, 0.1, moving=True))
    first_scan = controller.step(_seen(parameters, robot, 0.2))
    same_scan = controller.step(_seen(parameters, robot, 0.2))
    next_scan = controller.step(_seen(parameters, robot, 0.3))

    assert still_moving.outcome is Outcome.RUNNING and still_moving.stop
    assert still_moving.message == "at the pink tube? waiting for the base to come to rest"
    assert first_scan.outcome is Outcome.RUNNING and first_scan.message.endswith("confirming on the next scan")
    assert same_scan.outcome is Outcome.RUNNING
    assert next_scan.outcome is Outcome.SUCCEEDED and next_scan.stop


def test_too_close_it_backs_up(parameters):
    approach = parameters.mission.approach_tube
    controller = _controller(parameters)
    robot = _robot(parameters, approach.stop_range + TUBE_RADIUS - 0.04)
    controller.reset(0.0)

    assert controller.step(_seen(parameters, robot, 0.1)).velocity[0] < 0.0


def test_an_obstacle_too_near_to_pass_is_backed_away_from_only_with_room_behind(parameters):
    # A tube set down a moment ago may stand behind the robot: backing into it would
    # knock it over. Here a tube stands 0.25 m ahead, short of the pink one.
    controller = _controller(parameters)
    robot = ScriptedRobot(FakeClock(), parameters,
                          Scene(tubes=[SceneTube("pink", 1.5, 0.0), SceneTube("blue", 0.25, 0.0)]))
    controller.reset(0.0)
    room = controller.step(_seen(parameters, robot, 0.1))
    robot.range_overrides[math.pi] = parameters.mission.recovery.rear_clearance - 0.05
    no_room = controller.step(_seen(parameters, robot, 0.2))

    assert room.velocity[0] < 0.0
    assert no_room.velocity[0] >= 0.0


def test_forward_it_drives_no_faster_than_the_room_left_before_the_swept_circle_touches(parameters):
    # A tube 0.35 m aside, out of the corridor, is in the way only of a circle wider than
    # the body: with a swept radius of 0.5 m the speed is held to the room it leaves.
    avoidance = parameters.mission.avoidance
    wide = replace(parameters, mission=replace(parameters.mission, avoidance=replace(avoidance, swept_radius=0.5)))
    speeds = {}
    for name, chosen in (("shipped", parameters), ("wide", wide)):
        controller = _controller(chosen)
        robot = ScriptedRobot(FakeClock(), chosen,
                              Scene(tubes=[SceneTube("pink", 1.5, 0.0), SceneTube("blue", 0.5, -0.35)]))
        controller.reset(0.0)
        speeds[name] = controller.step(_seen(chosen, robot, 0.1)).velocity[0]

    room = 0.5 - TUBE_RADIUS - math.sqrt(0.5 ** 2 - (0.35 - TUBE_RADIUS) ** 2)
    assert speeds["shipped"] == pytest.approx(parameters.mission.approach_tube.cruise_speed, abs=0.02)
    assert speeds["wide"] == pytest.approx(avoidance.room_gain * room, abs=0.02)


def test_too_close_with_the_base_refusing_to_back_up_it_gives_up_for_a_recovery(parameters):
    # The Create 3 backs up at most 0.15 m since it last drove forward; a backing-up
    # approach it does not follow, with the backup limit reported, ends after
    # backup_blocked_s instead of backing up against it until the timeout.
    approach, safety = parameters.mission.approach_tube, parameters.mission.safety
    controller = _controller(parameters)
    robot = _robot(parameters, approach.stop_range + TUBE_RADIUS - 0.04)
    controller.reset(0.0)
    held = dict(last_linear=-approach.final_speed, backup_limit=True)

    warned = controller.step(_seen(parameters, robot, 0.1, backup_limit=True))
    first = controller.step(_seen(parameters, robot, 0.2, **held))
    later = controller.step(_seen(parameters, robot, 0.3 + safety.backup_blocked_s, **held))

    assert warned.velocity[0] < 0.0, "the hazard alone is a warning: some room may be left"
    assert first.outcome is Outcome.RUNNING
    assert later.outcome is Outcome.FAILED
    assert later.message == "too near the pink tube, and the base refuses to back up (its backup limit)"


def test_commanded_forward_without_moving_it_fails_as_blocked(parameters):
    avoidance = parameters.mission.avoidance
    controller, robot = _controller(parameters), _robot(parameters, 1.5)
    controller.reset(0.0)
    pushing = dict(last_linear=parameters.mission.approach_tube.cruise_speed)

    first = controller.step(_seen(parameters, robot, 0.1, **pushing))
    later = controller.step(_seen(parameters, robot, 0.2 + avoidance.stuck_after_s, **pushing))

    assert first.outcome is Outcome.RUNNING
    assert later.outcome is Outcome.FAILED and later.message.startswith("blocked on the way to the pink tube")


def test_a_turned_robot_steers_back_onto_the_bearing_seen_in_the_last_frame(parameters):
    controller, robot = _controller(parameters), _robot(parameters, 1.5, 0.3)
    controller.reset(0.0)
    controller.step(_seen(parameters, robot, 0.1))
    robot.pose = Pose2D(0.0, 0.0, math.atan2(0.3, 1.5) + 0.3)  # turned past the tube since

    step = controller.step(_seen(parameters, robot, 0.2, seeing=False))

    assert step.velocity[1] < 0.0  # back to the right
    assert float(step.message.split()[-2]) == pytest.approx(-0.3, abs=0.02)


def test_driven_on_towards_a_near_tube_off_to_one_side_it_steers_by_where_the_lidar_put_it(parameters):
    # Randomized seed 3029: correcting a lagging frame's bearing for the turn alone, the
    # approach steered 0.05-0.08 rad short of a tube 0.6 m off, its lidar window missed
    # the tube and it drove on into it.
    controller, robot = _controller(parameters), _robot(parameters, 0.7, 0.15)
    controller.reset(0.0)
    controller.step(_seen(parameters, robot, 0.1))
    controller.step(_seen(parameters, robot, 0.2))
    robot.pose = Pose2D(0.15, 0.0, 0.0)  # driven straight on since that frame

    step = controller.step(_seen(parameters, robot, 0.3, seeing=False))

    assert float(step.message.split()[-2]) == pytest.approx(math.atan2(0.15, 0.7 - 0.15), abs=0.015)


def test_a_side_that_cannot_be_passed_within_the_detour_limit_gives_way_to_the_other(parameters):
    # Randomized seed 3417: the side chosen for a bag no longer passed within max_detour
    # of the target's bearing, so the detour, held within it, drove at the bag for 10 s.
    max_detour = parameters.mission.avoidance.max_detour
    controller = _controller(parameters)
    robot = ScriptedRobot(FakeClock(), parameters,
                          Scene(tubes=[SceneTube("pink", 2.0, -0.1), SceneTube("blue", 0.5, 0.05)]))
    controller.reset(0.0)
    first = controller.step(_seen(parameters, robot, 0.1))
    # The target is now well to the left, the obstacle just right of straight ahead.
    robot.scene.tubes[:] = [SceneTube("pink", 1.7, 0.95), SceneTube("blue", 0.45, -0.05)]

    later = controller.step(_seen(parameters, robot, 0.2))

    assert float(first.message.split()[-2]) < 0.0, "passed on its right at first"
    target = float(later.message.split(", ")[1].split()[1])
    heading = float(later.message.split()[-2])
    assert target == pytest.approx(math.atan2(0.95, 1.7), abs=0.05)
    assert 0.3 < heading <= target + max_detour and later.velocity[1] > 0.0


@pytest.mark.parametrize("driven", [0.0, 0.3])
def test_one_short_lidar_reading_does_not_stand_as_the_progress_made(parameters, driven):
    # Randomized seed 3400: a turn swept the lidar's window across clutter 0.31 m off,
    # that reading stood as the best distance to go for good, and the approach to a
    # tube 2 m off failed 10 s later. Progress is measured to where the camera put it.
    approach, window = parameters.mission.approach_tube, parameters.mission.avoidance.progress_window_s
    controller, robot = _controller(parameters), _robot(parameters, 2.0)
    controller.reset(0.0)
    controller.step(_seen(parameters, robot, 0.1))
    robot.range_overrides[0.0] = approach.stop_range + 0.005
    controller.step(_seen(parameters, robot, 0.2))
    robot.range_overrides.clear()
    robot.pose = Pose2D(driven, 0.0, 0.0)

    step = controller.step(_seen(parameters, robot, 0.3 + window))

    if driven:
        assert step.outcome is Outcome.RUNNING
    else:
        assert step.outcome is Outcome.FAILED and step.message == "no progress towards the pink tube in 10 s"


def test_at_the_stop_range_it_turns_onto_the_target_whatever_the_corridor_holds(parameters):
    # Seed 3400: a reading across the corridor for one tick at the tube started a
    # detour, kept on for a second, which turned the robot away from the tube it stood at.
    approach = parameters.mission.approach_tube
    controller = _controller(parameters)
    robot = _robot(parameters, approach.stop_range + TUBE_RADIUS, 0.02)
    controller.reset(0.0)
    across = np.array([[0.14, lateral] for lateral in (-0.15, -0.05, 0.05, 0.15)])

    step = controller.step(replace(_seen(parameters, robot, 0.1), floor_points=across))

    assert "passing" not in step.message
    assert step.velocity[1] > 0.0  # towards the tube, 0.06 rad to the left


def test_held_still_by_something_beside_the_front_it_turns_until_that_falls_behind(parameters):
    # Randomized seed 3731: a tube beside the front right held the robot; the turn away,
    # to max_detour past the target 0.5 rad to the right, was the way it already faced,
    # and it stood there until "no progress".
    avoidance = parameters.mission.avoidance
    controller = _controller(parameters)
    robot = _robot(parameters, 1.4, 1.4 * math.tan(-avoidance.max_detour))
    controller.reset(0.0)
    beside = np.array([[0.03, -0.185], [0.05, -0.18], [0.07, -0.18]])

    step = controller.step(replace(_seen(parameters, robot, 0.1), floor_points=beside))

    linear, angular = step.velocity
    heading = angular / parameters.mission.approach_tube.bearing_gain
    # (0.03, -0.185) lies behind the front of the 0.19 m circle once turned by 0.16 rad.
    assert linear == 0.0 and heading >= 0.16 + avoidance.turn_away_margin - 0.01
