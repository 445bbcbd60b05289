"""LineUpController, step by step: square on it is done at once; at a slant it plans a
spot in front of the board, turns first when that spot is far off its heading, and
gives up when the tag never shows."""
import numpy as np

from bt_executor.mission.base_control import Outcome
from bt_executor.mission.line_up_control import LineUpController
from bt_executor.motion.loop_latency import LoopLatency
from bt_executor.robot.pose_history import Pose2D
from observations import observation
from scripted_robot import FakeClock, Scene, SceneTag, ScriptedRobot


def _controller(parameters):
    control = parameters.mission.motion_control
    latency = LoopLatency(memory_s=control.latency_memory_s, max_gain_latency=control.max_gain_latency)
    controller = LineUpController(parameters=parameters, tag_id=1, latency=latency)
    controller.reset(0.0)
    return controller


def _robot_before_a_wall(parameters, pose, wall_x=1.5):
    robot = ScriptedRobot(FakeClock(), parameters, Scene(tags=[SceneTag(1, wall_x, 0.0)]))
    robot.pose = pose

    def range_at(bearing):
        # A wall at x = wall_x in the world frame, facing -x: the tag's board is on it.
        cos_heading = np.cos(robot.pose.yaw + np.asarray(bearing))
        return np.where(cos_heading > 1e-6, (wall_x - robot.pose.x) / np.maximum(cos_heading, 1e-6), 5.0)
    robot.range_at = range_at
    return robot


def _seen(parameters, robot, now, **kwargs):
    return observation(robot, now, front=parameters.geometry.scan_front_angle, **kwargs)


def test_square_on_to_the_board_it_is_done_without_a_command(parameters):
    robot = _robot_before_a_wall(parameters, Pose2D(0.0, 0.0, 0.0))

    step = _controller(parameters).step(_seen(parameters, robot, 0.1))

    assert step.outcome is Outcome.SUCCEEDED and step.velocity is None
    assert step.message == "square on to tag 1 already"


def test_at_a_slant_it_heads_for_a_spot_in_front_of_the_board(parameters):
    controller = _controller(parameters)
    robot = _robot_before_a_wall(parameters, Pose2D(0.9, -0.9, 0.8))

    step = controller.step(_seen(parameters, robot, 0.1))

    assert step.outcome is Outcome.RUNNING
    # The spot lies on the board's normal, in front of the tag: off to the robot's left.
    assert step.message == "turning towards the spot in front of tag 1" and step.velocity[0] == 0.0
    assert step.velocity[1] > 0.0


def test_without_the_tag_in_view_it_holds_then_fails(parameters):
    controller = _controller(parameters)
    robot = _robot_before_a_wall(parameters, Pose2D(0.0, 0.0, 3.0))  # facing away
    lost_after = parameters.mission.approach_tag.lost_after_s

    holding = controller.step(_seen(parameters, robot, 0.1))
    given_up = controller.step(_seen(parameters, robot, lost_after + 0.2))

    assert holding.outcome is Outcome.RUNNING and holding.stop
    assert given_up.outcome is Outcome.FAILED and given_up.message == "tag 1 is not in view"
