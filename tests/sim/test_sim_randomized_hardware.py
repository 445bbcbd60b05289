"""The randomized world's camera and arm as built: the frame is made by a camera whose
focal lengths, optical centre, mount and pitch and roll differ from what camera_info and
robot_geometry.yaml say, the links stand off their encoders' zeros, and the gripper's
encoder reads the stall on a tube off by its calibration error."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from bt_executor.common.paths import config_file
from bt_executor.motion.controller_rules import GRIPPER_GOAL_TOLERANCE
from bt_executor.perception.colour_blobs import detect_tubes
from bt_executor.perception.perception_config import load_perception_config
from bt_executor.robot.types import GRIPPER_JOINT
from bt_executor.sim.arm import gripper_pose
from bt_executor.sim.config import load_randomized_ranges
from bt_executor.sim.world import SimWorld

OPEN, CLOSED = 0.019, -0.01  # the gripper's named open and close positions (arm.yaml)


@pytest.fixture(scope="module")
def ranges():
    return load_randomized_ranges()


def test_the_camera_errors_are_drawn_within_their_ranges(sim_config, ranges):
    draws = [SimWorld(sim_config, seed=seed, randomized=ranges).draw for seed in range(30)]
    for draw in draws:
        assert all(ranges.camera_focal_error[0] <= e <= ranges.camera_focal_error[1] for e in draw.camera_focal_error)
        assert all(ranges.camera_centre_error[0] <= e <= ranges.camera_centre_error[1]
                   for e in draw.camera_centre_error)
        assert all(ranges.arm_joint_offset[0] <= e <= ranges.arm_joint_offset[1] for e in draw.arm_joint_offsets)
        assert len(draw.arm_joint_offsets) == 4
    assert len({draw.camera_tilt for draw in draws}) == len(draws)


@pytest.mark.parametrize("seed", [1, 6, 9])
def test_a_tube_shows_where_the_camera_as_built_puts_it_while_camera_info_keeps_the_calibration(
        sim_config, ranges, tools, seed):
    world = SimWorld(sim_config, seed=seed, randomized=ranges)
    draw, camera = world.draw, world.config.camera
    perception = load_perception_config(config_file("perception.yaml"))
    assert np.array_equal(world.camera_matrix, [[camera.fx, 0, camera.cx], [0, camera.fy, camera.cy], [0, 0, 1]])
    name = world.config.tubes.names[1]
    x, y = world.layout.robot_start[:2]
    world.set_robot_pose(x, y, 0.0)
    tools.park_tubes_behind(world)
    distance, lateral = 0.8, 0.1
    world.set_tube(name, x + distance, y - lateral)
    found = [tube for tube in detect_tubes(world.render_camera(), world.camera_matrix, perception.hsv)
             if tube.colour == name]
    assert len(found) == 1
    depth = distance - camera.mount_forward
    near = depth - draw.tube_diameter / 2.0
    centre = tools.project_drawn(draw, camera, lateral, depth, draw.tube_height / 2.0)
    foot = tools.project_drawn(draw, camera, lateral, near, 0.0)
    left, top, width, height = found[0].bbox
    assert found[0].cx == pytest.approx(centre[0], abs=1.5)
    assert top + height == pytest.approx(foot[1], abs=2.0)
    # Against the calibrated model alone the foot is off by more than a pixel or two.
    nominal_foot = camera.cy + camera.mount_height * camera.fy / near
    assert abs(foot[1] - nominal_foot) > 1.0


def test_the_links_stand_off_the_encoders_by_the_drawn_offsets(sim_config, ranges, tools):
    world = SimWorld(sim_config, seed=2, randomized=ranges)
    tools.move_arm(world, "grasp")
    reported = np.array(world.arm_positions())
    assert reported == pytest.approx(sim_config.arm.limits.poses["grasp"], abs=1e-6)
    x, y, yaw = world.robot_pose()
    for links in (reported + np.array(world.draw.arm_joint_offsets), reported):
        pose = gripper_pose(links, world.config.arm.mount)
        expected = (x + math.cos(yaw) * pose.x - math.sin(yaw) * pose.y,
                    y + math.sin(yaw) * pose.x + math.cos(yaw) * pose.y, pose.z)
        if links is reported:
            assert np.linalg.norm(np.subtract(world.gripper_position(), expected)) > 0.002
        else:
            assert world.gripper_position() == pytest.approx(expected, abs=1e-9)


def test_the_gripper_reports_the_stall_on_a_drawn_tube_off_by_its_calibration_error(sim_config, ranges, tools):
    nominal = sim_config.gripper.stall_opening

    def stall(draw) -> float:
        return nominal + (draw.tube_diameter - sim_config.tubes.diameter) / 2.0 + draw.gripper_calibration_error

    # A stop within the controller's goal tolerance of the closed position would count as reached, not stalled.
    world = next(w for w in (SimWorld(sim_config, seed=seed, randomized=ranges) for seed in range(20))
                 if stall(w.draw) > CLOSED + GRIPPER_GOAL_TOLERANCE + 0.001
                 and abs(w.draw.gripper_calibration_error) > 0.001)
    draw = world.draw
    lane = tools.clear_lane(world)
    world.set_robot_pose(-0.6, lane, 0.0)
    tools.park_tubes_behind(world, keep=("pink",))
    tools.gripper(world, OPEN)
    tools.move_arm(world, "pre_grasp")
    tools.move_arm(world, "grasp")
    gx, gy, _ = world.gripper_position()
    world.set_tube("pink", gx, gy)
    goal = world.command_gripper(CLOSED, 1.0)
    world.step(3.0)
    assert world.held_tube() == "pink" and goal.result.stalled
    assert world.latest_joint_states().positions[GRIPPER_JOINT] == pytest.approx(stall(draw), abs=1e-6)


def test_the_lens_bends_the_frame_by_its_drawn_distortion_which_camera_info_reports(sim_config, ranges, tools):
    world = SimWorld(sim_config, seed=4, randomized=ranges)
    k1, k2, *rest = world.camera_distortion
    assert ranges.lens_k1[0] <= k1 <= ranges.lens_k1[1] and ranges.lens_k2[0] <= k2 <= ranges.lens_k2[1]
    assert rest == [0.0, 0.0, 0.0] and world.camera_distortion == world.draw.lens_distortion
    assert SimWorld(sim_config, seed=4).camera_distortion == ()
    # The same view through the drawn lens and through a distortion-free one of the same
    # world differs only away from the optical centre.
    pinhole = SimWorld(sim_config, seed=4, randomized=dataclasses.replace(ranges, lens_k1=(0.0, 0.0),
                                                                         lens_k2=(0.0, 0.0)))
    for each in (world, pinhole):
        each.set_robot_pose(*each.layout.robot_start[:2], 0.0)
        tools.park_tubes_behind(each)
    through_lens, plain = (each.render_camera().astype(int) for each in (world, pinhole))
    change = np.abs(through_lens - plain).sum(axis=2)
    assert change[115:135, 115:135].mean() < 3.0 < change[:, :15].mean() + change[:, -15:].mean()


def test_a_tube_casts_a_soft_shadow_on_the_floor_away_from_the_light(sim_config, ranges, tools):
    lit, shadowed = (SimWorld(sim_config, seed=4, randomized=dataclasses.replace(
        ranges, shadow_strength=(strength, strength), light_elevation=(0.8, 0.8), lens_k1=(0.0, 0.0),
        lens_k2=(0.0, 0.0))) for strength in (0.0, 0.5))
    assert shadowed.draw.shadow_strength == 0.5 and lit.draw.shadow_strength == 0.0
    for world in (lit, shadowed):
        x, y = world.layout.robot_start[:2]
        world.set_robot_pose(x, y, 0.0)
        tools.park_tubes_behind(world)
        world.set_tube(world.config.tubes.names[0], x + 0.8, y)
    plain, dark = (world.render_camera().astype(int).sum(axis=2) for world in (lit, shadowed))
    change = plain - dark
    # The room light comes from azimuth 0.8 rad (up and to the left of +x): the shadow
    # falls back towards the robot and to its right, on the floor below the tube's foot.
    assert change.min() >= -6 and change.max() > 60  # darker only (give or take the noise)
    rows, cols = np.nonzero(change[:, 95:155] > 30)  # around the tube (the clutter casts its own)
    foot_row = 125 + world.camera_matrix[1, 1] * world.config.camera.mount_height / (0.8 - world.config.camera.mount_forward)
    assert rows.min() > foot_row - 5 and np.mean(cols + 95) > 125
