"""VantageController, step by step: it picks the open direction, turns to it before
driving, remembers where it moved from, and fails when boxed in."""
import math

from bt_executor.mission.base_control import Outcome
from bt_executor.mission.vantage_control import VantageController
from bt_executor.motion.loop_latency import LoopLatency
from observations import observation
from scripted_robot import FakeClock, ScriptedRobot


def _controller(parameters):
    control = parameters.mission.motion_control
    latency = LoopLatency(memory_s=control.latency_memory_s, max_gain_latency=control.max_gain_latency)
    controller = VantageController(parameters=parameters, latency=latency)
    controller.reset(0.0)
    return controller


def _seen(parameters, robot, now):
    return observation(robot, now, front=parameters.geometry.scan_front_angle, seeing=False)


def test_it_turns_towards_the_one_opening_before_driving(parameters):
    robot = ScriptedRobot(FakeClock(), parameters)
    robot.scene.wall_range = 0.45
    for bearing in (math.pi / 2 - 0.4, math.pi / 2, math.pi / 2 + 0.4):  # an opening on the left
        robot.range_overrides[bearing] = 3.0
    controller = _controller(parameters)

    step = controller.step(_seen(parameters, robot, 0.1))

    assert step.outcome is Outcome.RUNNING and step.velocity[0] == 0.0 and step.velocity[1] > 0.0
    assert controller.visited == [(0.0, 0.0)]


def test_a_new_move_keeps_the_points_it_moved_from(parameters):
    robot = ScriptedRobot(FakeClock(), parameters)
    controller = _controller(parameters)
    controller.step(_seen(parameters, robot, 0.1))

    controller.reset(5.0)

    assert controller.visited == [(0.0, 0.0)]


def test_boxed_in_it_fails(parameters):
    robot = ScriptedRobot(FakeClock(), parameters)
    robot.scene.wall_range = 0.4

    step = _controller(parameters).step(_seen(parameters, robot, 0.1))

    assert step.outcome is Outcome.FAILED and step.message == "no open direction to move to"
