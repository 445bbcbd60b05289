"""FaceController and sweep_blocked: the turn towards where the tag was seen, taken
only while nothing is within the low arm's reach across the angle still to turn."""
import dataclasses
import math

import numpy as np

from bt_executor.mission.base_control import Outcome
from bt_executor.mission.face_control import FaceController, sweep_blocked
from bt_executor.motion.loop_latency import LoopLatency
from observations import observation
from scripted_robot import FakeClock, ScriptedRobot


def _controller(parameters, heading):
    control = parameters.mission.motion_control
    controller = FaceController(parameters=parameters, latency=LoopLatency(
        memory_s=control.latency_memory_s, max_gain_latency=control.max_gain_latency))
    controller.reset(heading)
    return controller


def _seen(parameters, *points):
    # Without a scan the controller sees only the remembered points (robot frame).
    seen = observation(ScriptedRobot(FakeClock(), parameters), 0.1, front=parameters.geometry.scan_front_angle,
                       seeing=False)
    return dataclasses.replace(seen, scan=None, floor_points=np.array(points, dtype=float).reshape(-1, 2))


def test_a_point_inside_the_swept_sector_and_the_reach_blocks_the_turn():
    left_ahead = np.array([[0.2, 0.3]])  # 56 degrees to the left, 0.36 m out

    assert sweep_blocked(left_ahead, turn=1.5, reach=0.5, margin=0.3)
    assert not sweep_blocked(left_ahead, turn=-1.5, reach=0.5, margin=0.3), "turning right sweeps away from it"
    assert not sweep_blocked(left_ahead, turn=1.5, reach=0.3, margin=0.3), "beyond the reach"


def test_the_margin_widens_the_sector_on_both_edges():
    just_right = np.array([[0.4, -0.08]])  # 0.2 rad behind the trailing edge of a left turn
    beyond_the_lead = np.array([[0.4 * math.cos(1.2), 0.4 * math.sin(1.2)]])  # 0.2 rad past a 1.0 rad turn

    assert sweep_blocked(just_right, turn=1.0, reach=0.5, margin=0.3)
    assert not sweep_blocked(just_right, turn=1.0, reach=0.5, margin=0.1)
    assert sweep_blocked(beyond_the_lead, turn=1.0, reach=0.5, margin=0.3)
    assert not sweep_blocked(beyond_the_lead, turn=1.0, reach=0.5, margin=0.1)


def test_a_turn_through_behind_the_robot_is_checked_across_the_wrap():
    behind_left = np.array([[-0.35, 0.05]])  # about 3.0 rad to the left

    assert sweep_blocked(behind_left, turn=math.pi, reach=0.5, margin=0.3)
    assert not sweep_blocked(behind_left, turn=2.0, reach=0.5, margin=0.3)


def test_with_the_sweep_clear_it_turns_towards_the_heading(parameters):
    step = _controller(parameters, heading=2.0).step(_seen(parameters))

    assert step.outcome is Outcome.RUNNING
    assert step.velocity[0] == 0.0 and step.velocity[1] > 0.0


def test_the_held_tube_itself_does_not_block_the_turn(parameters):
    # The lidar sees the near side of the held tube (radius 0.0225 m about its axis).
    ahead = parameters.mission.face_while_holding.held_tube_ahead

    step = _controller(parameters, heading=2.0).step(_seen(parameters, (ahead - 0.0225, 0.0), (ahead - 0.01, 0.02)))

    assert step.outcome is Outcome.RUNNING


def test_a_tube_standing_just_behind_the_held_one_blocks_the_turn(parameters):
    # Nominal seed 2528: a tube 4 cm behind the one just grasped, a little to the side.
    ahead = parameters.mission.face_while_holding.held_tube_ahead

    step = _controller(parameters, heading=2.0).step(_seen(parameters, (ahead - 0.0225, 0.0), (ahead + 0.018, 0.027)))

    assert step.outcome is Outcome.SUCCEEDED and step.stop


def test_something_in_the_arms_reach_ends_it_stopped_without_failing(parameters):
    step = _controller(parameters, heading=2.0).step(_seen(parameters, (0.0, 0.4)))  # on the left, 0.4 m out

    assert step.outcome is Outcome.SUCCEEDED and step.stop
    assert step.message.startswith("not turning with the arm low")


def test_facing_the_heading_already_or_having_none_ends_it(parameters):
    assert _controller(parameters, heading=0.01).step(_seen(parameters)).outcome is Outcome.SUCCEEDED
    nothing = _controller(parameters, heading=None).step(_seen(parameters))
    assert nothing.outcome is Outcome.SUCCEEDED and nothing.message == "nothing remembered to face"
