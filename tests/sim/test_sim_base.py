"""The base drives and turns as commanded within the Create 3 limits, stops after the
command timeout, stops against walls and boards and pushes or knocks over tubes."""
from __future__ import annotations

import math

import pytest

from bt_executor.robot.types import ARM_JOINTS, WHEEL_JOINTS
from bt_executor.sim.geometry import wrap_angle
from bt_executor.sim.world import SimWorld


def _drive(world: SimWorld, linear: float, angular: float, seconds: float, period: float = 0.05) -> None:
    """Repeats a velocity command every ``period`` for ``seconds``, as a tree ticking at 20 Hz does."""
    for _ in range(int(round(seconds / period))):
        world.command_velocity(linear, angular)
        world.step(period)


def test_driving_forward_covers_speed_times_time_less_the_ramp(sim_config, tools):
    world = SimWorld(sim_config, seed=0)
    lane = tools.clear_lane(world)
    world.set_robot_pose(-1.0, lane, 0.0)
    tools.park_tubes_behind(world)
    _drive(world, 0.2, 0.0, 2.0)
    x, y, yaw = world.robot_pose()
    ramp = 0.2 ** 2 / (2 * sim_config.base.max_linear_acceleration)
    assert x - (-1.0) == pytest.approx(0.2 * 2.0 - ramp, abs=0.01)
    assert abs(y - lane) < 1e-6 and abs(yaw) < 1e-6
    odometry = world.latest_odometry()
    assert odometry.linear == pytest.approx(0.2)
    start_x, start_y, start_yaw = world.layout.robot_start
    c, s = math.cos(start_yaw), math.sin(start_yaw)
    assert odometry.x == pytest.approx(c * (x - start_x) + s * (y - start_y), abs=0.01)


def test_turning_turns_by_rate_times_time_less_the_ramp(sim_config):
    world = SimWorld(sim_config, seed=0)
    start_yaw = world.robot_pose()[2]
    _drive(world, 0.0, 1.0, 1.5)
    ramp = 1.0 ** 2 / (2 * sim_config.base.max_angular_acceleration)
    assert wrap_angle(world.robot_pose()[2] - start_yaw) == pytest.approx(1.5 - ramp, abs=0.02)
    assert world.latest_odometry().angular == pytest.approx(1.0)


def test_the_wheel_joints_turn_with_the_wheels_travel_and_never_carry_the_arms(sim_config, tools):
    world = SimWorld(sim_config, seed=0)
    lane = tools.clear_lane(world)
    world.set_robot_pose(-1.0, lane, 0.0)
    tools.park_tubes_behind(world)
    radius, track = sim_config.base.wheel_radius, sim_config.base.wheel_separation
    _drive(world, 0.2, 0.0, 1.0)
    _drive(world, 0.0, 0.0, 1.0)
    wheels = world.latest_wheel_states()
    assert list(wheels.positions) == list(WHEEL_JOINTS) and not set(wheels.positions) & set(ARM_JOINTS)
    travelled = world.robot_pose()[0] - (-1.0)
    assert wheels.positions["left_wheel_joint"] * radius == pytest.approx(travelled, rel=1e-3)
    assert wheels.positions["right_wheel_joint"] * radius == pytest.approx(travelled, rel=1e-3)
    before = dict(wheels.positions)
    start_yaw = world.robot_pose()[2]
    _drive(world, 0.0, 1.0, 1.0)
    _drive(world, 0.0, 0.0, 1.0)
    turned = wrap_angle(world.robot_pose()[2] - start_yaw)
    after = world.latest_wheel_states().positions
    # Turning in place: the wheels turn opposite ways by half the track's arc each.
    assert (after["right_wheel_joint"] - before["right_wheel_joint"]) * radius == pytest.approx(turned * track / 2,
                                                                                                 rel=1e-3)
    assert (after["left_wheel_joint"] - before["left_wheel_joint"]) * radius == pytest.approx(-turned * track / 2,
                                                                                               rel=1e-3)
    assert after["wheel_drop_left_joint"] == after["wheel_drop_right_joint"] == 0.0


def test_commands_beyond_the_create3_limits_are_clamped(sim_config):
    world = SimWorld(sim_config, seed=0)
    world.set_robot_pose(-1.0, 0.0, 0.0)
    _drive(world, 2.0, 0.0, 1.0)
    assert world.latest_odometry().linear == pytest.approx(0.306)
    _drive(world, 0.0, -9.0, 1.5)
    assert world.latest_odometry().angular == pytest.approx(-1.9)


def test_the_base_stops_once_commands_stop_for_the_timeout(sim_config, tools):
    world = SimWorld(sim_config, seed=0)
    world.set_robot_pose(-1.0, 0.0, 0.0)
    tools.park_tubes_behind(world)
    _drive(world, 0.2, 0.0, 1.0)
    world.step(sim_config.base.command_timeout - 0.05)
    assert world.latest_odometry().linear == pytest.approx(0.2)
    world.step(0.4)
    stopped_at = world.robot_pose()
    assert world.latest_odometry().linear == 0.0
    world.step(2.0)
    assert world.robot_pose() == stopped_at


def test_the_robot_stops_against_a_wall_and_counts_one_collision(sim_config, tools):
    world = SimWorld(sim_config, seed=0)
    world.set_robot_pose(0.0, 0.3, math.pi)
    tools.park_tubes_behind(world)
    half = world.layout.half_x
    _drive(world, 0.3, 0.0, 8.0)
    x = world.robot_pose()[0]
    assert x == pytest.approx(-half + sim_config.base.body_radius, abs=0.01)
    assert x >= -half + sim_config.base.body_radius - 1e-9
    assert world.collisions == 1
    _drive(world, -0.2, 0.0, 1.0)
    assert world.robot_pose()[0] > x + 0.1


def test_the_robot_stops_against_a_board(sim_config, tools):
    world = SimWorld(sim_config, seed=0)
    board = world.layout.boards[0]
    nx, ny = board.normal
    world.set_robot_pose(board.x + nx * 0.8, board.y + ny * 0.8, board.facing + math.pi)
    tools.park_tubes_behind(world)
    _drive(world, 0.25, 0.0, 6.0)
    x, y, _ = world.robot_pose()
    assert board.face_coordinates(x, y)[0] == pytest.approx(sim_config.base.body_radius, abs=0.01)
    assert world.collisions == 1


@pytest.mark.parametrize("seed", range(6))
def test_a_tube_in_the_robots_way_is_pushed_or_knocked_over(sim_config, tools, seed):
    world = SimWorld(sim_config, seed=seed)
    lane = tools.clear_lane(world)
    world.set_robot_pose(-1.0, lane, 0.0)
    tools.park_tubes_behind(world, keep=("pink",))
    world.set_tube("pink", -0.3, lane + 0.02)
    _drive(world, 0.25, 0.0, 4.0)
    pink = world.tube_states()["pink"]
    robot_x, robot_y, _ = world.robot_pose()
    assert world.collisions >= 1
    if pink.standing:
        reach = sim_config.base.body_radius + sim_config.tubes.radius
        assert math.hypot(pink.x - robot_x, pink.y - robot_y) >= reach
        assert any(e.kind == "tube_pushed" for e in world.events)
    else:
        assert any(e.kind == "tube_knocked" for e in world.events)
    assert math.hypot(pink.x + 0.3, pink.y - lane - 0.02) > 0.05


def test_both_outcomes_of_running_into_a_tube_happen(sim_config, tools):
    outcomes = set()
    for seed in range(12):
        world = SimWorld(sim_config, seed=seed)
        lane = tools.clear_lane(world)
        world.set_robot_pose(-1.0, lane, 0.0)
        tools.park_tubes_behind(world, keep=("pink",))
        world.set_tube("pink", -0.3, lane)
        _drive(world, 0.25, 0.0, 4.0)
        outcomes.add(world.tube_states()["pink"].standing)
    assert outcomes == {True, False}


def test_the_world_records_the_path_it_drove(sim_config, tools):
    world = SimWorld(sim_config, seed=0)
    world.set_robot_pose(-1.0, 0.0, 0.0)
    tools.park_tubes_behind(world)
    _drive(world, 0.2, 0.5, 3.0)
    x, y, _ = world.robot_pose()
    assert len(world.path) > 20
    assert math.hypot(world.path[-1][0] - x, world.path[-1][1] - y) < 0.02


def test_the_backup_limit_stops_a_long_reverse_and_raises_the_hazard(sim_config, tools):
    world = SimWorld(sim_config, seed=0)
    world.set_robot_pose(0.5, 0.0, 0.0)
    tools.park_tubes_behind(world)
    _drive(world, -0.15, 0.0, 4.0)
    limit = sim_config.base.backup_limit
    backed = 0.5 - world.robot_pose()[0]
    assert limit <= backed < limit + 0.02  # a reverse command beyond the room brakes the base
    assert world.latest_odometry().linear == pytest.approx(0.0)
    assert world.latest_hazards().has("backup_limit")
    assert [event.kind for event in world.events].count("backup_limit") == 1


def _reverse_lane(world: SimWorld, tools) -> float:
    """Puts the robot at x 0.5 on a clear lane facing +x, the tubes parked ahead of it."""
    lane = tools.clear_lane(world)
    world.set_robot_pose(0.5, lane, math.pi)
    tools.park_tubes_behind(world)
    world.set_robot_pose(0.5, lane, 0.0)
    return lane


@pytest.mark.parametrize("override", ["backup_only", "full"])
def test_with_the_safety_overridden_a_long_reverse_goes_on_without_the_hazard(sim_config, tools, override):
    world = SimWorld(sim_config, seed=0, safety_override=override)
    _reverse_lane(world, tools)
    _drive(world, -0.15, 0.0, 4.0)
    backed = 0.5 - world.robot_pose()[0]
    ramp = 0.15 ** 2 / (2 * sim_config.base.max_linear_acceleration)
    assert backed == pytest.approx(0.15 * 4.0 - ramp, abs=0.01)  # four times the 0.15 m limit
    assert world.latest_odometry().linear == pytest.approx(-0.15)
    assert not world.latest_hazards().has("backup_limit")
    assert "backup_limit" not in [event.kind for event in world.events]


@pytest.mark.parametrize("override, top", [("none", 0.306), ("backup_only", 0.306), ("full", 0.46)])
def test_only_a_full_override_raises_the_speed_limit(sim_config, tools, override, top):
    world = SimWorld(sim_config, seed=0, safety_override=override)
    lane = tools.clear_lane(world)
    world.set_robot_pose(-1.0, lane, 0.0)
    tools.park_tubes_behind(world)
    _drive(world, 0.6, 0.0, 1.0)
    assert world.latest_odometry().linear == pytest.approx(top)


def test_an_unknown_safety_override_is_refused_naming_the_values(sim_config):
    with pytest.raises(ValueError, match="must be one of none, backup_only, full, got 'off'"):
        SimWorld(sim_config, seed=0, safety_override="off")


def test_the_backup_limit_hazard_warns_before_the_base_stops(sim_config, tools):
    world = SimWorld(sim_config, seed=0)
    world.set_robot_pose(0.5, 0.0, 0.0)
    tools.park_tubes_behind(world)
    _drive(world, -0.1, 0.0, 0.5)
    assert not world.latest_hazards().has("backup_limit")
    base = sim_config.base
    _drive(world, -0.1, 0.0, (base.backup_limit - base.backup_warning) / 0.1 - 0.3)
    assert world.latest_hazards().has("backup_limit")
    assert world.latest_odometry().linear == pytest.approx(-0.1)


def test_driving_forward_gives_back_the_room_to_back_up(sim_config, tools):
    world = SimWorld(sim_config, seed=0)
    world.set_robot_pose(0.0, 0.0, 0.0)
    tools.park_tubes_behind(world)
    _drive(world, -0.15, 0.0, 3.0)
    _drive(world, 0.15, 0.0, 2.0)
    assert not world.latest_hazards().has("backup_limit")
    start = world.robot_pose()[0]
    _drive(world, -0.15, 0.0, 3.0)
    assert start - world.robot_pose()[0] >= sim_config.base.backup_limit


def test_turning_and_forward_commands_are_not_limited(sim_config, tools):
    world = SimWorld(sim_config, seed=0)
    world.set_robot_pose(0.0, 0.0, 0.0)
    tools.park_tubes_behind(world)
    _drive(world, -0.15, 0.0, 3.0)
    _drive(world, 0.0, 1.0, 1.0)
    assert world.latest_odometry().angular == pytest.approx(1.0)


def test_a_body_against_a_wall_reports_a_bump_until_it_backs_off(sim_config, tools):
    world = SimWorld(sim_config, seed=0)
    world.set_robot_pose(0.0, 0.3, math.pi)
    tools.park_tubes_behind(world)
    _drive(world, 0.3, 0.0, 3.0)
    assert not world.latest_hazards().has("bump")
    _drive(world, 0.3, 0.0, 5.0)
    hazards = world.latest_hazards()
    assert hazards.has("bump") and hazards.stamp == pytest.approx(world.time, abs=0.06)
    _drive(world, -0.2, 0.0, 1.0)
    assert not world.latest_hazards().has("bump")
