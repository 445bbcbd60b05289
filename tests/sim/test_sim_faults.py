"""Each fault, switched on, does what its name says; switched off, it does nothing."""
from __future__ import annotations

import dataclasses
import math

import cv2
import numpy as np
import pytest

from bt_executor.sim.arm import gripper_pose
from bt_executor.sim.faults import FAULT_NAMES, FaultSet
from bt_executor.sim.world import SimWorld


def _with_faults(config, **changes):
    return dataclasses.replace(config, faults=dataclasses.replace(config.faults, **changes))


def test_fault_sets_parse_none_all_and_lists():
    assert FaultSet.parse("none").enabled == frozenset()
    # All but the cliff, which the tree cannot yet get around: it is asked for by name.
    assert FaultSet.parse("all").enabled == frozenset(FAULT_NAMES) - {"cliff"}
    faults = FaultSet.parse("grasp_slip, lidar_spikes")
    assert "grasp_slip" in faults and "lidar_spikes" in faults and "camera_drop" not in faults
    assert str(faults) == "grasp_slip,lidar_spikes"


def test_an_unknown_fault_is_named_with_the_valid_ones():
    with pytest.raises(ValueError) as error:
        FaultSet.parse("grasp_slip,camera_blur")
    assert "camera_blur" in str(error.value)
    assert all(name in str(error.value) for name in FAULT_NAMES)


def test_faults_do_not_change_the_layout(sim_config):
    assert SimWorld(sim_config, seed=5).layout == SimWorld(sim_config, seed=5, faults=FaultSet.parse("all")).layout


def _hold_pink(world: SimWorld, tools, pose: str = "lift") -> None:
    lane = tools.clear_lane(world)
    world.set_robot_pose(-0.6, lane, 0.0)
    tools.park_tubes_behind(world, keep=("pink",))
    world.set_tube("pink", *tools.ahead(world, gripper_pose(world.config.arm.limits.poses["grasp"], world.config.arm.mount).x))
    tools.gripper(world, 0.019)
    tools.move_arm(world, "pre_grasp")
    tools.move_arm(world, "grasp")
    tools.gripper(world, -0.01, wait=0.5)
    tools.move_arm(world, pose, duration=1.0, settle=0.0)
    assert world.held_tube() == "pink"


def test_grasp_slip_drops_the_held_tube_in_transport(sim_config, tools):
    config = _with_faults(sim_config, grasp_slip_probability=1.0, grasp_slip_after_s=(2.5, 2.5))
    world = SimWorld(config, seed=0, faults=FaultSet.parse("grasp_slip"))
    _hold_pink(world, tools)
    world.step(2.0)
    assert world.held_tube() is None
    assert not world.tube_states()["pink"].standing
    assert any(event.kind == "grasp_slip" for event in world.events)
    assert world.latest_joint_states().positions["gripper_left_joint"] < config.gripper.stall_opening - 0.005


def test_grasp_slip_held_just_off_the_floor_sets_the_tube_down_standing_ahead(sim_config, tools):
    config = _with_faults(sim_config, grasp_slip_probability=1.0, grasp_slip_after_s=(2.5, 2.5))
    world = SimWorld(config, seed=0, faults=FaultSet.parse("grasp_slip"))
    _hold_pink(world, tools, pose="low_lift")
    gripper = gripper_pose(world.config.arm.limits.poses["low_lift"], world.config.arm.mount)
    assert gripper.z < config.gripper.standing_release_height
    world.step(2.0)

    pink = world.tube_states()["pink"]
    assert world.held_tube() is None and pink.standing
    robot_x, robot_y, _ = world.robot_pose()
    ahead = math.hypot(pink.x - robot_x, pink.y - robot_y) - gripper.x
    assert config.gripper.contact_radius < ahead < config.gripper.contact_radius + 0.005
    assert not any(event.kind == "tube_knocked" for event in world.events)
    assert world.latest_joint_states().positions["gripper_left_joint"] < config.gripper.stall_opening - 0.005


def test_without_grasp_slip_the_tube_stays_held(sim_config, tools):
    config = _with_faults(sim_config, grasp_slip_probability=1.0, grasp_slip_after_s=(2.5, 2.5))
    world = SimWorld(config, seed=0)
    _hold_pink(world, tools)
    world.step(6.0)
    assert world.held_tube() == "pink"


def test_tube_nudge_moves_a_free_tube_by_the_configured_distance(sim_config):
    config = _with_faults(sim_config, tube_nudge_at_s=(1.0, 1.0), tube_nudge_distance=(0.2, 0.2))
    before = SimWorld(config, seed=2).tube_states()
    world = SimWorld(config, seed=2, faults=FaultSet.parse("tube_nudge"))
    world.step(0.9)
    assert world.tube_states() == before
    world.step(0.2)
    moved = [name for name, state in world.tube_states().items()
             if math.hypot(state.x - before[name].x, state.y - before[name].y) > 1e-9]
    assert len(moved) == 1
    state, start = world.tube_states()[moved[0]], before[moved[0]]
    assert math.hypot(state.x - start.x, state.y - start.y) == pytest.approx(0.2)
    assert state.standing
    calm = SimWorld(config, seed=2)
    calm.step(3.0)
    assert calm.tube_states() == before


def _frame_stamps(world: SimWorld, seconds: float) -> list[float]:
    stamps = []
    for _ in range(int(round(seconds / 0.01))):
        world.step(0.01)
        frame = world.latest_camera_jpeg()
        if frame is not None and (not stamps or frame[0] != stamps[-1]):
            stamps.append(frame[0])
    return stamps


def test_camera_drop_loses_frames(sim_config):
    config = _with_faults(sim_config, camera_drop_probability=0.5)
    dropping = SimWorld(config, seed=1, faults=FaultSet.parse("camera_drop"))
    stamps = _frame_stamps(dropping, 10.0)
    expected = sim_config.camera.rate_hz * 10.0
    assert 0.3 * expected < len(stamps) < 0.7 * expected
    assert dropping.frames_dropped + dropping.frames_rendered == pytest.approx(expected, abs=2)
    assert max(np.diff(stamps)) > 1.5 / sim_config.camera.rate_hz
    assert len(_frame_stamps(SimWorld(config, seed=1), 10.0)) == pytest.approx(expected, abs=2)


def test_camera_delay_delivers_frames_late(sim_config):
    config = _with_faults(sim_config, camera_delay_s=0.3)
    period = 1.0 / sim_config.camera.rate_hz
    late = SimWorld(config, seed=1, faults=FaultSet.parse("camera_delay"))
    on_time = SimWorld(config, seed=1)
    for world in (late, on_time):
        world.step(2.0)
    assert 0.3 - 1e-6 <= late.time - late.latest_camera_jpeg()[0] <= 0.3 + period
    assert on_time.time - on_time.latest_camera_jpeg()[0] < period


def test_link_latency_delivers_every_sensor_record_late_and_applies_commands_late(sim_config):
    config = _with_faults(sim_config, link_latency_s=0.3)
    slow = SimWorld(config, seed=1, faults=FaultSet.parse("link_latency"))
    slow.step(2.0)
    for record in (slow.latest_odometry(), slow.latest_scan(), slow.latest_joint_states()):
        assert 0.3 - 1e-6 <= slow.time - record.stamp <= 0.3 + 1.0 / config.lidar.rate_hz
    assert 0.3 - 1e-6 <= slow.time - slow.latest_camera_jpeg()[0] <= 0.3 + 1.0 / config.camera.rate_hz

    start = slow.robot_pose()
    slow.command_velocity(0.2, 0.0)
    slow.step(0.25)
    assert slow.robot_pose() == start
    slow.step(0.3)
    assert slow.robot_pose()[0] != start[0]


def test_lidar_spikes_add_short_false_ranges(exact_config):
    config = _with_faults(exact_config, lidar_spike_fraction=0.05, lidar_spike_range=(0.2, 0.5))
    spiky = SimWorld(config, seed=3, faults=FaultSet.parse("lidar_spikes"))
    clean = SimWorld(config, seed=3)
    for world in (spiky, clean):
        world.step(0.2)
    difference = np.abs(spiky.latest_scan().ranges - clean.latest_scan().ranges)
    spikes = np.nonzero(~(difference < 0.01))[0]
    assert len(spikes) == pytest.approx(0.05 * exact_config.lidar.beams, abs=2)
    assert np.all((spiky.latest_scan().ranges[spikes] >= 0.2) & (spiky.latest_scan().ranges[spikes] <= 0.5))


def test_tag_occlusion_hides_one_tag_for_a_while(sim_config, tools):
    config = _with_faults(sim_config, tag_occlusion_at_s=(1.0, 1.0), tag_occlusion_duration_s=(2.0, 2.0))
    world = SimWorld(config, seed=0, faults=FaultSet.parse("tag_occlusion"))
    occlusion = world.fault_schedule.tag_occlusion
    board = world.layout.board(occlusion.tag_id)
    nx, ny = board.normal
    world.set_robot_pose(board.x + nx * 0.9, board.y + ny * 0.9, board.facing + math.pi)
    seen = {}
    for time in (0.5, 2.0, 3.5):
        world.step(time - world.time)
        seen[time] = tools.detect_ids(world.latest_camera().image)
    assert occlusion.tag_id in seen[0.5]
    assert occlusion.tag_id not in seen[2.0]
    assert occlusion.tag_id in seen[3.5]


def test_lighting_change_scales_the_brightness(sim_config):
    config = _with_faults(sim_config, lighting_change_at_s=(1.0, 1.0), lighting_tint=0.0)
    world = SimWorld(config, seed=4, faults=FaultSet.parse("lighting_change"))
    change = world.fault_schedule.lighting_change
    world.step(0.9)
    before = float(cv2.cvtColor(world.latest_camera().image, cv2.COLOR_BGR2GRAY).mean())
    world.step(0.3)
    after = float(cv2.cvtColor(world.latest_camera().image, cv2.COLOR_BGR2GRAY).mean())
    assert after / before == pytest.approx(change.gain, rel=0.1)
    assert abs(change.gain - 1.0) >= 0.25
    steady = SimWorld(config, seed=4)
    steady.step(0.9)
    first = float(cv2.cvtColor(steady.latest_camera().image, cv2.COLOR_BGR2GRAY).mean())
    steady.step(0.3)
    later = float(cv2.cvtColor(steady.latest_camera().image, cv2.COLOR_BGR2GRAY).mean())
    assert later == pytest.approx(first, rel=0.02)
