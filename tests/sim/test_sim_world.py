"""A world is fixed by its seed, keeps the layout rules, produces its sensors at their
rates, judges placements as the course does, and reads its configuration carefully."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from bt_executor.common.paths import config_file
from bt_executor.robot.interface import RobotInterface
from bt_executor.robot.types import ARM_JOINTS, JointTrajectory, TrajectoryPoint
from bt_executor.sim.config import SimConfig, SimConfigError
from bt_executor.sim.faults import FaultSet
from bt_executor.sim.reward import PlacementRewards, placement_reward
from bt_executor.sim.robot_adapter import SimRobot
from bt_executor.sim.topdown import render_topdown
from bt_executor.sim.tubes import out_of_board
from bt_executor.sim.world import SimWorld


def _run(world: SimWorld) -> None:
    for _ in range(40):
        world.command_velocity(0.15, 0.4)
        world.step(0.05)


def test_the_same_seed_gives_the_same_world_and_the_same_images(sim_config):
    first, second = SimWorld(sim_config, seed=11, faults=FaultSet.parse("all")), \
        SimWorld(sim_config, seed=11, faults=FaultSet.parse("all"))
    assert first.layout == second.layout
    _run(first)
    _run(second)
    assert first.robot_pose() == second.robot_pose()
    assert first.latest_camera_jpeg() == second.latest_camera_jpeg()
    np.testing.assert_array_equal(first.latest_scan().ranges, second.latest_scan().ranges)


def test_different_seeds_give_different_layouts(sim_config):
    layouts = [SimWorld(sim_config, seed=seed).layout for seed in range(5)]
    assert len({layout.robot_start for layout in layouts}) == 5
    assert len({tuple(layout.tube_starts.values()) for layout in layouts}) == 5


@pytest.mark.parametrize("seed", range(25))
def test_layouts_keep_the_clearances(sim_config, seed):
    layout = SimWorld(sim_config, seed=seed).layout
    clearance = sim_config.tubes.clearance
    x0, y0, _ = layout.robot_start
    assert abs(x0) <= sim_config.base.start_offset_max and abs(y0) <= sim_config.base.start_offset_max
    starts = list(layout.tube_starts.values())
    for i, (x, y) in enumerate(starts):
        assert layout.inside(x, y, clearance - 1e-9)
        assert math.hypot(x - x0, y - y0) >= clearance
        assert all(board.distance_to(x, y) >= clearance for board in layout.boards)
        assert all(math.hypot(x - ox, y - oy) >= clearance for ox, oy in starts[i + 1:])
    assert sorted(board.tag_id for board in layout.boards) == [1, 2, 3]
    for i, board in enumerate(layout.boards):
        assert all(math.hypot(board.x - o.x, board.y - o.y) >= sim_config.tags.min_spacing
                   for o in layout.boards[i + 1:])
        inward = (-board.x * board.normal[0] - board.y * board.normal[1])
        assert inward > 0


def test_some_layouts_have_free_standing_boards(sim_config):
    assert any(not board.on_wall for seed in range(20) for board in SimWorld(sim_config, seed=seed).layout.boards)


@pytest.mark.parametrize("out, along, standing, placed", [
    (0.10, 0.0, True, True), (0.04, 0.18, True, True), (0.34, -0.19, True, True),
    (0.0225, 0.0, True, True), (-0.05, 0.0, True, False), (0.40, 0.0, True, False), (0.10, 0.25, True, False),
    (0.10, 0.0, False, False)])
def test_a_tube_counts_as_placed_only_standing_inside_the_box(sim_config, out, along, standing, placed):
    world = SimWorld(sim_config, seed=1)
    board = world.layout.board(2)
    nx, ny = board.normal
    ax, ay = board.along
    world.set_tube("green", board.x + nx * out + ax * along, board.y + ny * out + ay * along, standing=standing)
    assert world.tube_states()["green"].placed_tag == (2 if placed else 0)
    assert world.placement()[1] == (2 if placed else 0)


@pytest.mark.parametrize("out, along, to_out, to_along", [
    (0.004, 0.05, 0.0225, 0.05), (-0.01, -0.1, 0.0225, -0.1), (0.10, 0.0, 0.10, 0.0), (0.004, 0.30, 0.004, 0.30)])
def test_a_tube_moved_into_a_board_stops_against_its_face(sim_config, out, along, to_out, to_along):
    board = SimWorld(sim_config, seed=1).layout.board(2)
    nx, ny = board.normal
    ax, ay = board.along

    x, y = out_of_board(board, board.x + nx * out + ax * along, board.y + ny * out + ay * along, radius=0.0225)

    assert board.face_coordinates(x, y) == pytest.approx((to_out, to_along))


def test_the_course_reward_is_100_only_for_the_goal_placement(sim_config):
    reward = sim_config.reward
    assert placement_reward({"pink": 3, "green": 1, "blue": 2}, reward) == 100
    assert placement_reward({"pink": 3, "green": 2, "blue": 1}, reward) == 0
    assert placement_reward({"pink": 3, "green": 1, "blue": 0}, reward) == 0


def test_rewards_are_published_on_each_placement_change(sim_config):
    rewards = PlacementRewards(("pink", "green", "blue"), sim_config.reward)
    assert rewards.update((0, 0, 0)) is None
    assert rewards.update((0, 0, 0)) is None
    assert rewards.update((3, 0, 0)) == (0, 0)
    assert rewards.update((3, 1, 0)) == (0, 0)
    assert rewards.update((3, 1, 2)) == (100, 0)
    assert rewards.update((3, 1, 0)) == (0, 1)


def test_sensors_arrive_at_their_rates(sim_config):
    world = SimWorld(sim_config, seed=0)
    stamps = {"camera": set(), "scan": set(), "odom": set(), "joints": set()}
    for _ in range(500):
        world.step(0.01)
        stamps["camera"].add(world.latest_camera_jpeg()[0])
        stamps["scan"].add(world.latest_scan().stamp if world.latest_scan() else None)
        stamps["odom"].add(world.latest_odometry().stamp)
        stamps["joints"].add(world.latest_joint_states().stamp)
    rates = {name: len(values - {None}) / 5.0 for name, values in stamps.items()}
    assert rates["camera"] >= 15
    assert 5 <= rates["scan"] <= 10
    assert rates["odom"] == pytest.approx(20, abs=0.3)
    assert rates["joints"] >= 20


def test_steps_that_are_not_whole_physics_steps_add_up(sim_config):
    world = SimWorld(sim_config, seed=0)
    for _ in range(30):
        world.step(0.0333)
    assert world.time == pytest.approx(0.99, abs=sim_config.physics_dt)
    with pytest.raises(ValueError, match="non-negative"):
        world.step(-0.1)


def test_sim_robot_is_the_robot_interface_over_the_world(sim_config):
    world = SimWorld(sim_config, seed=0)
    robot = SimRobot(world)
    for method in ("latest_camera", "latest_scan", "latest_odometry", "latest_joint_states", "send_velocity",
                   "send_arm_trajectory", "send_gripper", "announce_action"):
        assert callable(getattr(robot, method)) and hasattr(RobotInterface, method)
    assert robot.latest_camera() is None and robot.latest_scan() is None
    for _ in range(20):
        robot.send_velocity(0.0, 1.0)
        world.step(0.05)
    assert robot.latest_odometry().yaw > 0.5
    assert robot.latest_camera().image.shape == (250, 250, 3)
    robot.send_arm_trajectory(JointTrajectory(ARM_JOINTS, (TrajectoryPoint(1.0, (0.5, 0.0, 0.0, 0.0), (), ()),)))
    robot.send_gripper(-0.01, 1.0)
    world.step(2.0)
    assert robot.latest_joint_states().positions["joint1"] == pytest.approx(0.5, abs=1e-3)
    assert robot.gripper_goal.result.reached_goal
    robot.announce_action("pink", 3)
    assert robot.announced == [("pink", 3)]


def test_the_top_down_picture_shows_the_tubes_and_the_path(sim_config):
    world = SimWorld(sim_config, seed=0)
    _run(world)
    image = render_topdown(world)
    scale, margin = sim_config.topdown.pixels_per_metre, sim_config.topdown.margin
    assert image.shape == (int(3.0 * scale) + 2 * margin, int(3.0 * scale) + 2 * margin, 3)
    for name, state in world.tube_states().items():
        u = int(round(margin + (state.x + 1.5) * scale))
        v = int(round(margin + (1.5 - state.y) * scale))
        assert tuple(image[v, u]) == sim_config.tubes.colours_bgr[name]
    blank = render_topdown(world, path=[])
    assert np.count_nonzero(np.any(image != blank, axis=2)) > 50


def _write_config(tmp_path: Path, change) -> Path:
    data = yaml.safe_load(config_file("sim.yaml").read_text())
    change(data)
    path = tmp_path / "sim.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_a_missing_config_file_is_named(tmp_path):
    with pytest.raises(SimConfigError, match="nowhere.yaml"):
        SimConfig.load(tmp_path / "nowhere.yaml")


def test_a_bad_value_is_named_with_its_file_and_key(tmp_path):
    path = _write_config(tmp_path, lambda data: data["camera"].__setitem__("rate_hz", "fast"))
    with pytest.raises(SimConfigError, match=r"sim.yaml: camera.rate_hz: expected a finite number"):
        SimConfig.load(path)
    path = _write_config(tmp_path, lambda data: data["lidar"].pop("beams"))
    with pytest.raises(SimConfigError, match=r"lidar.beams: missing"):
        SimConfig.load(path)
    path = _write_config(tmp_path, lambda data: data["reward"]["goal"].__setitem__("pink", 7))
    with pytest.raises(SimConfigError, match=r"reward.goal.pink: 7 is not one of the tag ids"):
        SimConfig.load(path)
