"""The arm follows trajectories in time within its limits; the gripper grasps a tube only
inside its envelope, knocks or pushes an off-centre one, carries and sets down what it holds."""
from __future__ import annotations

import math

import numpy as np
import pytest
import ruckig

from bt_executor.motion.controller_rules import GRIPPER_GOAL_TOLERANCE
from bt_executor.robot.types import ARM_JOINTS, GRIPPER_JOINT, JointTrajectory, TrajectoryPoint
from bt_executor.sim.arm import gripper_pose
from bt_executor.sim.gripper import ABORTED, SUCCEEDED
from bt_executor.sim.world import SimWorld

OPEN, CLOSED = 0.019, -0.01  # the gripper's named open and close positions (arm.yaml)


def _world_at_a_tube(sim_config, tools, seed: int = 0, lateral: float = 0.0, forward: float = 0.0) -> SimWorld:
    """A robot with the pink tube where the gripper centre will be at the grasp pose,
    shifted by ``lateral`` (left) and ``forward``; the other tubes out of the way."""
    world = SimWorld(sim_config, seed=seed)
    lane = tools.clear_lane(world)
    world.set_robot_pose(-0.6, lane, 0.0)
    tools.park_tubes_behind(world, keep=("pink",))
    reach = gripper_pose(sim_config.arm.limits.poses["grasp"], sim_config.arm.mount).x
    world.set_tube("pink", *tools.ahead(world, reach + forward, lateral))
    return world


def _grasp_sequence(world: SimWorld, tools):
    """What the tree does at a tube: open, pre_grasp, grasp, close."""
    tools.gripper(world, OPEN)
    tools.move_arm(world, "pre_grasp")
    tools.move_arm(world, "grasp")
    return tools.gripper(world, CLOSED)


def test_grasp_pose_puts_the_gripper_centre_where_the_contract_says(sim_config):
    pose = gripper_pose(sim_config.arm.limits.poses["grasp"], sim_config.arm.mount)
    assert pose.x == pytest.approx(0.339, abs=0.002) and pose.y == pytest.approx(0.0)
    assert pose.z == pytest.approx(0.13, abs=0.002)
    side = gripper_pose((1.3, 0.6, -0.35, 0.05), sim_config.arm.mount)
    assert math.atan2(side.y, side.x) == pytest.approx(1.3)


def test_joints_follow_the_trajectory_in_time(sim_config):
    world = SimWorld(sim_config, seed=0)
    start = np.array(world.arm_positions())
    goal = np.array(sim_config.arm.limits.poses["pre_grasp"])
    middle = (start + goal) / 2
    world.command_arm(JointTrajectory(ARM_JOINTS, (TrajectoryPoint(2.0, tuple(middle), (), ()),
                                                   TrajectoryPoint(4.0, tuple(goal), (), ()))))
    world.step(2.0)
    np.testing.assert_allclose(world.arm_positions(), middle, atol=0.02)
    world.step(2.1)
    np.testing.assert_allclose(world.arm_positions(), goal, atol=1e-6)
    states = world.latest_joint_states()
    assert set(states.positions) == set(ARM_JOINTS) | {GRIPPER_JOINT}
    np.testing.assert_allclose([states.positions[j] for j in ARM_JOINTS], goal, atol=1e-3)


def test_a_sampled_ruckig_trajectory_is_tracked_closely(sim_config):
    world = SimWorld(sim_config, seed=0)
    otg = ruckig.Ruckig(4)
    request = ruckig.InputParameter(4)
    request.current_position = list(world.arm_positions())
    request.target_position = list(sim_config.arm.limits.poses["grasp"])
    request.max_velocity = list(sim_config.arm.limits.max_velocity)
    request.max_acceleration = [3.7] * 4
    request.max_jerk = [20.0] * 4
    trajectory = ruckig.Trajectory(4)
    otg.calculate(request, trajectory)
    times = np.arange(0.02, trajectory.duration, 0.02).tolist() + [trajectory.duration]
    points = []
    for t in times:
        position, velocity, acceleration = trajectory.at_time(t)
        points.append(TrajectoryPoint(t, tuple(position), tuple(velocity), tuple(acceleration)))
    world.command_arm(JointTrajectory(ARM_JOINTS, tuple(points)))
    elapsed = 0.0
    for check in (0.25, 0.5, 0.75):
        world.step(check * trajectory.duration - elapsed)
        elapsed = check * trajectory.duration
        np.testing.assert_allclose(world.arm_positions(), trajectory.at_time(world.time)[0], atol=0.01)
    world.step(trajectory.duration - elapsed + 0.1)
    np.testing.assert_allclose(world.arm_positions(), sim_config.arm.limits.poses["grasp"], atol=1e-6)


def test_a_too_fast_trajectory_is_followed_at_the_velocity_limit(sim_config):
    world = SimWorld(sim_config, seed=0)
    before = world.arm_positions()[0]
    world.command_arm(JointTrajectory(ARM_JOINTS, (TrajectoryPoint(0.1, (1.0,) + world.arm_positions()[1:], (), ()),)))
    world.step(0.5)
    limit = sim_config.arm.limits.max_velocity[0]
    assert world.arm_positions()[0] - before == pytest.approx(limit * 0.5, abs=0.02)


def test_positions_beyond_the_limits_are_clamped(sim_config):
    world = SimWorld(sim_config, seed=0)
    world.command_arm(JointTrajectory(ARM_JOINTS, (TrajectoryPoint(1.0, (0.0, 3.0, -3.0, 0.0), (), ()),)))
    world.step(8.0)
    q = world.arm_positions()
    assert q[1] == pytest.approx(sim_config.arm.limits.position_max[1])
    assert q[2] == pytest.approx(sim_config.arm.limits.position_min[2])


def test_an_empty_trajectory_is_rejected_and_the_arm_keeps_going_one_point_holds_it(sim_config):
    world = SimWorld(sim_config, seed=0)
    grasp = tuple(sim_config.arm.limits.poses["grasp"])
    world.command_arm(JointTrajectory(ARM_JOINTS, (TrajectoryPoint(3.0, grasp, (), ()),)))
    world.step(1.0)
    with pytest.raises(ValueError, match="Empty trajectory received"):
        world.command_arm(JointTrajectory(ARM_JOINTS, ()))
    world.step(3.0)
    np.testing.assert_allclose(world.arm_positions(), grasp, atol=0.01)
    world.command_arm(JointTrajectory(ARM_JOINTS, (TrajectoryPoint(3.0, (0.0,) * 4, (), ()),)))
    world.step(1.0)
    here = world.arm_positions()
    world.command_arm(JointTrajectory(ARM_JOINTS, (TrajectoryPoint(0.02, tuple(here), (0.0,) * 4, ()),)))
    world.step(2.0)
    np.testing.assert_allclose(world.arm_positions(), here, atol=0.01)


def test_trajectories_the_controller_rejects_are_refused_with_its_reason(sim_config):
    world = SimWorld(sim_config, seed=0)
    with pytest.raises(ValueError, match="Incoming joint gripper_left_joint doesn't match"):
        world.command_arm(JointTrajectory(("joint1", "gripper_left_joint"), (TrajectoryPoint(1.0, (0.0, 0.0), (), ()),)))
    with pytest.raises(ValueError, match="not strictly increasing"):
        world.command_arm(JointTrajectory(ARM_JOINTS, (TrajectoryPoint(1.0, (0,) * 4, (), ()),
                                                       TrajectoryPoint(0.5, (0,) * 4, (), ()))))
    with pytest.raises(ValueError, match="Velocity of last trajectory point of joint joint2 is not zero"):
        world.command_arm(JointTrajectory(ARM_JOINTS, (TrajectoryPoint(1.0, (0,) * 4, (0.0, 0.1, 0.0, 0.0), ()),)))


def test_a_partial_trajectory_holds_the_joints_it_leaves_out(sim_config):
    world = SimWorld(sim_config, seed=0)
    before = world.arm_positions()
    world.command_arm(JointTrajectory(("joint1",), (TrajectoryPoint(1.0, (0.5,), (), ()),)))
    world.step(3.0)
    np.testing.assert_allclose(world.arm_positions(), (0.5, *before[1:]), atol=0.01)


def test_an_empty_close_succeeds_within_the_goal_tolerance_and_goes_on_to_the_closed_position(sim_config):
    # GripperActionController: SUCCEEDED once the finger is within goal_tolerance (0.01 m) of the goal.
    world = SimWorld(sim_config, seed=0)
    goal = world.command_gripper(CLOSED, 1.0)
    world.step(0.2)
    assert goal.result is None
    world.step(0.5)
    assert goal.status == SUCCEEDED and goal.result.reached_goal and not goal.result.stalled
    assert CLOSED < goal.result.position < CLOSED + GRIPPER_GOAL_TOLERANCE
    assert goal.result.position > CLOSED + GRIPPER_GOAL_TOLERANCE - 0.002, "it ended as soon as it was within"
    world.step(0.5)
    assert world.latest_joint_states().positions[GRIPPER_JOINT] == pytest.approx(CLOSED)


def test_a_close_beyond_the_joint_limit_stalls_empty_at_the_limit_after_the_stall_timeout(sim_config):
    world = SimWorld(sim_config, seed=0)
    goal = world.command_gripper(-0.03, 1.0)
    travel = (OPEN - sim_config.gripper.limits.position_min) / sim_config.gripper.limits.max_velocity
    world.step(travel + sim_config.gripper.stall_timeout - 0.05)
    assert goal.result is None, "stalled at the limit for less than stall_timeout"
    world.step(0.1)
    assert goal.status == ABORTED and goal.result.stalled and not goal.result.reached_goal
    assert goal.result.position == pytest.approx(sim_config.gripper.limits.position_min)
    assert world.held_tube() is None


@pytest.mark.parametrize("lateral, forward", [(0.0, 0.0), (0.012, 0.0), (-0.01, 0.01), (0.0, -0.015)])
def test_a_grasp_inside_the_envelope_holds_the_tube_and_aborts_stalled_after_the_stall_timeout(
        sim_config, tools, lateral, forward):
    world = _world_at_a_tube(sim_config, tools, lateral=lateral, forward=forward)
    tools.gripper(world, OPEN)
    tools.move_arm(world, "pre_grasp")
    tools.move_arm(world, "grasp")
    stall = sim_config.gripper.stall_opening
    goal = world.command_gripper(CLOSED, 1.0)
    met_at = None
    while goal.result is None and world.time < 10.0:
        world.step(0.01)
        if met_at is None and world.held_tube() == "pink":
            met_at = world.time
    assert met_at is not None and world.held_tube() == "pink"
    # ABORTED only once the fingers have stood on the tube for longer than stall_timeout.
    assert world.time - met_at == pytest.approx(sim_config.gripper.stall_timeout, abs=0.03)
    assert goal.status == ABORTED and goal.result.stalled and not goal.result.reached_goal
    assert goal.result.position == pytest.approx(stall)
    assert world.latest_joint_states().positions[GRIPPER_JOINT] == pytest.approx(stall)
    assert world.tube_states()["pink"].held


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("lateral, forward", [(0.022, 0.0), (-0.035, 0.0), (0.0, 0.03)])
def test_a_tube_off_centre_beyond_the_envelope_is_knocked_or_pushed_not_held(sim_config, tools, seed, lateral,
                                                                              forward):
    world = _world_at_a_tube(sim_config, tools, seed=seed, lateral=lateral, forward=forward)
    before = world.tube_states()["pink"]
    goal = _grasp_sequence(world, tools)
    after = world.tube_states()["pink"]
    assert world.held_tube() is None and not after.held
    assert goal.status == SUCCEEDED and goal.result.reached_goal
    assert world.latest_joint_states().positions[GRIPPER_JOINT] == pytest.approx(CLOSED)
    assert (not after.standing) or math.hypot(after.x - before.x, after.y - before.y) > 0.005
    gx, gy, _ = world.gripper_position()
    assert (not after.standing) or math.hypot(after.x - gx, after.y - gy) >= sim_config.gripper.contact_radius


def test_a_tube_far_from_the_gripper_is_left_alone(sim_config, tools):
    world = _world_at_a_tube(sim_config, tools, lateral=0.08)
    before = world.tube_states()["pink"]
    goal = _grasp_sequence(world, tools)
    assert goal.result.reached_goal and world.held_tube() is None
    assert world.tube_states()["pink"] == before


def test_a_held_tube_moves_with_the_gripper_and_leaves_the_camera_view_in_carry(sim_config, tools):
    world = _world_at_a_tube(sim_config, tools)
    _grasp_sequence(world, tools)
    tools.move_arm(world, "lift")
    gx, gy, gz = world.gripper_position()
    pink = world.tube_states()["pink"]
    assert (pink.x, pink.y) == pytest.approx((gx, gy))
    assert world._tubes["pink"].z > 0.05
    tools.move_arm(world, "carry")
    pink = world.tube_states()["pink"]
    x, y, yaw = world.robot_pose()
    bearing = math.atan2(pink.y - y, pink.x - x) - yaw
    assert bearing == pytest.approx(1.3, abs=0.15)
    assert pink.held and pink.standing


def test_a_tube_set_down_in_front_of_a_tag_counts_as_placed_there(sim_config, tools):
    world = _world_at_a_tube(sim_config, tools, seed=3)
    _grasp_sequence(world, tools)
    tools.move_arm(world, "lift")
    board = world.layout.board(3)
    nx, ny = board.normal
    world.set_robot_pose(board.x + nx * 0.46, board.y + ny * 0.46, board.facing + math.pi)
    tools.move_arm(world, "place")
    tools.gripper(world, OPEN)
    tools.move_arm(world, "lift")
    for _ in range(20):
        world.command_velocity(-0.1, 0.0)
        world.step(0.05)
    pink = world.tube_states()["pink"]
    assert pink.standing and not pink.held and pink.placed_tag == 3
    assert world.placement()[0] == 3


def test_a_tube_let_go_high_falls_over(sim_config, tools):
    world = _world_at_a_tube(sim_config, tools)
    _grasp_sequence(world, tools)
    high = (0.0, 0.2, -0.35, -0.3)
    assert gripper_pose(high, sim_config.arm.mount).z > sim_config.gripper.standing_release_height
    tools.move_arm(world, high)
    tools.gripper(world, OPEN)
    assert not world.tube_states()["pink"].standing
