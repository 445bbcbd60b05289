"""The cliff fault: a drop clear of what the mission needs, which the Create 3's cliff
sensors report and the base will not drive over forward unless its safety is fully
overridden."""
from __future__ import annotations

import pytest

from bt_executor.sim.cliff import CliffDrop
from bt_executor.sim.faults import FaultSet
from bt_executor.sim.world import SimWorld

CLIFF = FaultSet.parse("cliff")


def _drive(world: SimWorld, linear: float, angular: float, seconds: float, period: float = 0.05) -> None:
    for _ in range(int(round(seconds / period))):
        world.command_velocity(linear, angular)
        world.step(period)


def _facing_a_drop(sim_config, tools, override: str = "none") -> tuple[SimWorld, float]:
    """A robot at x -1.0 on a clear lane facing +x, a drop whose near edge is at x -0.5."""
    world = SimWorld(sim_config, seed=0, faults=CLIFF, safety_override=override)
    lane = tools.clear_lane(world)
    world.set_robot_pose(-1.0, lane, 0.0)
    tools.park_tubes_behind(world)
    world.cliff = CliffDrop(-0.3, lane, 0.2)
    return world, lane


@pytest.mark.parametrize("seed", range(20))
def test_the_drop_keeps_clear_of_the_start_the_tubes_and_the_boards_fronts(sim_config, seed):
    world = SimWorld(sim_config, seed=seed, faults=CLIFF)
    drop, keep = world.cliff, sim_config.base.body_radius + sim_config.faults.cliff_clearance
    assert drop is not None
    low, high = sim_config.faults.cliff_side
    assert low / 2 <= drop.half <= high / 2
    assert world.layout.inside(drop.x, drop.y, drop.half)
    x, y, _ = world.layout.robot_start
    assert drop.distance_to(x, y) >= keep
    assert all(drop.distance_to(tx, ty) >= keep for tx, ty in world.layout.tube_starts.values())
    for board in world.layout.boards:
        nx, ny = board.normal
        assert drop.distance_to(board.x + nx * 0.5, board.y + ny * 0.5) >= keep


def test_without_the_fault_there_is_no_drop(sim_config):
    world = SimWorld(sim_config, seed=0)
    assert world.cliff is None
    _drive(world, 0.0, 1.0, 1.0)
    assert not world.latest_hazards().has("cliff")


def test_the_base_stops_at_the_edge_reports_its_front_cliff_sensors_and_may_turn_and_back_away(sim_config, tools):
    world, _ = _facing_a_drop(sim_config, tools)
    _drive(world, 0.2, 0.0, 4.0)
    x, y, _ = world.robot_pose()
    front = sim_config.base.cliff_sensors["cliff_front_left"][0]
    # Stopped with its front sensors just over the edge (braking from 0.2 m/s), its centre on the floor.
    assert -0.5 - front <= x < -0.5 - front + 0.04 and not world.cliff.contains(x, y)
    assert world.latest_odometry().linear == pytest.approx(0.0)
    frames = {hazard.frame_id for hazard in world.latest_hazards().detections if hazard.kind == "cliff"}
    assert frames == {"cliff_front_left", "cliff_front_right"}
    assert [event.kind for event in world.events].count("cliff") == 1
    _drive(world, 0.0, 1.0, 0.5)
    assert world.robot_pose()[2] > 0.3, "turning stays allowed at the edge"
    _drive(world, -0.1, 0.0, 1.5)
    _drive(world, 0.0, 0.0, 0.5)
    assert world.robot_pose()[0] < x - 0.05 and not world.latest_hazards().has("cliff")


def test_with_the_safety_fully_overridden_the_base_drives_over_the_edge_and_falls(sim_config, tools):
    world, _ = _facing_a_drop(sim_config, tools, override="full")
    _drive(world, 0.2, 0.0, 4.0)
    x, y, _ = world.robot_pose()
    assert world.cliff.contains(x, y) and "cliff_fall" in [event.kind for event in world.events]
    _drive(world, -0.2, 0.0, 1.0)
    assert world.robot_pose()[:2] == (x, y), "a fallen robot moves no more"
    assert world.latest_odometry().linear == 0.0
